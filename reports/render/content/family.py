"""The plant family: bounds, Kharitonov polynomials, vertex plants, and the paper's printed plants checked exactly against the box.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from reports.result.study_result import StudyResult

from .formatting import _dec, format_poly


@dataclass(frozen=True, slots=True)
class PaperPlant:
    """A plant printed in the paper, checked exactly against the study's box.

    Attributes
    ----------
    figure : str
        Where the paper prints it (``"Fig. 17"``).
    text : str
        The plant as printed.
    num, den : tuple of str
        Its coefficients as printed (descending powers of s).
    applies : bool
        Same numerator and denominator degrees as the family (else not compared).
    in_box : bool
        Every printed coefficient lies within the family's bounds.
    vertex : str or None
        The vertex plant's label it equals, None if it is no vertex.
    outside : tuple of str
        The coefficients outside their interval (``"num s⁰: 18.6 < 19.2"``).
    scaled : str or None
        When not in the box as printed: the scale factors λ for which λ·(num, den)
        — the same transfer function — lies in the box, or None when none does.
    verdict : str
        One sentence.
    """

    figure: str
    text: str
    num: tuple[str, ...]
    den: tuple[str, ...]
    applies: bool
    in_box: bool
    vertex: str | None
    outside: tuple[str, ...]
    scaled: str | None
    verdict: str


#: The plants the paper prints with its figures: ``(figure, num, den)`` in descending powers of s (paper.md).
#: The DC motor (§VI, again with Fig. 22) is ``K/((Js + b)(Ls + R) + K²)`` as printed; §IX's SMC plant is the
#: same motor divided by J·L = 0.00676 and rounded (0.6/0.00676 = 88.757…, 0.1622/0.00676 = 23.994…,
#: 0.36/0.00676 = 53.254…), so in the DC motor's box it lies there only once scaled back.
PAPER_PLANTS = (
    ("Fig. 16", ("9.6",), ("1.2", "4.8", "6.4")),
    ("Fig. 17", ("28.8",), ("1.2", "7.2", "20.8", "28.8")),
    ("Fig. 18, 19", ("8",), ("1", "4", "8")),
    ("Fig. 20", ("18.6",), ("1", "9.9", "23.4", "26.6")),
    ("Sec. V (nominal)", ("24",), ("1", "9", "26", "24")),
    ("Sec. VI, Fig. 22 (DC motor)", ("0.6",), ("0.00676", "0.1622", "0.36")),
    ("Sec. IX (SMC motor)", ("88.76",), ("1", "24", "53.25")),
)


@dataclass(frozen=True, slots=True)
class FamilyContent:
    """The plant family section.

    Attributes
    ----------
    num_bounds, den_bounds : tuple of (str, str, str)
        Per coefficient: ``(power, lower, upper)``, decimals (exact values in
        ``results.json``); power as ``"s³"``.
    kharitonov_num, kharitonov_den : tuple of (str, str)
        ``(name, polynomial)``.
    vertices : tuple of (str, str, str)
        ``(label, numerator, denominator)`` of the distinct vertex plants.
    vertex_reason : str
        Why this many vertices.
    order, relative_degree : int
    paper_plants : tuple of PaperPlant
    notes : tuple of str
        The verification's notes (the DC motor's conservative box).
    """

    num_bounds: tuple[tuple[str, str, str], ...]
    den_bounds: tuple[tuple[str, str, str], ...]
    kharitonov_num: tuple[tuple[str, str], ...]
    kharitonov_den: tuple[tuple[str, str], ...]
    vertices: tuple[tuple[str, str, str], ...]
    vertex_reason: str
    order: int
    relative_degree: int
    paper_plants: tuple[PaperPlant, ...]
    notes: tuple[str, ...]


def _power(p: int) -> str:
    return "s" + str(p).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))


def _paper_plant(figure: str, num: tuple[str, ...], den: tuple[str, ...], result: StudyResult) -> PaperPlant:
    fam = result.family
    n, d = [Fraction(x) for x in num], [Fraction(x) for x in den]
    text = f"{format_poly(n)} / ({format_poly(d)})"
    if len(n) != len(fam.num_bounds) or len(d) != len(fam.den_bounds):
        return PaperPlant(figure, text, num, den, False, False, None, (), None,
                          "not of this family's degrees: not compared")
    coeffs = n + d
    bounds = list(fam.num_bounds) + list(fam.den_bounds)
    names = [f"num {_power(len(n) - 1 - i)}" for i in range(len(n))] + \
            [f"den {_power(len(d) - 1 - i)}" for i in range(len(d))]
    outside = []
    for name, c, (lo, hi) in zip(names, coeffs, bounds):
        if c < lo:
            outside.append(f"{name}: {_dec(c)} < {_dec(lo)}")
        elif c > hi:
            outside.append(f"{name}: {_dec(c)} > {_dec(hi)}")
    vertex = next((v.label for v in fam.vertices if tuple(v.num) == tuple(n) and tuple(v.den) == tuple(d)), None)
    scaled = None
    if outside:
        lo_l, hi_l = Fraction(0), None
        feasible = True
        for c, (lo, hi) in zip(coeffs, bounds):
            if c == 0:
                feasible &= lo <= 0 <= hi
                continue
            a, b = sorted((lo / c, hi / c))
            lo_l, hi_l = max(lo_l, a), (b if hi_l is None else min(hi_l, b))
        if feasible and hi_l is not None and lo_l <= hi_l and hi_l > 0:
            scaled = f"λ ∈ [{float(lo_l):.4g}, {float(hi_l):.4g}]"
    if vertex is not None:
        verdict = f"a vertex plant of the box ({vertex})"
    elif not outside:
        verdict = "inside the box, not a vertex"
    else:
        verdict = "outside the box as printed (" + "; ".join(outside) + ")"
        if scaled is not None:
            verdict += (f"; the same transfer function with numerator and denominator scaled by {scaled} "
                        "has every coefficient in the box")
    return PaperPlant(figure, text, num, den, True, not outside, vertex, tuple(outside), scaled, verdict)


def _family(result: StudyResult) -> FamilyContent:
    fam = result.family
    summary = result.study.summary
    bounds = lambda bs: tuple((_power(len(bs) - 1 - i), _dec(lo), _dec(hi)) for i, (lo, hi) in enumerate(bs))
    vertices = tuple((v.label, format_poly(v.num), format_poly(v.den)) for v in fam.vertices)
    plant = summary.get("plant", {})
    return FamilyContent(
        num_bounds=bounds(fam.num_bounds), den_bounds=bounds(fam.den_bounds),
        kharitonov_num=tuple((k, format_poly(c)) for k, c in fam.kharitonov_num),
        kharitonov_den=tuple((k, format_poly(c)) for k, c in fam.kharitonov_den),
        vertices=vertices, vertex_reason=str(summary.get("vertices", {}).get("reason", "")),
        order=int(plant.get("order", len(fam.den_bounds) - 1)),
        relative_degree=int(plant.get("relative_degree", len(fam.den_bounds) - len(fam.num_bounds))),
        paper_plants=tuple(_paper_plant(f, n, d, result) for f, n, d in PAPER_PLANTS), notes=tuple(result.notes))
