"""The verify runner: robust-stability certificates of every controller of a study.

:func:`verify_study` is the runner: a study in, frozen results out, nothing
printed or written. Their JSON forms are in :mod:`reports.result.verification_json`
and :mod:`reports.result.certificate_document`, ``certificate.json`` is written
by :mod:`reports.output.study_files`, the command glue and text are in
:mod:`reports.cli`.

``dobsmc verify STUDY.toml [--json] [--out DIR] [--lyapunov]``

1. *Validation first*: every controller's linear loop is built — exact
   controller, DOB (buildability), closed-loop degree invariance — before
   anything is certified; any error is bad input (exit 2, one line naming the
   key, no certificate written).
2. Each fully specified controller is certified (:func:`verify.certify.certify`)
   with the study's ``[verification]`` tolerances. A controller with gains
   left out is reported as not certified, reason ``"gains not given"``. The
   plain SMC (``sign`` switching) has no linear loop: it is certified by its
   reaching condition when the controller declares its operating region
   (``eta``, ``output_bounds``, ``d_max``; :func:`reaching_spec`), and
   is not certified, with the reason, otherwise. Sliding-mode laws with a
   boundary layer get the linear loop inside the layer and, with a declared
   region, the reaching condition outside it.
3. One file ``DIR/certificate.json`` holds the certificates of all
   controllers (:mod:`verify.certificate`), in ``--out DIR`` or, without it,
   ``./dobsmc-out`` (:mod:`reports.output`: atomic, and the files of an
   earlier dobsmc run in that folder are removed).
4. ``--lyapunov`` also searches a common quadratic Lyapunov function per
   controller (``lmi_margin`` of ``[verification]``; about a second each);
   it is supplementary — the verdict comes from the exact segment decision,
   which is necessary and sufficient — and its rational ``P`` is recorded and
   re-checked by ``dobsmc check``.
5. The digital loop at the study's sample time ``h`` — the loop that runs —
   is decided too (:func:`verify_digital`): falsified at the vertex, segment
   and sampled plants, then proven over the whole box (the default;
   ``--no-digital-proof`` skips the proof, and the loop is then tested, not
   proven; ``--digital-certificate`` is accepted as the default's old name);
   ``--max-sample-time`` brackets it in ``h`` (:mod:`reports.run.sample_time`).

"Certified" means both loops are proven: the continuous-time loop and the
digital loop at ``h`` (:attr:`ControllerVerification.status`, one of
:class:`Status`). A controller whose continuous-time loop is certified and
whose digital loop is only tested (not proven, or the proof skipped) is
:attr:`Status.CONTINUOUS_ONLY`: not certified, exit 1, and the reason says
what would prove it. A counterexample of either loop is a counterexample.

The linear certificate is of the loop without actuator saturation (``u_max``
and anti-windup are noted in ``assumptions``), with M-SMC's smooth switching
linearized at ``S = 0``. The reaching condition is of the controller as
declared: ``u_max`` is proved harmless (never reached, or itself enough) or
the claim is refused, ``lpf_tau`` is refused (:mod:`verify.sliding.reaching`).

Exit codes: 0 every controller certified (both loops proven), 1 some not, 2 bad input.
``dobsmc check CERTIFICATE.json``: 0 valid, 1 invalid, 2 unreadable.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, replace
from functools import partial
from typing import Callable

from design.control.values import DOB, MSMC, PIDSMC, SMC, Controller
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import exact
from verify.certify import Certificate, ReachingSpec, certify
from verify.robust.closed_loop import closed_loop
from verify.digital.certify import DigitalCertificate, certify_digital
from verify.digital.loop import DigitalLaw, digital_law
from verify.errors import DobsmcError, VerifyError
from verify.robust.linear_controller import LinearController, linear_controller
from verify.robust.observer import disturbance_observer_of
from verify.verdict import NotApplicable, Verdict

from reports.run.proof_cache import cached_hints, cached_seconds, proof_key, remember_proof
from reports.run.robustness import Robustness, loop_robustness
from reports.study.builder import BuiltController, StudyValues, build_controllers, build_dob
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from reports.study.specs import ControllerSpec, Study, VerificationSpec

__all__ = ["ControllerVerification", "Status", "SKIP_FLAG", "DIGITAL_MODES", "reaching_spec", "verdict_scope",
           "verify_study", "verification_tasks", "VerificationTask", "with_robustness", "verify_controller",
           "verify_digital", "digital_search", "observer_of", "DIGITAL_SAMPLES", "DIGITAL_PIECES"]

#: Random plants of the box whose digital loop is tested (besides every vertex and segment point); recorded
#: in each certificate's digital block.
DIGITAL_SAMPLES = 200

#: Linear pieces of the clock-dependent Lyapunov function tried for the digital loop's certificate.
DIGITAL_PIECES = (1, 2)

#: The command-line flag that skips the digital loop's whole-box proof (named wherever the proof was skipped).
SKIP_FLAG = "--no-digital-proof"

#: How :func:`verify_study` decides the digital loop at ``h``: ``"certify"`` (falsify, then prove over the
#: whole box; the default) or ``"falsify"`` (falsification alone: the proof skipped, :data:`SKIP_FLAG`).
DIGITAL_MODES = ("certify", "falsify")


class Status(enum.Enum):
    """What is known of one controller: both loops proven, a counterexample, or how far it got.

    ``CERTIFIED``
        The continuous-time loop and the digital loop at the study's sample
        time ``h`` are both proven over the whole box.
    ``COUNTEREXAMPLE``
        A plant of the box makes the continuous-time loop or the digital loop
        at ``h`` unstable.
    ``CONTINUOUS_ONLY``
        The continuous-time loop is certified; the digital loop at ``h`` was
        tested (no counterexample) but not proven — its whole-box proof did
        not succeed, was skipped (:data:`SKIP_FLAG`), or it was not decided.
        Not certified.
    ``NOT_CERTIFIED``
        The continuous-time loop is neither certified nor refuted.

    The value is the JSON name (``"continuous_only"``); :attr:`text` the
    words the text and the reports print.

    Examples
    --------
    >>> Status.CONTINUOUS_ONLY.value, Status.CONTINUOUS_ONLY.is_certified
    ('continuous_only', False)
    >>> Status.CERTIFIED.text
    'certified'
    """

    CERTIFIED = "certified"
    COUNTEREXAMPLE = "counterexample"
    CONTINUOUS_ONLY = "continuous_only"
    NOT_CERTIFIED = "not_certified"

    @property
    def is_certified(self) -> bool:
        """True only for :attr:`CERTIFIED`: the JSON ``certified`` flag, exit code 0."""
        return self is Status.CERTIFIED

    @property
    def text(self) -> str:
        """The status in words: ``"continuous-time loop certified; digital loop not proven"``."""
        return _STATUS_TEXT[self]


_STATUS_TEXT = {  # the verifier's words for its verdicts (Verdict.text), one more for the half-proven case
    Status.CERTIFIED: Verdict.CERTIFIED.text,
    Status.COUNTEREXAMPLE: Verdict.COUNTEREXAMPLE.text,
    Status.CONTINUOUS_ONLY: f"continuous-time loop {Verdict.CERTIFIED.text}; digital loop not proven",
    Status.NOT_CERTIFIED: Verdict.NOT_CERTIFIED.text,
}


@dataclass(frozen=True, slots=True)
class ControllerVerification:
    """The verification of one controller of a study.

    Parameters
    ----------
    spec : ControllerSpec
        The controller's table.
    controller : reports.study.builder.BuiltController
        The controller's design value (what was certified).
    certificate : Certificate or None
        None when the controller was not verified (see ``reason``).
    reason : str
        Why it was not verified; required (non-empty) without a certificate,
        empty with one (the certificate carries its own reason).
    digital : verify.digital.certify.DigitalCertificate or None
        The verdict on the digital loop at the study's sample time; None when
        it was not decided (then the controller is at best
        :attr:`Status.CONTINUOUS_ONLY`).
    digital_proof_skipped : bool
        True when the digital loop was decided by falsification alone
        because its whole-box proof was skipped (:data:`SKIP_FLAG`); the
        status text and the reason name the flag.
    robustness : reports.run.robustness.Robustness or None
        The continuous-time loop's margins, stability radius and frequency
        bands over the box (:func:`with_robustness`); None without a linear
        loop, or when not computed.
    """

    spec: ControllerSpec
    controller: BuiltController
    certificate: Certificate | None
    reason: str = ""
    digital: DigitalCertificate | None = None
    digital_proof_skipped: bool = False
    robustness: Robustness | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.controller, BuiltController):
            raise TypeError("ControllerVerification.controller: must be a reports.study.builder.BuiltController, "
                            f"got {type(self.controller).__name__}")
        if self.certificate is not None and not isinstance(self.certificate, Certificate):
            raise TypeError("ControllerVerification.certificate: must be a verify.certify.Certificate or None, "
                            f"got {type(self.certificate).__name__}")
        if self.digital is not None and not isinstance(self.digital, DigitalCertificate):
            raise TypeError("ControllerVerification.digital: must be a verify.digital.certify.DigitalCertificate "
                            f"or None, got {type(self.digital).__name__}")
        if (self.certificate is None) == (not self.reason):
            raise ValueError("ControllerVerification: give a certificate, or the reason there is none — not both")
        if self.robustness is not None and not isinstance(self.robustness, Robustness):
            raise TypeError("ControllerVerification.robustness: must be a reports.run.robustness.Robustness or "
                            f"None, got {type(self.robustness).__name__}")
        if not isinstance(self.digital_proof_skipped, bool):
            raise TypeError("ControllerVerification.digital_proof_skipped: must be a bool, "
                            f"got {type(self.digital_proof_skipped).__name__}")

    @classmethod
    def not_verified(cls, spec: ControllerSpec, controller: BuiltController,
                     why: NotApplicable) -> "ControllerVerification":
        """A controller that was not verified, and why.

        Parameters
        ----------
        spec : ControllerSpec
        controller : reports.study.builder.BuiltController
        why : NotApplicable

        Returns
        -------
        ControllerVerification
        """
        return cls(spec, controller, None, why.reason)

    @property
    def continuous_verdict(self) -> Verdict:
        """The continuous-time loop's verdict; ``NOT_CERTIFIED`` without a certificate."""
        return Verdict.NOT_CERTIFIED if self.certificate is None else self.certificate.verdict

    @property
    def continuous_why(self) -> str:
        """The continuous-time loop's reason: the certificate's, or why there is none."""
        return self.reason if self.certificate is None else self.certificate.reason

    @property
    def status(self) -> Status:
        """Both loops at once (:class:`Status`): certified only when both are proven.

        ``COUNTEREXAMPLE`` when either loop has one; ``CERTIFIED`` when the
        continuous-time loop is certified and the digital loop at ``h`` is
        certified (:attr:`verify.verdict.Verdict.CERTIFIED`);
        ``CONTINUOUS_ONLY`` when the continuous-time loop is certified and
        the digital loop is not proven (or not decided); ``NOT_CERTIFIED``
        otherwise.
        """
        c = self.continuous_verdict
        d = None if self.digital is None else self.digital.verdict
        if c is Verdict.COUNTEREXAMPLE or d is Verdict.COUNTEREXAMPLE:
            return Status.COUNTEREXAMPLE
        if c is not Verdict.CERTIFIED:
            return Status.NOT_CERTIFIED
        return Status.CERTIFIED if d is Verdict.CERTIFIED else Status.CONTINUOUS_ONLY

    @property
    def status_text(self) -> str:
        """The status in words, with the digital loop's sample time and the skip flag when it was used.

        ``"continuous-time loop certified; digital proof skipped (--no-digital-proof): digital loop at
        h = 1 ms tested, not proven"``.
        """
        status = self.status
        if status is not Status.CONTINUOUS_ONLY:
            return status.text
        if self.digital is None:
            return "continuous-time loop certified; digital loop at h not decided"
        if self.digital.law is None:  # no discrete linear law (a sign switching law): nothing was tested
            return f"continuous-time loop certified; {self.digital.scope} not proven (no linear digital loop)"
        tested = f"{self.digital.scope} tested, not proven"
        if self.digital_proof_skipped:
            return f"continuous-time loop certified; digital proof skipped ({SKIP_FLAG}): {tested}"
        return f"continuous-time loop certified; {tested}"

    @property
    def verdict(self) -> Verdict:
        """The controller's verdict over both loops (:attr:`status` as a :class:`verify.verdict.Verdict`).

        ``CERTIFIED`` only when both loops are proven, ``COUNTEREXAMPLE``
        when either has one, ``NOT_CERTIFIED`` otherwise (a
        :attr:`Status.CONTINUOUS_ONLY` controller is not certified).
        """
        status = self.status
        if status is Status.CONTINUOUS_ONLY:
            return Verdict.NOT_CERTIFIED
        return Verdict(status.value)

    @property
    def certified(self) -> bool:
        """True iff both loops are proven: the continuous-time loop and the digital loop at ``h``."""
        return self.status.is_certified

    @property
    def to_prove(self) -> str:
        """What would prove a :attr:`Status.CONTINUOUS_ONLY` controller; ``""`` for any other status."""
        if self.status is not Status.CONTINUOUS_ONLY:
            return ""
        if self.digital is None:
            return "decide the digital loop at h with its whole-box proof (dobsmc verify)"
        if self.digital_proof_skipped:
            return f"run without {SKIP_FLAG} to search the digital loop's whole-box proof"
        if self.digital.law is None:
            return "the digital loop at h has no linear model to prove (see its reason)"
        return ("the digital loop's whole-box proof was searched and did not succeed; a proof at this h "
                "(or a smaller h, --max-sample-time) would certify it")

    @property
    def why(self) -> str:
        """The reason of the verdict, naming the loop each part is about (and, for
        :attr:`Status.CONTINUOUS_ONLY`, what would prove it)."""
        if self.digital is None:
            why = self.continuous_why
        else:
            c = self.continuous_verdict
            head = {Verdict.CERTIFIED: "the continuous loop is certified",
                    Verdict.COUNTEREXAMPLE: "the continuous loop has a counterexample",
                    Verdict.NOT_CERTIFIED: "the continuous loop is not certified"}[c]
            why = f"{head} ({self.continuous_why}); {self.digital.reason}"
        if self.status is Status.CONTINUOUS_ONLY:
            why = f"{why}; to prove it: {self.to_prove}"
        return why


