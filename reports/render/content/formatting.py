"""Numbers and polynomials as the report prints them.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence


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
