"""Interval polynomials and their Kharitonov polynomials and edges.

An interval polynomial is the family ``{ a_n s^n + … + a_0 : a_i ∈ [l_i, u_i] }``
with independent coefficients. Bounds are given in **descending powers of s**
(as everywhere in dobsmc) and kept exact.

Kharitonov polynomials follow the period-4 pattern on the *ascending*
coefficients ``(a0, a1, a2, a3, a4, …)``:

====  ==================
K1    (l, l, u, u, l, …)
K2    (u, u, l, l, u, …)
K3    (l, u, u, l, l, …)
K4    (u, l, l, u, u, …)
====  ==================

(Bhattacharyya, Chapellat & Keel, *Robust Control: The Parametric Approach*,
1995, §5.2.) The "all upper" and "all lower" polynomials of the paper's
eq. (8) are members of the family but not Kharitonov polynomials, and their
stability proves nothing about the family.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.errors import IntervalError
from .polynomial import Poly, exact_tuple

__all__ = ["IntervalPoly", "KHARITONOV_PATTERNS", "KHARITONOV_EDGES"]

#: For Kharitonov polynomial ``Ki`` and ascending coefficient index ``k``,
#: ``KHARITONOV_PATTERNS[i][k % 4]`` is ``"l"`` (lower bound) or ``"u"``.
KHARITONOV_PATTERNS: dict[str, str] = {
    "K1": "lluu",
    "K2": "uull",
    "K3": "luul",
    "K4": "ullu",
}

#: The four Kharitonov edges used by the generalized Kharitonov theorem.
KHARITONOV_EDGES: tuple[tuple[str, str], ...] = (
    ("K1", "K3"),
    ("K1", "K4"),
    ("K2", "K3"),
    ("K2", "K4"),
)


@dataclass(frozen=True, slots=True)
class IntervalPoly:
    """A polynomial whose coefficients lie independently in intervals.

    Parameters
    ----------
    lower, upper : sequence of numbers
        Bounds in descending powers of s, same length, ``lower[i] <= upper[i]``,
        finite.
    field : str
        Name of the family used in error messages (e.g. ``"den_bounds"``).
    leading_may_vanish : bool
        Whether the leading interval ``[lower[0], upper[0]]`` may contain 0.
        False (the default): it must not, so that every member has the same
        degree — Kharitonov's theorem needs this, and so does a plant's
        denominator. True: allowed (a plant's numerator, whose degree may
        drop inside the box, see :attr:`degree_invariant`); a leading
        interval ``[0, 0]`` is still refused (drop the coefficient). This is
        a check of the use, not a property of the value: it is not stored.

    Raises
    ------
    IntervalError
        Naming the coefficient index and its bounds.

    Examples
    --------
    >>> f = IntervalPoly([1, 7.2, 20.8, 19.2], [1, 10.8, 31.2, 28.8])
    >>> f.kharitonov()["K1"]
    Poly([1, 54/5, 104/5, 96/5])
    """

    lower: tuple[Fraction, ...]
    upper: tuple[Fraction, ...]

    def __init__(self, lower: Sequence[object], upper: Sequence[object], field: str = "bounds", *,
                 leading_may_vanish: bool = False):
        lo = exact_tuple(lower, f"{field}.lower")
        hi = exact_tuple(upper, f"{field}.upper")
        if len(lo) != len(hi):
            raise IntervalError(
                field, f"lower has {len(lo)} coefficients and upper has {len(hi)}; they must match"
            )
        if not lo:
            raise IntervalError(field, "must have at least one coefficient")
        for i, (a, b) in enumerate(zip(lo, hi)):
            if a > b:
                raise IntervalError(
                    f"{field}[{i}]", f"interval [{_num(a)}, {_num(b)}] has lower > upper"
                )
        if not isinstance(leading_may_vanish, bool):
            raise IntervalError("leading_may_vanish", f"must be True or False, got {leading_may_vanish!r}")
        if lo[0] == hi[0] == 0:
            raise IntervalError(
                f"{field}[0]",
                "interval [0, 0] contains 0; every member has a lower degree, so give the "
                "coefficients without the leading zero" if len(lo) > 1 else
                "interval [0, 0] contains 0; the polynomial is identically 0",
            )
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        if not leading_may_vanish:
            self.require_degree_invariant(field)

    def require_degree_invariant(self, field: str = "bounds") -> None:
        """Raise unless the leading interval excludes 0 (every member has degree :attr:`degree`).

        Parameters
        ----------
        field : str
            Name of the family in the error message (``field[0]`` is named).

        Raises
        ------
        IntervalError
            ``field[0]: interval [l, u] contains 0; …``.
        """
        if not self.degree_invariant:
            raise IntervalError(
                f"{field}[0]",
                f"interval [{_num(self.lower[0])}, {_num(self.upper[0])}] contains 0; "
                "the leading coefficient must keep one sign over the box",
            )

    @classmethod
    def point(cls, coeffs: Sequence[object], field: str = "coefficients") -> "IntervalPoly":
        """The degenerate family containing one polynomial.

        Parameters
        ----------
        coeffs : sequence of numbers
            The polynomial, descending powers, leading coefficient nonzero.
        field : str
            Name of the family used in error messages.
        """
        return cls(coeffs, coeffs, field)

    @classmethod
    def from_nominal(
        cls, coeffs: Sequence[object], tolerance: object, field: str = "coefficients", *,
        leading_may_vanish: bool = False,
    ) -> "IntervalPoly":
        """Family ``c_i · (1 ± t_i)``.

        Parameters
        ----------
        coeffs : sequence of numbers
            Nominal coefficients, descending powers.
        tolerance : number or sequence of numbers
            Relative tolerance ``t >= 0``, one for all coefficients or one per
            coefficient. Negative nominal coefficients get ``[c(1+t), c(1-t)]``.
        field : str
            Name of the family used in error messages.
        leading_may_vanish : bool
            As for the constructor: whether the leading interval may contain 0
            (a tolerance ``>= 1`` on the leading coefficient).
        """
        nominal = exact_tuple(coeffs, field)
        if isinstance(tolerance, (list, tuple, np.ndarray)):
            tol = exact_tuple(tolerance, f"{field}.tolerance")
            if len(tol) != len(nominal):
                raise IntervalError(
                    f"{field}.tolerance",
                    f"has {len(tol)} entries for {len(nominal)} coefficients; give one per coefficient or one number",
                )
        else:
            tol = exact_tuple([tolerance], f"{field}.tolerance") * len(nominal)
        for i, t in enumerate(tol):
            if t < 0:
                raise IntervalError(
                    f"{field}.tolerance", f"entry {i} is {_num(t)}; a tolerance must be >= 0"
                )
        lo = [min(c * (1 - t), c * (1 + t)) for c, t in zip(nominal, tol)]
        hi = [max(c * (1 - t), c * (1 + t)) for c, t in zip(nominal, tol)]
        return cls(lo, hi, field, leading_may_vanish=leading_may_vanish)

    @property
    def degree(self) -> int:
        """Formal degree ``len(lower) − 1``: the degree of every member when
        :attr:`degree_invariant`, otherwise the largest degree in the family."""
        return len(self.lower) - 1

    @property
    def degree_invariant(self) -> bool:
        """True if the leading interval excludes 0, so every member has degree :attr:`degree`."""
        return not self.lower[0] <= 0 <= self.upper[0]

    @property
    def leading_bounds(self) -> tuple[Fraction, Fraction]:
        """``(lower[0], upper[0])``, the interval of the leading coefficient."""
        return self.lower[0], self.upper[0]

    def is_point(self) -> bool:
        """True if every interval is degenerate."""
        return self.lower == self.upper

    def centre(self) -> Poly:
        """The member at the centre of the box."""
        return Poly([(a + b) / 2 for a, b in zip(self.lower, self.upper)])

    def kharitonov(self) -> dict[str, Poly]:
        """The four Kharitonov polynomials ``{"K1": …, "K4": …}``."""
        return {name: self._pick(pattern) for name, pattern in KHARITONOV_PATTERNS.items()}

    def kharitonov_edges(self) -> dict[str, tuple[Poly, Poly]]:
        """The four Kharitonov edges ``{"K1-K3": (K1, K3), …}``.

        Each edge is the segment ``(1 − λ)·Ka + λ·Kb``, ``λ ∈ [0, 1]``.
        """
        k = self.kharitonov()
        return {f"{a}-{b}": (k[a], k[b]) for a, b in KHARITONOV_EDGES}

    def _pick(self, pattern: str) -> Poly:
        n = self.degree
        coeffs = []
        for i in range(n + 1):
            k = n - i  # ascending index of descending position i
            coeffs.append(self.lower[i] if pattern[k % 4] == "l" else self.upper[i])
        return Poly(coeffs)

    def contains(self, poly: Poly | Sequence[object]) -> bool:
        """True if ``poly`` is a member of the family.

        Parameters
        ----------
        poly : Poly or sequence of numbers
            Descending powers. A member of lower degree than :attr:`degree`
            (possible when the leading interval contains 0) is read with
            leading zeros.
        """
        coeffs = exact_tuple(poly, "poly")
        if len(coeffs) > len(self.lower):
            return False
        coeffs = (Fraction(0),) * (len(self.lower) - len(coeffs)) + tuple(coeffs)
        return all(a <= c <= b for a, c, b in zip(self.lower, coeffs, self.upper))

    def padded(self, poly: Poly) -> tuple[Fraction, ...]:
        """The coefficients of ``poly`` with leading zeros up to the formal degree.

        Parameters
        ----------
        poly : Poly
            A polynomial of degree at most :attr:`degree` (e.g. a Kharitonov
            polynomial whose leading coefficient is 0).

        Returns
        -------
        tuple of Fraction
            ``degree + 1`` coefficients, descending powers.
        """
        coeffs = exact_tuple(poly, "poly")
        if len(coeffs) > len(self.lower):
            raise IntervalError("poly", f"has degree {len(coeffs) - 1}; the family has degree {self.degree}")
        return (Fraction(0),) * (len(self.lower) - len(coeffs)) + tuple(coeffs)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` members drawn uniformly from the box, as a float array ``(n, degree+1)``.

        Parameters
        ----------
        rng : numpy.random.Generator
            The caller's seeded generator; no global state is used.
        n : int
            Number of samples, ``>= 0``.
        """
        lo = np.array([float(a) for a in self.lower])
        hi = np.array([float(b) for b in self.upper])
        return lo + (hi - lo) * rng.random((n, lo.size))

    def lower_float(self) -> np.ndarray:
        """Lower bounds as floats."""
        return np.array([float(a) for a in self.lower])

    def upper_float(self) -> np.ndarray:
        """Upper bounds as floats."""
        return np.array([float(b) for b in self.upper])

    def __str__(self) -> str:
        return "[" + ", ".join(f"[{_num(a)}, {_num(b)}]" for a, b in zip(self.lower, self.upper)) + "]"


def _num(x: Fraction) -> str:
    """Short decimal rendering of an exact number for messages."""
    if x.denominator == 1:
        return str(x.numerator)
    return f"{float(x):g}"
