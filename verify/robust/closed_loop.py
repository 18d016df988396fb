"""Closed-loop characteristic polynomials of an interval plant and a fixed linear controller.

The verifier never trusts the designer: it recomputes here, in exact rational
arithmetic, the closed-loop polynomial

    δ(s) = F1(s)·D(s) + F2(s)·N(s)

of the plant family ``P = N/D`` (independent coefficient intervals) under a
fixed controller. ``F1`` and ``F2`` are fixed polynomials; the generalized
Kharitonov theorem (:mod:`verify.robust.segments`) needs exactly this form.

Loops
-----
Unity feedback, ``C = Nc/Dc`` acting on ``e = r − y``:
    ``F1 = Dc``, ``F2 = Nc``.
A low-pass filter ``1/(τ s + 1)`` on the control signal is folded into the
controller: ``C ← Nc / (Dc·(τ s + 1))`` (the filter sits between the outer
controller and the plant input; with a DOB, between the outer controller and
the DOB's summing junction).
Disturbance observer (paper Fig. 2; nominal ``Pn = Nn/Dn``, ``Q = NQ/DQ``):
    ``δ = D·Nn·Dc·(DQ − NQ) + N·(Dn·NQ·Dc + Nc·Nn·DQ)``, i.e.
    ``F1 = Nn·Dc·(DQ − NQ)``, ``F2 = Dn·NQ·Dc + Nc·Nn·DQ``.
    It is the characteristic polynomial when ``Q`` and ``Q/Pn`` are realized as
    stable filters, which needs ``Pn`` minimum phase, ``DQ`` Hurwitz and
    ``relQ >= relPn`` (checked by :class:`verify.robust.observer.DisturbanceObserver`).

The controller is a :class:`verify.robust.linear_controller.LinearController`,
recomputed exactly from the design's controller value
(:func:`verify.robust.linear_controller.linear_controller`).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from design.plant.interval import IntervalPoly
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from .linear_controller import LinearController
from .observer import DisturbanceObserver

__all__ = ["ClosedLoop", "closed_loop", "shift"]


@dataclass(frozen=True, slots=True)
class ClosedLoop:
    """``δ(s) = F1(s)·D(s) + F2(s)·N(s)`` over an interval plant, degree invariant.

    Build with :func:`closed_loop`.

    Attributes
    ----------
    plant : IntervalPlant
    controller : LinearController
    dob : DisturbanceObserver or None
    F1, F2 : Poly
    degree : int
        Degree of every member of the family.
    leading_bounds : (Fraction, Fraction)
        Range of δ's leading coefficient over the box (excludes 0).
    """

    plant: IntervalPlant
    controller: LinearController
    dob: DisturbanceObserver | None
    F1: Poly
    F2: Poly
    degree: int
    leading_bounds: tuple[Fraction, Fraction]

    def delta(self, num: Poly, den: Poly) -> Poly:
        """δ for one member ``num/den`` of the family.

        Parameters
        ----------
        num, den : Poly
            The member's numerator and denominator, descending powers of s.
        """
        return self.F1 * den + self.F2 * num

    def degree_invariance(self) -> str:
        """Why δ has the same degree for every member — the hypothesis of the
        generalized Kharitonov theorem — in one sentence (for certificates).

        Returns
        -------
        str
        """
        N, D = self.plant.num, self.plant.den
        lo, hi = self.leading_bounds
        top = f"its s^{self.degree} coefficient ranges over [{_show(lo)}, {_show(hi)}], which excludes 0"
        num_top = not self.F2.is_zero and self.F2.degree + N.degree == self.degree
        den_top = not self.F1.is_zero and self.F1.degree + D.degree == self.degree
        if num_top and den_top:
            how = (f"{top} (F1's leading coefficient {_show(self.F1.leading)} × D's leading coefficient "
                   f"∈ [{_show(D.lower[0])}, {_show(D.upper[0])}] + F2's leading coefficient "
                   f"{_show(self.F2.leading)} × N's leading coefficient ∈ [{_show(N.lower[0])}, {_show(N.upper[0])}])")
        elif den_top and N.degree_invariant:
            how = top
        elif den_top:
            how = (f"deg F2 + deg N = {self.F2.degree + N.degree if not self.F2.is_zero else '-∞'} < "
                   f"deg F1 + deg D = {self.degree}, so N's leading coefficient does not reach δ's, and {top} "
                   f"(F1's leading coefficient {_show(self.F1.leading)} × D's leading coefficient ∈ "
                   f"[{_show(D.lower[0])}, {_show(D.upper[0])}])")
        else:
            how = top
        text = f"δ = F1·D + F2·N has degree {self.degree} for every member: {how}"
        if not N.degree_invariant:
            rmin, rmax = self.plant.relative_degree_range
            text = (f"the numerator's leading coefficient interval [{_show(N.lower[0])}, {_show(N.upper[0])}] "
                    f"contains 0 (the plant's relative degree ranges over {rmin}…{rmax}; the theorem needs "
                    f"degree invariance of δ, not of N); " + text)
        return text


def closed_loop(plant: IntervalPlant, controller: LinearController, *,
                dob: DisturbanceObserver | None = None) -> ClosedLoop:
    """Recompute the closed-loop family exactly and check degree invariance.

    Parameters
    ----------
    plant : IntervalPlant
    controller : LinearController
    dob : DisturbanceObserver, optional

    Returns
    -------
    ClosedLoop

    Raises
    ------
    VerifyError
        If δ's leading coefficient can vanish on the box (the degree of δ
        would drop; the generalized Kharitonov theorem needs it constant).

    Examples
    --------
    >>> P = IntervalPlant.fixed([1], [1, 1])
    >>> from verify.robust.linear_controller import pid
    >>> L = closed_loop(P, pid(2, 1, n=100))
    >>> L.delta(Poly([1]), Poly([1, 1]))
    Poly([1, 3, 1])
    """
    if not isinstance(plant, IntervalPlant):
        raise VerifyError("plant", f"must be a design.IntervalPlant, got {type(plant).__name__}")
    if not isinstance(controller, LinearController):
        raise VerifyError("controller", f"must be a verify.LinearController (see pid, transfer_function), "
                          f"got {type(controller).__name__}")
    if dob is not None and not isinstance(dob, DisturbanceObserver):
        raise VerifyError("dob", f"must be None or a verify.DisturbanceObserver, got {type(dob).__name__}")
    Nc, Dc = controller.num, controller.den
    if dob is None:
        F1, F2 = Dc, Nc
    else:
        F1 = dob.pn_num * Dc * (dob.q_den - dob.q_num)
        F2 = dob.pn_den * dob.q_num * Dc + Nc * dob.pn_num * dob.q_den
    if F1.is_zero:
        raise VerifyError("dob.q_num", "Q = 1 makes F1 = 0; the DOB loop is not defined")
    degree, lo, hi = _leading_range(F1, plant.den, F2, plant.num)
    if lo <= 0 <= hi and not plant.num.degree_invariant and not F2.is_zero \
            and F2.degree + plant.num.degree == degree:
        N = plant.num
        raise VerifyError(
            "plant.num_bounds[0]",
            f"the numerator's leading coefficient interval [{_show(N.lower[0])}, {_show(N.upper[0])}] contains 0 "
            f"and reaches the closed-loop polynomial's leading coefficient (s^{degree}), which then ranges over "
            f"[{_show(lo)}, {_show(hi)}] and vanishes for some plant of the box: the loop is ill-posed there "
            "(1 + P·C = 0 at s = ∞, the closed-loop degree drops); the degree of δ must be constant over "
            "the family (generalized Kharitonov theorem)",
        )
    if lo <= 0 <= hi:
        raise VerifyError(
            "controller",
            f"the leading coefficient of the closed-loop polynomial (degree {degree}) ranges over "
            f"[{float(lo):g}, {float(hi):g}] on the plant box and can vanish; the degree must be "
            "constant over the family (degree invariance)",
        )
    return ClosedLoop(plant, controller, dob, F1, F2, degree, (lo, hi))


def _leading_range(F1: Poly, D: IntervalPoly, F2: Poly, N: IntervalPoly) -> tuple[int, Fraction, Fraction]:
    parts = []
    if not F1.is_zero:
        parts.append((F1.degree + D.degree, F1.leading, D.lower[0], D.upper[0]))
    if not F2.is_zero:
        parts.append((F2.degree + N.degree, F2.leading, N.lower[0], N.upper[0]))
    degree = max(p[0] for p in parts)
    lo = hi = Fraction(0)
    for deg, f, a, b in parts:
        if deg == degree:
            lo += min(f * a, f * b)
            hi += max(f * a, f * b)
    return degree, lo, hi


def _show(x: Fraction) -> str:
    """Short decimal rendering of an exact number for reasons."""
    return str(x.numerator) if x.denominator == 1 else f"{float(x):g}"


def shift(poly: Poly, margin: object) -> Poly:
    """``p(s − margin)``, exact: its roots are those of ``p`` moved right by ``margin``.

    ``p(s − α)`` Hurwitz ⇔ every root of ``p`` has ``Re < −α``.

    Examples
    --------
    >>> shift(Poly([1, 3]), 1)     # s + 3 → s + 2
    Poly([1, 2])
    """
    alpha = exact(margin, "margin")
    if alpha == 0:
        return poly
    out = Poly([0])
    base = Poly([1, -alpha])
    for c in poly.coeffs:
        out = out * base + Poly([c])
    return out
