"""The synthesis runner: every free gain of a study, synthesized, certified and re-simulated.

:func:`synthesize_study` is the runner (a study in, a frozen
:class:`StudySynthesis` out, nothing printed or written). For each
controller with gains left out it builds a
:class:`design.synthesis.SynthesisProblem` from the study — the plant family,
the controller value (its free gains within their ``bounds``, from their
``start``), its low-pass filter, the study's DOB when the controller runs
with it, the study's disturbances, reference, horizon and sample time, and
the ``[synthesis]`` options, and for a plain SMC that declares its operating
region the reaching condition as a constraint — and calls :func:`design.synthesis.synthesize`
with a certifier that is verify's certification of that controller
(:func:`reports.run.verify.verify_controller`: exact segments over the whole
box, with the reaching condition when the controller declares its region;
then the digital loop at the study's sample time, falsified and proven over
the whole box by default, :func:`reports.run.verify.verify_digital`), with
verify's observer of the study's DOB built once for the whole study
(:func:`reports.run.verify.observer_of`; the study runner passes its own). A
counterexample plant of either loop — the continuous-time loop's or the
digital loop's (:attr:`verify.digital.certify.DigitalCertificate.counterexample`)
— joins the scenarios of the next round. A candidate, and the synthesized
controller, is certified only when both loops are proven
(:attr:`reports.run.verify.Status.CERTIFIED`); ``digital_proof=False``
(``dobsmc synth --no-digital-proof``) skips the digital loop's proof, so the
result is at best "continuous-time loop certified; digital loop tested, not
proven". The final verdict of each synthesized controller is ``dobsmc
verify``'s. ``design`` never imports ``verify``: the certifier is passed in.

A PID is held to ``[synthesis.limits] ms_max`` (default
:data:`reports.study.schema.DEFAULT_MS_MAX`) and ``mt_max`` when given:
the optimizer constrains the peaks on a frequency grid
(:mod:`design.synthesis.sensitivity`), and every candidate whose
continuous-time loop is certified has its worst-case peaks over the whole
box bounded rigorously (:func:`reports.run.peaks.check_peaks`); a bound
above its limit is a counterexample whose plant and frequency join the peak
constraints of the next round. :attr:`ControllerSynthesis.peaks` is the
final controller's re-check, and :attr:`StudySynthesis.certified` needs it
met (``dobsmc synth`` exits 1 otherwise); ``dobsmc verify``'s verdict is
the loops' stability alone.

Every figure reported comes from the real batch simulator at the study's
sample time (:func:`reports.run.simulate.simulate_study`), not from the
optimization's objective: each synthesized controller is re-simulated on
every vertex plant under every disturbance, and its per-scenario ITAE and
worst case are what ``dobsmc simulate`` reports for the synthesized study.

:attr:`StudySynthesis.filled` is the study with every synthesized gain filled
in (what ``DIR/synthesized.toml`` loads as, :mod:`reports.output.synthesized_toml`);
:attr:`StudySynthesis.values` are the design values the runner was given with
those gains filled in (:meth:`design.control.gains.Gains.with_gains`: equal to
a build of the filled tables, without building the study again).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Iterator, Mapping

from design.control.linear import PID
from design.control.values import SMC
from design.errors import DesignError, DobsmcError
from design.control.gains import FreeGain
from design.plant.transfer import TransferFunction
from verify.certify import ReachingSpec
from verify.verdict import Verdict

from reports.study.builder import BuiltController, StudyValues, build_study
from reports.study.errors import StudyError
from reports.study.specs import ControllerSpec, Study
from . import verify as verify_runner
from .peaks import PeakCheck, check_peaks
from .simulate import NOMINAL, StudySimulation, simulate_study
from .verify import ControllerVerification

__all__ = ["ScenarioITAE", "ControllerSynthesis", "StudySynthesis", "synthesis_problem", "study_certifier",
           "synthesize_study", "with_simulation", "free_controllers", "progress_display"]

Progress = Callable[[str], None]
#: The relative margin of the synthesis's reaching constraint ``K >= (1 + margin)·K_needed``
#: (covers the 6-digit rounding of the synthesized gains and IPOPT's constraint tolerance).
REACHING_MARGIN = 1e-5


@dataclass(frozen=True, slots=True)
class ScenarioITAE:
    """The ITAE of one re-simulated run of a synthesized controller (the study's sample time).

    Attributes
    ----------
    plant : str
        The vertex plant's label (``N:K1/D:K2``).
    disturbance : str
        The disturbance's name (``"none"`` without one).
    itae : float
        ``∫ t·|r − y| dt`` over the horizon, as ``dobsmc simulate`` reports it (NaN if the run diverged).
    overshoot : float
        [% of |r|] over the set-point window, as ``dobsmc simulate`` reports it.
    peak_u : float
        ``max |u|`` of the plant input.
    """

    plant: str
    disturbance: str
    itae: float
    overshoot: float = math.nan
    peak_u: float = math.nan


@dataclass(frozen=True, slots=True)
class ControllerSynthesis:
    """The synthesis of one controller of a study.

    Attributes
    ----------
    index : int
        Its position in the study (``controller[index]``).
    spec : ControllerSpec
        Its table as written (gains left out).
    filled : ControllerSpec
        The same table with every synthesized gain given, ``bounds`` and ``start`` removed.
    controller : reports.study.builder.BuiltController
        The synthesized design value (what was certified and simulated).
    synthesis : design.synthesis.Synthesis
        The optimizer's result: gains, objective, rounds, solver statistics.
    verification : ControllerVerification
        verify's certification of :attr:`controller` (exactly as ``dobsmc verify``).
    scenarios : tuple of ScenarioITAE
        The re-simulation on every vertex plant under every disturbance.
    peaks : reports.run.peaks.PeakCheck or None
        The rigorous re-check of :attr:`controller`'s ``ms_max`` / ``mt_max``
        over the whole box (None without those limits).
    """

    index: int
    spec: ControllerSpec
    filled: ControllerSpec
    controller: BuiltController
    synthesis: Any
    verification: ControllerVerification
    scenarios: tuple[ScenarioITAE, ...]
    peaks: PeakCheck | None = None

    @property
    def name(self) -> str:
        """The controller's name."""
        return self.spec.name

    @property
    def path(self) -> str:
        """Its key path, ``controller[index]``."""
        return f"controller[{self.index}]"

    @property
    def success(self) -> bool:
        """True iff the optimizer reported success."""
        return bool(self.synthesis.success)

    @property
    def certified(self) -> bool:
        """True iff the synthesized controller is certified over the whole family: both loops proven."""
        return self.verification.certified

    @property
    def peaks_met(self) -> bool | None:
        """True when the frequency-domain limits are proven met (or none is given), False when one is
        exceeded, None when undecided (:attr:`PeakCheck.met`)."""
        return True if self.peaks is None else self.peaks.met

    @property
    def worst_overshoot(self) -> float:
        """The largest re-simulated overshoot [% of |r|] over the scenarios (NaN when none or one diverged)."""
        values = [s.overshoot for s in self.scenarios]
        return max(values) if values and not any(math.isnan(v) for v in values) else math.nan

    @property
    def worst_peak_u(self) -> float:
        """The largest re-simulated ``max |u|`` over the scenarios (NaN when none or one diverged)."""
        values = [s.peak_u for s in self.scenarios]
        return max(values) if values and not any(math.isnan(v) for v in values) else math.nan

    @property
    def worst_itae(self) -> float:
        """The largest re-simulated ITAE over the scenarios (NaN if a run diverged; NaN when none)."""
        values = [s.itae for s in self.scenarios]
        if not values or any(math.isnan(v) for v in values):
            return math.nan
        return max(values)

    @property
    def worst_scenario(self) -> ScenarioITAE | None:
        """The scenario of :attr:`worst_itae` (None when a run diverged or there are none)."""
        if math.isnan(self.worst_itae):
            return None
        return max(self.scenarios, key=lambda s: s.itae)


@dataclass(frozen=True, slots=True)
class StudySynthesis:
    """The synthesis of every controller of a study with gains left out.

    Attributes
    ----------
    study : Study
        The study as written.
    filled : Study
        The study with every synthesized gain filled in (``synthesized.toml``).
    values : reports.study.builder.StudyValues
        The design values of :attr:`filled`.
    controllers : tuple of ControllerSynthesis
        One per synthesized controller, in the study's order.
    simulation : reports.run.simulate.StudySimulation or None
        The simulation the scenarios were read from: the re-simulation of the
        synthesized controllers, or the caller's simulation of the synthesized
        study (:func:`with_simulation`); None when none was synthesized.
    timings : mapping of str to float
        Seconds: ``"synthesize"`` (every controller's synthesis, certification
        included), ``"simulate"`` (the re-simulation, when it ran here), ``"total"``.
    """

    study: Study
    filled: Study
    values: StudyValues
    controllers: tuple[ControllerSynthesis, ...]
    simulation: StudySimulation | None
    timings: Mapping[str, float]

    @property
    def certified(self) -> bool:
        """True iff every synthesized controller was synthesized successfully, is certified, and its
        frequency-domain limits are proven met (:attr:`ControllerSynthesis.peaks_met`)."""
        return all(c.success and c.certified and c.peaks_met is True for c in self.controllers)

    def controller(self, name: str) -> ControllerSynthesis:
        """The synthesis of the controller named ``name``.

        Parameters
        ----------
        name : str

        Returns
        -------
        ControllerSynthesis

        Raises
        ------
        KeyError
            If no controller of that name was synthesized.
        """
        for c in self.controllers:
            if c.name == name:
                return c
        raise KeyError(name)


@contextmanager
def progress_display(title: str) -> Iterator[Progress]:
    """A one-line progress display on stderr (rich), as a ``progress(message)`` callable.

    Parameters
    ----------
    title : str
        The first line shown.

    Yields
    ------
    callable
        ``progress(message)`` replaces the line.
    """
    from rich.console import Console

    with Console(stderr=True).status(title) as status:
        yield lambda message: status.update(message)


def free_controllers(values: StudyValues) -> tuple[int, ...]:
    """The indices of a study's controllers with gains left out.

    Parameters
    ----------
    values : reports.study.builder.StudyValues

    Returns
    -------
    tuple of int
    """
    return tuple(i for i, c in enumerate(values.controllers) if c.value.free_gains())


def _options(study: Study, value=None):
    """The weights, limits and options of ``[synthesis]``; the limits for the controller ``value`` when
    given (``ms_max`` :data:`reports.study.schema.DEFAULT_MS_MAX` for a PID that leaves it out)."""
    from design.synthesis import Limits, SynthesisOptions, Weights
    from reports.study.schema import DEFAULT_MS_MAX

    s = study.synthesis
    limits = dict(s.limits)
    if isinstance(value, PID) and limits.get("ms_max") is None:
        limits["ms_max"] = DEFAULT_MS_MAX
    return (Weights(**dict(s.weights)), Limits(**limits),
            SynthesisOptions(starts=s.starts, seed=s.seed, max_rounds=s.max_rounds, max_iter=s.max_iter,
                             decay_margin=s.decay_margin, simulate=False))  # re-simulated by the study's runner


def _located(error: DobsmcError, path: str, study: Study) -> StudyError:
    """A design error of a synthesis problem, located in the study."""
    field, detail = error.field, error.detail
    h = study.synthesis.sample_time
    if h is not None and h != study.simulation.sample_time and field.startswith("disturbances"):
        detail = f"{detail} (at the optimization's synthesis.sample_time = {h:g} s)"
    top = field.split(".", 1)[0].split("[", 1)[0]
    if top in ("weights", "limits"):
        return StudyError(f"synthesis.{field}", detail)
    if top == "opt_sample_time":
        return StudyError("synthesis.sample_time" + field[len(top):], detail)
    if top in ("horizon", "sample_time", "reference"):
        return StudyError(f"simulation.{field}", detail)
    if top == "disturbances":
        return StudyError("disturbance" + field[len(top):], detail)
    if top == "dob":
        return StudyError(field, detail)
    return StudyError(f"{path}.{field}" if field else path, detail)


def _at_upper_bounds(value):
    """``value`` with every free gain at its upper bound (a probe: which certificates apply to this design)."""
    gains = {}
    for name in value.free_gains():
        gain = getattr(value, name)
        gains[name] = tuple(g.upper if isinstance(g, FreeGain) else g for g in gain) if isinstance(gain, tuple) \
            else gain.upper
    return value.with_gains(gains)


def _reaching_constraints(values: StudyValues, built: BuiltController) -> tuple:
    """The reaching condition as a synthesis constraint, for a plain SMC that declares its operating region.

    ``K >= K_needed`` at every vertex of the box, with ``K_needed`` the
    verifier's own formula (:func:`verify.sliding.reaching.box_vertex_needs`, exact
    for the certificate, on CasADi symbols here): what ``dobsmc verify``
    then certifies. The optimizer meets ``K >= (1 + REACHING_MARGIN)·K_needed``:
    the synthesized gains are rounded to 6 significant digits (a relative
    change of at most 5e-6 each) and IPOPT meets constraints only to its
    tolerance, so a design with the constraint active would otherwise land
    a hair below the exact ``K_needed`` the verifier computes and be refused.
    Empty when the reaching condition does not apply to the controller
    (:func:`reports.run.verify.reaching_spec` says why).
    """
    from design.synthesis import GainConstraint
    from verify.sliding.reaching import box_vertex_needs

    value = built.value
    if not isinstance(value, SMC) or value.region is None:
        return ()
    probe = dataclasses.replace(built, value=_at_upper_bounds(value))
    if not isinstance(verify_runner.reaching_spec(probe, values.plant, built.dob and values.dob is not None),
                      ReachingSpec):
        return ()
    region, plant = value.region, values.plant
    centre = plant.nominal()
    d_max = value.d_max or 0

    def reaching(gains, params, abs_):
        needs = box_vertex_needs(plant, params["c"], params["ki"], region.output_bounds, 0, d_max, region.eta,
                                 centre.num.coeffs, centre.den.coeffs, abs_=abs_, number=float)
        return [need * (1 + REACHING_MARGIN) - params["k"] for need, *_ in needs]

    return (GainConstraint(f"reaching condition K >= (1 + {REACHING_MARGIN:g})·K_needed at every box vertex "
                           "(verify.sliding.reaching)", reaching),)


def synthesis_problem(study: Study, values: StudyValues, index: int):
    """The :class:`design.synthesis.SynthesisProblem` of controller ``index`` of a study.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues
        Its design values (:func:`reports.study.builder.build_study`).
    index : int
        The controller's position; it must have gains left out.

    Returns
    -------
    design.synthesis.SynthesisProblem

    Raises
    ------
    StudyError
        A problem the synthesis refuses (e.g. a controller type it does not
        synthesize), naming the study's key.
    """
    from design.synthesis import SynthesisProblem

    built = values.controllers[index]
    path = f"controller[{index}]"
    sim = study.simulation
    weights, limits, _ = _options(study, built.value)
    try:
        return SynthesisProblem(values.plant, built.value, lpf=built.lpf, dob=values.dob if built.dob else None,
                                disturbances=tuple(values.disturbances), reference=sim.reference,
                                horizon=sim.horizon, sample_time=sim.sample_time,
                                opt_sample_time=study.synthesis.sample_time, weights=weights, limits=limits,
                                constraints=_reaching_constraints(values, built), name=built.name)
    except DesignError as e:
        if e.field == "controller":
            raise StudyError(f"{path}.type", f"{built.type!r}: {e.detail}; synthesis takes pid, smc, msmc "
                                             "and pidsmc") from e
        if e.field in ("limits.ms_max", "limits.mt_max"):
            raise StudyError(f"synthesis.{e.field}", f"{e.detail} ({path} is {built.type!r} with free gains)") from e
        raise _located(e, path, study) from e


class _Certifier:
    """verify's certification of one controller of a study, as a synthesis certifier (remembers its verdicts).

    Each round's verdict is the continuous-time loop's (exact, over the whole
    box, with its counterexample plant) and, when that is certified, the
    digital loop's at the study's sample time: falsified, then (``digital_proof``,
    the default) proven over the whole box. A plant whose digital loop is
    unstable is a counterexample too and joins the scenarios. A candidate is
    certified only when both loops are proven. Between the two, the peak
    limits of ``limits`` (``ms_max``, ``mt_max``; a PID) are bounded over the
    box (:meth:`peaks`); a bound above its limit is answered with its plant
    and frequency. The final verdict
    (:meth:`verification`) is ``dobsmc verify``'s with the same
    ``digital_proof``. ``observer`` is verify's observer of the study's DOB
    (:func:`reports.run.verify.observer_of`), built once per study by the
    caller.
    """

    __slots__ = ("spec", "built", "index", "study", "values", "observer", "digital_proof", "limits",
                 "_continuous", "_digital", "_peaks")

    def __init__(self, spec: ControllerSpec, built: BuiltController, index: int, study: Study,
                 values: StudyValues, observer, digital_proof: bool = True, limits=None) -> None:
        self.spec, self.built, self.index, self.study, self.values = spec, built, index, study, values
        self.observer = observer
        self.digital_proof = bool(digital_proof)
        self.limits = limits if limits is not None else _options(study, built.value)[1]
        self._continuous: list[tuple[Any, ControllerVerification]] = []
        self._digital: list[tuple[Any, bool, Any]] = []
        self._peaks: list[tuple[Any, PeakCheck | None]] = []

    def peaks(self, value) -> PeakCheck | None:
        """The rigorous re-check of the peak limits for ``value`` (:func:`reports.run.peaks.check_peaks`)."""
        for seen, result in self._peaks:
            if seen == value:
                return result
        result = check_peaks(self._candidate(value), self.values.plant, self.observer, self.limits.ms_max,
                             self.limits.mt_max)
        self._peaks.append((value, result))
        return result

    def _candidate(self, value) -> BuiltController:
        return dataclasses.replace(self.built, value=value)

    def continuous(self, value) -> ControllerVerification:
        """verify's certification of the continuous-time loop of the controller with ``value``."""
        for seen, result in self._continuous:
            if seen == value:
                return result
        result = verify_runner.verify_controller(self.spec, self._candidate(value), plant=self.values.plant,
                                                 dob=self.values.dob, verification=self.study.verification,
                                                 index=self.index, observer=self.observer)
        self._continuous.append((value, result))
        return result

    def digital(self, value, *, search: bool):
        """verify's verdict on the digital loop at the study's sample time (``search``: the whole-box certificate)."""
        for seen, searched, result in self._digital:
            if seen == value and searched == search:
                return result
        observer = self.observer if self.spec.dob else None
        result = verify_runner.verify_digital(self._candidate(value), self.values.plant, observer,
                                              self.study.simulation.sample_time, seed=self.study.verification.seed,
                                              search=search, name=self.spec.name)
        self._digital.append((value, search, result))
        return result

    def verification(self, value) -> ControllerVerification:
        """The final verdict on ``value``: both loops, as ``dobsmc verify`` decides them (the digital
        loop proven over the whole box unless ``digital_proof`` is False)."""
        result = self.continuous(value)
        return dataclasses.replace(result, digital=self.digital(value, search=self.digital_proof),
                                   digital_proof_skipped=not self.digital_proof)

    def __call__(self, value):
        from design.synthesis import CertifierVerdict

        try:
            result = self.continuous(value)
            cert = result.certificate
            if not result.continuous_verdict.is_certified:
                counterexample = None
                if cert is not None and cert.counterexample is not None and cert.counterexample.num is not None:
                    counterexample = TransferFunction(cert.counterexample.num, cert.counterexample.den)
                return CertifierVerdict(False, result.continuous_why, counterexample)
            peaks = self.peaks(value)
            if peaks is not None and peaks.met is False:  # a peak counterexample joins the peak constraints
                _, _, case = peaks.violation()
                finite = math.isfinite(case.frequency) and case.frequency > 0
                return CertifierVerdict(False, f"not certified: {peaks.reason}",
                                        TransferFunction(case.num, case.den) if finite else None,
                                        frequency=case.frequency if finite else None)
            both = self.verification(value)
        except DobsmcError as e:  # these gains give a loop verify cannot build: not certified, say why
            return CertifierVerdict(False, f"the loop of these gains cannot be certified: {e}")
        digital = both.digital
        cx = digital.counterexample
        if digital.verdict is Verdict.COUNTEREXAMPLE and cx is not None:  # the plant joins the scenarios
            return CertifierVerdict(False, digital.reason, TransferFunction(cx.num, cx.den))
        return CertifierVerdict(both.certified, both.why)


def study_certifier(study: Study, values: StudyValues, index: int, observer=None, *,
                    digital_proof: bool = True) -> Callable[[Any], Any]:
    """The certifier of controller ``index``: ``certifier(value) -> design.synthesis.CertifierVerdict``.

    verify's certification of the controller with the candidate gains
    (:func:`reports.run.verify.verify_controller`, the study's
    ``[verification]`` tolerances), with the plant of a counterexample (a
    point of a generalized Kharitonov segment or a falsification draw) as a
    :class:`design.plant.transfer.TransferFunction`.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues
    index : int
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of the study's DOB (:func:`reports.run.verify.observer_of`),
        when the caller has built it; built here otherwise.
    digital_proof : bool
        Prove the digital loop at the study's sample time over the whole box
        (default); False decides it by falsification alone (``--no-digital-proof``),
        and no candidate is then certified.

    Returns
    -------
    callable
    """
    if observer is None:
        observer = verify_runner.observer_of(values.dob)
    return _Certifier(study.controllers[index], values.controllers[index], index, study, values, observer,
                      digital_proof)


def _final(certifier: _Certifier, value) -> ControllerVerification:
    """The final verdict; a loop verify cannot build is not certified, with the reason."""
    try:
        return certifier.verification(value)
    except DobsmcError as e:
        return ControllerVerification(certifier.spec, certifier.built, None, f"the loop cannot be certified: {e}")


def _final_peaks(certifier: _Certifier, value) -> PeakCheck | None:
    """The final re-check of the peak limits; a loop verify cannot build leaves them undecided, with the reason."""
    try:
        return certifier.peaks(value)
    except DobsmcError as e:
        lim = certifier.limits
        if not lim.peaks:
            return None
        return PeakCheck(lim.ms_max, lim.mt_max, None, None, f"not re-checked: the loop cannot be built: {e}")


def _number(x: Fraction) -> float:
    return float(x)


def _filled_spec(spec: ControllerSpec, gains: Mapping[str, Any]) -> ControllerSpec:
    params = dict(spec.params)
    for name, value in gains.items():
        params[name] = tuple(_number(v) for v in value) if isinstance(value, tuple) else _number(value)
    return dataclasses.replace(spec, params=params, bounds={}, start={})


def _filled_controller(built: BuiltController, filled: ControllerSpec, gains: Mapping[str, Any]) -> BuiltController:
    """The built controller with its synthesized gains filled in: the value of its filled table ``filled``.

    The gains are read from ``filled.params`` (the numbers ``synthesized.toml``
    holds) and filled in with :meth:`~design.control.gains.Gains.with_gains`, so
    the value equals what :func:`reports.study.builder.build_controller` builds
    from ``filled``; the study is not built again.
    """
    try:
        value = built.value.with_gains({name: filled.params[name] for name in gains})
    except DesignError as e:
        raise e.at(built.path) from e
    return dataclasses.replace(built, value=value)


def _scenarios(simulation: StudySimulation, name: str) -> tuple[ScenarioITAE, ...]:
    return tuple(ScenarioITAE(str(r["plant"]), str(r["disturbance"]), float(r["itae"]), float(r["overshoot"]),
                              float(r["peak_u"]))
                 for r in simulation.metrics.as_records() if r["controller"] == name and r["plant"] != NOMINAL)


def synthesize_study(study: Study, values: StudyValues | None = None, progress: Progress | None = None, *,
                     synthesize: Callable[..., Any] | None = None, simulate: bool = True,
                     observer=None, digital_proof: bool = True) -> StudySynthesis:
    """Synthesize every free gain of a study, certify and re-simulate the result; nothing printed or written.

    Two or more controllers are synthesized side by side: a forked worker
    (:func:`reports.run.beside.share`) and this process each take one
    controller whole — its synthesis, certificate and peak re-check — with
    the same results as in sequence (``DOBSMC_SERIAL`` set, one CPU, or a
    ``synthesize`` of the caller's). With ``progress``, a controller the
    worker takes shows no messages of its own.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues, optional
        Its design values, when the caller has built them; built here otherwise.
    progress : callable, optional
        ``progress(message)``, called as each controller's synthesis starts
        and for every start and round (messages prefixed with the controller's name).
    synthesize : callable, optional
        The synthesis function, default :func:`design.synthesis.synthesize`
        (same signature; for tests).
    simulate : bool
        Re-simulate the synthesized controllers here (default). False for a
        caller that simulates the synthesized study itself and hands its
        simulation to :func:`with_simulation` (the controllers are then not
        simulated twice); the scenarios are empty until then.
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of the study's DOB (:func:`reports.run.verify.observer_of`),
        when the caller has built it; built here otherwise, once for every
        controller and candidate certified.
    digital_proof : bool
        Prove each candidate's digital loop at the study's sample time over
        the whole box (default). False (``dobsmc synth --no-digital-proof``)
        decides it by falsification alone: a digital counterexample still
        joins the scenarios, but no controller is then certified (its
        continuous-time loop at best, :attr:`reports.run.verify.Status.CONTINUOUS_ONLY`).

    Returns
    -------
    StudySynthesis
        With no controllers when every gain is given.

    Raises
    ------
    StudyError
        Bad input (a problem the synthesis refuses), naming the study's key;
        raised before any controller is synthesized.
    """
    from design.simulation.discretize import single_threaded_blas

    with single_threaded_blas():  # small matrices only: more BLAS threads cost CPU and no time
        return _synthesize_study(study, values, progress, synthesize=synthesize, simulate=simulate,
                                 observer=observer, digital_proof=digital_proof)


def _synthesize_study(study: Study, values: StudyValues | None, progress: Progress | None, *,
                      synthesize: Callable[..., Any] | None, simulate: bool, observer,
                      digital_proof: bool) -> StudySynthesis:
    start = time.perf_counter()
    values = build_study(study) if values is None else values
    indices = free_controllers(values)
    problems = {i: synthesis_problem(study, values, i) for i in indices}
    own = synthesize is None
    if indices:
        _, _, options = _options(study)
        if synthesize is None:
            from design.synthesis import synthesize
        if observer is None:
            observer = verify_runner.observer_of(values.dob)

    # the controllers are independent problems: shared with a second core (a forked worker), each whole in one
    # process, unless a caller's own synthesis function is used (its calls are then all made here)
    from design.synthesis.closed_form import closed_form_reason
    from .beside import can_fork, share

    fork = own and len(indices) > 1 and can_fork()
    # a linear loop synthesized alone shares its round's solves (one per start) with the worker instead (a
    # sliding law's traced loop already evaluates its scenarios on two threads); its starts then know nothing
    # of each other (no start joins another's optimum: design.synthesis.synthesize's run_all), and in sequence
    # (DOBSMC_SERIAL, one CPU) they are run the same way, so that the results are the same
    alone = own and len(indices) == 1 and closed_form_reason(problems[indices[0]]) is None
    starts_beside = None
    if alone:
        starts_beside = ((lambda calls: share(calls, lambda: None)[0]) if can_fork() else
                         (lambda calls: [call() for call in calls]))

    here = os.getpid()

    def designed(i: int) -> ControllerSynthesis:
        """Controller ``i`` synthesized, its gains filled in, certified and its peaks re-checked: one whole task."""
        name = values.controllers[i].name
        # the display is this process's: a controller the worker synthesizes shows no messages of its own
        say = None if progress is None or os.getpid() != here else (lambda message: progress(f"{name}: {message}"))
        if say is not None:
            say(f"synthesizing {', '.join(problems[i].free_gains)}")
        certifier = _Certifier(study.controllers[i], values.controllers[i], i, study, values, observer,
                               digital_proof, problems[i].limits)
        extra = {} if starts_beside is None else {"run_all": starts_beside}
        result = synthesize(problems[i], certifier=certifier, options=options, progress=say, **extra)
        spec = _filled_spec(study.controllers[i], result.gains)
        controller = _filled_controller(values.controllers[i], spec, result.gains)
        verification = dataclasses.replace(_final(certifier, controller.value), spec=spec, controller=controller)
        return ControllerSynthesis(i, study.controllers[i], spec, controller, result, verification, (),
                                   _final_peaks(certifier, controller.value))

    if fork and progress is not None:
        progress(f"synthesizing {len(indices)} controllers, two at a time")
    if fork:  # what every synthesis imports, once before the fork rather than once in each process
        import casadi  # noqa: F401
    out, _, _, _ = share([functools.partial(designed, i) for i in indices], lambda: None, fork=fork)
    specs = list(study.controllers)
    controllers = list(values.controllers)
    for c in out:
        specs[c.index], controllers[c.index] = c.filled, c.controller
    filled = dataclasses.replace(study, controllers=tuple(specs))
    filled_values = dataclasses.replace(values, controllers=tuple(controllers))
    synthesis = StudySynthesis(study, filled, filled_values, tuple(out), None,
                               {"synthesize": time.perf_counter() - start})
    return with_simulation(synthesis, progress=progress) if simulate else synthesis


def with_simulation(synthesis: StudySynthesis, simulation: StudySimulation | None = None,
                    progress: Progress | None = None) -> StudySynthesis:
    """The synthesis with every synthesized controller's re-simulation (its ITAE per scenario) filled in.

    Parameters
    ----------
    synthesis : StudySynthesis
        From :func:`synthesize_study` (``simulate=False``).
    simulation : reports.run.simulate.StudySimulation, optional
        A simulation of the synthesized study (:attr:`StudySynthesis.filled`)
        that the caller ran anyway: a controller it holds is read from it.
        The synthesized controllers it does not hold (all, without one) are
        simulated here (:func:`reports.run.simulate.simulate_study`).
    progress : callable, optional
        ``progress(message)``, called before simulating.

    Returns
    -------
    StudySynthesis
        Its ``timings`` gain ``"simulate"`` (when anything was simulated
        here) and ``"total"``.
    """
    start = time.perf_counter()
    held = set() if simulation is None else {str(r["controller"]) for r in simulation.metrics.as_records()}
    missing = [c for c in synthesis.controllers if c.name not in held]
    here = {c.index for c in missing}
    simulated = None
    if missing:
        if progress is not None:
            progress(f"simulating the synthesized controllers at h = {synthesis.study.simulation.sample_time:g} s")
        subset = dataclasses.replace(synthesis.values, controllers=tuple(c.controller for c in missing))
        simulated = simulate_study(synthesis.filled, values=subset)
    controllers = tuple(dataclasses.replace(c, scenarios=_scenarios(simulated if c.index in here else simulation,
                                                                    c.name))
                        for c in synthesis.controllers)
    elapsed = time.perf_counter() - start
    timings = dict(synthesis.timings)
    if missing:
        timings["simulate"] = elapsed
    timings["total"] = timings.get("total", timings["synthesize"]) + elapsed
    return dataclasses.replace(synthesis, controllers=controllers,
                               simulation=simulated if simulation is None else simulation, timings=timings)