def _at(error: DobsmcError, index: int) -> DobsmcError:
    """Locate an error of controller ``index``'s loop: verify's kernels name their ``controller`` argument."""
    return (error if error.field else error.at("controller")).rebase("controller", f"controller[{index}]")


_REGION_KEYS = ("eta", "output_bounds")


def reaching_spec(controller: BuiltController, plant: IntervalPlant, dob: bool
                  ) -> ReachingSpec | NotApplicable | None:
    """The reaching-condition inputs of a sliding-mode controller value, or why there are none.

    A reaching condition is checked when the controller declares its
    operating region (:class:`design.control.values.ReachingRegion`:
    ``eta`` and ``output_bounds``, and ``error_bound`` for the PID surface),
    with ``d_max`` (default 0) the bound of ``|d|``. The controller's
    ``u_max`` and low-pass filter go into the spec (the certificate is of the
    controller as declared: saturation proved harmless or the claim refused;
    a low-pass filter refused). A numerator that is not a constant, or whose
    high-frequency gain changes sign over the box, gives the reason instead.

    Parameters
    ----------
    controller : reports.study.builder.BuiltController
        With every gain fixed.
    plant : IntervalPlant
    dob : bool
        True if the controller runs inside the DOB loop.

    Returns
    -------
    ReachingSpec, NotApplicable or None
        The spec to certify; :class:`verify.verdict.NotApplicable` with the
        reason when a region is declared but cannot be used; None when no
        region is declared (or the type has no reaching condition). Never a
        bare string.
    """
    value = controller.value
    if not isinstance(value, (SMC, MSMC, PIDSMC)) or value.region is None:
        return None
    if dob:
        return NotApplicable("the reaching condition covers the sliding-mode law acting on the plant alone; inside the "
                "DOB loop the plant input also carries the estimate d̂, whose bound is not declared "
                "(set dob = false on this controller to certify the reaching condition)")
    if isinstance(value, MSMC):
        return NotApplicable("the reaching condition is decided for sign and sat switching; M-SMC's smooth switching "
                "never reaches ±1, so its reaching rate needs a declared reach level the schema does not have")
    if plant.num.degree != 0:
        return NotApplicable(f"the reaching condition is derived for a constant numerator (relative degree = order); this "
                f"plant's numerator has degree {plant.num.degree}")
    b_lo, b_hi = plant.num.lower[0], plant.num.upper[0]
    a_lo = plant.den.lower[0]
    if b_lo <= 0 <= b_hi or (b_lo > 0) != (a_lo > 0):
        return NotApplicable(f"the high-frequency gain b/a_n (b in [{float(b_lo):g}, {float(b_hi):g}]) "
                             + ("changes sign over the box" if b_lo <= 0 <= b_hi else "is negative over the box")
                             + "; the reaching condition needs one known control direction b/a_n > 0")
    if isinstance(value, SMC):
        surface, integral = (1, *value.c), 0
        switching, layer, gain = "sign", None, value.k
    else:
        if plant.relative_degree != 2:
            return NotApplicable(f"the PID-surface reaching condition is derived for relative degree 2; the plant has "
                    f"{plant.relative_degree}")
        surface, integral = (value.lambda3, value.lambda1), value.lambda2
        switching, layer, gain = "sat", value.phi, value.k_sw
    region = value.region
    return ReachingSpec(surface, integral, gain, value.d_max or 0, region.eta, region.output_bounds,
                        error_bound=region.error_bound, switching=switching, boundary_layer=layer,
                        initial_surface=region.initial_surface, u_max=value.u_max,
                        lpf_tau=None if controller.lpf is None else controller.lpf.tau)


