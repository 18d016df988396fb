"""The sample times a controller's digital loop is proven and refuted at (``--max-sample-time``).

:func:`max_sample_time` brackets one controller's digital loop in ``h``
with whole-box probes (:func:`verify.digital.certify.certify_digital`:
falsification, then the proof by subdivision); each probe ends certified,
with a counterexample (a plant of the box whose loop has a pole
``|z| >= 1``), or not certified (the proof's budget ran out):

1. **the study's h** is not probed again: the verdict table's digital
   verdict there (``decided``, from :func:`reports.run.verify.verify_study`
   with ``digital="certify"``) is the search's first probe, so the two
   tables cannot disagree;
2. **climb** — from a certified ``h``, probe ``2h, 4h, …`` up to the first
   probe that is not certified (or :data:`SCAN_END`); from an ``h`` that
   is not certified, probe ``h/2, h/4, …`` down to the first certified one
   (at most :data:`DESCENTS` halvings);
3. **bisect** — :data:`BISECTIONS` geometric bisections between the largest
   certified ``h`` and the smallest probed ``h`` above it, none lower than
   :data:`TARGET` of the smallest counterexample ``h`` while that lies in
   the bracket (a probe that ends in a counterexample is cheap and not
   counted);
4. **counterexample** — before the bisection of step 3: when no probe found
   one, falsification alone (cheap) climbs on by doubling; then a few
   falsification bisections below the smallest ``h`` with a counterexample
   (a bracket's top is only a probe whose proof ran or that found a
   counterexample).

Each proof starts from the sub-boxes of the last certified probe (the
previous one while the search climbs; ``hints`` of
:func:`verify.digital.certify.certify_digital`): their forms are tried
first, every sub-box is proven again. Each probe has its own budget
(:data:`PROBE_BOXES`, :data:`PROBE_SECONDS`), and the proofs of a study's
whole search share :data:`STUDY_SECONDS`, each controller in proportion to
its proof's time at the study's ``h`` (what one leaves goes to the next);
falsification is cheap and runs regardless.

What is said is what was shown: the largest certified ``h`` is the largest
``h`` a probe certified (the proof is not monotone in ``h``: a budget can
run out at a smaller ``h``, and those are named); the smallest
counterexample ``h`` is "a counterexample at h = …", a fact about one plant
at one ``h`` — never "unstable from h = …", which no finite set of probes
shows.

:func:`sample_time_limits` runs it for every controller of a study, as
``dobsmc verify --max-sample-time`` and ``dobsmc study --max-sample-time`` do.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from fractions import Fraction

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

__all__ = ["Probe", "SampleTimeLimit", "max_sample_time", "sample_time_limits", "limit_reason", "search_seconds",
           "PROBE_BOXES", "PROBE_SECONDS", "STUDY_SECONDS", "COMMAND_SECONDS", "MIN_STUDY_SECONDS",
           "MIN_SHARE_WEIGHT", "MIN_PROOF_SECONDS", "PROBE_SAMPLES", "BISECTIONS", "DESCENTS", "SCAN_END", "TARGET"]

#: Sub-boxes each probe's proof may examine.
PROBE_BOXES = 150

#: Seconds each probe's proof may take (at most; less when the search's own budget is nearly spent).
PROBE_SECONDS = 12.0

#: Seconds the proofs of a whole study's search may take by default (:func:`sample_time_limits` shares them
#: among the controllers, what one leaves goes to the next); the verdicts at the study's ``h`` come on top.
#: ``dobsmc verify`` passes :func:`search_seconds` instead.
STUDY_SECONDS = 24.0

#: Seconds from the start of ``dobsmc verify --max-sample-time``'s runner by which the search's proofs are to
#: be done (:func:`search_seconds`): the verdicts at the study's ``h`` take their time first.
COMMAND_SECONDS = 50.0

#: The least proof budget of a study's search, however long the verdicts took.
MIN_STUDY_SECONDS = 10.0

#: The least weight of a loop's share of :data:`STUDY_SECONDS` (its proof's seconds at the study's ``h``
#: otherwise): a cheap proof at the study's ``h`` still costs a few times more near the limit.
MIN_SHARE_WEIGHT = 2.0

#: A proof is not started with fewer seconds left than this.
MIN_PROOF_SECONDS = 0.5

#: Random plants of each probe's falsification (besides the vertices and segment points).
PROBE_SAMPLES = 20

#: Geometric bisections between the largest certified and the smallest failed ``h``.
BISECTIONS = 3

#: Halvings below the study's ``h`` when it is not certified there.
DESCENTS = 6

#: A bisection probes no lower than this fraction of the smallest counterexample ``h`` while that lies in its
#: bracket (a certificate there is within this fraction of the stability limit, which is at most that ``h``).
TARGET = 0.81

#: The largest ``h`` [s] probed.
SCAN_END = Fraction(1, 10)


@dataclass(frozen=True, slots=True)
class Probe:
    """One ``h`` the search decided.

    Attributes
    ----------
    sample_time : Fraction
        ``h`` [s].
    verdict : Verdict
        ``CERTIFIED`` (proven over the whole box), ``COUNTEREXAMPLE`` or ``NOT_CERTIFIED``.
    proof : bool
        Whether the whole-box proof ran (False: falsification alone, or a counterexample before the proof).
    hinted : int
        Sub-boxes of an earlier probe the proof started from (0: none).
    seconds : float
        Wall time of the probe (0 for the study's ``h``, decided by the verdict table).
    from_verdict : bool
        True for the study's ``h``: the verdict table's digital verdict.
    """

    sample_time: Fraction
    verdict: Verdict
    proof: bool = True
    hinted: int = 0
    seconds: float = 0.0
    from_verdict: bool = False

    @property
    def certified(self) -> bool:
        """True only for :attr:`Verdict.CERTIFIED`."""
        return self.verdict is Verdict.CERTIFIED

    def json(self) -> dict:
        """``{"sample_time", "certified", "verdict", "proof"}`` (seconds; the verdict's value; the proof ran)."""
        return {"sample_time": float(self.sample_time), "certified": self.certified, "verdict": self.verdict.value,
                "proof": self.proof}


@dataclass(frozen=True, slots=True)
class SampleTimeLimit:
    """The sample times a controller's digital loop is certified and refuted at.

    Parameters
    ----------
    certified_h_max : float or None
        The largest ``h`` [s] a probe certified over the whole box; None if
        none did. Not a claim about every smaller ``h``: see ``not_certified_below``.
    counterexample_h_min : float or None
        The smallest ``h`` [s] at which a probe found a plant of the box
        whose digital loop is unstable; None if none was found up to the scan's end.
    reason : str
        What was shown, in words (:func:`limit_reason`).
    probes : tuple of Probe
        Every ``h`` decided, increasing.
    scan : (float, float) or None
        The range of ``h`` [s] the search could probe; None when nothing was searched.
    seconds : float
        Wall time of the search.
    """

    certified_h_max: float | None
    counterexample_h_min: float | None
    reason: str
    probes: tuple[Probe, ...] = ()
    scan: tuple[float, float] | None = None
    seconds: float = 0.0

    @property
    def not_certified_below(self) -> tuple[float, ...]:
        """The ``h`` [s] below :attr:`certified_h_max` where the proof ran and did not certify."""
        if self.certified_h_max is None:
            return ()
        return tuple(float(p.sample_time) for p in self.probes
                     if p.sample_time < self.certified_h_max and p.proof and not p.certified)

    def json(self) -> dict:
        """``{"certified_h_max", "counterexample_h_min", "reason", "range", "probes", "not_certified_below"}``.

        Sample times in seconds; ``probes`` as ``[{"sample_time", "certified", "verdict", "proof"}]``.
        """
        out = {"certified_h_max": self.certified_h_max, "counterexample_h_min": self.counterexample_h_min,
               "reason": self.reason}
        if self.scan is not None:
            out["range"] = list(self.scan)
        out["probes"] = [p.json() for p in self.probes]
        out["not_certified_below"] = list(self.not_certified_below)
        return out


def _short(h: float) -> Fraction:
    """``h`` to 3 significant digits, exactly (a short decimal)."""
    return Fraction(f"{h:.3g}")


def _ms(hs) -> str:
    """``"0.1, 0.0527 ms"``."""
    return ", ".join(f"{float(h) * 1000:.3g}" for h in hs) + " ms"


def limit_reason(probes: tuple[Probe, ...], sample_time: Fraction) -> str:
    """What the probes showed, in words: the largest certified ``h`` and the smallest with a counterexample.

    The counterexample is "a counterexample at h = …" (a plant at one
    ``h``); the text adds "every h probed below it is certified" only when
    that is so, and never says "unstable from h = …".

    Parameters
    ----------
    probes : tuple of Probe
        Increasing ``h``.
    sample_time : Fraction
        The study's ``h`` [s].

    Returns
    -------
    str

    Examples
    --------
    >>> import textwrap
    >>> ps = (Probe(Fraction(1, 1000), Verdict.CERTIFIED, from_verdict=True), Probe(Fraction(2, 1000),
    ...       Verdict.COUNTEREXAMPLE, proof=False))
    >>> print(textwrap.fill(limit_reason(ps, Fraction(1, 1000)), 100))
    certified over the whole box up to h = 1 ms (the study's h, the verdict table's proof); a
    counterexample at h = 2 ms (the smallest h probed with one; every h probed below it is certified)
    """
    certified = [p.sample_time for p in probes if p.certified]
    cx = [p.sample_time for p in probes if p.verdict is Verdict.COUNTEREXAMPLE]
    if certified:
        top = max(certified)
        head = f"certified over the whole box up to {sample_time_text(top)}"
        others = [h for h in certified if h != top]
        if top == sample_time:
            head += " (the study's h, the verdict table's proof"
            head += f"; also certified at {_ms(others)})" if others else ")"
        else:
            head += f" (also certified at {_ms(others)})" if others else ""
        failed = [p.sample_time for p in probes if p.sample_time < top and p.proof and not p.certified]
        if failed:
            head += (f"; not certified at {_ms(failed)} below it (the proof's budget ran out there: not every h "
                     "below the largest certified one is certified)")
    else:
        head = (f"not certified over the whole box at any h probed ({_ms(p.sample_time for p in probes)})"
                if probes else "nothing probed")
    if cx:
        low = min(cx)
        tail = f"a counterexample at {sample_time_text(low)} (the smallest h probed with one"
        below = [p for p in probes if p.sample_time < low]
        tail += "; every h probed below it is certified)" if below and all(p.certified for p in below) else ")"
        if low == sample_time:
            tail += ", the verdict table's counterexample at the study's h"
    else:
        top = max((p.sample_time for p in probes), default=None)
        tail = ("no counterexample found" if top is None
                else f"no counterexample found at any h probed (up to {sample_time_text(top)})")
    return f"{head}; {tail}"


def max_sample_time(controller: BuiltController, plant: IntervalPlant, dob, *, seed: int, sample_time: float,
                    decided: DigitalCertificate, samples: int = PROBE_SAMPLES, max_boxes: int = PROBE_BOXES,
                    time_limit: float = PROBE_SECONDS, seconds: float,
                    bisections: int = BISECTIONS, descents: int = DESCENTS,
                    scan_end: object = SCAN_END) -> SampleTimeLimit:
    """The largest certified and the smallest refuted sample time of a controller's digital loop.

    See the module docstring for the search. At the study's own ``h`` the
    verdict table's digital verdict (``decided``) is the answer; the search
    never decides that ``h`` again.

    Parameters
    ----------
    controller : reports.study.builder.BuiltController
    plant : IntervalPlant
    dob : verify.robust.observer.DisturbanceObserver or None
    seed : int
        Seed of each probe's falsification draws.
    sample_time : float
        The study's ``h`` [s].
    decided : verify.digital.certify.DigitalCertificate
        The verdict table's digital verdict at ``sample_time`` (the
        verification row's ``digital``), decided by the whole-box proof
        (``verify_study(..., digital="certify")``) or by a counterexample.
    samples : int
        Random plants of each probe's falsification.
    max_boxes, time_limit : int, float
        Each probe's proof budget: sub-boxes examined, seconds.
    seconds : float
        The proofs of this search may take this many seconds in all (each
        probe's ``time_limit`` is cut to what is left; no proof starts with
        less than :data:`MIN_PROOF_SECONDS` left); falsification runs regardless.
    bisections : int
        Geometric bisections of the certified bracket, and of the counterexample's.
    descents : int
        Halvings below the study's ``h`` when it is not certified there.
    scan_end : number
        The largest ``h`` [s] probed, > ``sample_time``.

    Returns
    -------
    SampleTimeLimit

    Raises
    ------
    ValueError
        If ``decided`` is at another ``h``, or was decided by falsification alone.
    """
    h0 = exact(sample_time, "sample_time")
    end = exact(scan_end, "scan_end")
    if decided.sample_time != h0:
        raise ValueError(f"decided: a verdict at h = {decided.sample_time} s, not at the study's "
                         f"sample_time {sample_time!r} s")
    law = digital_law(controller.value, plant, lpf=controller.lpf)
    if isinstance(law, NotApplicable):
        return SampleTimeLimit(None, None, law.reason)
    if decided.verdict is not Verdict.COUNTEREXAMPLE and decided.subdivision is None:
        raise ValueError("decided: a verdict without the whole-box proof (falsification alone); the search "
                         "needs the proof at the study's h: verify_study(..., digital='certify')")
    start = time.perf_counter()
    probes: dict[Fraction, Probe] = {h0: Probe(h0, decided.verdict, decided.subdivision is not None,
                                               from_verdict=True)}
    hints = decided.subdivision.leaves if decided.certified else ()

    def left() -> float:
        return seconds - (time.perf_counter() - start)

    def can_prove() -> bool:
        return left() >= MIN_PROOF_SECONDS

    def probe(h: Fraction, proof: bool = True) -> Probe:
        nonlocal hints
        proof = proof and can_prove()
        t0 = time.perf_counter()
        cert = certify_digital(plant, law, h, dob=dob, samples=samples, seed=seed,
                               balancing_sweeps=BALANCING_SWEEPS, search=proof, max_boxes=max_boxes,
                               time_limit=min(time_limit, max(left(), 0.0)), hints=hints if proof else ())
        ran = proof and cert.subdivision is not None
        p = Probe(h, cert.verdict, ran, len(hints) if ran else 0, time.perf_counter() - t0)
        probes[h] = p
        if cert.certified:
            hints = cert.subdivision.leaves
        return p

    def settled(p: Probe) -> bool:
        """Decided for the bracket: the proof ran, or a counterexample was found (falsification alone is not)."""
        return p.proof or p.verdict is Verdict.COUNTEREXAMPLE

    def bracket() -> tuple[Fraction | None, Fraction | None]:
        """The largest certified ``h`` and the smallest settled ``h`` above it (None: none)."""
        lo = max((h for h, p in probes.items() if p.certified), default=None)
        hi = min((h for h, p in probes.items() if settled(p) and (lo is None or h > lo)), default=None)
        return lo, hi

    def counterexamples() -> list[Fraction]:
        return [h for h, p in probes.items() if p.verdict is Verdict.COUNTEREXAMPLE]

    if probes[h0].certified:
        h = 2 * h0
        while h <= end and can_prove() and probe(h).certified:
            h *= 2
    else:
        h = h0
        for _ in range(descents):
            h /= 2
            if not can_prove() or probe(h).certified:
                break
    if not counterexamples():  # falsification alone (cheap) climbs on to a counterexample
        h = 2 * max(probes)
        while h <= end and probe(h, proof=False).verdict is not Verdict.COUNTEREXAMPLE:
            h *= 2
    for _ in range(bisections):  # and refines the smallest one, before the proofs aim below it
        cx = counterexamples()
        if not cx:
            break
        low = min(cx)
        below = max((h for h, p in probes.items() if h < low), default=None)
        if below is None or low / below < Fraction(11, 10):
            break
        mid = _short(math.sqrt(below * low))
        if not below < mid < low or mid in probes:
            break
        probe(mid, proof=False)
    steps = 0
    for _ in range(3 * bisections):  # a counterexample probe (cheap: falsification finds it) is not a step
        lo, hi = bracket()
        if steps >= bisections or lo is None or hi is None or not can_prove():
            break
        mid = _short(math.sqrt(lo * hi))
        cx = counterexamples()
        if cx:  # never below the h that would be within TARGET of the smallest counterexample h
            target = _short(float(min(cx)) * TARGET)
            if lo < target < hi and mid < target:
                mid = target
        if not lo < mid < hi or (mid in probes and settled(probes[mid])):
            break
        steps += probe(mid).verdict is not Verdict.COUNTEREXAMPLE
    cx = counterexamples()
    ordered = tuple(probes[h] for h in sorted(probes))
    lo = max((p.sample_time for p in ordered if p.certified), default=None)
    low = min(cx, default=None)
    return SampleTimeLimit(None if lo is None else float(lo), None if low is None else float(low),
                           limit_reason(ordered, h0), ordered, (float(min(probes)), float(end)),
                           time.perf_counter() - start)


def search_seconds(spent: float) -> float:
    """The proof budget of a study's search when the verdicts took ``spent`` seconds.

    What is left of :data:`COMMAND_SECONDS`, at least :data:`MIN_STUDY_SECONDS`.

    Parameters
    ----------
    spent : float
        Seconds the command has run so far.

    Returns
    -------
    float

    Examples
    --------
    >>> search_seconds(20.0), search_seconds(45.0)
    (30.0, 10.0)
    """
    return max(COMMAND_SECONDS - spent, MIN_STUDY_SECONDS)


def sample_time_limits(study: Study, results: tuple[ControllerVerification, ...], *,
                       values: StudyValues | None = None, observer=None,
                       seconds: float = STUDY_SECONDS) -> dict[str, SampleTimeLimit]:
    """:func:`max_sample_time` of every verified controller of a study, by name.

    Parameters
    ----------
    study : Study
    results : tuple of reports.run.verify.ControllerVerification
        From :func:`reports.run.verify.verify_study` with ``digital="certify"``
        (their design values are searched; each one's ``digital`` verdict is
        the search's answer at the study's ``h``).
    values : reports.study.builder.StudyValues, optional
        The study's design values (its DOB is built here otherwise).
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of the study's DOB (:func:`reports.run.verify.observer_of`),
        when the caller has built it; built here otherwise.
    seconds : float
        The proofs of the whole search may take this many seconds: each
        controller in turn, cheapest proof at the study's ``h`` first, gets
        a share of what is left in proportion to the time of that proof (at
        least :data:`MIN_SHARE_WEIGHT`).

    Returns
    -------
    dict of str to SampleTimeLimit
        Controllers whose digital loop was not decided (``digital`` None)
        are left out.
    """
    if observer is None:
        observer = observer_of(build_dob(study) if values is None else values.dob)
    plant = study.plant.family
    todo = [r for r in results if r.digital is not None]
    # a loop's share is in proportion to its proof's time at the study's h (its probes cost about as much), the
    # cheapest first: what their share leaves goes to the costlier ones; the loops not searched get none
    weight = [0.0 if r.digital.law is None else max(r.digital.timings.get("proof", 0.0), MIN_SHARE_WEIGHT)
              for r in todo]
    order = sorted(range(len(todo)), key=lambda i: weight[i])
    remaining = sum(weight)
    start, out = time.perf_counter(), {}
    for i in order:
        r = todo[i]
        share = 0.0
        if weight[i] > 0:
            share = max(seconds - (time.perf_counter() - start), 0.0) * weight[i] / remaining
            remaining -= weight[i]
        out[r.spec.name] = max_sample_time(r.controller, plant, observer if r.spec.dob else None,
                                           seed=study.verification.seed, sample_time=study.simulation.sample_time,
                                           decided=r.digital, seconds=share)
    return {r.spec.name: out[r.spec.name] for r in todo}
