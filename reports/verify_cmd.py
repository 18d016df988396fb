"""``dobsmc verify`` and ``dobsmc check``: robust-stability certificates of a study.

:func:`verify_study` is the pure function (a study in, frozen results out);
:func:`run_verify` and :func:`run_check` are what the command line calls.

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
   ``./dobsmc-out`` (:mod:`reports.outputs`: atomic, and the files of an
   earlier dobsmc run in that folder are removed).
4. ``--lyapunov`` also searches a common quadratic Lyapunov function per
   controller (``lmi_margin`` of ``[verification]``; about a second each);
   it is supplementary — the verdict comes from the exact segment decision,
   which is necessary and sufficient — and its rational ``P`` is recorded and
   re-checked by ``dobsmc check``.

The linear certificate is of the loop without actuator saturation (``u_max``
and anti-windup are noted in ``assumptions``), with M-SMC's smooth switching
linearized at ``S = 0``. The reaching condition is of the controller as
declared: ``u_max`` is proved harmless (never reached, or itself enough) or
the claim is refused, ``lpf_tau`` is refused (:mod:`verify.reaching`).

Exit codes: 0 every controller certified, 1 some not, 2 bad input.
``dobsmc check CERTIFICATE.json``: 0 valid, 1 invalid, 2 unreadable.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path

from design.controller_values import MSMC, PIDSMC, SMC
from design.plant import IntervalPlant
from verify.certificate import (
    certificate_document, certificate_entry, check_certificate, counterexample_json, lyapunov_json,
    not_verified_entry, reaching_inputs_json, reaching_result_json, write_certificate_file,
)
from verify.certify import Certificate, ReachingSpec, certify
from verify.kharitonov import Counterexample
from verify.verdict import NotApplicable, Verdict
from verify.closed_loop import closed_loop
from verify.linear_controller import LinearController, linear_controller
from verify.observer import disturbance_observer_of
from verify.errors import DobsmcError, VerifyError

from .builder import BuiltController, StudyValues, build_controllers, build_dob
from .errors import StudyError
from .exit_codes import EXIT_NOT_CERTIFIED, EXIT_OK
from .outputs import OutputFolder, output_dir
from .study import ControllerSpec, Study

__all__ = ["ControllerVerification", "reaching_spec", "verify_study", "verify_json",
           "study_certificate_document",
           "verification_report", "verification_lines", "write_study_certificate", "run_verify", "run_check"]


@dataclass(frozen=True, slots=True)
class ControllerVerification:
    """The verification of one controller of a study.

    Parameters
    ----------
    spec : ControllerSpec
        The controller.
    certificate : Certificate or None
        None when the controller was not verified (see ``reason``).
    reason : str
        Why it was not verified; required (non-empty) without a certificate,
        empty with one (the certificate carries its own reason).
    """

    spec: ControllerSpec
    certificate: Certificate | None
    reason: str = ""

    def __post_init__(self) -> None:
        if self.certificate is not None and not isinstance(self.certificate, Certificate):
            raise TypeError("ControllerVerification.certificate: must be a verify.certify.Certificate or None, "
                            f"got {type(self.certificate).__name__}")
        if (self.certificate is None) == (not self.reason):
            raise ValueError("ControllerVerification: give a certificate, or the reason there is none — not both")

    @classmethod
    def not_verified(cls, spec: ControllerSpec, why: NotApplicable) -> "ControllerVerification":
        """A controller that was not verified, and why.

        Parameters
        ----------
        spec : ControllerSpec
        why : NotApplicable

        Returns
        -------
        ControllerVerification
        """
        return cls(spec, None, why.reason)

    @property
    def verdict(self) -> Verdict:
        """The certificate's verdict; ``NOT_CERTIFIED`` without a certificate."""
        return Verdict.NOT_CERTIFIED if self.certificate is None else self.certificate.verdict

    @property
    def certified(self) -> bool:
        """True iff a certificate with verdict ``CERTIFIED`` exists."""
        return self.verdict.is_certified

    @property
    def why(self) -> str:
        """The reason of the verdict: the certificate's, or why there is none."""
        return self.reason if self.certificate is None else self.certificate.reason


