"""The verdict on the digital loop at the sample time h: falsified, certified, or not certified because ….

:func:`certify_digital` decides the loop that runs (:mod:`verify.digital.loop`):
first it falsifies it at the vertex plants, the generalized Kharitonov
segments' points and a seeded sample of the box (:mod:`verify.digital.falsify`);
a pole with ``|z| >= 1`` is a counterexample. Otherwise it searches the
sound whole-box certificate (:mod:`verify.digital.clock_dependent`), which is issued
only after its exact re-check. Anything else is ``NOT_CERTIFIED`` with the
reason — a sampled "stable" never certifies.

Every verdict names its scope, :attr:`DigitalCertificate.scope`:
``"digital loop at h = 1 ms"``; the continuous certificate's scope is
:data:`CONTINUOUS_SCOPE`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Mapping

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import exact

from verify.robust.observer import DisturbanceObserver
from verify.verdict import NotApplicable, Verdict
from .clock_dependent import METHOD, SampledDataResult, clock_lyapunov
from .falsify import DigitalCounterexample, DigitalFalsification, falsify_digital, sample_time_text
from .loop import DigitalLaw

__all__ = ["DigitalCertificate", "certify_digital", "CONTINUOUS_SCOPE", "digital_scope", "FALSIFICATION_METHOD"]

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
        The numbers of Lyapunov pieces tried.
    falsification : DigitalFalsification or None
    sampled_data : SampledDataResult or None
        The whole-box certificate search (None when a counterexample was found first).
    name : str
    timings : mapping of str to float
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
        """The plant whose digital loop is unstable, if one was found."""
        return None if self.falsification is None else self.falsification.counterexample


def certify_digital(plant: IntervalPlant, law: DigitalLaw | NotApplicable, sample_time: object, *,
                    dob: DisturbanceObserver | None = None, samples: int, seed: int,
                    pieces: tuple[int, ...] = (1, 2, 4), balancing_sweeps: int, search: bool = True,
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
        Linear pieces of the clock-dependent Lyapunov function tried.
    balancing_sweeps : int
        Passes of the balancing before the search
        (:func:`verify.lyapunov.realization.balancing_scale`'s ``sweeps``).
    search : bool
        Search the whole-box certificate when falsification finds nothing
        (False: falsification only, the verdict is then at best not certified).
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
    fals = falsify_digital(plant, law, h, dob=dob, samples=samples, seed=seed)
    timings["falsification"] = time.perf_counter() - t0
    if fals.counterexample is not None:
        return DigitalCertificate(plant, h, Verdict.COUNTEREXAMPLE, FALSIFICATION_METHOD, fals.counterexample.message,
                                  law, dob, samples, seed, tuple(pieces), fals, None, name, timings)
    tested = (f"every one of the {fals.members} plants tested (vertices, segment points, box samples) has a "
              f"stable digital loop (largest |z| = {fals.max_modulus:.6g}, {fals.worst_source})")
    if not search:
        return DigitalCertificate(plant, h, Verdict.NOT_CERTIFIED, FALSIFICATION_METHOD,
                                  f"{scope} not certified: {tested}; the whole-box certificate was not searched "
                                  "(dobsmc verify --digital-certificate searches it)",
                                  law, dob, samples, seed, tuple(pieces), fals, None, name, timings)
    t0 = time.perf_counter()
    result = clock_lyapunov(law, plant, h, dob=dob, pieces=pieces, balancing_sweeps=balancing_sweeps)
    timings["sampled_data"] = time.perf_counter() - t0
    if result.certified:
        return DigitalCertificate(plant, h, Verdict.CERTIFIED, METHOD, f"{scope} certified: {result.reason}",
                                  law, dob, samples, seed, tuple(pieces), fals, result, name, timings)
    return DigitalCertificate(plant, h, Verdict.NOT_CERTIFIED, METHOD,
                              f"{scope} not certified: {result.reason}; {tested}",
                              law, dob, samples, seed, tuple(pieces), fals, result, name, timings)
