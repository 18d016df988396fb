"""The sample times a controller's digital loop is certified and refuted at (``--max-sample-time``).

:func:`max_sample_time` brackets one controller's digital loop in ``h``:

- the **smallest refuted** ``h`` — falsification (:func:`verify.digital.certify.certify_digital`
  without the search: vertex plants, segment points, seeded box draws; a
  pole ``|z| >= 1`` is a counterexample) on a log scan, then bisection
  between the last stable and the first unstable scan point. A
  counterexample is a fact about one plant, whatever the bisection assumed;
- the **largest certified** ``h`` — the sound whole-box test at the first
  certified of a few sample times, then bisection towards the refuted ``h``.

The bisections assume the answer is monotone in ``h``. For the whole-box
test it is not: its numerics get worse as ``h`` shrinks (the LMIs' margins
scale with ``h``, down to the solver's tolerance), so a loop certified at
``h`` may fail the test at ``h/10``. The search therefore records every
``h`` the sound test ran at (:attr:`SampleTimeLimit.probes`), probes a few
``h`` below the largest certified one, and says which were not certified
(:attr:`SampleTimeLimit.not_certified_below`): the reported ``h_max`` is
"the largest ``h`` the search certified", not "every ``h <= h_max`` is
certified".

:func:`sample_time_limits` runs it for every controller of a study, as
``dobsmc verify --max-sample-time`` and ``dobsmc study --max-sample-time`` do.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import exact
from verify.digital.certify import DigitalCertificate, certify_digital
from verify.digital.falsify import sample_time_text
from verify.digital.loop import digital_law
from verify.verdict import NotApplicable, Verdict

from reports.study.builder import BuiltController, StudyValues, build_dob
from reports.study.schema import BALANCING_SWEEPS
from reports.study.specs import Study
from .verify import ControllerVerification, observer_of

__all__ = ["SampleTimeLimit", "max_sample_time", "sample_time_limits", "BELOW_PROBES"]

#: Fractions of the largest certified ``h`` at which the sound test is run again (certification is not
#: monotone in ``h``): ``h_max/3``, ``h_max/10``, ``h_max/100`` (those inside the scanned range).
BELOW_PROBES = (1 / 3, 1 / 10, 1 / 100)


@dataclass(frozen=True, slots=True)
class SampleTimeLimit:
    """The sample times a controller's digital loop is certified and refuted at.

    Parameters
    ----------
    certified_h_max : float or None
        The largest ``h`` [s] at which the sound whole-box test certified
        the digital loop in this search; None if no ``h`` tried was
        certified. Not a claim about every smaller ``h``: see
        ``not_certified_below``.
    counterexample_h_min : float or None
        The smallest ``h`` [s] at which falsification found a plant of the
        box whose digital loop is unstable; None if none was found up to
        the scan's end.
    reason : str
        How they were found, or why there are none.
    probes : tuple of (float, bool)
        Every ``h`` [s] the sound test ran at and whether it certified, in
        increasing ``h``.
    scan : (float, float) or None
        The range of ``h`` [s] searched; None when nothing was searched.
    """

    certified_h_max: float | None
    counterexample_h_min: float | None
    reason: str
    probes: tuple[tuple[float, bool], ...] = ()
    scan: tuple[float, float] | None = None

    @property
    def not_certified_below(self) -> tuple[float, ...]:
        """The probed ``h`` [s] below :attr:`certified_h_max` that the sound test did not certify."""
        if self.certified_h_max is None:
            return ()
        return tuple(h for h, ok in self.probes if h < self.certified_h_max and not ok)

    def json(self) -> dict:
        """``{"certified_h_max", "counterexample_h_min", "reason", "range", "probes", "not_certified_below"}``.

        Sample times in seconds; ``probes`` as ``[{"sample_time", "certified"}]``.
        """
        out = {"certified_h_max": self.certified_h_max, "counterexample_h_min": self.counterexample_h_min,
               "reason": self.reason}
        if self.scan is not None:
            out["range"] = list(self.scan)
        out["probes"] = [{"sample_time": h, "certified": ok} for h, ok in self.probes]
        out["not_certified_below"] = list(self.not_certified_below)
        return out


def _short(h: float) -> float:
    """``h`` to 3 significant digits (its exact value is then a short decimal)."""
    return float(f"{h:.3g}")


def _ms(hs) -> str:
    """``"0.1, 0.0527 ms"``."""
    return ", ".join(f"{h * 1000:.3g}" for h in hs) + " ms"


def max_sample_time(controller: BuiltController, plant: IntervalPlant, dob, *, seed: int, sample_time: float,
                    decided: DigitalCertificate | None = None, samples: int = 50,
                    scan: tuple[float, float] = (1e-5, 0.1), bisections: int = 5, pieces: tuple[int, ...] = (1,),
                    below: tuple[float, ...] = BELOW_PROBES) -> SampleTimeLimit:
    """The largest certified and the smallest refuted sample time of a controller's digital loop.

    The smallest refuted ``h``: falsification (vertices, segment points,
    ``samples`` box draws) on 25 log-spaced sample times over ``scan``, then
    bisection between the last stable and the first unstable one. The
    largest certified ``h``: the sound test (:func:`verify.digital.certify.certify_digital`)
    at the first certified of ``sample_time`` and 1/2, 1/4, 1/10, 1/100 of the
    refuted ``h`` (or of the scan's end), then bisection towards the refuted
    ``h``; then the sound test again at the fractions ``below`` of the
    result, because certification is not monotone in ``h`` (see the module
    docstring). Every sound-test run is recorded.

    At the study's own ``h`` the search takes the study's verdict
    (``decided``) instead of deciding it again with its own settings, so the
    bracket and the verdict table cannot disagree there: a counterexample
    at ``sample_time`` refutes it (the smallest refuted ``h`` is then at
    most ``sample_time``), and a verdict whose whole-box search ran is the
    sound test's answer at ``sample_time`` (a probe). A falsification-only
    verdict without a counterexample leaves the sound test at
    ``sample_time`` to the search.

    Parameters
    ----------
    controller : reports.study.builder.BuiltController
    plant : IntervalPlant
    dob : verify.robust.observer.DisturbanceObserver or None
    seed : int
    sample_time : float
        The study's ``h`` [s], where the certified search starts.
    decided : verify.digital.certify.DigitalCertificate, optional
        The study's verdict on this digital loop at ``sample_time`` (the
        verification row's ``digital``); None decides ``sample_time`` here too.
    samples : int
        Box draws per falsification.
    scan : (float, float)
        The range of ``h`` [s] searched, ``0 < scan[0] < scan[1]``.
    bisections : int
        Steps of each bisection.
    pieces : tuple of int
        Lyapunov pieces of the sound test.
    below : tuple of float
        Fractions in (0, 1) of the largest certified ``h`` probed again
        (those not below ``scan[0]``).

    Returns
    -------
    SampleTimeLimit
    """
    if decided is not None and decided.sample_time != exact(sample_time, "sample_time"):
        raise ValueError(f"decided: a verdict at h = {decided.sample_time} s, not at the study's "
                         f"sample_time {sample_time!r} s")
    law = digital_law(controller.value, plant, lpf=controller.lpf)
    if isinstance(law, NotApplicable):
        return SampleTimeLimit(None, None, law.reason)
    refuted_here = decided is not None and decided.verdict is Verdict.COUNTEREXAMPLE
    # the sound test's answer at the study's h when the verdict ran it (the study's h keeps its exact value,
    # every other h is shortened); a refuted h is never probed: it is the top of the certified search
    probes: dict[float, bool] = {}
    if not refuted_here and decided is not None and decided.sampled_data is not None:
        probes[sample_time] = decided.certified
    unstable = lambda h: certify_digital(plant, law, _short(h), dob=dob, samples=samples, seed=seed,  # noqa: E731
                                         balancing_sweeps=BALANCING_SWEEPS, search=False).verdict \
        is Verdict.COUNTEREXAMPLE

    def certified(h: float) -> bool:
        h = h if h == sample_time else _short(h)
        if h not in probes:
            probes[h] = certify_digital(plant, law, h, dob=dob, samples=samples, seed=seed, pieces=pieces,
                                        balancing_sweeps=BALANCING_SWEEPS).certified
        return probes[h]

    grid = np.geomspace(scan[0], scan[1], 25)
    h_bad = None
    for i, h in enumerate(grid):
        if unstable(h):
            lo, hi = (grid[i - 1] if i else scan[0] / 10), h
            for _ in range(bisections):
                mid = np.sqrt(lo * hi)
                lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
            h_bad = _short(hi)
            break
    from_verdict = refuted_here and (h_bad is None or h_bad > sample_time)
    if from_verdict:  # the verdict's counterexample at the study's h is a fact the scan missed
        h_bad = sample_time
    top = h_bad if h_bad is not None else scan[1]
    tries = [h for h in (sample_time, top / 2, top / 4, top / 10, top / 100) if h < top]
    h_ok = next((h for h in tries if certified(h)), None)
    if h_ok is not None:
        lo, hi = h_ok, top
        for _ in range(bisections):
            mid = np.sqrt(lo * hi)
            lo, hi = (mid, hi) if certified(mid) else (lo, mid)
        h_ok = _short(lo)
        for f in below:
            if h_ok * f >= scan[0]:
                certified(h_ok * f)
    limit = SampleTimeLimit(h_ok, h_bad, "", tuple(sorted(probes.items())), (float(scan[0]), float(scan[1])))
    if h_ok is None:
        head = f"not certified over the whole box at any h tried ({_ms(sorted(probes))})"
    else:
        head = (f"certified over the whole box (sound test) up to {sample_time_text(h_ok)}, the largest h the "
                f"bisection ({bisections} steps) certified")
        failed, smaller = limit.not_certified_below, [h for h, _ in limit.probes if h < h_ok]
        if failed:
            head += (f"; not certified at {_ms(failed)} below it: the whole-box test is not monotone in h (its "
                     "numerics get worse as h shrinks), so not every h below h_max is certified")
        else:
            head += f"; certified too at every h probed below it ({_ms(smaller)})" if smaller else \
                "; no smaller h probed"
    if from_verdict:
        tail = (f"unstable at a plant of the box at the study's {sample_time_text(h_bad)} (the digital verdict's "
                "counterexample; the log scan and bisection found none below it)")
    elif h_bad is not None:
        tail = (f"unstable at a plant of the box from {sample_time_text(h_bad)} (the smallest h with a "
                "counterexample: log scan, then bisection)")
    else:
        tail = f"no counterexample found for h in [{scan[0] * 1000:.3g}, {scan[1] * 1000:.3g}] ms"
    return SampleTimeLimit(h_ok, h_bad, f"{head}; {tail}", limit.probes, limit.scan)


def sample_time_limits(study: Study, results: tuple[ControllerVerification, ...], *,
                       values: StudyValues | None = None, observer=None) -> dict[str, SampleTimeLimit]:
    """:func:`max_sample_time` of every verified controller of a study, by name.

    Parameters
    ----------
    study : Study
    results : tuple of reports.run.verify.ControllerVerification
        From :func:`reports.run.verify.verify_study` (their design values are
        searched; each one's ``digital`` verdict at the study's ``h`` is taken
        as the search's answer there, see :func:`max_sample_time`).
    values : reports.study.builder.StudyValues, optional
        The study's design values (its DOB is built here otherwise).
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of the study's DOB (:func:`reports.run.verify.observer_of`),
        when the caller has built it; built here otherwise.

    Returns
    -------
    dict of str to SampleTimeLimit
        Controllers whose digital loop was not decided (``digital`` None)
        are left out.
    """
    if observer is None:
        observer = observer_of(build_dob(study) if values is None else values.dob)
    return {r.spec.name: max_sample_time(r.controller, study.plant.family, observer if r.spec.dob else None,
                                         seed=study.verification.seed, sample_time=study.simulation.sample_time,
                                         decided=r.digital)
            for r in results if r.digital is not None}
