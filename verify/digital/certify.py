"""The verdict on the digital loop at the sample time h: falsified, certified, or not certified because ….

:func:`certify_digital` decides the loop that runs (:mod:`verify.digital.loop`):
first it falsifies it at the vertex plants, the generalized Kharitonov
segments' points and a seeded sample of the box (:mod:`verify.digital.falsify`);
a pole with ``|z| >= 1`` is a counterexample. Otherwise it proves it over the
whole box by subdivision (:mod:`verify.digital.subdivision`: one quadratic
form per sub-box, each proven in ball arithmetic on an enclosure of the
monodromy), which may also end in a counterexample at an exact member of the
family. Anything else is ``NOT_CERTIFIED`` with the reason — a sampled
"stable" never certifies. (The clock-dependent certificate of
:mod:`verify.digital.clock_dependent` is kept for the files that carry one.)

Every verdict names its scope, :attr:`DigitalCertificate.scope`:
``"digital loop at h = 1 ms"``; the continuous certificate's scope is
:data:`CONTINUOUS_SCOPE`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Mapping, Sequence

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.robust.observer import DisturbanceObserver
from verify.verdict import NotApplicable, Verdict
from .clock_dependent import SampledDataResult
from .enclosure import affine_flow, instability_proven
from .falsify import DigitalCounterexample, DigitalFalsification, falsify_digital, sample_time_text
from .loop import DigitalLaw, hybrid_loop
from .subdivision import METHOD as SUBDIVISION_METHOD, Subdivision, prove_subdivision

__all__ = ["DigitalCertificate", "certify_digital", "CONTINUOUS_SCOPE", "digital_scope", "FALSIFICATION_METHOD",
           "SUBDIVISION_METHOD", "MAX_BOXES", "TIME_LIMIT"]

#: Sub-boxes the proof may examine per controller (its budget, with :data:`TIME_LIMIT`).
MAX_BOXES = 400

#: Seconds the proof may take per controller.
TIME_LIMIT = 120.0

#: The scope of every continuous-time certificate.
CONTINUOUS_SCOPE = "continuous-time loop"

#: The method of a digital verdict decided by falsification alone.
FALSIFICATION_METHOD = "digital loop falsification (vertices, segment points, box samples: |z| of J·e^{Fh})"


def digital_scope(h: Fraction | float) -> str:
    """``"digital loop at h = 1 ms"``.

    Examples
    --------
    >>> digital_scope(Fraction(1, 1000))
    'digital loop at h = 1 ms'
    """
    return f"digital loop at {sample_time_text(h)}"


@dataclass(frozen=True, slots=True)
class DigitalCertificate:
    """The verdict on the digital loop of one controller at sample time ``h``.

    Attributes
    ----------
    plant : IntervalPlant
    sample_time : Fraction
        ``h`` [s].
    verdict : Verdict
    method : str or None
        None when the digital loop is not linear or not run (``law`` is None).
    reason : str
    law : DigitalLaw or None
    dob : DisturbanceObserver or None
    samples, seed : int
        Falsification draws.
    pieces : tuple of int
        The numbers of pieces of a clock-dependent Lyapunov function (files that carry one).
    falsification : DigitalFalsification or None
    sampled_data : SampledDataResult or None
        A clock-dependent certificate search (None for the subdivision proof).
    name : str
    timings : mapping of str to float
    subdivision : Subdivision or None
        The whole-box proof by subdivision (None when falsification found a counterexample first, or was all
        that ran).
    """

    plant: IntervalPlant
    sample_time: Fraction
    verdict: Verdict
    method: str | None
    reason: str
    law: DigitalLaw | None
    dob: DisturbanceObserver | None
    samples: int
    seed: int
    pieces: tuple[int, ...]
    falsification: DigitalFalsification | None
    sampled_data: SampledDataResult | None
    name: str = ""
    timings: Mapping[str, float] = field(default_factory=dict)
    subdivision: Subdivision | None = None

    @property
    def certified(self) -> bool:
        """True only for :attr:`Verdict.CERTIFIED`."""
        return self.verdict.is_certified

    @property
    def scope(self) -> str:
        """``"digital loop at h = …"``."""
        return digital_scope(self.sample_time)

    @property
    def counterexample(self) -> DigitalCounterexample | None:
        """The plant whose digital loop is unstable, if one was found (by falsification or by the proof's search)."""
        if self.subdivision is not None and self.subdivision.counterexample is not None:
            return self.subdivision.counterexample
        return None if self.falsification is None else self.falsification.counterexample


def certify_digital(plant: IntervalPlant, law: DigitalLaw | NotApplicable, sample_time: object, *,
                    dob: DisturbanceObserver | None = None, samples: int, seed: int,
                    pieces: tuple[int, ...] = (1, 2), balancing_sweeps: int, search: bool = True,
                    max_boxes: int = MAX_BOXES, time_limit: float = TIME_LIMIT, hints: Sequence = (),
                    name: str = "") -> DigitalCertificate:
    """Decide the digital loop of ``law`` at ``h`` over the box.

    Parameters
    ----------
    plant : IntervalPlant
    law : DigitalLaw or NotApplicable
        From :func:`verify.digital.loop.digital_law`; a NotApplicable gives
        ``NOT_CERTIFIED`` with its reason.
    sample_time : number
        ``h`` [s], > 0.
    dob : DisturbanceObserver, optional
    samples, seed : int
        Random draws of the falsification and their seed.
    pieces : tuple of int
        Recorded in the inputs (the clock-dependent certificate's pieces; unused by the subdivision proof).
    balancing_sweeps : int
        Passes of the balancing of the coordinates the proof's forms are searched in
        (:func:`verify.lyapunov.realization.balancing_scale`'s ``sweeps``).
    search : bool
        Prove the loop over the whole box when falsification finds nothing
        (False: falsification only, the verdict is then at best not certified).
    max_boxes, time_limit : int, float
        The proof's budget: sub-boxes examined and seconds.
    hints : sequence of verify.digital.subdivision.SubBox
        Leaves of an earlier proof of the same family, tried first
        (:func:`verify.digital.subdivision.prove_subdivision`); they only
        propose, every sub-box is proven again.
    name : str

    Returns
    -------
    DigitalCertificate
    """
    h = exact(sample_time, "sample_time")
    scope = digital_scope(h)
    if isinstance(law, NotApplicable):
        return DigitalCertificate(plant, h, Verdict.NOT_CERTIFIED, None, f"{scope} not certified: {law.reason}",
                                  None, dob, samples, seed, tuple(pieces), None, None, name)
    timings = {}
    t0 = time.perf_counter()
    try:  # built once: the falsification evaluates it at every member, the proof encloses it over sub-boxes
        flow, not_affine = affine_flow(law, plant, h, dob=dob), None
    except VerifyError as e:
        flow, not_affine = None, e
    fals = falsify_digital(plant, law, h, dob=dob, samples=samples, seed=seed, flow=flow)
    timings["falsification"] = time.perf_counter() - t0
    cx = fals.counterexample
    if cx is not None and instability_proven(hybrid_loop(law, Poly(list(cx.num)), Poly(list(cx.den)), h, dob=dob)):
        return DigitalCertificate(plant, h, Verdict.COUNTEREXAMPLE, FALSIFICATION_METHOD, cx.message,
                                  law, dob, samples, seed, tuple(pieces), fals, None, name, timings)
    if cx is not None:  # |z| >= 1 in floating point but not proven: no counterexample is claimed
        fals = replace(fals, counterexample=None)
    tested = (f"every one of the {fals.members} plants tested (vertices, segment points, box samples) has a "
              f"stable digital loop (largest |z| = {fals.max_modulus:.6g}, {fals.worst_source})")
    if not search:
        return DigitalCertificate(plant, h, Verdict.NOT_CERTIFIED, FALSIFICATION_METHOD,
                                  f"{scope} not certified: {tested}; the whole-box proof was skipped "
                                  "(--no-digital-proof)",
                                  law, dob, samples, seed, tuple(pieces), fals, None, name, timings)
    t0 = time.perf_counter()
    if flow is None:
        raise not_affine
    sub = prove_subdivision(flow, plant, max_boxes=max_boxes, time_limit=time_limit,
                            balancing_sweeps=balancing_sweeps, hints=hints)
    timings["proof"] = time.perf_counter() - t0
    timings["proof_sdp"] = sub.sdp_seconds
    if sub.certified:
        verdict, reason = Verdict.CERTIFIED, f"{scope} certified: {sub.reason}"
    elif sub.counterexample is not None:
        verdict, reason = Verdict.COUNTEREXAMPLE, sub.counterexample.message
    else:
        verdict, reason = Verdict.NOT_CERTIFIED, f"{scope} not certified: {sub.reason}; {tested}"
    return DigitalCertificate(plant, h, verdict, SUBDIVISION_METHOD, reason, law, dob, samples, seed, tuple(pieces),
                              fals, None, name, timings, sub)
