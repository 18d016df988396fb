"""The content of a study's report, as frozen, renderer-neutral data: what the HTML and the PDF both show.

:func:`report_content` turns a :class:`~reports.result.study_result.StudyResult`
(``results.json``), optionally the certificate document (``certificate.json``),
the trajectories (``trajectories.npz``, read by :func:`read_trajectories`) and
the derivation (:class:`~reports.run.derive.Derivation` sections, or the
saved equations of :func:`equations_from_json`) into a :class:`ReportContent`:
numbers, strings and figure data (numpy arrays, decimated to plot
resolution) — nothing in it knows HTML or Typst. Renderers only render
(:mod:`reports.render.html`, :mod:`reports.render.pdf`); every number a
renderer prints is a string or float of this model.

The model, section by section (each :class:`ReportContent` attribute):

``verdicts`` : :class:`VerdictTable`
    One row per controller: certified or not, by which method (segments,
    Lyapunov, reaching), scope (global / local), and the worst case over
    every disturbance and vertex plant of ITAE, IAE, overshoot, settling,
    recovery, TV(u), peak |u|; ``Cell.best`` marks the best value per column.
``metrics`` : :class:`MetricsTable`
    The worst case per controller × disturbance (the full table).
``family`` : :class:`FamilyContent`
    Bounds, Kharitonov polynomials, distinct vertex plants, and the paper's
    printed plants checked exactly against the box (:class:`PaperPlant`).
``equations`` : tuple of :class:`EquationGroup`
    The derivation (eq. 1–3, Q, δ = F1·D + F2·N, the equivalent controls),
    each equation as text, LaTeX and presentation MathML.
``responses`` : tuple of :class:`ResponseFigure`
    Per disturbance, per controller: output envelope (min/max over every
    simulated plant), control-signal envelope, DOB estimate against the true
    disturbance.
``frequency`` : :class:`FrequencyFigure` or None
    |S_DOB(jω)| and |T_DOB(jω)| in dB for every vertex plant (None without DOB).
``value_sets`` : tuple of :class:`ValueSetFigure`
    Per certified-linear controller, the value set of δ(jω) over the family at
    a few frequencies, and its distance from the origin.
``certificate`` : :class:`CertificateSummary`
``differences`` : tuple of :class:`Difference`
    Where the paper differs from what dobsmc computes.
``legend`` : tuple of :class:`MetricLegend`
``variants`` : tuple of :class:`VariantGroup`
    Controllers of one type that differ only in DOB / low-pass filter.

Section and figure ids (``SECTIONS``, ``ResponseFigure.id`` …) are stable:
the HTML uses them as element ids, tests and the browser test locate by them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import sympy as sp

from ..result.study_result import StudyResult

__all__ = [
    "SECTIONS", "Cell", "Column", "VerdictRow", "VerdictTable", "MetricsRow", "MetricsTable", "PaperPlant",
    "FamilyContent", "Equation", "EquationGroup", "Band", "ResponsePanel", "ResponseFigure", "FrequencyFigure",
    "ValueSetFigure", "ResponseGroup", "CertificateEntry", "CertificateSummary", "Difference", "MetricLegend", "VariantGroup",
    "Trajectories", "ReportContent", "report_content", "read_trajectories", "equations_of", "equations_to_json",
    "equations_from_json", "PAPER_PLANTS", "format_number", "format_poly",
]

#: The report's sections in order: ``(id, title)``. Renderers use the ids as anchors.
SECTIONS = (
    ("verdicts", "Verdicts"),
    ("family", "The plant family"),
    ("equations", "Derived equations"),
    ("responses", "Time responses"),
    ("frequency", "DOB sensitivity over frequency"),
    ("value-sets", "Kharitonov value sets"),
    ("certificate", "Certificate"),
    ("paper-differences", "Where the paper differs"),
    ("metrics", "Worst case per disturbance"),
    ("legend", "Metric legend"),
)

#: Points per plotted time series (min/max per bin: chattering stays visible as a band).
PLOT_POINTS = 120


# ---------------------------------------------------------------- formatting

def format_number(x: float | Fraction | None, digits: int = 4) -> str:
    """A number for reading: ``4`` significant digits, ``"—"`` for None.

    Parameters
    ----------
    x : float, Fraction or None
    digits : int
        Significant digits.
    """
    if x is None:
        return "—"
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    if abs(x) >= 10 ** digits:  # "g" would switch to an exponent here (3.789e+04); whole numbers read better
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def _dec(q: Fraction) -> str:
    """An exact rational as a short decimal (exact when it terminates within 6 digits)."""
    f = float(q)
    s = f"{f:.6g}"
    return s


def format_poly(coeffs: Sequence[Fraction], var: str = "s") -> str:
    """A polynomial in descending powers of ``var`` as text (``1.2 s³ + 7.2 s² + 20.8 s + 28.8``).

    Parameters
    ----------
    coeffs : sequence of Fraction
        Descending powers.
    var : str
    """
    sup = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")
    n = len(coeffs) - 1
    terms = []
    for k, c in enumerate(coeffs):
        p = n - k
        if c == 0:
            continue
        mag = _dec(abs(Fraction(c)))
        power = "" if p == 0 else (var if p == 1 else var + str(p).translate(sup))
        body = (mag if p == 0 or mag != "1" else "") + (" " if power and mag != "1" else "") + power
        sign = "−" if c < 0 else "+"
        terms.append((sign, body))
    if not terms:
        return "0"
    text = ("−" if terms[0][0] == "−" else "") + terms[0][1]
    for sign, body in terms[1:]:
        text += f" {sign} {body}"
    return text


# ---------------------------------------------------------------- verdicts

@dataclass(frozen=True, slots=True)
class Column:
    """A metric column: its key in the worst-case records, title, unit and which way is better.

    Attributes
    ----------
    key : str
        :data:`design.metrics.METRICS` name (``"itae"``).
    title : str
    unit : str
        ``""`` when dimensionless.
    lower_is_better : bool
    """

    key: str
    title: str
    unit: str
    lower_is_better: bool = True


@dataclass(frozen=True, slots=True)
class Cell:
    """One table value.

    Attributes
    ----------
    text : str
        As printed (``"—"``: does not exist, see the legend).
    value : float or None
    best : bool
        The best value of its column.
    """

    text: str
    value: float | None
    best: bool = False


#: The verdict table's metric columns.
VERDICT_COLUMNS = (
    Column("itae", "ITAE", "s²"),
    Column("iae", "IAE", "s"),
    Column("overshoot", "overshoot", "%"),
    Column("settling_time", "settling", "s"),
    Column("recovery_time", "recovery", "s"),
    Column("tv_u", "TV(u)", ""),
    Column("peak_u", "peak |u|", ""),
)

#: The per-disturbance table's columns.
METRICS_COLUMNS = (
    Column("iae", "IAE", "s"), Column("ise", "ISE", "s"), Column("itae", "ITAE", "s²"),
    Column("overshoot", "OS", "%"), Column("settling_time", "Ts", "s"), Column("steady_state_error", "|e_ss|", ""),
    Column("peak_u", "peak |u|", ""), Column("tv_u", "TV(u)", ""), Column("peak_dev", "dev", ""),
    Column("recovery_time", "Trec", "s"), Column("dob_rms", "DOB rms", ""),
)

#: Metrics for which None means "never within the window" (worse than any value), not "does not apply".
_NONE_IS_WORST = {"settling_time", "recovery_time", "rise_time"}


@dataclass(frozen=True, slots=True)
class VerdictRow:
    """One controller's verdict and worst-case metrics.

    Attributes
    ----------
    controller, type : str
    dob : bool
        Inside the DOB loop.
    lpf_tau : str or None
        The low-pass filter's time constant [s] as printed, None without.
    certified : bool
    verdict : str
        ``certified``, ``counterexample`` or ``not_certified``.
    how : str
        ``"segments"``, ``"Lyapunov"``, ``"reaching"``, ``"vertices"`` or
        ``"—"`` (not certified).
    method : str
        The method as the verifier names it (``""`` if none).
    scope : str
        ``"global"``, ``"local"`` or ``"—"``.
    scope_detail : str
        The verifier's scope sentence.
    reason : str
    cells : tuple of Cell
        One per :attr:`VerdictTable.columns`.
    simulated : bool
        False: the controller was not simulated (cells all ``"—"``).
    """

    controller: str
    type: str
    dob: bool
    lpf_tau: str | None
    certified: bool
    verdict: str
    how: str
    method: str
    scope: str
    scope_detail: str
    reason: str
    cells: tuple[Cell, ...]
    simulated: bool


@dataclass(frozen=True, slots=True)
class VerdictTable:
    """The verdict table (first in the report).

    Attributes
    ----------
    columns : tuple of Column
    rows : tuple of VerdictRow
    note : str
        What the metric cells are (worst case over what).
    """

    columns: tuple[Column, ...]
    rows: tuple[VerdictRow, ...]
    note: str


@dataclass(frozen=True, slots=True)
class MetricsRow:
    """The worst case of one controller under one disturbance.

    Attributes
    ----------
    controller, disturbance : str
    members : int
        Plants in the group.
    cells : tuple of Cell
    """

    controller: str
    disturbance: str
    members: int
    cells: tuple[Cell, ...]


@dataclass(frozen=True, slots=True)
class MetricsTable:
    """Worst case per controller × disturbance; best marked per column within each disturbance.

    Attributes
    ----------
    columns : tuple of Column
    rows : tuple of MetricsRow
    """

    columns: tuple[Column, ...]
    rows: tuple[MetricsRow, ...]


def _how(method: str | None) -> str:
    if not method:
        return "—"
    m = method.lower()
    if "lyapunov" in m:
        return "Lyapunov"
    if "reaching" in m:
        return "reaching"
    if "segment" in m:
        return "segments"
    if "vert" in m or "kharitonov" in m:
        return "vertices"
    return method


def _scope(scope: str | None) -> str:
    if not scope:
        return "—"
    return "global" if scope.startswith("global") else ("local" if scope.startswith("local") else scope)


def _worse(key: str, a: float | None, b: float | None) -> float | None:
    """The worse of two worst-case values (None: never within the window, for settling/recovery)."""
    if key in _NONE_IS_WORST and (a is None or b is None):
        return None
    if a is None:
        return b
    if b is None:
        return a
    return max(a, b)


def _mark_best(columns: Sequence[Column], values: Sequence[Sequence[float | None]]) -> list[list[Cell]]:
    rows = [[Cell(format_number(v), v) for v in r] for r in values]
    for j, col in enumerate(columns):
        present = [r[j] for r in values if r[j] is not None]
        if len(present) < 2 and len(values) > 1 and len(present) == 0:
            continue
        if not present:
            continue
        best = min(present) if col.lower_is_better else max(present)
        for i, r in enumerate(values):
            if r[j] is not None and r[j] == best:
                rows[i][j] = Cell(rows[i][j].text, r[j], True)
    return rows


def _verdicts(result: StudyResult) -> VerdictTable:
    worst: dict[str, dict[str, float | None]] = {}
    sim = result.simulation
    if sim is not None:
        for w in sim.worst_case:
            acc = worst.setdefault(w.controller, {})
            values = dict(w.worst)
            for col in VERDICT_COLUMNS:
                v = values.get(col.key)
                acc[col.key] = v if col.key not in acc else _worse(col.key, acc[col.key], v)
    names = [c.name for c in result.controllers]
    values = [[worst[n].get(col.key) if n in worst else None for col in VERDICT_COLUMNS] for n in names]
    simulated_values = [v for n, v in zip(names, values) if n in worst]
    marked = iter(_mark_best(VERDICT_COLUMNS, simulated_values))
    rows = []
    for c, vals in zip(result.controllers, values):
        simulated = c.name in worst
        cells = tuple(next(marked)) if simulated else tuple(Cell("—", None) for _ in VERDICT_COLUMNS)
        lpf = c.row.get("lpf_tau")
        rows.append(VerdictRow(
            controller=c.name, type=c.type, dob=bool(c.row.get("dob")), lpf_tau=None if lpf is None else format_number(lpf),
            certified=bool(c.certified), verdict=c.verdict, how=_how(c.method) if c.certified else "—",
            method=c.method or "", scope=_scope(c.scope) if c.certified else "—", scope_detail=c.scope or "",
            reason=c.reason or "", cells=cells, simulated=simulated))
    members = sim.worst_case[0].members if sim is not None and sim.worst_case else 0
    dists = sorted({w.disturbance for w in sim.worst_case}) if sim is not None else []
    note = (f"worst case over {members} vertex plants × {len(dists)} disturbances "
            f"({', '.join(dists)}); best value per column in bold" if sim is not None else "nothing was simulated")
    return VerdictTable(VERDICT_COLUMNS, tuple(rows), note)


def _metrics(result: StudyResult) -> MetricsTable:
    sim = result.simulation
    if sim is None:
        return MetricsTable(METRICS_COLUMNS, ())
    rows: list[MetricsRow] = []
    by_dist: dict[str, list] = {}
    for w in sim.worst_case:
        by_dist.setdefault(w.disturbance, []).append(w)
    order = {w.disturbance: i for i, w in reversed(list(enumerate(sim.worst_case)))}
    for dist in sorted(by_dist, key=order.get):
        group = by_dist[dist]
        vals = [[dict(w.worst).get(col.key) for col in METRICS_COLUMNS] for w in group]
        vals = [[abs(v) if v is not None and col.key == "steady_state_error" else v
                 for v, col in zip(r, METRICS_COLUMNS)] for r in vals]
        for w, cells in zip(group, _mark_best(METRICS_COLUMNS, vals)):
            rows.append(MetricsRow(w.controller, w.disturbance, w.members, tuple(cells)))
    return MetricsTable(METRICS_COLUMNS, tuple(rows))


# ---------------------------------------------------------------- plant family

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
PAPER_PLANTS = (
    ("Fig. 16", ("9.6",), ("1.2", "4.8", "6.4")),
    ("Fig. 17", ("28.8",), ("1.2", "7.2", "20.8", "28.8")),
    ("Fig. 18, 19", ("8",), ("1", "4", "8")),
    ("Fig. 20", ("18.6",), ("1", "9.9", "23.4", "26.6")),
    ("Sec. V (nominal)", ("24",), ("1", "9", "26", "24")),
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


# ---------------------------------------------------------------- equations

@dataclass(frozen=True, slots=True)
class Equation:
    """One derived quantity, in every form a renderer may need.

    Attributes
    ----------
    label : str
        ``"S_DOB"``, ``"u_eq (constant r)"``.
    text : str
        Plain text (always present).
    latex : str
    mathml : str or None
        A whole ``<math>`` element (presentation MathML); None for prose.
    note : str
    num, den : tuple of str or None
        Exact coefficients (descending powers of s) when the value is a
        numeric rational function of s.
    typst : str or None
        Typst math (:func:`reports.render.typst_math.typst_math`, safe to
        evaluate); None for prose.
    """

    label: str
    text: str
    latex: str
    mathml: str | None
    note: str = ""
    num: tuple[str, ...] | None = None
    den: tuple[str, ...] | None = None
    typst: str | None = None


@dataclass(frozen=True, slots=True)
class EquationGroup:
    """A titled group of equations (one derivation section).

    Attributes
    ----------
    title : str
    id : str
        Stable anchor (``"eq-q-filter"``).
    equations : tuple of Equation
    """

    title: str
    id: str
    equations: tuple[Equation, ...]


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "x"


_MATHML_NS = 'xmlns="http://www.w3.org/1998/Math/MathML"'


def _mathml(expr: sp.Basic, label: str) -> str:
    body = sp.mathml(expr, printer="presentation")
    return f'<math {_MATHML_NS} display="block">{body}</math>'


def equations_of(sections: Sequence[Any]) -> tuple[EquationGroup, ...]:
    """The equation groups of derivation sections (:class:`reports.render.derivation.Section`).

    Parameters
    ----------
    sections : sequence of reports.render.derivation.Section
        From :func:`reports.run.derive.derive_sections` (``.sections``).

    Returns
    -------
    tuple of EquationGroup
    """
    from .derivation import _json_value, _readable, _numeric_rational  # the derivation renderer's own forms
    from .typst_math import typst_math

    groups = []
    for sec in sections:
        eqs = []
        for e in sec.entries:
            data = _json_value(e.value)
            mathml = None
            if isinstance(e.value, sp.Basic):
                value = e.value
                pair = _numeric_rational(value) if isinstance(value, sp.Expr) else None
                if pair is not None:
                    from design.symbolic import s as s_sym
                    n, d = pair
                    poly = lambda p: sum(sp.Rational(c.numerator, c.denominator) * s_sym ** (len(p.coeffs) - 1 - i)
                                         for i, c in enumerate(p.coeffs))
                    value = sp.Mul(poly(n), sp.Pow(poly(d), -1, evaluate=False), evaluate=False) \
                        if d.coeffs != (Fraction(1),) else poly(n)
                mathml = _mathml(_readable(value) if isinstance(value, sp.Expr) else value, e.label)
            elif isinstance(e.value, (int, Fraction)):
                mathml = _mathml(sp.nsimplify(e.value), e.label)
            eqs.append(Equation(e.label, data["text"], data["latex"], mathml, e.note,
                                tuple(data["num"]) if "num" in data else None,
                                tuple(data["den"]) if "den" in data else None,
                                None if isinstance(e.value, str) else typst_math(e.value)))
        groups.append(EquationGroup(sec.title, "eq-" + _slug(sec.title), tuple(eqs)))
    return tuple(groups)


def equations_to_json(groups: Sequence[EquationGroup]) -> dict:
    """The equations as JSON data (``derivation.json`` beside ``results.json``).

    Parameters
    ----------
    groups : sequence of EquationGroup
    """
    return {"format": "dobsmc-equations/1", "groups": [
        {"title": g.title, "id": g.id, "equations": [
            {"label": e.label, "text": e.text, "latex": e.latex, "mathml": e.mathml, "note": e.note,
             "num": None if e.num is None else list(e.num), "den": None if e.den is None else list(e.den),
             "typst": e.typst}
            for e in g.equations]} for g in groups]}


def equations_from_json(data: Mapping[str, Any]) -> tuple[EquationGroup, ...]:
    """Read :func:`equations_to_json`'s data.

    Parameters
    ----------
    data : mapping
    """
    tup = lambda x: None if x is None else tuple(x)  # noqa: E731
    return tuple(EquationGroup(g["title"], g["id"], tuple(
        Equation(e["label"], e["text"], e["latex"], e["mathml"], e["note"], tup(e["num"]), tup(e["den"]),
                 e.get("typst"))
        for e in g["equations"])) for g in data["groups"])


# ---------------------------------------------------------------- trajectories

@dataclass(frozen=True, slots=True)
class Trajectories:
    """The saved trajectories, as the report reads them.

    Attributes
    ----------
    time : numpy.ndarray
        Shape ``(samples,)`` [s].
    signals : mapping of str to numpy.ndarray
        ``y, u, u_c, d, d_hat, s``, each ``(runs, samples)``.
    labels : tuple of mapping
        Per run: ``controller, type, lpf, dob, disturbance, plant``.
    """

    time: np.ndarray
    signals: Mapping[str, np.ndarray]
    labels: tuple[Mapping[str, Any], ...]


def read_trajectories(path: str | Path) -> Trajectories:
    """Read ``trajectories.npz`` through :func:`reports.output.trajectories_file.read_trajectories`.

    Parameters
    ----------
    path : str or Path
        The file, or the output folder holding it.
    """
    from ..output.trajectories_file import read_trajectories as read_file

    time, signals, records = read_file(path)
    names = records.dtype.names
    labels = tuple({k: (v.item() if isinstance(v, np.generic) else v) for k, v in zip(names, row)}
                   for row in records.tolist())
    return Trajectories(time, signals, labels)


# ---------------------------------------------------------------- figures: time responses

@dataclass(frozen=True, slots=True)
class Band:
    """A min/max band over plants and over each time bin, and a line drawn in it.

    Attributes
    ----------
    low, high : numpy.ndarray
        Per bin, the min/max over the bin's samples and every plant.
    line : numpy.ndarray or None
        The drawn member's mean per bin (None: no line).
    line_low, line_high : numpy.ndarray or None
        The drawn member's own min/max per bin (its chattering band).
    """

    low: np.ndarray
    high: np.ndarray
    line: np.ndarray | None = None
    line_low: np.ndarray | None = None
    line_high: np.ndarray | None = None


@dataclass(frozen=True, slots=True)
class ResponsePanel:
    """One panel of a response figure.

    Attributes
    ----------
    quantity : str
        ``"output"``, ``"control"`` or ``"dob"``.
    ylabel : str
    band : Band
        Over every plant (``"dob"``: the estimate d̂).
    reference : float or None
        The set point (output panel).
    truth : numpy.ndarray or None
        The true disturbance per bin (``"dob"`` panel).
    """

    quantity: str
    ylabel: str
    band: Band
    reference: float | None = None
    truth: np.ndarray | None = None


@dataclass(frozen=True, slots=True)
class ResponseFigure:
    """The responses of one controller to one disturbance, over every simulated plant.

    Attributes
    ----------
    id : str
        Stable id: ``"fig-response-<controller>-<disturbance>"``.
    controller, disturbance : str
    caption : str
    time : numpy.ndarray
        Bin centres [s].
    panels : tuple of ResponsePanel
    plants : int
        Plants in the envelope.
    line_label : str
        What the drawn line is (the nominal plant, or the named vertex).
    disturbance_start : float or None
        [s].
    """

    id: str
    controller: str
    disturbance: str
    caption: str
    time: np.ndarray
    panels: tuple[ResponsePanel, ...]
    plants: int
    line_label: str
    disturbance_start: float | None


def _bins(n: int, points: int) -> np.ndarray:
    return np.linspace(0, n, min(points, n) + 1).astype(int)


def _reduce(x: np.ndarray, edges: np.ndarray, how: str) -> np.ndarray:
    """Per-bin min, max or mean of ``x`` (last axis)."""
    fn = {"min": np.minimum.reduceat, "max": np.maximum.reduceat, "mean": np.add.reduceat}[how]
    out = fn(x, edges[:-1], axis=-1)
    if how == "mean":
        out = out / np.diff(edges)
    return out.astype(np.float32)


def _responses(result: StudyResult, traj: Trajectories, points: int = PLOT_POINTS) -> tuple[ResponseFigure, ...]:
    summary = result.study.summary
    ref = summary.get("simulation", {}).get("reference")
    starts = {d["name"]: d.get("start") for d in summary.get("disturbances", [])}
    worst_iae: dict[tuple[str, str], tuple[float, str]] = {}
    if result.simulation is not None:
        for r in result.simulation.runs:
            v = r.metric("iae")
            key = (r.controller, r.disturbance)
            if v is not None and (key not in worst_iae or v > worst_iae[key][0]):
                worst_iae[key] = (v, r.plant)
    edges = _bins(traj.time.size, points)
    t = _reduce(traj.time, edges, "mean")
    groups: dict[tuple[str, str], list[int]] = {}
    for i, lab in enumerate(traj.labels):
        groups.setdefault((lab["controller"], lab["disturbance"]), []).append(i)
    figures = []
    for (ctrl, dist), idx in groups.items():
        plants = [traj.labels[i]["plant"] for i in idx]
        if "nominal" in plants:
            line_i, line_label = idx[plants.index("nominal")], "nominal plant"
        else:
            worst_plant = worst_iae.get((ctrl, dist), (None, plants[0]))[1]
            line_i = idx[plants.index(worst_plant)] if worst_plant in plants else idx[0]
            line_label = f"worst-IAE vertex {traj.labels[line_i]['plant']} (the nominal plant is not simulated)"
        panels = []
        for q, sig, ylabel in (("output", "y", "output y"), ("control", "u", "control u"),
                               ("dob", "d_hat", "disturbance")):
            if sig not in traj.signals:
                continue
            x = np.asarray(traj.signals[sig])[idx]
            if q == "dob" and not np.any(np.isfinite(x)) or (q == "dob" and not any(
                    traj.labels[i].get("dob") in (True, "True", "true", 1) for i in idx)):
                continue
            x = np.nan_to_num(x)
            line = np.asarray(traj.signals[sig])[line_i]
            band = Band(_reduce(x, edges, "min").min(axis=0), _reduce(x, edges, "max").max(axis=0),
                        _reduce(line, edges, "mean"), _reduce(line, edges, "min"), _reduce(line, edges, "max"))
            truth = _reduce(np.asarray(traj.signals["d"])[line_i], edges, "mean") if q == "dob" and "d" in traj.signals \
                else None
            panels.append(ResponsePanel(q, ylabel, band, ref if q == "output" else None, truth))
        cap = (f"{ctrl} under the {dist} disturbance: band = min/max over {len(idx)} plants; "
               f"line = {line_label}.")
        figures.append(ResponseFigure(f"fig-response-{_slug(ctrl)}-{_slug(dist)}", ctrl, dist, cap, t, tuple(panels),
                                      len(idx), line_label, starts.get(dist)))
    return tuple(figures)


@dataclass(frozen=True, slots=True)
class ResponseGroup:
    """The response figures of every controller under one disturbance (drawn as one figure).

    Attributes
    ----------
    id : str
        Stable id: ``"fig-responses-<disturbance>"``.
    disturbance : str
    figures : tuple of ResponseFigure
        One per controller, in the study's order (variants side by side).
    caption : str
    """

    id: str
    disturbance: str
    figures: tuple[ResponseFigure, ...]
    caption: str


def _response_groups(responses: Sequence[ResponseFigure]) -> tuple[ResponseGroup, ...]:
    by: dict[str, list[ResponseFigure]] = {}
    for f in responses:
        by.setdefault(f.disturbance, []).append(f)
    out = []
    for dist, figs in by.items():
        line = figs[0].line_label
        line = "the nominal plant" if line.startswith("nominal") else "the worst-IAE vertex plant of each controller"
        out.append(ResponseGroup(f"fig-responses-{_slug(dist)}", dist, tuple(figs), (
            f"{dist} disturbance: per controller (rows) output y, control u, DOB estimate d̂ against the true d; "
            f"light band = min/max over the {figs[0].plants} simulated plants, dark = {line}"
            + ("" if line.startswith("the nominal") else " (the nominal plant is not simulated)") + ".")))
    return tuple(out)


# ---------------------------------------------------------------- figures: frequency and value sets

@dataclass(frozen=True, slots=True)
class FrequencyFigure:
    """|S_DOB(jω)| and |T_DOB(jω)| [dB] for every vertex plant.

    Attributes
    ----------
    id : str
        ``"fig-dob-frequency"``.
    omega : numpy.ndarray
        [rad/s], log-spaced.
    labels : tuple of str
        Vertex plant labels.
    s_db, t_db : numpy.ndarray
        Shape ``(vertices, frequencies)``: 20·log10 of S_DOB = P·Pn·(1−Q)/(Pn + Q·(P − Pn))
        (disturbance to output) and T_DOB = P·Q/(Pn + Q·(P − Pn)) (sensor noise to output).
    q_text : str
        Q(s) as text.
    caption : str
    """

    id: str
    omega: np.ndarray
    labels: tuple[str, ...]
    s_db: np.ndarray
    t_db: np.ndarray
    q_text: str
    caption: str


def _polyval(coeffs: Sequence[Fraction], x: np.ndarray) -> np.ndarray:
    return np.polyval([float(c) for c in coeffs], x)


def _q_filter(result: StudyResult, certificate: Mapping[str, Any] | None) -> tuple[list[Fraction], list[Fraction]] | None:
    dob = result.study.summary.get("dob")
    if not dob:
        return None
    for c in (certificate or {}).get("certificates", []):
        cd = c.get("inputs", {}).get("dob")
        if cd and cd.get("q_num"):
            return [Fraction(x) for x in cd["q_num"]], [Fraction(x) for x in cd["q_den"]]
    if dob.get("q_num"):
        return [Fraction(str(x)) for x in dob["q_num"]], [Fraction(str(x)) for x in dob["q_den"]]
    from design.symbolic import umeno_hori_q
    q = umeno_hori_q(int(dob["q_order"]), Fraction(str(dob["q_tau"])), int(dob["q_relative_degree"]),
                     dob.get("q_coefficients") or "binomial")
    return [Fraction(x) for x in q.tf.num.coeffs], [Fraction(x) for x in q.tf.den.coeffs]


def _frequency(result: StudyResult, certificate: Mapping[str, Any] | None) -> FrequencyFigure | None:
    q = _q_filter(result, certificate)
    dob = result.study.summary.get("dob")
    if q is None or not dob:
        return None
    nq, dq = q
    pn_num = [Fraction(str(x)) for x in dob["pn_num"]]
    pn_den = [Fraction(str(x)) for x in dob["pn_den"]]
    omega = np.logspace(-2, 4, 240)
    jw = 1j * omega
    Q = _polyval(nq, jw) / _polyval(dq, jw)
    Pn = _polyval(pn_num, jw) / _polyval(pn_den, jw)
    s_db, t_db = [], []
    for v in result.family.vertices:
        P = _polyval(v.num, jw) / _polyval(v.den, jw)
        den = Pn + Q * (P - Pn)
        s_db.append(20 * np.log10(np.abs(P * Pn * (1 - Q) / den)))
        t_db.append(20 * np.log10(np.abs(P * Q / den)))
    q_text = f"({format_poly(nq)}) / ({format_poly(dq)})"
    cap = (f"|S_DOB(jω)| (disturbance d to output y) and |T_DOB(jω)| (sensor noise to y) of the DOB loop "
           f"(eq. 2–3), Q = {q_text}, for each of the {len(result.family.vertices)} vertex plants.")
    return FrequencyFigure("fig-dob-frequency", omega.astype(np.float32), tuple(v.label for v in result.family.vertices),
                           np.array(s_db, dtype=np.float32), np.array(t_db, dtype=np.float32), q_text, cap)


@dataclass(frozen=True, slots=True)
class ValueSetFigure:
    """The value set of δ(jω) = F1(jω)·D(jω) + F2(jω)·N(jω) over the family, at a few frequencies.

    D(jω) and N(jω) range over the Kharitonov rectangles (corners: the four
    Kharitonov polynomials at jω); the value set is their images' Minkowski
    sum, a convex polygon. Each polygon is divided by the modulus of its centre
    (a positive scale: it keeps the origin's position relative to the polygon).

    Attributes
    ----------
    id : str
        ``"fig-value-set-<controller>"``.
    controller : str
    omegas : tuple of float
        [rad/s].
    polygons : tuple of numpy.ndarray
        Per frequency, the polygon's vertices ``(k, 2)`` (re, im), normalized, closed.
    distances : tuple of float
        Per frequency, the normalized distance from the origin to the polygon
        (0: the origin is inside, the family would have a root at jω).
    caption : str
    """

    id: str
    controller: str
    omegas: tuple[float, ...]
    polygons: tuple[np.ndarray, ...]
    distances: tuple[float, ...]
    caption: str


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (monotone chain) of 2-D points, counter-clockwise, closed."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) < 3:
        return np.array(pts + pts[:1])
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])  # noqa: E731
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull + hull[:1])


def _origin_distance(poly: np.ndarray) -> float:
    """Distance from 0 to a closed convex polygon (0 if inside)."""
    a, b = poly[:-1], poly[1:]
    inside = np.all((b[:, 0] - a[:, 0]) * (-a[:, 1]) - (b[:, 1] - a[:, 1]) * (-a[:, 0]) >= 0)
    if inside:
        return 0.0
    ab = b - a
    t = np.clip(-(a * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * ab).T)))


def _value_sets(result: StudyResult, certificate: Mapping[str, Any] | None) -> tuple[ValueSetFigure, ...]:
    if not certificate:
        return ()
    kd = [[float(c) for c in cs] for _, cs in result.family.kharitonov_den]
    kn = [[float(c) for c in cs] for _, cs in result.family.kharitonov_num]
    figures = []
    for c in certificate.get("certificates", []):
        cl = c.get("closed_loop")
        if not cl or not cl.get("F1"):
            continue
        F1 = [float(Fraction(x)) for x in cl["F1"]]
        F2 = [float(Fraction(x)) for x in cl["F2"]]
        nominal = np.polyadd(np.polymul(F1, np.mean(kd, 0)), np.polymul(F2, np.mean(kn, 0)))
        roots = np.abs(np.roots(nominal))
        roots = roots[roots > 1e-9]
        lo, hi = (float(roots.min()), float(roots.max())) if roots.size else (0.1, 10.0)
        omegas = tuple(float(f"{w:.2g}") for w in np.geomspace(max(lo / 3, 1e-3), hi * 3, 6))
        polys, dists = [], []
        for w in omegas:
            jw = 1j * w
            f1, f2 = np.polyval(F1, jw), np.polyval(F2, jw)
            Dv = [np.polyval(k, jw) for k in kd]
            Nv = [np.polyval(k, jw) for k in kn]
            pts = np.array([f1 * d + f2 * n for d in Dv for n in Nv])
            centre = abs(np.mean(pts)) or 1.0
            pts = pts / centre
            hull = _hull(np.column_stack([pts.real, pts.imag]))
            polys.append(hull.astype(np.float32))
            dists.append(_origin_distance(hull))
        cap = (f"{c['name']}: value set of δ(jω) = F1·D + F2·N over the box at ω = "
               f"{', '.join(f'{w:g}' for w in omegas)} rad/s, each scaled by 1/|its centre|; "
               f"the origin (cross) lies outside every polygon: min distance {min(dists):.3g}.")
        figures.append(ValueSetFigure(f"fig-value-set-{_slug(c['name'])}", c["name"], omegas, tuple(polys),
                                      tuple(dists), cap))
    return tuple(figures)


# ---------------------------------------------------------------- certificate, differences, legend

@dataclass(frozen=True, slots=True)
class CertificateEntry:
    """One controller's entry of ``certificate.json``.

    Attributes
    ----------
    controller, verdict, method, reason : str
    certified : bool
    degree : int or None
        Degree of δ.
    segments : str
        ``"20 of 20 distinct segments Hurwitz"`` or ``""``.
    sha256 : str
        The entry's ``inputs_sha256`` (``""`` if absent).
    """

    controller: str
    verdict: str
    method: str
    reason: str
    certified: bool
    degree: int | None
    segments: str
    sha256: str


@dataclass(frozen=True, slots=True)
class CertificateSummary:
    """The certificate section.

    Attributes
    ----------
    file : str
        ``"certificate.json"``.
    command : str
        How to re-check it (``dobsmc check certificate.json``).
    sha256 : str
        The document's digest (``""`` without a certificate).
    entries : tuple of CertificateEntry
    """

    file: str
    command: str
    sha256: str
    entries: tuple[CertificateEntry, ...]


def _certificate(result: StudyResult, certificate: Mapping[str, Any] | None) -> CertificateSummary:
    entries = []
    if certificate:
        for c in certificate.get("certificates", []):
            segs = c.get("segments") or []
            seg_text = f"{sum(1 for s in segs if s.get('hurwitz'))} of {len(segs)} distinct segments Hurwitz" if segs else ""
            entries.append(CertificateEntry(c.get("name", ""), c.get("verdict", ""), c.get("method") or "",
                                            c.get("reason") or "", bool(c.get("certified")),
                                            (c.get("closed_loop") or {}).get("degree"), seg_text,
                                            c.get("inputs_sha256", "")))
    else:
        for c in result.controllers:
            entries.append(CertificateEntry(c.name, c.verdict, c.method or "", c.reason or "", bool(c.certified),
                                            None, "", ""))
    sha = (certificate or {}).get("sha256", "")
    return CertificateSummary("certificate.json", "dobsmc check certificate.json", sha, tuple(entries))


@dataclass(frozen=True, slots=True)
class Difference:
    """One point where the paper and dobsmc differ.

    Attributes
    ----------
    topic : str
    paper : str
        What the paper does.
    dobsmc : str
        What dobsmc does instead, and why.
    """

    topic: str
    paper: str
    dobsmc: str


def _differences(result: StudyResult) -> tuple[Difference, ...]:
    fam = result.family
    up = format_poly([hi for _, hi in fam.den_bounds])
    low = format_poly([lo for lo, _ in fam.den_bounds])
    kh = "; ".join(f"{k} = {format_poly(c)}" for k, c in fam.kharitonov_den)
    summary = result.study.summary
    r = int(summary.get("plant", {}).get("relative_degree", 0))
    dob = summary.get("dob") or {}
    out = [
        Difference("Kharitonov polynomials",
                   f"N1/D1 take every upper bound and N2/D2 every lower bound (eq. 8): here D1 = {up}, D2 = {low}.",
                   f"Those are not Kharitonov polynomials. dobsmc uses the period-4 pattern: {kh}."),
        Difference("vertices versus segments",
                   "Stability is checked on the vertex plants.",
                   "With a fixed controller, δ = F1·D + F2·N; vertex stability does not prove the family stable. "
                   "dobsmc checks the 32 generalized-Kharitonov segments (Chapellat–Bhattacharyya) exactly."),
        Difference("PID-surface u_eq",
                   "The PID-surface equivalent control is printed for relative degree 2 only.",
                   "dobsmc derives u_eq symbolically for the plant's relative degree (see the equations) and "
                   "checks it reproduces the paper's formula for 88.76/(s² + 24 s + 53.25)."),
        Difference("relative degree ≥ 3",
                   "The SMC formulas assume relative degree 2 (u appears in dS/dt with a surface in e, ė).",
                   f"This family has relative degree {r}: the surfaces use e, …, e^({max(r - 1, 0)}) "
                   "(plus ∫e for the PID surface) so that u appears in dS/dt."),
        Difference("gains, Q, disturbances",
                   "The paper prints no controller gains, no Q time constant and no disturbance amplitudes.",
                   "Every gain, the Q-filter" + (f" (order {dob.get('q_order')}, τ = {dob.get('q_tau')} s)" if dob else "")
                   + " and every disturbance amplitude in this report are dobsmc's choices, given in the study file."),
    ]
    return tuple(out)


@dataclass(frozen=True, slots=True)
class MetricLegend:
    """One metric: symbol, unit, definition and the time window it covers.

    Attributes
    ----------
    key, symbol, unit, definition, window : str
    """

    key: str
    symbol: str
    unit: str
    definition: str
    window: str


def _legend(result: StudyResult) -> tuple[MetricLegend, ...]:
    summary = result.study.summary
    sim = summary.get("simulation", {})
    horizon = sim.get("horizon")
    starts = [d.get("start") for d in summary.get("disturbances", []) if d.get("start") is not None]
    td = min(starts) if starts else None
    settings = result.simulation.settings if result.simulation is not None else {}
    band = settings.get("band", 0.02)
    cutoff = settings.get("cutoff")
    tail = settings.get("tail", 0.05)
    whole = f"[0, {horizon:g}] s (whole horizon)" if horizon is not None else "whole horizon"
    before = f"[0, {td:g}) s, before the first disturbance" if td is not None else whole
    after = "from each disturbance onset to the next (worst over onsets)"
    return (
        MetricLegend("iae", "IAE", "s", "∫|e| dt, e = r − y (per unit of r)", whole),
        MetricLegend("ise", "ISE", "s", "∫e² dt", whole),
        MetricLegend("itae", "ITAE", "s²", "∫t·|e| dt", whole),
        MetricLegend("overshoot", "OS", "%", "100·max(0, max y − r)/|r|", before),
        MetricLegend("settling_time", "Ts", "s",
                     f"first time after which |e| ≤ {band:g}·|r| for the rest of the window; — : never settles in it",
                     before),
        MetricLegend("steady_state_error", "|e_ss|", "units of y",
                     f"|mean e| over the last {tail:g} of the window", before),
        MetricLegend("peak_u", "peak |u|", "units of u", "max |u| at the plant input", whole),
        MetricLegend("tv_u", "TV(u)", "units of u", "Σ|u_{k+1} − u_k|, the chattering index", whole),
        MetricLegend("hf_share_u", "HF share", "—", f"share of the power of u above {cutoff} Hz", whole),
        MetricLegend("peak_dev", "dev", "units of y", "max |e| after a disturbance onset", after),
        MetricLegend("recovery_time", "Trec", "s",
                     f"time from the onset until |e| stays within {band:g}·|r|; — : not within the window", after),
        MetricLegend("dob_rms", "DOB rms", "units of d", "√mean((d̂ − d)²); — : no DOB", whole),
    )


# ---------------------------------------------------------------- variants and the whole report

@dataclass(frozen=True, slots=True)
class VariantGroup:
    """Controllers of one type that the study runs as variants (with/without DOB, low-pass filter).

    Attributes
    ----------
    type : str
    controllers : tuple of str
        Names, in the study's order.
    labels : tuple of str
        Per controller: ``"DOB, LPF τ = 0.01 s"``, ``"no DOB"`` …
    """

    type: str
    controllers: tuple[str, ...]
    labels: tuple[str, ...]


def _variants(result: StudyResult) -> tuple[VariantGroup, ...]:
    by_type: dict[str, list] = {}
    for c in result.controllers:
        by_type.setdefault(c.type, []).append(c)
    out = []
    for t, cs in by_type.items():
        keys = {(bool(c.row.get("dob")), c.row.get("lpf_tau")) for c in cs}
        if len(cs) > 1 and len(keys) > 1:
            lab = lambda c: ("DOB" if c.row.get("dob") else "no DOB") + (  # noqa: E731
                "" if c.row.get("lpf_tau") is None else f", LPF τ = {format_number(c.row['lpf_tau'])} s")
            out.append(VariantGroup(t, tuple(c.name for c in cs), tuple(lab(c) for c in cs)))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class ReportContent:
    """Everything a report shows (see the module docstring); renderer-neutral.

    Attributes
    ----------
    title : str
    study_name, source : str
    sections : tuple of (str, str)
        ``(id, title)`` of the sections present, in order.
    verdicts : VerdictTable
    metrics : MetricsTable
    family : FamilyContent
    equations : tuple of EquationGroup
        Empty when no derivation was given.
    synthesis : None
        Reserved: gains synthesized and refinement rounds, when synthesis runs
        (it does not yet; renderers omit the section when None).
    responses : tuple of ResponseFigure
    response_groups : tuple of ResponseGroup
        The same figures grouped per disturbance (one drawn figure each).
    frequency : FrequencyFigure or None
    value_sets : tuple of ValueSetFigure
    certificate : CertificateSummary
    differences : tuple of Difference
    legend : tuple of MetricLegend
    variants : tuple of VariantGroup
    skipped : tuple of (str, str)
        ``(controller, reason)`` not simulated.
    settings : tuple of (str, str)
        Study settings for the header (horizon, sample time, reference …).
    timings : tuple of (str, str)
    """

    title: str
    study_name: str
    source: str
    sections: tuple[tuple[str, str], ...]
    verdicts: VerdictTable
    metrics: MetricsTable
    family: FamilyContent
    equations: tuple[EquationGroup, ...]
    synthesis: None
    responses: tuple[ResponseFigure, ...]
    response_groups: tuple[ResponseGroup, ...]
    frequency: FrequencyFigure | None
    value_sets: tuple[ValueSetFigure, ...]
    certificate: CertificateSummary
    differences: tuple[Difference, ...]
    legend: tuple[MetricLegend, ...]
    variants: tuple[VariantGroup, ...]
    skipped: tuple[tuple[str, str], ...]
    settings: tuple[tuple[str, str], ...]
    timings: tuple[tuple[str, str], ...] = field(default=())


def report_content(result: StudyResult, *, trajectories: Trajectories | None = None,
                   certificate: Mapping[str, Any] | None = None,
                   equations: Sequence[EquationGroup] = ()) -> ReportContent:
    """The report's content from a study result and its saved files; pure.

    Parameters
    ----------
    result : StudyResult
        From :func:`reports.run.study.run_study` or ``StudyResult.from_json``.
    trajectories : Trajectories or None
        :func:`read_trajectories` of ``trajectories.npz``; None: no response figures.
    certificate : mapping or None
        The parsed ``certificate.json``: F1, F2 for the value sets, the
        certificate section's digests; None: those parts from ``result`` alone.
    equations : sequence of EquationGroup
        :func:`equations_of` the derivation, or :func:`equations_from_json`
        of ``derivation.json``; empty: no equations section.

    Returns
    -------
    ReportContent
    """
    summary = result.study.summary
    sim = summary.get("simulation", {})
    responses = _responses(result, trajectories) if trajectories is not None else ()
    frequency = _frequency(result, certificate)
    value_sets = _value_sets(result, certificate)
    present = {"verdicts", "family", "certificate", "paper-differences", "legend"}
    if equations:
        present.add("equations")
    if responses:
        present.add("responses")
    if frequency is not None:
        present.add("frequency")
    if value_sets:
        present.add("value-sets")
    if result.simulation is not None:
        present.add("metrics")
    settings = (
        ("study file", result.study.source),
        ("horizon", f"{sim.get('horizon', float('nan')):g} s"),
        ("sample time h", f"{sim.get('sample_time', float('nan')):g} s"),
        ("reference r", f"{sim.get('reference', float('nan')):g}"),
        ("vertex plants", str(len(result.family.vertices))),
        ("controllers", str(len(result.controllers))),
        ("disturbances", ", ".join(d["name"] for d in summary.get("disturbances", [])) or "none"),
    )
    t = result.timings
    timings = (("verify", f"{t.verify:.2f} s"), ("simulate", "—" if t.simulate is None else f"{t.simulate:.2f} s"),
               ("total", f"{t.total:.2f} s"))
    return ReportContent(
        title=f"dobsmc study: {result.study.name}", study_name=result.study.name, source=result.study.source,
        sections=tuple(s for s in SECTIONS if s[0] in present), verdicts=_verdicts(result), metrics=_metrics(result),
        family=_family(result), equations=tuple(equations), synthesis=None, responses=responses,
        response_groups=_response_groups(responses), frequency=frequency,
        value_sets=value_sets, certificate=_certificate(result, certificate), differences=_differences(result),
        legend=_legend(result), variants=_variants(result),
        skipped=tuple((s.name, s.reason) for s in result.skipped), settings=settings, timings=timings)
