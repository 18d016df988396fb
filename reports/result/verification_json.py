"""The JSON of a study's verification: ``dobsmc verify --json`` and the controller rows of ``results.json``.

Each row's ``certified`` is true only when both loops are proven — the
continuous-time loop and the digital loop at the study's sample time;
``status`` names the state (:class:`reports.run.verify.Status`:
``"certified"``, ``"counterexample"``, ``"continuous_only"`` — the
continuous-time loop certified, the digital loop tested, not proven —, or
``"not_certified"``), ``status_text`` says it in words, and
``digital_proof`` says whether the digital loop's whole-box proof was
``"searched"`` or ``"skipped"`` (``--no-digital-proof``; null when the
digital loop was not decided).

:func:`verification_report` is the object ``dobsmc verify --json`` prints
and :class:`reports.result.study_result.StudyResult` stores per controller.
Exact values come from the certificate file's serializers
(:mod:`verify.certificate`); this adds their float forms.
"""

from __future__ import annotations

from fractions import Fraction

from design.control.values import MSMC, PID, PIDSMC, SMC
from verify.certificate import counterexample_json, lyapunov_json, reaching_inputs_json, reaching_result_json
from verify.certify import Certificate
from verify.digital.certify import CONTINUOUS_SCOPE, DigitalCertificate
from verify.robust.kharitonov import Counterexample

from reports.run.robustness import curves_json, margins_json
from reports.run.verify import ControllerVerification, verdict_scope
from reports.study.specs import Study

__all__ = ["verify_json", "verification_report", "verification_notes"]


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
    value = r.controller.value
    if r.certificate is not None and r.certificate.loop is not None:
        out.append(r.certificate.loop.controller.description)
        if r.spec.u_max is not None:
            out.append(f"actuator limit u_max = {r.spec.u_max:g} not modeled: the linear loop is certified, "
                       "valid while |u| < u_max")
        if isinstance(value, PID) and value.anti_windup != "none" and value.u_max is not None:
            out.append("anti-windup acts only in saturation and is not part of the linear loop")
        if isinstance(value, (SMC, MSMC, PIDSMC)) and value.d_max is not None and r.certificate.reaching is None:
            out.append("d_max is used by the reaching-condition certificate, which needs a declared operating "
                       "region (eta, output_bounds) and no DOB; not checked")
    return out


def _digital_cx_json(d: DigitalCertificate) -> dict | None:
    cx = d.counterexample
    if cx is None or d.verdict.value != "counterexample":
        return None
    return {"num": [float(x) for x in cx.num], "den": [float(x) for x in cx.den],
            "num_exact": [str(x) for x in cx.num], "den_exact": [str(x) for x in cx.den],
            "source": cx.source, "modulus": cx.modulus, "pole": [cx.pole.real, cx.pole.imag]}


def digital_json(d: DigitalCertificate | None, max_sample_time: dict | None = None) -> dict | None:
    """``--json``'s object of the digital loop at the sample time (None when it was not decided).

    Parameters
    ----------
    d : verify.digital.certify.DigitalCertificate or None
    max_sample_time : dict, optional
        The ``--max-sample-time`` result (:meth:`reports.run.sample_time.SampleTimeLimit.json`).

    Returns
    -------
    dict or None
    """
    if d is None:
        return None
    fals = d.falsification
    out = {"scope": d.scope, "sample_time": float(d.sample_time), "verdict": d.verdict.value,
           "certified": d.certified, "method": d.method, "reason": d.reason,
           "counterexample": _digital_cx_json(d),
           "members_tested": None if fals is None else fals.members,
           "max_modulus": None if fals is None else fals.max_modulus}
    if max_sample_time is not None:
        out["max_sample_time"] = max_sample_time
    return out


def verify_json(results: tuple[ControllerVerification, ...], max_sample_times: dict | None = None) -> dict:
    """The ``--json`` object ``{"controllers": [...]}`` of :func:`verify_study`'s results.

    Parameters
    ----------
    results : tuple of ControllerVerification
    max_sample_times : dict, optional
        Controller name to its ``--max-sample-time`` JSON.

    Returns
    -------
    dict
        Per controller, the verdict over both loops (``certified``: both
        proven; ``verdict``; ``status``, ``status_text``; ``digital_proof``:
        ``"searched"``, ``"skipped"`` or null; ``reason``), then
        ``continuous`` (the continuous-time loop's verdict; ``method`` and
        ``counterexample`` at the top level are its, as before) and
        ``digital`` (the loop at the sample time, or null).
    """
    rows = []
    for r in results:
        c = r.certificate
        row = {"name": r.spec.name, "type": r.spec.type, "certified": r.certified,
               "verdict": r.verdict.value, "status": r.status.value, "status_text": r.status_text,
               "digital_proof": None if r.digital is None else ("skipped" if r.digital_proof_skipped else "searched"),
               "method": None if c is None else c.method,
               "reason": r.why,
               "counterexample": None if c is None else _cx_json(c.counterexample),
               "dob": r.spec.dob, "lpf_tau": r.spec.lpf_tau, "assumptions": _assumptions(r),
               "scope": None if c is None or not c.certified else verdict_scope(r.controller.value, c),
               "continuous": {"scope": CONTINUOUS_SCOPE, "verdict": r.continuous_verdict.value,
                              "certified": r.continuous_verdict.is_certified,
                              "method": None if c is None else c.method, "reason": r.continuous_why},
               "digital": digital_json(r.digital, (max_sample_times or {}).get(r.spec.name))}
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
        rob = r.robustness
        row["margins"] = None if rob is None else margins_json(rob)
        row["frequency_response"] = None if rob is None else curves_json(rob)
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



def verification_notes(study: Study) -> list[str]:
    """The notes every verification of ``study`` carries (a DC motor's box is conservative).

    Parameters
    ----------
    study : Study

    Returns
    -------
    list of str
    """
    if study.plant.form == "dc_motor":
        return ["the DC motor's coefficients depend on each other; the certificate covers the coefficient box "
                "containing every motor of the family: sound but conservative"]
    return []


def verification_report(study: Study, results: tuple[ControllerVerification, ...],
                        max_sample_times: dict | None = None) -> dict:
    """The ``verify --json`` object: :func:`verify_json` plus the study's notes.

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification
    max_sample_times : dict, optional
        Controller name to its ``--max-sample-time`` JSON.
    """
    return {**verify_json(results, max_sample_times), "notes": verification_notes(study)}