def _linear(controller: BuiltController, plant: IntervalPlant) -> LinearController | NotApplicable | None:
    """The controller's linear loop, None for plain SMC (no linear loop), or why there is none."""
    value = controller.value
    if isinstance(value, SMC):
        return None
    try:
        return linear_controller(value, plant, lpf=controller.lpf)
    except VerifyError as e:
        if isinstance(value, (MSMC, PIDSMC)) and e.field.startswith("plant."):
            return NotApplicable(f"not supported for this plant: {e}")
        raise



def verdict_scope(controller: Controller, cert: Certificate) -> str:
    """What a linear-loop verdict covers for a nonlinear law ("global" for linear controllers).

    Parameters
    ----------
    controller : design.control.values.Controller
        The controller value that was certified.
    cert : Certificate
        Its certificate.

    Returns
    -------
    str
        ``"global"``, or the local scope of M-SMC's linearization or of
        PID-SMC's boundary layer.
    """
    if cert.loop is None or not isinstance(controller, (MSMC, PIDSMC)):
        return "global"
    if isinstance(controller, MSMC):
        return ("local: the smooth switching is linearized at S = 0, so this proves local exponential "
                "stability of the equilibrium for every plant of the box")
    if cert.reaching is not None and cert.reaching.verdict.is_certified:
        return ("inside the boundary layer |S| <= phi the loop is linear and certified; outside it the "
                "reaching condition holds over the declared region")
    return ("local: the loop is linear, and certified, inside the boundary layer |S| <= phi; reaching the "
            "layer is not proven (declare eta and output_bounds for the reaching condition)")


