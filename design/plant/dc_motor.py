"""Armature-controlled DC motor, voltage to speed, and its interval family.

With armature resistance ``R`` [Ω], inductance ``L`` [H], rotor inertia
``J`` [kg·m²], viscous friction ``b`` [N·m·s] and torque/back-EMF constant
``K = K_t = K_e`` [N·m/A = V·s/rad] (paper §VI)::

    P(s) = ω(s)/V(s) = K / ((J s + b)(L s + R) + K²)
         = K / (J L s² + (J R + b L) s + (b R + K²))      [rad/s / V]

The paper's motor, ``0.6 / (0.00676 s² + 0.1622 s + 0.36)``, is one instance.

With each physical parameter in an interval, the coefficients are *dependent*
(they share parameters). :func:`dc_motor_family` returns the smallest
coefficient box that contains every physical combination. Each coefficient
is multilinear in ``(R, L, J, b)`` and increasing in ``K > 0``, so its extremes
over the parameter box are attained at parameter vertices; evaluating all
2⁵ vertices in exact arithmetic gives the box exactly. The box is a sound
over-bound of the physical family — it also contains coefficient
combinations no motor has — so a certificate for the box is valid for the
motor but may be conservative.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

from design.errors import DesignError
from .interval import IntervalPoly
from .interval_plant import IntervalPlant
from .polynomial import exact
from .transfer import TransferFunction

__all__ = ["DCMotor", "dc_motor", "dc_motor_family", "PARAMETERS"]

#: Physical parameters, in the order of :class:`DCMotor`'s fields.
PARAMETERS = ("R", "L", "J", "b", "K")


@dataclass(frozen=True, slots=True)
class DCMotor:
    """Physical parameters of a DC motor (SI units), all exact and > 0 (``b >= 0``).

    Examples
    --------
    >>> m = DCMotor(R="2", L="0.5", J="0.02", b="0.2", K="0.1")
    >>> m.transfer_function().den.coeffs
    (Fraction(1, 100), Fraction(7, 50), Fraction(41, 100))
    """

    R: Fraction
    L: Fraction
    J: Fraction
    b: Fraction
    K: Fraction

    def __post_init__(self):
        for name in PARAMETERS:
            value = exact(getattr(self, name), f"plant.dc_motor.{name}")
            smallest_ok = value >= 0 if name == "b" else value > 0
            if not smallest_ok:
                allowed = ">= 0" if name == "b" else "> 0"
                raise DesignError(f"plant.dc_motor.{name}", f"must be {allowed}, got {float(value):g}")
            object.__setattr__(self, name, value)

    def coefficients(self) -> tuple[tuple[Fraction], tuple[Fraction, Fraction, Fraction]]:
        """``(num, den)`` coefficients, descending powers."""
        R, L, J, b, K = (getattr(self, p) for p in PARAMETERS)
        return (K,), (J * L, J * R + b * L, b * R + K * K)

    def transfer_function(self) -> TransferFunction:
        """``K / ((Js + b)(Ls + R) + K²)``."""
        num, den = self.coefficients()
        return TransferFunction(num, den)


def dc_motor(R: object, L: object, J: object, b: object, K: object) -> TransferFunction:
    """The voltage-to-speed transfer function ``K/((Js+b)(Ls+R)+K²)``."""
    return DCMotor(R, L, J, b, K).transfer_function()


def dc_motor_family(
    R: object, L: object, J: object, b: object, K: object, tolerance: object = 0
) -> IntervalPlant:
    """The coefficient box containing every motor with parameters ``p·(1 ± t)``.

    Parameters
    ----------
    R, L, J, b, K : number
        Nominal physical parameters (see :class:`DCMotor`).
    tolerance : number or dict
        Relative tolerance ``0 <= t < 1``, one for all parameters or a dict
        ``{"R": 0.1, …}`` (missing parameters are exact).

    Returns
    -------
    IntervalPlant
        The exact coefficient box (a sound over-bound of the physical family).
    """
    nominal = DCMotor(R, L, J, b, K)
    if isinstance(tolerance, dict):
        unknown = set(tolerance) - set(PARAMETERS)
        if unknown:
            raise DesignError(
                "plant.dc_motor.tolerance",
                f"unknown parameters {sorted(unknown)}; allowed: {', '.join(PARAMETERS)}",
            )
        tol = {p: exact(tolerance.get(p, 0), f"plant.dc_motor.tolerance.{p}") for p in PARAMETERS}
    else:
        t = exact(tolerance, "plant.dc_motor.tolerance")
        tol = {p: t for p in PARAMETERS}
    for p, t in tol.items():
        if not 0 <= t < 1:
            raise DesignError(
                f"plant.dc_motor.tolerance.{p}" if isinstance(tolerance, dict) else "plant.dc_motor.tolerance",
                f"must be in [0, 1) so every parameter stays positive, got {float(t):g}",
            )
    ranges = [
        sorted({getattr(nominal, p) * (1 - tol[p]), getattr(nominal, p) * (1 + tol[p])})
        for p in PARAMETERS
    ]
    nums, dens = [], []
    for corner in itertools.product(*ranges):
        num, den = DCMotor(*corner).coefficients()
        nums.append(num)
        dens.append(den)
    num_lo = [min(c[i] for c in nums) for i in range(1)]
    num_hi = [max(c[i] for c in nums) for i in range(1)]
    den_lo = [min(c[i] for c in dens) for i in range(3)]
    den_hi = [max(c[i] for c in dens) for i in range(3)]
    return IntervalPlant(
        IntervalPoly(num_lo, num_hi, "plant.dc_motor.num"),
        IntervalPoly(den_lo, den_hi, "plant.dc_motor.den"),
    )
