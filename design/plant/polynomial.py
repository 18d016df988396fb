"""Exact polynomials in descending powers of s.

Coefficients are stored as :class:`fractions.Fraction`, so that the verifier
can recompute closed-loop polynomials in exact rational arithmetic. Input
numbers are converted by :func:`exact`:

* ``int`` and ``Fraction`` are kept as they are;
* ``str`` is parsed as a decimal or rational literal (``"0.1622"``, ``"3/7"``);
* ``float`` is converted through its shortest round-trip decimal
  representation, so ``0.1622`` becomes ``1622/10000`` — the number the user
  typed, not the binary approximation ``0.16220000000000000639…``.

NaN, infinities and booleans are rejected.
"""

from __future__ import annotations

import decimal
import math
import numbers
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.errors import InvalidCoefficientError

__all__ = ["exact", "exact_tuple", "coefficient_sequence", "Poly"]


def exact(value: object, field: str = "value") -> Fraction:
    """Convert a number to an exact :class:`~fractions.Fraction`.

    Parameters
    ----------
    value : int, float, str, Fraction, Decimal, numpy scalar or 0-d numeric array
        The number. Floats are read through their shortest decimal
        representation (``repr``); strings as decimal or ``p/q`` literals.
        Booleans, None, complex numbers and sequences are refused.
    field : str
        Name used in the error message.

    Returns
    -------
    Fraction

    Raises
    ------
    InvalidCoefficientError
        If the value is not a finite real number.

    Examples
    --------
    >>> exact(0.1622)
    Fraction(811, 5000)
    >>> exact("3/7")
    Fraction(3, 7)
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]  # a 0-d numeric array is a scalar
    if isinstance(value, (bool, np.bool_)):
        raise InvalidCoefficientError(field, f"must be a finite real number, got {value!r}")
    if isinstance(value, Fraction):
        return value
    if isinstance(value, numbers.Integral):
        return Fraction(int(value))
    if isinstance(value, numbers.Real):
        as_float = float(value)
        if not math.isfinite(as_float):
            raise InvalidCoefficientError(field, f"must be a finite real number, got {as_float!r}")
        return Fraction(repr(as_float))
    if isinstance(value, decimal.Decimal):
        if not value.is_finite():
            raise InvalidCoefficientError(field, f"must be a finite real number, got {value!r}")
        return Fraction(value)
    if isinstance(value, str):
        try:
            result = Fraction(value.strip())
        except (ValueError, ZeroDivisionError) as e:
            raise InvalidCoefficientError(
                field, f"must be a finite real number, got {value!r}"
            ) from e
        return result
    raise InvalidCoefficientError(field, f"must be a finite real number, got {value!r}")


def _describe(value: object) -> str:
    """Short description of a rejected argument for error messages."""
    if isinstance(value, np.ndarray):
        return f"a {value.ndim}-d array of shape {value.shape}"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def coefficient_sequence(values: object, field: str = "coefficients") -> tuple[object, ...]:
    """Check that ``values`` is a one-dimensional sequence and return its items.

    The one shared argument check of dobsmc for "a list of numbers" (used by
    :func:`exact_tuple`, hence by :class:`Poly`, the interval polynomials and
    the verifier): lists, tuples, 1-d arrays, ranges and :class:`Poly` (its
    coefficients) are accepted; None, numbers, 0-d and multi-dimensional
    arrays, strings, bytes, mappings, sets, iterators and nested sequences
    are refused with an error naming ``field``.

    Parameters
    ----------
    values : object
        The argument to check.
    field : str
        Name of the argument in error messages.

    Returns
    -------
    tuple
        The items, unconverted.

    Raises
    ------
    InvalidCoefficientError
        Naming ``field``, what was received and what is allowed.

    Examples
    --------
    >>> coefficient_sequence(np.array([1.0, 2.0]), "den")
    (np.float64(1.0), np.float64(2.0))
    >>> coefficient_sequence(np.array(3.0), "coeffs")
    Traceback (most recent call last):
    ...
    design.errors.InvalidCoefficientError: coeffs: must be a 1-d sequence of numbers (a list, tuple or 1-d array, descending powers of s), got a 0-d array of shape ()
    """
    allowed = "must be a 1-d sequence of numbers (a list, tuple or 1-d array, descending powers of s)"
    if isinstance(values, Poly):
        return values.coeffs
    if isinstance(values, np.ndarray):
        if values.ndim != 1:
            raise InvalidCoefficientError(field, f"{allowed}, got {_describe(values)}")
        return tuple(values)
    if isinstance(values, (list, tuple, range)):
        items = tuple(values)
        for i, item in enumerate(items):
            if isinstance(item, (list, tuple, range, np.ndarray, Poly)):
                raise InvalidCoefficientError(
                    f"{field}[{i}]", f"must be a number ({field} is one polynomial, a 1-d sequence), "
                    f"got {_describe(item)}"
                )
        return items
    raise InvalidCoefficientError(field, f"{allowed}, got {_describe(values)}")


def exact_tuple(values: object, field: str = "coefficients") -> tuple[Fraction, ...]:
    """Convert a sequence of numbers with :func:`exact`, naming the index on error.

    Parameters
    ----------
    values : sequence of numbers
        Checked by :func:`coefficient_sequence` (a 1-d list, tuple or array).
    field : str
        Name used in error messages; ``field[i]`` for an entry.

    Returns
    -------
    tuple of Fraction
    """
    return tuple(exact(v, f"{field}[{i}]") for i, v in enumerate(coefficient_sequence(values, field)))


def _strip(coeffs: tuple[Fraction, ...]) -> tuple[Fraction, ...]:
    i = 0
    while i < len(coeffs) - 1 and coeffs[i] == 0:
        i += 1
    return coeffs[i:] if coeffs else (Fraction(0),)


@dataclass(frozen=True, slots=True)
class Poly:
    """An exact real polynomial, coefficients in descending powers of s.

    Leading zeros are removed; the zero polynomial is ``Poly((0,))``.

    Parameters
    ----------
    coeffs : sequence of numbers
        ``coeffs[0] * s**n + ... + coeffs[n]``; converted with :func:`exact`.
    field : str
        Name used in error messages (an index is appended, ``den[2]``).

    Examples
    --------
    >>> p = Poly([1, 9, 26, 24])
    >>> p.degree
    3
    >>> p(-2)
    Fraction(0, 1)
    >>> (p * Poly([1, 1])).coeffs[:2]
    (Fraction(1, 1), Fraction(10, 1))
    """

    coeffs: tuple[Fraction, ...]

    def __init__(self, coeffs: Sequence[object], field: str = "coefficients"):
        object.__setattr__(self, "coeffs", _strip(exact_tuple(coeffs, field)))

    @property
    def degree(self) -> int:
        """Degree; ``0`` for constants including the zero polynomial."""
        return len(self.coeffs) - 1

    @property
    def is_zero(self) -> bool:
        """True for the zero polynomial."""
        return self.coeffs == (Fraction(0),)

    @property
    def leading(self) -> Fraction:
        """Leading coefficient."""
        return self.coeffs[0]

    def ascending(self) -> tuple[Fraction, ...]:
        """Coefficients in ascending powers (``a0, a1, …``)."""
        return self.coeffs[::-1]

    def to_float(self) -> np.ndarray:
        """Coefficients as a float array (descending powers)."""
        return np.array([float(c) for c in self.coeffs], dtype=float)

    def roots(self) -> np.ndarray:
        """Numerical roots (numpy); empty for constants."""
        if self.degree == 0:
            return np.array([], dtype=complex)
        return np.roots(self.to_float()).astype(complex)

    def __call__(self, s):
        """Evaluate by Horner's rule: exact for rationals, numeric for floats/complex/arrays."""
        if isinstance(s, (int, Fraction)):
            acc = Fraction(0)
            for c in self.coeffs:
                acc = acc * s + c
            return acc
        return np.polyval(self.to_float(), s)

    def __add__(self, other: "Poly") -> "Poly":
        a, b = self.ascending(), other.ascending()
        n = max(len(a), len(b))
        summed = [
            (a[i] if i < len(a) else 0) + (b[i] if i < len(b) else 0) for i in range(n)
        ]
        return Poly(summed[::-1])

    def __neg__(self) -> "Poly":
        return Poly([-c for c in self.coeffs])

    def __sub__(self, other: "Poly") -> "Poly":
        return self + (-other)

    def __mul__(self, other: "Poly | int | Fraction") -> "Poly":
        if not isinstance(other, Poly):
            factor = exact(other)
            return Poly([c * factor for c in self.coeffs])
        out = [Fraction(0)] * (len(self.coeffs) + len(other.coeffs) - 1)
        for i, a in enumerate(self.coeffs):
            if a == 0:
                continue
            for j, b in enumerate(other.coeffs):
                out[i + j] += a * b
        return Poly(out)

    __rmul__ = __mul__

    def __repr__(self) -> str:
        return f"Poly([{', '.join(str(c) for c in self.coeffs)}])"

    def __str__(self) -> str:
        return format_poly(self.coeffs)


def format_poly(coeffs: Sequence[Fraction], var: str = "s") -> str:
    """Human-readable rendering, e.g. ``s^3 + 9 s^2 + 26 s + 24``."""
    n = len(coeffs) - 1
    terms: list[str] = []
    for i, c in enumerate(coeffs):
        if c == 0 and n > 0:
            continue
        power = n - i
        value = float(c) if Fraction(c).denominator != 1 else int(c)
        magnitude = abs(value)
        text = f"{magnitude:g}"
        if power > 0 and magnitude == 1:
            text = ""
        if power >= 1:
            text = f"{text} {var}" if text else var
            if power > 1:
                text += f"^{power}"
        sign = "-" if value < 0 else "+"
        terms.append((sign, text))
    if not terms:
        return "0"
    first_sign, first = terms[0]
    out = ("-" if first_sign == "-" else "") + first
    for sign, text in terms[1:]:
        out += f" {sign} {text}"
    return out
