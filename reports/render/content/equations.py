"""The derived equations as text, LaTeX, MathML and Typst math, and their JSON form (``derivation.json``).

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Any, Mapping, Sequence

if TYPE_CHECKING:  # pragma: no cover - sympy is imported where equations are rendered from a derivation
    import sympy as sp

from .formatting import decimal_coefficients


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
    import sympy as sp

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
    import sympy as sp

    from reports.render.derivation import _json_value, _readable, numeric_rational  # the derivation renderer's own forms
    from reports.render.typst_math import typst_math

    groups = []
    for sec in sections:
        eqs = []
        for e in sec.entries:
            data = _json_value(e.value)
            mathml = None
            if isinstance(e.value, sp.Basic):
                value = e.value
                pair = numeric_rational(value) if isinstance(value, sp.Expr) else None
                if pair is not None:
                    from design.symbolic import s as s_sym
                    n, d = pair
                    poly = lambda p: sum(sp.Rational(c.numerator, c.denominator) * s_sym ** (len(p.coeffs) - 1 - i)
                                         for i, c in enumerate(p.coeffs))
                    value = sp.Mul(poly(n), sp.Pow(poly(d), -1, evaluate=False), evaluate=False) \
                        if d.coeffs != (Fraction(1),) else poly(n)
                # a numeric transfer function reads in decimals as its text does; a symbolic one keeps 1/24
                readable = decimal_coefficients(_readable(value), min_denominator=1 if pair is not None else 10**4) \
                    if isinstance(value, sp.Expr) else value
                mathml = _mathml(readable, e.label)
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