def verify_study(study: Study, *, values: StudyValues | None = None, observer=None, lyapunov: bool = False,
                 digital: str | None = "certify") -> tuple[ControllerVerification, ...]:
    """Certify every fully specified controller of a study.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.study.builder.build_study`); its DOB and controllers are
        built here otherwise. The verifier reads them as data and recomputes
        every polynomial itself.
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of the study's DOB (:func:`observer_of`), when the
        caller has built it; built here otherwise (None without a DOB).
    lyapunov : bool
        Also search a common quadratic Lyapunov function (``lmi_margin`` of
        the study; supplementary to the exact segment decision).
    digital : {"certify", "falsify"} or None
        The digital loop at the study's sample time (``[simulation]
        sample_time``; :func:`verify_digital`): ``"certify"`` (the default)
        looks for a plant whose digital loop is unstable and then searches
        the sound whole-box proof; ``"falsify"`` skips the proof (the
        command line's :data:`SKIP_FLAG`; about 0.2 s per controller), so a
        controller is at best :attr:`Status.CONTINUOUS_ONLY`; None leaves the
        digital loop undecided (likewise at best ``CONTINUOUS_ONLY``).

    Returns
    -------
    tuple of ControllerVerification
        Each with its continuous-time loop's robust performance
        (:func:`with_robustness`: worst-case margins over the box, stability radius).

    Raises
    ------
    StudyError
        For a loop that cannot be built or is not degree invariant, naming
        ``controller[i]`` or ``dob`` — raised before anything is certified.
    """
    return tuple(task() for task in verification_tasks(study, values=values, observer=observer, lyapunov=lyapunov,
                                                       digital=digital))


