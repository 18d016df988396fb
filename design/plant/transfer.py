"""Exact transfer functions and the state-space realization dobsmc uses.

A :class:`TransferFunction` is ``num(s)/den(s)`` with exact coefficients in
descending powers of s. :func:`controllable_canonical` gives the realization
used throughout dobsmc (:class:`StateSpace`, float). Conversion to and from
python-control and scipy lives in :mod:`design.plant.interop` (which imports
this module; :mod:`design` re-exports both).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.errors import DesignError, ImproperPlantError
from .polynomial import Poly

__all__ = [
    "TransferFunction",
    "StateSpace",
    "controllable_canonical",
]


@dataclass(frozen=True, slots=True)
class TransferFunction:
    """``num(s) / den(s)``, exact, descending powers of s.

    Parameters
    ----------
    num, den : Poly or sequence of numbers
        Numerator and denominator. The denominator must not be zero. Proper
        or improper transfer functions are both representable (a PID without
        derivative filter is improper); plants are checked for properness by
        :class:`design.plant.interval_plant.IntervalPlant`.

    Examples
    --------
    >>> P = TransferFunction([24], [1, 9, 26, 24])
    >>> P.relative_degree
    3
    >>> P.dc_gain()
    Fraction(1, 1)
    """

    num: Poly
    den: Poly

    def __init__(self, num: Poly | Sequence[object], den: Poly | Sequence[object]):
        n = num if isinstance(num, Poly) else Poly(num, "num")
        d = den if isinstance(den, Poly) else Poly(den, "den")
        if d.is_zero:
            raise DesignError("den", "the denominator must not be the zero polynomial")
        object.__setattr__(self, "num", n)
        object.__setattr__(self, "den", d)

    @property
    def order(self) -> int:
        """Degree of the denominator."""
        return self.den.degree

    @property
    def relative_degree(self) -> int:
        """``deg(den) − deg(num)``; negative for improper transfer functions."""
        return self.den.degree - self.num.degree

    @property
    def is_proper(self) -> bool:
        """True if ``deg(num) <= deg(den)``."""
        return self.relative_degree >= 0

    def dc_gain(self) -> Fraction | float:
        """``num(0)/den(0)``; ``inf`` when the denominator vanishes at 0."""
        d0 = self.den.coeffs[-1]
        if d0 == 0:
            return float("inf")
        return self.num.coeffs[-1] / d0

    def __call__(self, s):
        """Frequency response at complex ``s`` (scalar or array)."""
        return self.num(s) / self.den(s)

    def normalized(self) -> "TransferFunction":
        """The same transfer function with a monic denominator."""
        lead = self.den.leading
        return TransferFunction(self.num * (1 / lead), self.den * (1 / lead))

    def __mul__(self, other: "TransferFunction") -> "TransferFunction":
        return TransferFunction(self.num * other.num, self.den * other.den)

    def __str__(self) -> str:
        return f"({self.num}) / ({self.den})"


@dataclass(frozen=True, slots=True)
class StateSpace:
    """Float state-space matrices ``ẋ = A x + B u``, ``y = C x + D u``."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray

    def __post_init__(self):
        for name in ("A", "B", "C", "D"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def controllable_canonical(tf: TransferFunction) -> StateSpace:
    """Controllable canonical realization of a proper transfer function.

    With the denominator made monic, ``den = s^n + a_{n-1} s^{n-1} + … + a_0``
    and the numerator ``b_n s^n + … + b_0``, the states are
    ``x = (z, ż, …, z^(n−1))`` of the partial state ``z = u / den``:

    ``A`` is the companion matrix with last row ``(−a_0, …, −a_{n−1})``,
    ``B = e_n``, ``C_k = b_k − b_n a_k``, ``D = b_n``.

    This is the second realization of the paper's §VII
    (``q1 = z, q2 = ż, q3 = z̈``), which makes the output derivatives of a
    plant with constant numerator explicit states.

    Raises
    ------
    ImproperPlantError
        If the numerator degree exceeds the denominator's.

    Examples
    --------
    >>> ss = controllable_canonical(TransferFunction([24], [1, 9, 26, 24]))
    >>> ss.A[-1].tolist(), ss.C.tolist()
    ([-24.0, -26.0, -9.0], [[24.0, 0.0, 0.0]])
    """
    if not tf.is_proper:
        raise ImproperPlantError(
            "num",
            f"degree {tf.num.degree} exceeds the denominator's degree {tf.den.degree}; "
            "a realizable plant must be proper",
        )
    monic = tf.normalized()
    n = monic.den.degree
    a = [float(c) for c in monic.den.ascending()[:-1]]  # a_0 … a_{n-1}
    b_asc = list(monic.num.ascending()) + [Fraction(0)] * (n + 1 - len(monic.num.coeffs))
    b = [float(c) for c in b_asc]  # b_0 … b_n
    if n == 0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[b[0]]])
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = [-ak for ak in a]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = np.array([[b[k] - b[n] * a[k] for k in range(n)]])
    D = np.array([[b[n]]])
    return StateSpace(A, B, C, D)
