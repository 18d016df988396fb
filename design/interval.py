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

from .errors import IntervalError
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
        finite. The leading interval ``[lower[0], upper[0]]`` must not contain
        0, so that every member has the same degree (Kharitonov's theorem
        needs this).
    field : str
        Name of the family used in error messages (e.g. ``"den_bounds"``).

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

    def __init__(self, lower: Sequence[object], upper: Sequence[object], field: str = "bounds"):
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
        if lo[0] <= 0 <= hi[0]:
            raise IntervalError(
                f"{field}[0]",
                f"interval [{_num(lo[0])}, {_num(hi[0])}] contains 0; "
                "the leading coefficient must keep one sign over the box",
            )
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @classmethod
    def point(cls, coeffs: Sequence[object], field: str = "coefficients") -> "IntervalPoly":
        """The degenerate family containing one polynomial."""
        return cls(coeffs, coeffs, field)

    @classmethod
    def from_nominal(
        cls, coeffs: Sequence[object], tolerance: object, field: str = "coefficients"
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
        """
        nominal = exact_tuple(coeffs, field)
        if isinstance(tolerance, (list, tuple)):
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
        return cls(lo, hi, field)

    @property
    def degree(self) -> int:
        """Degree of every member."""
        return len(self.lower) - 1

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
        """True if ``poly`` (same degree) is a member of the family."""
        coeffs = poly.coeffs if isinstance(poly, Poly) else exact_tuple(poly)
        if len(coeffs) != len(self.lower):
            return False
        return all(a <= c <= b for a, c, b in zip(self.lower, coeffs, self.upper))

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