def verification_tasks(study: Study, *, values: StudyValues | None = None, observer=None, lyapunov: bool = False,
                       digital: str | None = "certify") -> tuple[VerificationTask, ...]:
    """Each controller's whole verification as a call of its own, every loop validated first.

    What :func:`verify_study` computes, one call per controller (its
    continuous-time certificate, its digital loop, its robust performance),
    so that a caller can run the calls in any order or in two processes
    (:func:`reports.run.beside.share`): no call depends on another.

    Parameters
    ----------
    study, values, observer, lyapunov, digital
        As for :func:`verify_study`.

    Returns
    -------
    tuple of VerificationTask
        In the study's order; each call returns the controller's :class:`ControllerVerification`.

    Raises
    ------
    StudyError
        For a loop that cannot be built or is not degree invariant, naming
        ``controller[i]`` or ``dob`` — raised here, before any call runs.
    """
    plant = study.plant.family
    controllers = build_controllers(study) if values is None else values.controllers
    if observer is None:
        observer = observer_of(build_dob(study) if values is None else values.dob)
    search = None if digital is None else digital_search(digital)
    planned = [_plan(spec, built, i, plant, observer) for i, (spec, built) in enumerate(zip(study.controllers,
                                                                                          controllers))]
    h = study.simulation.sample_time
    return tuple(VerificationTask(p[0].name, _expected_seconds(p, plant, observer, h, search),
                                  partial(_verified, p, plant, observer, study.verification, lyapunov, search, h))
                 for p in planned)


