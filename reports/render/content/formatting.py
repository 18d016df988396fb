"""Numbers and polynomials as the report prints them.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from fractions import Fraction
from typing import TYPE_CHECKING, Sequence

if TYPE_CHECKING:  # pragma: no cover - sympy is imported where an expression is formatted
    import sympy as sp

#: Significant digits of a non-integer rational printed as a decimal (the text's ``%.6g``).
DECIMAL_DIGITS = 6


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


def decimal_coefficients(expr: sp.Basic, digits: int = DECIMAL_DIGITS, min_denominator: int = 1) -> sp.Basic:
    """``expr`` with every non-integer number shown as a decimal of ``digits`` significant digits.

    For reading only (the report's MathML): a synthesized gain ``24430509/50000``
    reads ``488.61``, as the text prints it, and one that rounds to a whole
    number reads as an integer. Integers, symbols and exponents are kept;
    the exact rationals stay in ``derivation.json`` and ``results.json``.

    Parameters
    ----------
    expr : sympy.Basic
    digits : int
        Significant digits (``1 <= digits <= 15``).
    min_denominator : int
        Only rationals whose denominator exceeds this become decimals (floats
        always do): ``10**4`` keeps a derivation's ``y⁽¹⁾/24`` exact and turns
        a synthesized gain's ``363709/50000`` into ``7.27418``.

    Returns
    -------
    sympy.Basic

    Examples
    --------
    >>> import sympy as sp
    >>> s = sp.Symbol("s")
    >>> e = decimal_coefficients(sp.Rational(24430509, 50000) * s**2 + s / 3 + 24)
    >>> [float(c) for c in sp.Poly(e, s).all_coeffs()]
    [488.61, 0.333333, 24.0]
    """
    import sympy as sp

    if not 1 <= digits <= 15:
        raise ValueError(f"digits: must be an integer from 1 to 15, got {digits!r}")
    exponents = {e.exp for e in expr.atoms(sp.Pow)}
    numbers = [q for q in expr.atoms(sp.Rational, sp.Float)
               if not q.is_Integer and q not in exponents and not (q.is_Float and not q.is_finite)
               and (q.is_Float or q.q > min_denominator)]
    return expr.xreplace({q: _rounded(q, digits) for q in numbers}) if numbers else expr


def _rounded(q: sp.Number, digits: int) -> sp.Number:
    """``q`` rounded to ``digits`` significant digits: an Integer when that is whole (``20478``, not ``20478.0``)."""
    import sympy as sp

    # the decimal is the rounded value itself (488.61, not the 6-digit binary float near it)
    text = f"{float(q):.{digits}g}"
    value = float(text)
    return sp.Integer(int(value)) if value.is_integer() and abs(value) < 1e15 else sp.Float(text, 15)
