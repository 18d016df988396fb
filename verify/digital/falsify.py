"""Falsification of the digital loop: plants of the box whose sampled-data loop is unstable at h.

For every distinct Kharitonov vertex plant, points of the generalized
Kharitonov segments (``λ = 1/4, 1/2, 3/4``) and a seeded uniform sample of
the box, the digital loop of :mod:`verify.digital.loop` is built exactly and
its monodromy ``M = J e^{F h}`` evaluated; a member with spectral radius
``|z| >= 1 + tolerance`` is a counterexample: the digital loop at ``h`` is
unstable at that plant. It proves nothing when it finds none; a sampled
"stable" is never a certificate (that is :mod:`verify.digital.clock_dependent`).

A counterexample's plant is an exact member of the box (vertices and
segment points are exact; a random draw is converted to rationals and
clipped into the box before its loop is built).

The loop is built once per controller, not once per member: its flow is an
exact affine function of the plant's normalized coefficients
(:class:`verify.digital.enclosure.AffineFlow`), so each member's ``F`` is
that function evaluated exactly (the same rationals as
:func:`verify.digital.loop.hybrid_loop` of the member) and the monodromies
of all members are evaluated together (:func:`verify.digital.loop.spectral_radii`,
the same floats as one at a time). A member the decomposition does not
realize in the same coordinates (a numerator whose leading coefficient is
0 there) is built on its own.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.robust.falsify import _exact_member
from verify.robust.observer import DisturbanceObserver
from verify.robust.segments import generalized_kharitonov_segments
from .enclosure import AffineFlow, affine_flow
from .loop import DigitalLaw, hybrid_loop, spectral_radii, spectral_radius

__all__ = ["DigitalCounterexample", "DigitalFalsification", "falsify_digital", "digital_members",
           "digital_member_count", "member_flows", "SCHUR_TOLERANCE", "sample_time_text"]

#: A member counts as unstable when its spectral radius is at least ``1 + SCHUR_TOLERANCE`` (round-off guard).
SCHUR_TOLERANCE = 1e-9

#: The points of each generalized Kharitonov segment that are tested.
SEGMENT_POINTS = (Fraction(1, 4), Fraction(1, 2), Fraction(3, 4))


def sample_time_text(h: Fraction | float) -> str:
    """``"h = 1 ms"``-style rendering of a sample time.

    Examples
    --------
    >>> sample_time_text(Fraction(1, 1000)), sample_time_text(Fraction(1, 10000)), sample_time_text(0.02)
    ('h = 1 ms', 'h = 0.1 ms', 'h = 20 ms')
    """
    ms = float(h) * 1000
    return f"h = {ms:.6g} ms" if ms < 1000 else f"h = {float(h):.6g} s"


@dataclass(frozen=True, slots=True)
class DigitalCounterexample:
    """A plant of the box whose digital loop at ``h`` has a pole with ``|z| >= 1``.

    Attributes
    ----------
    num, den : tuple of Fraction
        The plant member, exact, descending powers of s.
    source : str
        ``"vertex N:K1/D:K2"``, ``"segment … at λ = 1/2"`` or ``"interior"``.
    modulus : float
        The monodromy's spectral radius ``|z|``.
    pole : complex
        That eigenvalue ``z``.
    sample_time : Fraction
        ``h`` [s].
    """

    num: tuple[Fraction, ...]
    den: tuple[Fraction, ...]
    source: str
    modulus: float
    pole: complex
    sample_time: Fraction

    @property
    def message(self) -> str:
        """``"the digital loop at h = 1 ms is unstable at this plant (|z| = 4.27)"``."""
        return (f"the digital loop at {sample_time_text(self.sample_time)} is unstable at this plant "
                f"({self.source}: |z| = {self.modulus:.6g})")


@dataclass(frozen=True, slots=True)
class DigitalFalsification:
    """Outcome of :func:`falsify_digital`.

    Attributes
    ----------
    sample_time : Fraction
    members : int
        Plants tested (vertices + segment points + random draws).
    samples, seed : int
        The random draws and their seed.
    counterexample : DigitalCounterexample or None
        The member with the largest ``|z|`` when it is ``>= 1 + SCHUR_TOLERANCE``.
    max_modulus : float
        The largest spectral radius over the members tested (numerical, informative).
    worst_source : str
        Which member had it.
    """

    sample_time: Fraction
    members: int
    samples: int
    seed: int
    counterexample: DigitalCounterexample | None
    max_modulus: float
    worst_source: str


def _proper_segments(plant: IntervalPlant) -> list:
    """The generalized Kharitonov segments that are not a single point."""
    return [seg for seg in generalized_kharitonov_segments(plant)
            if not (seg.num0 == seg.num1 and seg.den0 == seg.den1)]


def digital_member_count(plant: IntervalPlant, *, samples: int) -> int:
    """How many plants :func:`digital_members` returns, without drawing them (exact).

    Parameters
    ----------
    plant : IntervalPlant
    samples : int
        Random draws (``>= 0``).

    Returns
    -------
    int
        Vertices + 3 points of every segment that is not a point + ``samples``.
    """
    return len(plant.vertices()) + len(SEGMENT_POINTS) * len(_proper_segments(plant)) + samples


def digital_members(plant: IntervalPlant, *, samples: int, seed: int) -> list[tuple[Poly, Poly, str]]:
    """The plants :func:`falsify_digital` tests: vertices, segment points, seeded draws (exact members).

    Parameters
    ----------
    plant : IntervalPlant
    samples : int
        Random draws (``>= 0``).
    seed : int

    Returns
    -------
    list of (num, den, source)
    """
    return list(_members(plant, samples, seed))


@functools.lru_cache(maxsize=8)
def _members(plant: IntervalPlant, samples: int, seed: int) -> tuple:
    """:func:`digital_members`, drawn once per family, count and seed (every controller of a study tests them)."""
    out = [(v.tf.num, v.tf.den, f"vertex {v.label}") for v in plant.vertices()]
    for seg in _proper_segments(plant):
        for lam in SEGMENT_POINTS:
            num, den = seg.member(lam)
            out.append((num, den, f"segment {seg.label} at λ = {lam}"))
    rng = np.random.default_rng(seed)
    nums, dens = plant.sample(rng, samples)
    for n_, d_ in zip(nums, dens):
        out.append((_exact_member(n_, plant.num.lower, plant.num.upper),
                    _exact_member(d_, plant.den.lower, plant.den.upper), "interior"))
    return tuple(out)


def member_flows(flow: AffineFlow, members: list) -> tuple[np.ndarray, list[int]]:
    """The float flows ``F`` of plant members from the loop's exact affine decomposition.

    Member ``(num, den)`` has the normalized coefficients ``p = (den[1:]/den[0],
    num/den[0])`` and the flow ``F(p) = F(c) + Σ_k (p_k − c_k) F_k``, evaluated
    exactly entry by entry (only the entries that depend on ``p``) and then
    rounded: the same floats as ``hybrid_loop(law, num, den, h).float_matrices()[0]``.

    Parameters
    ----------
    flow : verify.digital.enclosure.AffineFlow
    members : list of (num, den, source)

    Returns
    -------
    (ndarray (P, n, n), list of int)
        The flows of the members the decomposition realizes, and their
        indices in ``members``; a member whose numerator has a lower degree
        than the box's (another realization) is left out.
    """
    n, nd = flow.size, flow.den_count
    nn = len(flow.centre) - nd
    varying: dict[tuple[int, int], list[tuple[int, Fraction]]] = {}
    for k, S in enumerate(flow.slopes):
        for i in range(n):
            for j in range(n):
                if S[i][j]:
                    varying.setdefault((i, j), []).append((k, S[i][j]))
    kept = [m for m, (num, den, _) in enumerate(members) if len(num.coeffs) == nn and den.degree == nd]
    F = np.empty((len(kept), n, n))
    F[:] = np.array(flow.base, dtype=float)
    centre = flow.centre
    for row, m in enumerate(kept):
        num, den, _ = members[m]
        lead = den.leading
        d = [c / lead - centre[k] for k, c in enumerate(den.coeffs[1:])] + \
            [c / lead - centre[nd + k] for k, c in enumerate(num.coeffs)]
        for (i, j), terms in varying.items():
            value = flow.base[i][j]
            for k, slope in terms:
                if d[k]:
                    value += d[k] * slope
            F[row, i, j] = float(value)
    return F, kept


def falsify_digital(plant: IntervalPlant, law: DigitalLaw, sample_time: object, *,
                    dob: DisturbanceObserver | None = None, samples: int, seed: int,
                    members: list | None = None, flow: AffineFlow | None = None) -> DigitalFalsification:
    """Look for a plant of the box whose digital loop at ``h`` is unstable.

    Parameters
    ----------
    plant : IntervalPlant
    law : DigitalLaw
        From :func:`verify.digital.loop.digital_law`.
    sample_time : number
        ``h`` [s], > 0 (exact: ``0.001`` is ``1/1000``).
    dob : DisturbanceObserver, optional
    samples : int
        Random draws of the box (``>= 0``); vertices and segment points are always tested.
    seed : int
        Seed of the draws.
    members : list, optional
        The plants to test (:func:`digital_members`), when the caller reuses them.
    flow : verify.digital.enclosure.AffineFlow, optional
        The loop's exact affine decomposition at this ``h`` (and ``law``,
        ``dob``), when the caller has built it; built here otherwise. Without
        one (a loop that is not affine in the coefficients) every member's
        loop is built on its own.

    Returns
    -------
    DigitalFalsification
    """
    for name, value in (("samples", samples), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise VerifyError(name, f"must be an integer >= 0, got {value!r}")
    h = exact(sample_time, "sample_time")
    if h <= 0:
        raise VerifyError("sample_time", f"must be > 0, got {sample_time!r}")
    if members is None:
        members = digital_members(plant, samples=samples, seed=seed)
    radii, poles = _radii(plant, law, h, dob, members, flow)
    worst_i = int(np.argmax(radii))
    # a vertex plant is the clearest counterexample: report the worst unstable vertex when there is one
    vertices = [i for i, m in enumerate(members) if m[2].startswith("vertex ")]
    unstable_vertices = [i for i in vertices if radii[i] >= 1 + SCHUR_TOLERANCE]
    pick = max(unstable_vertices, key=lambda i: radii[i]) if unstable_vertices else worst_i
    cx = None
    if radii[pick] >= 1 + SCHUR_TOLERANCE:
        num, den, source = members[pick]
        cx = DigitalCounterexample(num.coeffs, den.coeffs, source, radii[pick], poles[pick], h)
    return DigitalFalsification(h, len(members), samples, seed, cx, radii[worst_i], members[worst_i][2])


def _radii(plant, law, h, dob, members, flow) -> tuple[list[float], list[complex]]:
    """Every member's spectral radius (``inf`` when not finite) and the eigenvalue that has it."""
    radii: list[float | None] = [None] * len(members)
    poles: list[complex | None] = [None] * len(members)
    if flow is None:
        try:
            flow = affine_flow(law, plant, h, dob=dob)
        except VerifyError:
            flow = None
    if flow is not None and (flow.law != law or flow.dob != dob or flow.h != h):
        raise VerifyError("flow", "is the affine flow of another law, DOB or sample time")
    if flow is not None and members:
        F, kept = member_flows(flow, members)
        rho, z = spectral_radii(F, np.array(flow.jump, dtype=float), h)
        for r, m in enumerate(kept):
            if not np.isnan(rho[r]):
                radii[m], poles[m] = float(rho[r]), complex(z[r])
    for m, (num, den, _) in enumerate(members):
        if radii[m] is None:  # not realized by the decomposition, or not finite: built (and failing) as before
            rho, z = spectral_radius(hybrid_loop(law, num, den, h, dob=dob))
            radii[m] = rho if np.isfinite(rho) else float("inf")
            poles[m] = z
    return radii, poles