@dataclass(frozen=True, slots=True)
class VerificationTask:
    """One controller's whole verification as a call (:func:`verification_tasks`).

    Attributes
    ----------
    name : str
        The controller's name.
    expected : float
        How long its digital loop took to decide the last time [s] (the proof
        cache; 0 when unknown): a runner that shares the calls starts the
        longest first, so that the two processes end together.
    call : callable
        Returns the :class:`ControllerVerification`.
    """

    name: str
    expected: float
    call: Callable[[], ControllerVerification]

    def __call__(self) -> ControllerVerification:
        return self.call()


def _verified(planned: _Planned, plant: IntervalPlant, dob, v: VerificationSpec, lyapunov: bool,
              search: bool | None, sample_time: float) -> ControllerVerification:
    """One planned controller's verification: its continuous-time loop, its digital loop (unless ``search`` is
    None), its robust performance."""
    r = _certified(planned, plant, dob, v, lyapunov)
    if search is not None:
        r = replace(r, digital=verify_digital(r.controller, plant, dob if r.spec.dob else None, sample_time,
                                              seed=v.seed, name=r.spec.name, search=search),
                    digital_proof_skipped=not search)
    return with_robustness(r)


def with_robustness(r: ControllerVerification) -> ControllerVerification:
    """A verification with its continuous-time loop's robust performance
    (:func:`reports.run.robustness.loop_robustness`).

    Unchanged without a linear loop (no certificate, or a sign switching law)
    or when it already has it. The margins are computed only for a loop
    certified robustly stable; any loop gets its stability radius.

    Parameters
    ----------
    r : ControllerVerification

    Returns
    -------
    ControllerVerification
    """
    c = r.certificate
    if r.robustness is not None or c is None or c.loop is None:
        return r
    return replace(r, robustness=loop_robustness(c.loop, certified=c.verdict is Verdict.CERTIFIED))


