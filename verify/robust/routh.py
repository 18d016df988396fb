"""Exact Routh–Hurwitz test in rational arithmetic.

A real polynomial ``a_n s^n + … + a_0`` (``a_n != 0``) is *Hurwitz* when all
its roots have negative real part. After normalising the sign so that
``a_n > 0``:

* all coefficients must be positive (necessary condition, checked first);
* it is Hurwitz if and only if every element of the first column of the
  Routh table is positive (Routh, 1877; Ogata, *Modern Control Engineering*,
  5th ed., §5-6). A zero in the first column — including a whole row of zeros
  — means a root on or to the right of the imaginary axis, so the answer is
  ``False`` without the ε or auxiliary-polynomial continuation; otherwise the
  number of sign changes is the number of roots with ``Re > 0``.

All arithmetic is in :class:`fractions.Fraction`, so boundary cases such as
``s^3 + 2 s^2 + 3 s + 6`` (roots ``±j√3``) are decided exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from design.plant.polynomial import Poly, exact_tuple

from verify.errors import VerifyError

__all__ = ["RouthResult", "coefficients", "routh_table", "routh_hurwitz", "is_hurwitz"]


def coefficients(coeffs: Poly | Sequence[object], field: str = "coeffs") -> tuple[Fraction, ...]:
    """Validate polynomial coefficients and convert them to exact fractions.

    Parameters
    ----------
    coeffs : Poly or sequence of int, Fraction, str or float
        Coefficients in descending powers of s; floats are read through their
        shortest decimal representation (:func:`design.plant.polynomial.exact`).
    field : str
        Name used in error messages.

    Returns
    -------
    tuple of Fraction
        Descending coefficients, leading one nonzero.

    Raises
    ------
    VerifyError
        If the sequence is empty, has a leading zero or is the zero polynomial.
    design.errors.InvalidCoefficientError
        If a coefficient is not a finite real number.

    Examples
    --------
    >>> coefficients([1, "0.5", 2.25])
    (Fraction(1, 1), Fraction(1, 2), Fraction(9, 4))
    """
    values = coeffs.coeffs if isinstance(coeffs, Poly) else exact_tuple(coeffs, field)
    if not values:
        raise VerifyError(field, "is empty; give at least one coefficient")
    if all(c == 0 for c in values):
        raise VerifyError(field, "is the zero polynomial; stability is undefined for it")
    if values[0] == 0:
        raise VerifyError(
            f"{field}[0]",
            "leading coefficient is 0; give the coefficients without leading zeros",
        )
    return values


def routh_table(
    coeffs: Poly | Sequence[object], field: str = "coeffs"
) -> tuple[tuple[Fraction, ...], ...]:
    """The Routh table of a polynomial, in exact arithmetic.

    Rows are computed until the table is complete (``n + 1`` rows for degree
    ``n``) or until a row starts with zero; that row is the last one returned
    (no ε or auxiliary-polynomial continuation). The coefficients are used as
    given, without sign normalisation.

    Parameters
    ----------
    coeffs : Poly or sequence of numbers
        Coefficients in descending powers of s, leading one nonzero.
    field : str
        Name used in error messages.

    Returns
    -------
    tuple of tuple of Fraction
        Row ``k`` belongs to ``s^(n-k)``; rows are padded with zeros to equal
        length.

    Examples
    --------
    >>> [[str(x) for x in row] for row in routh_table([1, 9, 26, 24])]
    [['1', '26'], ['9', '24'], ['70/3', '0'], ['24', '0']]
    """
    return tuple(tuple(row) for row in _rows(coefficients(coeffs, field), Fraction(0)))


def _rows(values, zero):
    """The Routh table's rows of exact coefficients ``values`` (descending), in the arithmetic of ``zero`` (Python's
    Fractions, or python-flint's rationals); it ends after ``len(values)`` rows or at a row that starts with zero."""
    width = (len(values) + 1) // 2
    above = list(values[0::2]) + [zero] * (width - len(values[0::2]))
    yield above
    if len(values) == 1:
        return
    current = list(values[1::2]) + [zero] * (width - len(values[1::2]))
    yield current
    for _ in range(len(values) - 2):
        if current[0] == 0:
            return
        pivot = current[0]
        above, current = current, [(pivot * above[i + 1] - above[0] * current[i + 1]) / pivot
                                   for i in range(width - 1)] + [zero]
        yield current


@dataclass(frozen=True, slots=True)
class RouthResult:
    """Outcome of the Routh–Hurwitz test.

    Attributes
    ----------
    hurwitz : bool
        True if every root has negative real part.
    first_column : tuple of Fraction
        First column of the Routh table of the sign-normalised polynomial, as
        far as it was computed (empty when a coefficient test failed first).
    reason : str
        Why, e.g. ``"all first-column entries positive"``,
        ``"zero in first column at row 2 (s^1)"`` (rows counted from 0),
        ``"sign changes: 2"``.
    """

    hurwitz: bool
    first_column: tuple[Fraction, ...]
    reason: str


def routh_hurwitz(coeffs: Poly | Sequence[object], field: str = "coeffs") -> RouthResult:
    """Decide exactly whether a polynomial is Hurwitz.

    Parameters
    ----------
    coeffs : Poly or sequence of int, Fraction, str or float
        Coefficients in descending powers of s, leading one nonzero. A negative
        leading coefficient is allowed (the sign is normalised). A nonzero
        constant is Hurwitz (it has no roots).
    field : str
        Name used in error messages.

    Returns
    -------
    RouthResult

    Raises
    ------
    VerifyError
        If the coefficients are empty, start with 0 or are all 0.

    Examples
    --------
    >>> routh_hurwitz([1, 9, 26, 24]).hurwitz
    True
    >>> routh_hurwitz([1, 1, 1, 1]).reason
    'zero in first column at row 2 (s^1)'
    """
    values = coefficients(coeffs, field)
    if values[0] < 0:
        values = tuple(-c for c in values)
    degree = len(values) - 1
    for i, c in enumerate(values):
        if c <= 0:
            return RouthResult(
                False, (), f"coefficient of s^{degree - i} is {c} <= 0 (necessary condition)"
            )
    column = tuple(row[0] for row in routh_table(values, field))
    if column[-1] == 0:
        row = len(column) - 1
        return RouthResult(
            False, column, f"zero in first column at row {row} (s^{degree - row})"
        )
    changes = sum(1 for a, b in zip(column, column[1:]) if (a > 0) != (b > 0))
    if changes:
        return RouthResult(False, column, f"sign changes: {changes}")
    return RouthResult(True, column, "all first-column entries positive")


def is_hurwitz(coeffs: Poly | Sequence[object], field: str = "coeffs") -> bool:
    """True if every root of the polynomial has negative real part (exact).

    Parameters
    ----------
    coeffs : Poly or sequence of numbers
        Coefficients in descending powers of s; see :func:`routh_hurwitz`.
    field : str
        Name used in error messages.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_hurwitz([1, 2, 3, 6])      # (s + 2)(s^2 + 3): roots ±j√3
    False
    >>> is_hurwitz([1, 2, 3, "5.999999999999"])
    True
    """
    values = coefficients(coeffs, field)
    sign = -1 if values[0] < 0 else 1
    if any(sign * c <= 0 for c in values):  # the necessary condition, as routh_hurwitz states it
        return False
    # routh_hurwitz's table in python-flint's exact rationals (the same numbers, computed in C): Hurwitz iff every
    # first-column entry is positive
    import flint

    q = [flint.fmpq(sign * c.numerator, c.denominator) for c in values]
    return all(row[0] > 0 for row in _rows(q, flint.fmpq(0)))
