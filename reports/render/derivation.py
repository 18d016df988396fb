"""Text, LaTeX and JSON renderings of derived expressions.

Renderers only render: the data are :class:`Section` values built by the
caller (e.g. :mod:`reports.run.derive`) from the derivations.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import sympy as sp

from design.plant.polynomial import Poly, format_poly
from design.symbolic import s

__all__ = ["Entry", "Section", "to_text", "to_latex", "render_text", "render_latex", "render_json"]

_LATEX_NAMES = {sp.Symbol("int_e"): r"\int e\,dt", sp.Symbol("sigma"): r"\sigma"}


@dataclass(frozen=True, slots=True)
class Entry:
    """One derived quantity.

    Attributes
    ----------
    label : str
        Its name, e.g. ``"y/r"`` or ``"u_eq"``.
    value : sympy.Expr, Poly, number or str
    note : str
        A short remark shown after the value (may be empty).
    """

    label: str
    value: object
    note: str = ""


@dataclass(frozen=True, slots=True)
class Section:
    """A titled group of entries."""

    title: str
    entries: tuple[Entry, ...]


def numeric_rational(expr: sp.Expr) -> tuple[Poly, Poly] | None:
    """``(num, den)``, monic denominator, if ``expr`` is a rational function of s with rational coefficients.

    Parameters
    ----------
    expr : sympy.Expr

    Returns
    -------
    tuple of Poly, or None
        None for anything else (other symbols, irrational coefficients, no s).
    """
    if not isinstance(expr, sp.Expr) or expr.free_symbols - {s} or s not in expr.free_symbols:
        return None
    num, den = sp.fraction(sp.cancel(expr))
    try:
        pn, pd = sp.Poly(num, s), sp.Poly(den, s)
    except sp.PolynomialError:
        return None
    coeffs = pn.all_coeffs() + pd.all_coeffs()
    if not all(c.is_Rational for c in coeffs):
        return None
    lead = pd.LC()
    pn, pd = pn * (1 / lead), pd * (1 / lead)  # monic denominator
    conv = lambda p: Poly([Fraction(int(c.p), int(c.q)) for c in p.all_coeffs()])  # noqa: E731
    return conv(pn), conv(pd)


def to_text(value: object) -> str:
    """Plain text: a numeric rational function of s as ``(num) / (den)``, else sympy's ``str``.

    For reading only: rationals with denominators above 10^6 are shown as
    10-digit floats; :func:`render_json` carries the exact coefficients.
    """
    if isinstance(value, Poly):
        return format_poly(value.coeffs)
    if isinstance(value, sp.Expr):
        pair = numeric_rational(value)
        if pair is not None:
            num, den = pair
            if den.coeffs == (Fraction(1),):
                return format_poly(num.coeffs)
            return f"({format_poly(num.coeffs)}) / ({format_poly(den.coeffs)})"
        return sp.sstr(_readable(value))
    return str(value)


def _readable(expr: sp.Expr) -> sp.Expr:
    """Show rationals with huge denominators (rounded Butterworth coefficients) as 10-digit floats."""
    big = [q for q in expr.atoms(sp.Rational) if not q.is_Integer and q.q > 10**6]
    return expr.xreplace({q: sp.Float(q, 10) for q in big}) if big else expr


def to_latex(value: object) -> str:
    """LaTeX of an expression, polynomial or number (``int_e`` shown as ``\\int e\\,dt``)."""
    if isinstance(value, Poly):
        value = sp.Poly([sp.Rational(c.numerator, c.denominator) for c in value.coeffs], s).as_expr()
    if isinstance(value, sp.Expr):
        pair = numeric_rational(value)
        if pair is not None:
            num, den = (_poly_latex(p) for p in pair)
            return num if den == "1" else f"\\frac{{{num}}}{{{den}}}"
    if isinstance(value, sp.Basic):
        return sp.latex(value, symbol_names=_LATEX_NAMES)
    if isinstance(value, str):
        return r"\text{" + _escape(value) + "}"
    return sp.latex(sp.sympify(value))


def _poly_latex(p: Poly) -> str:
    expr = sp.Poly([sp.Rational(c.numerator, c.denominator) for c in p.coeffs], s).as_expr()
    return sp.latex(expr)


def render_text(sections: Sequence[Section], title: str = "") -> str:
    """Readable text, one ``label = value`` line per entry."""
    lines = [title, "=" * len(title)] if title else []
    for sec in sections:
        lines += ["", sec.title, "-" * len(sec.title)]
        for e in sec.entries:
            line = f"{e.label} = {to_text(e.value)}"
            if e.note:
                line += f"    ({e.note})"
            lines.append(line)
    return "\n".join(lines).lstrip("\n") + "\n"


_ESCAPES = {"\\": r"\textbackslash{}", "_": r"\_", "^": r"\^{}", "#": r"\#", "$": r"\$", "%": r"\%",
            "&": r"\&", "{": r"\{", "}": r"\}", "~": r"\~{}", "|": r"$|$", "<": r"$<$", ">": r"$>$"}


def _escape(text: str) -> str:
    """Escape LaTeX's special characters for text mode."""
    return "".join(_ESCAPES.get(ch, ch) for ch in text)


def _latex_label(label: str) -> str:
    return r"\text{" + _escape(label) + "}"


def render_latex(sections: Sequence[Section], title: str = "") -> str:
    """A LaTeX fragment: one ``\\subsection*`` and one ``align*`` per section."""
    out = [f"\\section*{{{title}}}"] if title else []
    for sec in sections:
        out.append(f"\\subsection*{{{sec.title}}}")
        out.append(r"\begin{align*}")
        rows = [f"{_latex_label(e.label)} &= {to_latex(e.value)}" for e in sec.entries]
        out.append(" \\\\\n".join(rows))
        out.append(r"\end{align*}")
    return "\n".join(out) + "\n"


def _json_value(value: object) -> dict:
    out: dict = {"text": to_text(value), "latex": to_latex(value)}
    if isinstance(value, Poly):
        out["coefficients"] = [str(c) for c in value.coeffs]
    elif isinstance(value, sp.Expr):
        pair = numeric_rational(value)
        if pair is not None:
            out["num"] = [str(c) for c in pair[0].coeffs]
            out["den"] = [str(c) for c in pair[1].coeffs]
    elif isinstance(value, (int, float)):
        out["value"] = value
    return out


def render_json(sections: Sequence[Section], title: str = "") -> dict:
    """A JSON-ready dict: ``{"title", "sections": [{"title", "entries": [{"label", "text", "latex", …}]}]}``.

    Exact coefficients are strings (``"3/2500"``), descending powers of s.
    """
    return {
        "title": title,
        "sections": [
            {
                "title": sec.title,
                "entries": [{"label": e.label, **_json_value(e.value), "note": e.note} for e in sec.entries],
            }
            for sec in sections
        ],
    }