def digital_search(digital: str) -> bool:
    """Whether a digital mode (:data:`DIGITAL_MODES`) searches the whole-box proof.

    Parameters
    ----------
    digital : {"certify", "falsify"}

    Returns
    -------
    bool
        True for ``"certify"``, False for ``"falsify"`` (the proof skipped).

    Raises
    ------
    ValueError
        For any other value.

    Examples
    --------
    >>> digital_search("certify"), digital_search("falsify")
    (True, False)
    """
    if digital not in DIGITAL_MODES:
        raise ValueError(f"digital: must be 'certify', 'falsify' or None, got {digital!r}")
    return digital == "certify"


def verify_digital(controller: BuiltController, plant: IntervalPlant, dob, sample_time: float, *,
                   seed: int, samples: int = DIGITAL_SAMPLES, pieces: tuple[int, ...] = DIGITAL_PIECES,
                   search: bool = True, name: str = "") -> DigitalCertificate:
    """The verdict on one controller's digital loop at ``sample_time`` (:func:`verify.digital.certify.certify_digital`).

    Parameters
    ----------
    controller : reports.study.builder.BuiltController
    plant : IntervalPlant
    dob : verify.robust.observer.DisturbanceObserver or None
        The DOB the controller runs with.
    sample_time : float
        ``h`` [s] (read through its shortest decimal: 0.001 is 1/1000).
    seed : int
        Seed of the random plants.
    samples : int
        Random plants besides the vertices and segment points.
    pieces : tuple of int
        Lyapunov pieces tried.
    search : bool
        Search the whole-box certificate (False: falsification only, the
        reason then names :data:`SKIP_FLAG`).
    name : str

    Returns
    -------
    verify.digital.certify.DigitalCertificate
    """
    start = time.perf_counter()
    law = digital_law(controller.value, plant, lpf=controller.lpf)
    key = _proof_key(law, plant, dob, sample_time) if search else None
    result = certify_digital(plant, law, sample_time, dob=dob, samples=samples, seed=seed, pieces=pieces,
                             balancing_sweeps=BALANCING_SWEEPS, search=search, name=name,
                             hints=() if key is None else cached_hints(key))
    if key is not None:
        remember_proof(key, result.subdivision, time.perf_counter() - start)
    return result


def _proof_key(law, plant: IntervalPlant, dob, sample_time: float) -> str | None:
    """The proof cache's key of a digital loop (:func:`reports.run.proof_cache.proof_key`); None for a law the
    proof does not search."""
    return proof_key(law, plant, dob, exact(sample_time, "sample_time")) if isinstance(law, DigitalLaw) else None


def _expected_seconds(planned: _Planned, plant: IntervalPlant, dob, sample_time: float, search: bool | None) -> float:
    """How long a planned controller's digital loop took to decide the last time (the proof cache), else 0."""
    spec, built = planned[:2]
    if not search:
        return 0.0
    try:
        key = _proof_key(digital_law(built.value, plant, lpf=built.lpf), plant, dob if spec.dob else None,
                         sample_time)
    except DobsmcError:  # decided (and reported) by the verification itself
        return 0.0
    return (cached_seconds(key) if key is not None else None) or 0.0


_Planned = tuple  # (spec, built, linear or NotApplicable or None, reaching spec or NotApplicable or None)


def _plan(spec: ControllerSpec, built: BuiltController, index: int, plant: IntervalPlant, dob) -> _Planned:
    """Build (validate) one controller's loop before anything is certified; bad input raises, located."""
    if built.value.free_gains():
        return spec, built, NotApplicable("gains not given"), None
    try:
        linear = _linear(built, plant)
        if isinstance(linear, LinearController):
            closed_loop(plant, linear, dob=dob if built.dob else None)
        reaching = reaching_spec(built, plant, dob is not None and built.dob)
    except DobsmcError as e:
        raise _at(e, index) from e
    if linear is None and not isinstance(reaching, ReachingSpec):
        in_dob = dob is not None and spec.dob
        linear = reaching or NotApplicable(
            "sign switching (plain SMC) is not a linear loop; its reaching condition needs a declared "
            "operating region (eta and output_bounds)" + (" and does not cover the DOB loop" if in_dob else ""))
    return spec, built, linear, reaching


