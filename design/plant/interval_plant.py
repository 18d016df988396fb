"""Interval plant families ``P(s) = N(s)/D(s)`` with independent coefficient intervals.

The family is ``{ N/D : N ∈ 𝒩, D ∈ 𝒟 }`` where 𝒩 and 𝒟 are interval
polynomials (:class:`~design.plant.interval.IntervalPoly`). Its *Kharitonov vertex
plants* are ``Ni/Dj`` for the Kharitonov polynomials ``Ni`` of 𝒩 and ``Dj`` of
𝒟: 16 in general, fewer when some Kharitonov polynomials coincide — a constant
numerator has only two distinct Kharitonov polynomials (its lower and upper
bound), giving 2 × 4 = 8 vertex plants.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from design.errors import DesignError, ImproperPlantError, IntervalError
from .interval import IntervalPoly
from .polynomial import Poly
from .transfer import StateSpace, TransferFunction, controllable_canonical

__all__ = ["IntervalPlant", "VertexPlant"]


@dataclass(frozen=True, slots=True)
class VertexPlant:
    """One Kharitonov vertex plant ``N_i / D_j``.

    Attributes
    ----------
    num_label, den_label : str
        Which Kharitonov polynomials were used; a label lists every name that
        gives the same polynomial (``"K1=K3"``).
    tf : TransferFunction
    """

    num_label: str
    den_label: str
    tf: TransferFunction

    @property
    def label(self) -> str:
        """``"N:K1/D:K2"``."""
        return f"N:{self.num_label}/D:{self.den_label}"


@dataclass(frozen=True, slots=True)
class IntervalPlant:
    """An interval plant family ``N/D`` with independent coefficient intervals.

    Parameters
    ----------
    num, den : IntervalPoly
        Numerator and denominator families, descending powers of s. The plant
        must be proper for every member: the numerator's formal degree is at
        most the denominator's (``deg N <= deg D``). The denominator's leading
        interval must exclude 0, so every member has the same order. The
        numerator's leading interval may contain 0 (build it with
        ``leading_may_vanish=True``): the plant's zero then moves through
        infinity inside the box and members with a zero leading coefficient
        have a higher relative degree — still a proper family. The
        closed-loop verifier decides such families exactly (it needs the
        closed-loop polynomial's degree, not the numerator's, to be constant).

    Raises
    ------
    ImproperPlantError
        If ``deg N > deg D``.
    IntervalError
        If the denominator's leading interval contains 0 (``plant.den[0]``).

    Notes
    -----
    Relative degree: :attr:`relative_degree` is the nominal model's (the box
    centre's), the model the DOB's nominal ``Pn`` and the sliding-mode
    equivalent control are built on by default; it is every member's when
    :attr:`relative_degree_invariant`. :attr:`relative_degree_range` gives the
    smallest and largest relative degree over the box.

    Examples
    --------
    >>> P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    >>> len(P.vertices())
    8
    >>> P.nominal().den.coeffs[1]
    Fraction(9, 1)
    """

    num: IntervalPoly
    den: IntervalPoly

    def __post_init__(self):
        if not isinstance(self.num, IntervalPoly) or not isinstance(self.den, IntervalPoly):
            raise DesignError("plant", "num and den must be IntervalPoly values")
        self.den.require_degree_invariant("plant.den")
        if self.num.degree > self.den.degree:
            raise ImproperPlantError(
                "plant.num",
                f"has degree {self.num.degree} but the denominator has degree {self.den.degree}; "
                "the plant must be proper (relative degree >= 0)",
            )

    @classmethod
    def from_nominal(
        cls,
        num: Sequence[object],
        den: Sequence[object],
        tolerance: object,
    ) -> "IntervalPlant":
        """Family ``c_i (1 ± t)`` around a nominal plant.

        Parameters
        ----------
        num, den : sequence of numbers
            Nominal coefficients, descending powers.
        tolerance : number, or dict with keys ``"num"`` and ``"den"``
            Relative tolerance ``>= 0``; one number for all coefficients, or
            per polynomial a number or one number per coefficient.
        """
        if isinstance(tolerance, dict):
            unknown = set(tolerance) - {"num", "den"}
            if unknown:
                raise DesignError(
                    "plant.tolerance", f"unknown keys {sorted(unknown)}; allowed: 'num', 'den'"
                )
            tol_num = tolerance.get("num", 0)
            tol_den = tolerance.get("den", 0)
        else:
            tol_num = tol_den = tolerance
        return cls(
            IntervalPoly.from_nominal(num, tol_num, "plant.num", leading_may_vanish=True),
            IntervalPoly.from_nominal(den, tol_den, "plant.den"),
        )

    @classmethod
    def from_bounds(
        cls,
        num_bounds: Sequence[Sequence[object]],
        den_bounds: Sequence[Sequence[object]],
    ) -> "IntervalPlant":
        """Family from explicit ``[[lower, upper], …]`` pairs, descending powers.

        Parameters
        ----------
        num_bounds, den_bounds : sequence of [lower, upper] pairs, or array of shape (n, 2)
            Coefficient intervals, descending powers of s. The numerator's
            leading interval may contain 0, the denominator's may not.
        """
        return cls(_from_pairs(num_bounds, "plant.num_bounds", leading_may_vanish=True),
                   _from_pairs(den_bounds, "plant.den_bounds"))

    @classmethod
    def fixed(cls, num: Sequence[object], den: Sequence[object]) -> "IntervalPlant":
        """A family with a single member."""
        return cls(IntervalPoly.point(num, "plant.num"), IntervalPoly.point(den, "plant.den"))

    @property
    def order(self) -> int:
        """Degree of the denominator."""
        return self.den.degree

    @property
    def relative_degree(self) -> int:
        """The nominal model's (box centre's) ``deg D − deg N``.

        Every member's when :attr:`relative_degree_invariant`; otherwise see
        :attr:`relative_degree_range`.
        """
        return self.nominal().relative_degree

    @property
    def relative_degree_invariant(self) -> bool:
        """True if every member has the same relative degree (numerator's leading interval excludes 0)."""
        return self.num.degree_invariant

    @property
    def relative_degree_range(self) -> tuple[int, int]:
        """``(smallest, largest)`` relative degree over the box.

        The smallest is ``deg D − deg N`` (formal degrees); the largest is
        reached where the leading numerator coefficients whose intervals
        contain 0 all vanish (``deg D`` if every numerator interval contains 0,
        where the member ``N = 0`` has no relative degree).
        """
        k = 0
        while k < len(self.num.lower) and self.num.lower[k] <= 0 <= self.num.upper[k]:
            k += 1
        smallest = self.den.degree - self.num.degree
        return smallest, min(self.den.degree, smallest + k)

    def nominal(self) -> TransferFunction:
        """The centre of the coefficient box."""
        return TransferFunction(self.num.centre(), self.den.centre())

    def vertices(self) -> tuple[VertexPlant, ...]:
        """The distinct Kharitonov vertex plants ``N_i / D_j``.

        Identical Kharitonov polynomials are merged, so a constant numerator
        gives 2 distinct numerators × 4 denominators = 8 plants, a fixed
        numerator 4, and a general family 16.
        """
        nums = _distinct(self.num.kharitonov())
        dens = _distinct(self.den.kharitonov())
        return tuple(
            VertexPlant(nl, dl, TransferFunction(n, d)) for nl, n in nums for dl, d in dens
        )

    def vertex_count_reason(self) -> str:
        """One sentence on why :meth:`vertices` has the length it has."""
        n = len(_distinct(self.num.kharitonov()))
        d = len(_distinct(self.den.kharitonov()))
        parts = []
        for name, fam, count in (("numerator", self.num, n), ("denominator", self.den, d)):
            if count == 4:
                parts.append(f"the {name} has 4 distinct Kharitonov polynomials")
            elif fam.is_point():
                parts.append(f"the {name} is fixed (1 polynomial)")
            elif fam.degree == 0:
                parts.append(f"the {name} is a constant interval (2 Kharitonov polynomials: its bounds)")
            else:
                parts.append(f"the {name} has {count} distinct Kharitonov polynomials")
        return f"{n * d} vertex plants: {parts[0]} and {parts[1]}."

    def contains(self, tf: TransferFunction) -> bool:
        """True if ``tf`` (with the family's degrees) lies in the box."""
        return self.num.contains(tf.num) and self.den.contains(tf.den)

    def member(self, num: Sequence[object], den: Sequence[object]) -> TransferFunction:
        """A member of the family, checked to lie in the box."""
        tf = TransferFunction(num, den)
        if not self.contains(tf):
            raise IntervalError("plant", f"{tf} is not a member of the family")
        return tf

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` members drawn uniformly: arrays ``(n, deg N + 1)`` and ``(n, deg D + 1)``."""
        return self.num.sample(rng, n), self.den.sample(rng, n)

    def realization(self, member: TransferFunction | None = None) -> StateSpace:
        """Controllable canonical realization of ``member`` (default: the nominal plant)."""
        tf = self.nominal() if member is None else member
        return controllable_canonical(tf)


def _from_pairs(pairs: Sequence[Sequence[object]], field: str, *, leading_may_vanish: bool = False) -> IntervalPoly:
    if isinstance(pairs, np.ndarray):
        if pairs.ndim != 2 or pairs.shape[1] != 2 or pairs.shape[0] == 0:
            raise IntervalError(field, f"must be a non-empty list of [lower, upper] pairs (shape (n, 2)), "
                                f"got an array of shape {pairs.shape}")
        pairs = [tuple(row) for row in pairs]
    if isinstance(pairs, (str, bytes)) or not isinstance(pairs, Sequence) or not pairs:
        raise IntervalError(field, f"must be a non-empty list of [lower, upper] pairs, got {pairs!r}")
    lo, hi = [], []
    for i, pair in enumerate(pairs):
        if isinstance(pair, np.ndarray) and pair.shape == (2,):
            pair = tuple(pair)
        if isinstance(pair, (str, bytes)) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise IntervalError(f"{field}[{i}]", f"must be a [lower, upper] pair, got {pair!r}")
        lo.append(pair[0])
        hi.append(pair[1])
    return IntervalPoly(lo, hi, field, leading_may_vanish=leading_may_vanish)


def _distinct(polys: dict[str, Poly]) -> list[tuple[str, Poly]]:
    groups: list[tuple[list[str], Poly]] = []
    for name, p in polys.items():
        for names, q in groups:
            if q == p:
                names.append(name)
                break
        else:
            groups.append(([name], p))
    return [("=".join(names), p) for names, p in groups]