def _at(error: DobsmcError, index: int) -> DobsmcError:
    """Locate an error of controller ``index``'s loop: verify's kernels name their ``controller`` argument."""
    return (error if error.field else error.at("controller")).rebase("controller", f"controller[{index}]")


_REGION_KEYS = ("eta", "output_bounds")


def reaching_spec(controller: BuiltController, plant: IntervalPlant, dob: bool
                  ) -> ReachingSpec | NotApplicable | None:
    """The reaching-condition inputs of a sliding-mode controller value, or why there are none.

    A reaching condition is checked when the controller declares its
    operating region (:class:`design.controller_values.ReachingRegion`:
    ``eta`` and ``output_bounds``, and ``error_bound`` for the PID surface),
    with ``d_max`` (default 0) the bound of ``|d|``. The controller's
    ``u_max`` and low-pass filter go into the spec (the certificate is of the
    controller as declared: saturation proved harmless or the claim refused;
    a low-pass filter refused). A numerator that is not a constant, or whose
    high-frequency gain changes sign over the box, gives the reason instead.

    Parameters
    ----------
    controller : reports.builder.BuiltController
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


def _scope(spec: ControllerSpec, cert: Certificate) -> str:
    """What a linear-loop verdict covers for a nonlinear law ("global" for linear controllers)."""
    if cert.loop is None or spec.type not in ("msmc", "pidsmc"):
        return "global"
    if spec.type == "msmc":
        return ("local: the smooth switching is linearized at S = 0, so this proves local exponential "
                "stability of the equilibrium for every plant of the box")
    if cert.reaching is not None and cert.reaching.verdict.is_certified:
        return ("inside the boundary layer |S| <= phi the loop is linear and certified; outside it the "
                "reaching condition holds over the declared region")
    return ("local: the loop is linear, and certified, inside the boundary layer |S| <= phi; reaching the "
            "layer is not proven (declare eta and output_bounds for the reaching condition)")


def verify_study(study: Study, *, values: StudyValues | None = None,
                 lyapunov: bool = False) -> tuple[ControllerVerification, ...]:
    """Certify every fully specified controller of a study.

    Parameters
    ----------
    study : Study
    values : reports.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.builder.build_study`); its DOB and controllers are
        built here otherwise. The verifier reads them as data and recomputes
        every polynomial itself.
    lyapunov : bool
        Also search a common quadratic Lyapunov function (``lmi_margin`` of
        the study; supplementary to the exact segment decision).

    Returns
    -------
    tuple of ControllerVerification

    Raises
    ------
    StudyError
        For a loop that cannot be built or is not degree invariant, naming
        ``controller[i]`` or ``dob`` — raised before anything is certified.
    """
    plant = study.plant.family
    controllers = build_controllers(study) if values is None else values.controllers
    dob_value = build_dob(study) if values is None else values.dob
    try:
        dob = None if dob_value is None else disturbance_observer_of(dob_value)
    except DobsmcError as e:
        if e.field:
            raise
        raise e.at("dob") from e
    v = study.verification
    planned: list[tuple[ControllerSpec, LinearController | NotApplicable | None,
                        ReachingSpec | NotApplicable | None]] = []
    for i, (spec, built) in enumerate(zip(study.controllers, controllers)):
        if built.value.free_gains():
            planned.append((spec, NotApplicable("gains not given"), None))
            continue
        try:
            linear = _linear(built, plant)
            if isinstance(linear, LinearController):
                closed_loop(plant, linear, dob=dob if built.dob else None)
            reaching = reaching_spec(built, plant, dob is not None and built.dob)
        except DobsmcError as e:
            raise _at(e, i) from e
        if linear is None and not isinstance(reaching, ReachingSpec):
            in_dob = dob is not None and spec.dob
            linear = reaching or NotApplicable(
                "sign switching (plain SMC) is not a linear loop; its reaching condition needs a declared "
                "operating region (eta and output_bounds)" + (" and does not cover the DOB loop" if in_dob else ""))
        planned.append((spec, linear, reaching))
    out = []
    for spec, linear, reaching in planned:
        if isinstance(linear, NotApplicable):
            out.append(ControllerVerification.not_verified(spec, linear))
            continue
        cert = certify(plant, linear, dob=dob if spec.dob else None, margin=v.margin, samples=v.samples,
                       seed=v.seed, lmi_margin=v.lmi_margin if lyapunov else None,
                       reaching=reaching if isinstance(reaching, ReachingSpec) else None, name=spec.name)
        scope = _scope(spec, cert)
        if scope != "global" and cert.certified:
            cert = replace(cert, reason=f"{cert.reason} — {scope}")
        if isinstance(reaching, NotApplicable) and cert.certified:
            cert = replace(cert, reason=f"{cert.reason}; reaching condition not checked: {reaching.reason}")
        out.append(ControllerVerification(spec, cert))
    return tuple(out)


def _floats(rationals: list[str]) -> list[float]:
    return [float(Fraction(x)) for x in rationals]


def _opt_float(rational: str | None) -> float | None:
    return None if rational is None else float(Fraction(rational))


def _cx_json(cx: Counterexample | None) -> dict | None:
    """``--json``'s counterexample: the certificate file's (:func:`verify.certificate.counterexample_json`) plus floats."""
    exact = counterexample_json(cx)
    if exact is None:
        return None
    return {"num": _floats(exact["num"]), "den": _floats(exact["den"]), "root": exact["root"],
            "num_exact": exact["num"], "den_exact": exact["den"], "source": exact["source"]}


def _lyapunov_json(c: Certificate) -> dict:
    """``--json``'s Lyapunov keys, from the certificate file's block (:func:`verify.certificate.lyapunov_json`)."""
    block = lyapunov_json(c.lyapunov)
    if block is None:
        return {"lyapunov": None}
    if c.lyapunov.result is None:  # not applicable: the reason alone, as a string
        return {"lyapunov": block["reason"]}
    return {"lyapunov": block["verdict"], "lyapunov_reason": block["reason"],
            "lyapunov_decay_rate": _opt_float(block["decay_rate"])}


def _assumptions(r: ControllerVerification) -> list[str]:
    out = []
    if r.certificate is not None and r.certificate.loop is not None:
        out.append(r.certificate.loop.controller.description)
        if r.spec.u_max is not None:
            out.append(f"actuator limit u_max = {r.spec.u_max:g} not modeled: the linear loop is certified, "
                       "valid while |u| < u_max")
        if r.spec.type == "pid" and r.spec.params.get("anti_windup") not in (None, "none") and r.spec.u_max is not None:
            out.append("anti-windup acts only in saturation and is not part of the linear loop")
        if r.spec.params.get("d_max") is not None and r.certificate.reaching is None:
            out.append("d_max is used by the reaching-condition certificate, which needs a declared operating "
                       "region (eta, output_bounds) and no DOB; not checked")
    return out


def verify_json(results: tuple[ControllerVerification, ...]) -> dict:
    """The ``--json`` object ``{"controllers": [...]}`` of :func:`verify_study`'s results.

    Parameters
    ----------
    results : tuple of ControllerVerification

    Returns
    -------
    dict
    """
    rows = []
    for r in results:
        c = r.certificate
        row = {"name": r.spec.name, "type": r.spec.type, "certified": r.certified,
               "verdict": r.verdict.value,
               "method": None if c is None else c.method,
               "reason": r.why,
               "counterexample": None if c is None else _cx_json(c.counterexample),
               "dob": r.spec.dob, "lpf_tau": r.spec.lpf_tau, "assumptions": _assumptions(r),
               "scope": None if c is None or not c.certified else _scope(r.spec, c)}
        if c is not None:
            seg = c.segments
            row["vertices_alone_pass"] = c.vertices_alone_pass
            if seg is not None:
                row["segments"] = {"distinct": len(seg.segments),
                                   "hurwitz": sum(1 for x in seg.segments if x.decision.hurwitz is True),
                                   "vertex_plants": len(seg.vertices)}
            row["margin"] = float(c.margin)
            row["stability_margin_estimate"] = None if seg is None else -seg.sampled_max_real_root
            row.update(_lyapunov_json(c))
            row["reaching"] = _reaching_json(c)
        rows.append(row)
    return {"controllers": rows}


def _reaching_json(c: Certificate) -> dict | None:
    """``--json``'s reaching-condition numbers: the certificate file's result and inputs
    (:func:`verify.certificate.reaching_result_json`, :func:`~verify.certificate.reaching_inputs_json`) as floats."""
    result, spec = reaching_result_json(c.reaching), reaching_inputs_json(c.reaching_spec)
    if result is None:
        return None
    return {"verdict": result["verdict"], "surface_hurwitz": result["surface_hurwitz"],
            "switching": spec["switching"], "k_given": float(Fraction(result["k_given"])),
            "k_needed": float(Fraction(result["k_needed"])), "k_needed_exact": result["k_needed"],
            "eta": float(Fraction(spec["eta"])), "d_max": float(Fraction(spec["d_max"])),
            "output_bounds": _floats(spec["output_bounds"]), "error_bound": _opt_float(spec["error_bound"]),
            "boundary_layer": _opt_float(spec["boundary_layer"]),
            "reaching_time_bound": _opt_float(result["reaching_time_bound"]),
            "assumption": "trajectories stay in the declared operating region (not proven)"}


def study_certificate_document(study: Study, results: tuple[ControllerVerification, ...]) -> dict:
    """The ``certificate.json`` document of a study's verification (what ``verify`` writes).

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification
        From :func:`verify_study`.

    Returns
    -------
    dict
        :func:`verify.certificate.certificate_document` of every controller.
    """
    entries = []
    for r in results:
        if r.certificate is None:
            entries.append(not_verified_entry(r.spec.name, r.spec.type, r.reason))
        else:
            entries.append(certificate_entry(r.certificate, kind=r.spec.type))
    return certificate_document(entries, study=study.name)


_document = study_certificate_document


def _text(results: tuple[ControllerVerification, ...]) -> list[str]:
    lines = []
    for r in results:
        c = r.certificate
        if c is None:
            lines.append(f"{r.spec.name} ({r.spec.type}): not certified — {r.reason}")
            continue
        lines.append(f"{r.spec.name} ({r.spec.type}): {c.verdict.value} — {c.reason}")
        lines.append(f"  method: {c.method}")
        if c.counterexample is not None:
            cx = c.counterexample
            lines.append(f"  counterexample: num={[float(x) for x in cx.num]}, den={[float(x) for x in cx.den]}, "
                         f"root={cx.root:.6g}")
            if c.vertices_alone_pass:
                lines.append("  note: every vertex plant is stable — checking vertices alone would have passed")
        if c.lyapunov is not None:
            lyap = c.lyapunov
            lines.append(f"  lyapunov: {lyap.reason}" if not lyap.applicable
                         else f"  lyapunov: {lyap.verdict.value} — {lyap.reason}")
        if c.reaching is not None:
            rc = c.reaching
            bound = "" if rc.reaching_time_bound is None else f", reaching time <= {float(rc.reaching_time_bound):.4g} s"
            lines.append(f"  reaching: K = {float(rc.k_given):g}, needed {float(rc.k_needed):.6g} "
                         f"(eta {float(rc.eta):g}, |d| <= {float(rc.d_max):g}){bound}; assumes the states stay in "
                         f"|y^(i)| <= {[float(y) for y in rc.region.output_bounds]}")
    return lines


def run_verify(study: Study, *, as_json: bool, out: Path | None, lyapunov: bool = False) -> tuple[int, str]:
    """Run ``dobsmc verify`` on a loaded study.

    Parameters
    ----------
    study : Study
    as_json : bool
        Print the JSON object instead of text.
    out : Path or None
        Directory for ``certificate.json`` (created if needed); None is
        :data:`reports.outputs.DEFAULT_OUT` (``./dobsmc-out``). Files an
        earlier dobsmc run left there are removed
        (:class:`reports.outputs.OutputFolder`).
    lyapunov : bool
        Also search Lyapunov certificates.

    Returns
    -------
    (int, str)
        Exit code and the text to print on stdout.

    Raises
    ------
    StudyError
        Bad input (exit 2; nothing written).
    OSError
        If ``out`` cannot be written.
    """
    results = verify_study(study, lyapunov=lyapunov)
    folder_path = output_dir(out)
    with OutputFolder(folder_path, command="verify", study=study.name) as folder:
        path = write_study_certificate(folder, study, results)
    data = verification_report(study, results)
    if as_json:
        text = json.dumps({**data, "out": str(folder_path), "files": [str(path)]}, indent=2)
    else:
        text = "\n".join(verification_lines(study, results) + [f"wrote {folder_path}: {path.name}"])
    code = EXIT_OK if all(r.certified for r in results) else EXIT_NOT_CERTIFIED
    return code, text


def _notes(study: Study) -> list[str]:
    if study.plant.form == "dc_motor":
        return ["the DC motor's coefficients depend on each other; the certificate covers the coefficient box "
                "containing every motor of the family: sound but conservative"]
    return []


def verification_report(study: Study, results: tuple[ControllerVerification, ...]) -> dict:
    """The ``verify --json`` object: :func:`verify_json` plus the study's notes.

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification
    """
    return {**verify_json(results), "notes": _notes(study)}


def verification_lines(study: Study, results: tuple[ControllerVerification, ...]) -> list[str]:
    """The text ``dobsmc verify`` prints.

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification
    """
    return _text(results) + [f"note: {n}" for n in _notes(study)]


def write_study_certificate(folder: OutputFolder, study: Study, results: tuple[ControllerVerification, ...]) -> Path:
    """Write ``certificate.json`` (one file, every controller) atomically into an open output folder.

    Parameters
    ----------
    folder : reports.outputs.OutputFolder
        Inside its ``with`` block.
    study : Study
    results : tuple of ControllerVerification

    Returns
    -------
    Path
        The certificate's path.
    """
    document = _document(study, results)
    return folder.write_path("certificate.json", lambda tmp: write_certificate_file(tmp, document))


def run_check(path: Path, *, as_json: bool, document: dict | None = None) -> tuple[int, str]:
    """Run ``dobsmc check`` on a certificate file.

    Parameters
    ----------
    path : Path
        The file (read with :func:`verify.certificate.load_certificate` unless
        ``document`` is given).
    as_json : bool
        Print ``{"valid", "problems", "checked"}`` instead of text.
    document : dict, optional
        The file's parsed contents, when the caller has read it already.

    Returns
    -------
    (int, str)
        Exit code (0 valid, 1 invalid) and the text to print; every problem is
        one line.

    Raises
    ------
    OSError, ValueError
        Unreadable file or not bounded, finite JSON
        (:class:`verify.certificate.CertificateUnreadable`; the caller maps
        them to exit 2).
    """
    result = check_certificate(path if document is None else document)
    problems = [" ".join(p.split()) for p in result.problems]
    if as_json:
        text = json.dumps({"valid": result.valid, "problems": problems,
                           "checked": list(result.checked)}, indent=2)
    else:
        head = "valid" if result.valid else "INVALID"
        text = "\n".join([f"{path}: {head}", *(f"  {c}" for c in result.checked),
                          *(f"  problem: {p}" for p in problems)])
    return (EXIT_OK if result.valid else EXIT_NOT_CERTIFIED), text
