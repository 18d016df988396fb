"""Shared helpers: the Laplace variable, conversions between sympy and exact polynomials."""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import sympy as sp

from design.errors import DesignError
from design.plant.polynomial import Poly, exact
from design.plant.transfer import TransferFunction

__all__ = ["s", "poly_expr", "tf_expr", "to_poly", "poly_key", "tf_key", "as_tf"]

#: The Laplace variable used by every derivation.
s = sp.Symbol("s")


def _rational(c: Fraction) -> sp.Rational:
    return sp.Rational(c.numerator, c.denominator)


def poly_key(p: Poly | Sequence[object]) -> tuple[Fraction, ...]:
    """A hashable key (exact descending coefficients) for caching."""
    return (p if isinstance(p, Poly) else Poly(p)).coeffs


def tf_key(tf: TransferFunction | None) -> tuple | None:
    """A hashable key of a transfer function (``None`` stays ``None``)."""
    if tf is None:
        return None
    return (tf.num.coeffs, tf.den.coeffs)


def poly_expr(coeffs: Sequence[Fraction], var: sp.Symbol = s) -> sp.Expr:
    """The sympy polynomial expression of exact descending coefficients."""
    n = len(coeffs) - 1
    return sp.Add(*[_rational(Fraction(c)) * var ** (n - i) for i, c in enumerate(coeffs)])


def tf_expr(key: tuple | None, var: sp.Symbol = s) -> tuple[sp.Expr, sp.Expr] | None:
    """``(num, den)`` sympy expressions of a :func:`tf_key`."""
    if key is None:
        return None
    return poly_expr(key[0], var), poly_expr(key[1], var)


def as_tf(value: object, field: str) -> TransferFunction:
    """Accept a TransferFunction or a ``(num, den)`` pair of coefficient lists."""
    if isinstance(value, TransferFunction):
        return value
    if isinstance(value, tuple) and len(value) == 2:
        return TransferFunction(value[0], value[1])
    raise DesignError(field, f"must be a TransferFunction or a (num, den) pair, got {value!r}")


def to_poly(expr: sp.Expr, field: str = "polynomial", var: sp.Symbol = s) -> Poly:
    """Exact :class:`~design.plant.polynomial.Poly` of a polynomial sympy expression in ``var``.

    Rational coefficients are kept exactly; an irrational number (a Butterworth
    coefficient such as ``sqrt(2)``) is rounded to the nearest double and then
    read exactly with :func:`design.plant.polynomial.exact`.

    Raises
    ------
    DesignError
        If ``expr`` is not a polynomial in ``var`` with numeric coefficients.
    """
    try:
        p = sp.Poly(sp.expand(expr), var)
    except sp.PolynomialError as e:
        raise DesignError(field, f"is not a polynomial in {var}: {expr}") from e
    out = []
    for c in p.all_coeffs():
        if c.is_Rational:
            out.append(Fraction(int(c.p), int(c.q)))
        elif c.is_number and c.is_real:
            out.append(exact(float(c), field))
        else:
            raise DesignError(field, f"has a non-numeric coefficient {c}; substitute every symbol first")
    return Poly(out, field)