def _certified(planned: _Planned, plant: IntervalPlant, dob, v, lyapunov: bool) -> ControllerVerification:
    """Certify one planned controller (:func:`_plan`)."""
    spec, built, linear, reaching = planned
    if isinstance(linear, NotApplicable):
        return ControllerVerification.not_verified(spec, built, linear)
    cert = certify(plant, linear, dob=dob if spec.dob else None, margin=v.margin, samples=v.samples,
                   seed=v.seed, edge_fraction=FALSIFICATION_EDGE_FRACTION, balancing_sweeps=BALANCING_SWEEPS,
                   lmi_margin=v.lmi_margin if lyapunov else None,
                   reaching=reaching if isinstance(reaching, ReachingSpec) else None, name=spec.name)
    scope = verdict_scope(built.value, cert)
    if scope != "global" and cert.certified:
        cert = replace(cert, reason=f"{cert.reason} — {scope}")
    if isinstance(reaching, NotApplicable) and cert.certified:
        cert = replace(cert, reason=f"{cert.reason}; reaching condition not checked: {reaching.reason}")
    return ControllerVerification(spec, built, cert)


def observer_of(dob_value: DOB | None):
    """verify's disturbance observer of a study's DOB value: the one place the runners build it.

    Parameters
    ----------
    dob_value : design.control.values.DOB or None
        The study's DOB (:attr:`reports.study.builder.StudyValues.dob`).

    Returns
    -------
    verify.robust.observer.DisturbanceObserver or None
        None without a DOB.

    Raises
    ------
    DobsmcError
        If the verifier cannot build it, located at ``dob``.
    """
    try:
        return None if dob_value is None else disturbance_observer_of(dob_value)
    except DobsmcError as e:
        if e.field:
            raise
        raise e.at("dob") from e


def verify_controller(spec: ControllerSpec, controller: BuiltController, *, plant: IntervalPlant,
                      dob: DOB | None, verification: VerificationSpec, index: int = 0,
                      lyapunov: bool = False, observer=None) -> ControllerVerification:
    """Certify one controller's continuous-time loop, exactly as :func:`verify_study` certifies each.

    For a caller that certifies controller values one at a time (gain
    synthesis certifies each candidate): the same loop construction, the
    same reaching condition when the controller declares its region, the
    same verdict scope. The digital loop is not decided here (``digital``
    None, so the result is at best :attr:`Status.CONTINUOUS_ONLY`): add it
    with :func:`verify_digital`, as :func:`verify_study` does.

    Parameters
    ----------
    spec : ControllerSpec
        The controller's table (its name and DOB flag).
    controller : reports.study.builder.BuiltController
        The controller's design value; a value with free gains is "not
        verified, gains not given".
    plant : IntervalPlant
        The family.
    dob : design.control.values.DOB or None
        The study's DOB (used when the controller runs with it).
    verification : VerificationSpec
        The study's ``[verification]`` tolerances.
    index : int
        The controller's position in the study, to locate errors (``controller[index]``).
    lyapunov : bool
        Also search a common quadratic Lyapunov function.
    observer : verify.robust.observer.DisturbanceObserver, optional
        verify's observer of ``dob`` (:func:`observer_of`), when the caller
        has built it (gain synthesis builds it once per study, not once per
        candidate); built here otherwise.

    Returns
    -------
    ControllerVerification

    Raises
    ------
    StudyError
        For a loop that cannot be built or is not degree invariant, naming
        ``controller[index]`` or ``dob``.
    """
    if observer is None:
        observer = observer_of(dob)
    return _certified(_plan(spec, controller, index, plant, observer), plant, observer, verification, lyapunov)
