"""The root with the largest real part, made reliable on the stability boundary.

``numpy.roots`` is accurate to about machine precision times the size of the
coefficients, so for a root on or very near the imaginary axis the sign of
its computed real part is noise. :func:`max_real_root` uses the exact Routh
test (:mod:`verify.robust.routh`) as the arbiter and, when numpy disagrees with it,

* finds imaginary-axis roots exactly: ``p(0) = 0`` gives the root 0, and
  ``p(jω) = R(ω) + j I(ω) = 0`` for real ``ω ≠ 0`` if and only if ``ω`` is a
  real root of ``gcd(R, I)`` (computed by sympy over the rationals);
* otherwise recomputes the roots in multiple precision until the sign of the
  largest real part agrees with Routh.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np

from design.plant.polynomial import Poly

from verify.errors import VerifyError
from .routh import coefficients, is_hurwitz

__all__ = ["max_real_root", "imaginary_axis_roots"]



def imaginary_axis_roots(
    coeffs: Poly | Sequence[object], field: str = "coeffs"
) -> tuple[complex, ...]:
    """Roots on the imaginary axis, found exactly.

    Parameters
    ----------
    coeffs : Poly or sequence of numbers
        Coefficients in descending powers of s, leading one nonzero.
    field : str
        Name used in error messages.

    Returns
    -------
    tuple of complex
        The distinct roots ``jω`` (``ω`` real, ``0`` included), sorted by
        ``ω``; the values of ``ω`` are exact algebraic numbers rounded to
        float only at the end.

    Examples
    --------
    >>> imaginary_axis_roots([1, 1, 1, 1])   # (s + 1)(s^2 + 1)
    (-1j, 1j)
    >>> imaginary_axis_roots([1, 1, 0])      # s (s + 1)
    (0j,)
    """
    # the Parameters repeat routh.py's (each public function documents its own); the reading is shared:
    # routh.coefficients
    values = coefficients(coeffs, field)
    ascending = values[::-1]
    import sympy  # imported when a root is on the axis: a certified run needs none

    omega = sympy.Symbol("omega", real=True)
    real_part = sympy.Integer(0)
    imaginary_part = sympy.Integer(0)
    for k, a in enumerate(ascending):
        term = sympy.Rational(a.numerator, a.denominator) * omega**k
        # (jω)^k = j^k ω^k, j^k cycles through 1, j, -1, -j
        if k % 4 == 0:
            real_part += term
        elif k % 4 == 1:
            imaginary_part += term
        elif k % 4 == 2:
            real_part -= term
        else:
            imaginary_part -= term
    common = sympy.gcd(
        sympy.Poly(real_part, omega, domain="QQ"),
        sympy.Poly(imaginary_part, omega, domain="QQ"),
    )
    if common.degree() <= 0:
        return ()
    omegas = sorted(set(sympy.real_roots(common)), key=lambda r: float(r))
    return tuple(complex(0.0, float(w)) for w in omegas)


def max_real_root(coeffs: Poly | Sequence[object], field: str = "coeffs") -> complex:
    """The root with the largest real part, its sign agreeing with exact Routh.

    Parameters
    ----------
    coeffs : Poly or sequence of numbers
        Coefficients in descending powers of s, degree at least 1.
    field : str
        Name used in error messages.

    Returns
    -------
    complex
        A root ``r`` with maximal real part (to numerical accuracy). Its sign
        is exact: ``r.real < 0`` if and only if the polynomial is Hurwitz. If
        the polynomial is not Hurwitz and the largest real part is (to
        rounding) zero, ``r`` is an exact imaginary-axis root ``complex(0, ω)``.

    Raises
    ------
    VerifyError
        If the polynomial is a constant (it has no roots) or invalid.

    Examples
    --------
    >>> max_real_root([1, 0, 1])            # s^2 + 1
    1j
    >>> max_real_root([1, 3, 2]).real       # (s + 1)(s + 2)
    -1.0
    """
    values = coefficients(coeffs, field)
    if len(values) == 1:
        raise VerifyError(field, "is a nonzero constant; it has no roots")
    hurwitz = is_hurwitz(values, field)
    roots = np.roots(np.array([float(c) for c in values])).astype(complex)
    candidate = complex(roots[np.argmax(roots.real)])
    scale = max(1.0, abs(candidate))
    if not hurwitz and candidate.real <= 1e-8 * scale:
        on_axis = imaginary_axis_roots(values, field)
        if on_axis:
            return min(on_axis, key=lambda r: (abs(r.imag - candidate.imag), -r.imag))
    if (candidate.real < 0) == hurwitz:
        return candidate
    return _refined_max_real_root(values, hurwitz)


def _refined_max_real_root(values: tuple[Fraction, ...], hurwitz: bool) -> complex:
    """Multiple-precision roots until the largest real part has Routh's sign."""
    import sympy

    s = sympy.Symbol("s")
    poly = sympy.Poly([sympy.Rational(c.numerator, c.denominator) for c in values], s)
    digits = 50
    while digits <= 800:
        roots = poly.nroots(n=digits, maxsteps=50 * digits)
        best = max(roots, key=lambda r: sympy.re(r))
        if (sympy.re(best) < 0) == hurwitz:
            return complex(best)
        digits *= 2
    raise ArithmeticError(  # pragma: no cover - would need a pathological polynomial
        f"could not resolve the sign of the largest real part of {values} in {digits // 2} digits"
    )
