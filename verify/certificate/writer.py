"""Certificate documents: the JSON of a certificate's inputs and results, their digests, the file.

A certificate file (``certificate.json``) holds one or more certificates::

    {"format": "dobsmc-certificates/1", "dobsmc_version": "...",
     "certificates": [ {...}, ... ], "sha256": "<of the canonical JSON of the rest>"}

Each certificate holds its exact **inputs** — the plant's coefficient bounds,
the controller's ``Nc/Dc`` (low-pass filter folded in) and the parameters of
its value (:mod:`verify.certificate.controller`; both loops are rebuilt from
them), the DOB's ``Pn`` and
``Q``, the margin and the falsification and LMI settings — as rational strings
(``"811/5000"``), the SHA-256 of their canonical JSON, and the **results**:
method, ``F1`` and ``F2``, per-vertex and per-segment exact results, the
counterexample, the Lyapunov ``P`` as rationals when one was found, and
numerical, informative margins. Canonical JSON: ``sort_keys``, separators
``(",", ":")``, UTF-8, ``ensure_ascii=False``.

This module only writes; it proves nothing. The serializers here are the one
serializer of each result type, reused by ``verify --json`` and by the
re-check (:mod:`verify.certificate.check`), which compares a file's blocks
with the serialization of its own recomputation.
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path
from typing import Any, Mapping, Sequence

from .canonical import canonical_json, sha256_of
# _q, _qs, _f: the short names the serializers below read best with
from verify.certify import Certificate, ReachingSpec
from verify.digital.certify import CONTINUOUS_SCOPE
from verify.errors import VerifyError
from verify.lyapunov.quadratic import LyapunovOutcome
from verify.robust.kharitonov import Counterexample
from verify.sliding.reaching import ReachingCertificate
from verify.verdict import Verdict
from .canonical import finite_float as _f, rational_string as _q, rational_strings as _qs
from .controller import controller_parameters_json, entry_loop
from .digital import digital_json

__all__ = [
    "FORMAT", "INFORMATIVE_NOTE", "dobsmc_version", "canonical_json", "sha256_of",
    "certificate_entry", "not_verified_entry", "counterexample_json", "lyapunov_json", "reaching_inputs_json",
    "reaching_result_json", "closed_loop_json", "vertices_json", "segments_json", "certificate_document",
    "write_certificate_file",
]

#: Format tag of a certificate file.
FORMAT = "dobsmc-certificates/1"

#: The note on an entry's ``informative`` block: its numbers are not claims.
INFORMATIVE_NOTE = "numerical (floating point), not part of the proof"



def dobsmc_version() -> str:
    """The installed dobsmc version, or the source tree's ``pyproject.toml`` version."""
    try:
        from importlib.metadata import PackageNotFoundError, version

        return version("dobsmc")
    except PackageNotFoundError:
        pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
        try:
            return str(tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]["version"])
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            return "unknown"


def reaching_inputs_json(spec: ReachingSpec | None) -> dict | None:
    """The certificate file's JSON of a reaching-condition spec (its inputs), rational strings.

    Parameters
    ----------
    spec : ReachingSpec or None

    Returns
    -------
    dict or None
    """
    if spec is None:
        return None
    opt = lambda v: None if v is None else _q(v)
    return {"surface": _qs(spec.surface), "integral": _q(spec.integral), "switching_gain": _q(spec.switching_gain),
            "d_max": _q(spec.d_max), "eta": _q(spec.eta), "output_bounds": _qs(spec.output_bounds),
            "error_bound": opt(spec.error_bound), "switching": spec.switching,
            "boundary_layer": opt(spec.boundary_layer), "initial_surface": opt(spec.initial_surface),
            "u_max": opt(spec.u_max), "lpf_tau": opt(spec.lpf_tau), "nominal": "box centre"}


def reaching_result_json(result: ReachingCertificate | None) -> dict | None:
    """The certificate file's JSON of a reaching-condition result, rational strings.

    Parameters
    ----------
    result : verify.sliding.reaching.ReachingCertificate or None

    Returns
    -------
    dict or None
    """
    if result is None:
        return None
    opt = lambda v: None if v is None else _q(v)
    return {"verdict": result.verdict.value, "reason": result.reason, "surface_hurwitz": result.surface_hurwitz,
            "surface_polynomial": _qs(result.surface_polynomial), "k_needed": _q(result.k_needed),
            "k_given": _q(result.k_given), "max_mismatch": _q(result.max_mismatch),
            "reaching_time_bound": opt(result.reaching_time_bound), "vertex_count": result.vertex_count,
            "command_bound": _q(result.command_bound),
            "saturation_level_needed": _q(result.saturation_level_needed)}



def _inputs(cert: Certificate, kind: str, controller, lpf) -> dict:
    loop = cert.loop
    P = cert.plant
    dob = None if loop is None else loop.dob
    return {
        "plant": {"num_lower": _qs(P.num.lower), "num_upper": _qs(P.num.upper),
                  "den_lower": _qs(P.den.lower), "den_upper": _qs(P.den.upper)},
        "controller": {"name": cert.name, "type": kind} if loop is None else {
            "name": cert.name, "type": kind, "num": _qs(loop.controller.num.coeffs),
            "den": _qs(loop.controller.den.coeffs), "description": loop.controller.description,
            "parameters": None if controller is None else controller_parameters_json(controller, lpf)},
        "reaching": reaching_inputs_json(cert.reaching_spec),
        "dob": None if dob is None else {"pn_num": _qs(dob.pn_num.coeffs), "pn_den": _qs(dob.pn_den.coeffs),
                                         "q_num": _qs(dob.q_num.coeffs), "q_den": _qs(dob.q_den.coeffs)},
        "margin": _q(cert.margin),
        "samples": cert.samples,
        "seed": cert.seed,
        "lmi_margin": None if cert.lmi_margin is None else _q(cert.lmi_margin),
    }


def counterexample_json(cx: Counterexample | None) -> dict | None:
    """The certificate file's JSON of a counterexample (the one serializer of :class:`Counterexample`).

    Parameters
    ----------
    cx : Counterexample or None
        A plant member of the box (``num`` and ``den`` given).

    Returns
    -------
    dict or None
        ``{"num", "den"}`` as rational strings, ``"root": [re, im]``,
        ``"source"``, ``"lambda"`` (rational string or null).
    """
    if cx is None:
        return None
    if cx.num is None or cx.den is None:
        raise VerifyError("counterexample", "is a polynomial member without a plant; a certificate records plants")
    return {"num": _qs(cx.num), "den": _qs(cx.den), "root": [cx.root.real, cx.root.imag],
            "source": cx.source, "lambda": None if cx.lam is None else _q(cx.lam)}


def lyapunov_json(outcome: LyapunovOutcome | None) -> dict | None:
    """The certificate file's JSON of a Lyapunov outcome (the one serializer of :class:`LyapunovOutcome`).

    Parameters
    ----------
    outcome : LyapunovOutcome or None

    Returns
    -------
    dict or None
        ``{"verdict", "reason", "P"}`` when the search did not apply; with a
        result also ``decay_rate``, ``margin``, the solver's provenance
        (``solver``, ``solver_version``, ``solver_status``), ``vertex_count``
        and ``margin_found``. ``P`` and ``decay_rate`` only when certified.
    """
    if outcome is None:
        return None
    lyap = outcome.result
    if lyap is None:
        return {"verdict": outcome.verdict.value, "reason": outcome.reason, "P": None}
    certified = lyap.verdict.is_certified
    return {
        "verdict": lyap.verdict.value, "reason": lyap.reason,
        "P": None if lyap.P is None or not certified else [_qs(row) for row in lyap.P],
        "decay_rate": None if lyap.decay_rate is None or not certified else _q(lyap.decay_rate),
        "margin": _q(lyap.margin), "solver": lyap.solver.name, "solver_version": lyap.solver.version,
        "solver_status": lyap.solver.status, "vertex_count": lyap.vertex_count,
        "margin_found": _f(lyap.margin_found),
    }



def closed_loop_json(loop) -> dict | None:
    """The certificate file's JSON of a closed loop: ``F1``, ``F2``, degree and leading-coefficient bounds."""
    if loop is None:
        return None
    return {"F1": _qs(loop.F1.coeffs), "F2": _qs(loop.F2.coeffs), "degree": loop.degree,
            "leading_bounds": _qs(loop.leading_bounds)}


def vertices_json(seg) -> list | None:
    """The certificate file's JSON of a segment analysis's vertex results."""
    if seg is None:
        return None
    return [{"label": v.label, "num": _qs(v.num.coeffs), "den": _qs(v.den.coeffs), "hurwitz": v.hurwitz}
            for v in seg.vertices]


def segments_json(seg) -> list | None:
    """The certificate file's JSON of a segment analysis's per-segment decisions."""
    if seg is None:
        return None
    return [{"label": r.label, "hurwitz": r.decision.hurwitz, "reason": r.decision.reason,
             "unstable_lambda": None if r.decision.unstable_lambda is None else _q(r.decision.unstable_lambda)}
            for r in seg.segments]


def certificate_entry(cert: Certificate, *, kind: str, digital=None, controller=None, lpf=None) -> dict:
    """The JSON object of one certificate.

    Parameters
    ----------
    cert : Certificate
        The continuous-time loop's certificate (``"scope": "continuous-time loop"``).
    kind : str
        The controller's study type (``pid``, ``tf``, ``msmc``, …).
    digital : verify.digital.certify.DigitalCertificate, optional
        The verdict on the digital loop at the sample time, recorded as the
        entry's ``"digital"`` block (:func:`verify.certificate.digital.digital_json`);
        it must be the digital loop of ``controller`` (the block is bound to
        the entry: the re-check rebuilds its law from the entry's parameters).
    controller : design.control.values.Controller, optional
        The controller value ``cert`` is of; its parameters are recorded as
        ``inputs.controller.parameters`` (:mod:`verify.certificate.controller`),
        from which the re-check rebuilds both loops. Without it a linear
        entry records ``"parameters": null`` and no digital law can be bound to it.
    lpf : design.control.values.LowPass, optional
        The controller's low-pass filter.

    Returns
    -------
    dict
        JSON-ready; exact numbers as rational strings.

    Raises
    ------
    VerifyError
        If ``controller`` does not give the certificate's ``Nc/Dc``, or
        ``digital`` is not the digital loop of the entry's controller and DOB.
    """
    inputs = _inputs(cert, kind, controller, lpf)
    if cert.loop is not None and controller is not None:
        rebuilt = entry_loop(inputs, kind).linear
        if rebuilt is None or rebuilt != cert.loop.controller:
            raise VerifyError("controller", "the controller value does not give the certificate's linear "
                                            "controller Nc/Dc")
    seg = cert.segments
    loop = cert.loop
    entry = {
        "name": cert.name,
        "type": kind,
        "scope": CONTINUOUS_SCOPE,
        "inputs": inputs,
        "inputs_sha256": sha256_of(inputs),
        "verdict": cert.verdict.value,
        "certified": cert.certified,
        "method": cert.method,
        "reason": cert.reason,
        "closed_loop": closed_loop_json(loop),
        "vertices": vertices_json(seg),
        "vertices_alone_pass": None if seg is None else seg.vertices_alone_pass,
        "segments": segments_json(seg),
        "counterexample": counterexample_json(cert.counterexample),
        "lyapunov": lyapunov_json(cert.lyapunov),
        "reaching": reaching_result_json(cert.reaching),
        "informative": {
            "note": INFORMATIVE_NOTE,
            "sampled_max_real_root_on_segments": None if seg is None else _f(seg.sampled_max_real_root),
            "stability_margin_estimate": None if seg is None else _f(-seg.sampled_max_real_root),
            "falsification_samples": None if cert.falsification is None else cert.falsification.samples,
            "falsification_max_real_part": None if cert.falsification is None else _f(cert.falsification.max_real_part),
            "timings_s": {k: _f(v) for k, v in cert.timings.items()},
        },
    }
    if digital is not None:
        entry["digital"] = digital_json(digital, entry_loop(inputs, kind))
    return entry


def not_verified_entry(name: str, kind: str, reason: str, digital=None) -> dict:
    """The JSON object of a controller that was not verified (e.g. gains not given).

    Parameters
    ----------
    name, kind : str
        The controller's label and type.
    reason : str
        Why it was not verified.
    digital : verify.digital.certify.DigitalCertificate, optional
        The verdict on its digital loop (``"digital"`` block).

    Returns
    -------
    dict
    """
    inputs = {"controller": {"name": name, "type": kind}}
    entry = {"name": name, "type": kind, "scope": CONTINUOUS_SCOPE, "inputs": inputs,
             "inputs_sha256": sha256_of(inputs), "verdict": Verdict.NOT_CERTIFIED.value, "certified": False,
             "method": None, "reason": reason, "counterexample": None}
    if digital is not None:
        entry["digital"] = digital_json(digital, entry_loop(inputs, kind))
    return entry


def certificate_document(entries: Sequence[dict], *, study: str = "") -> dict:
    """The whole file: entries, version and the digest of the rest.

    Parameters
    ----------
    entries : sequence of dict
        From :func:`certificate_entry` / :func:`not_verified_entry`.
    study : str
        The study's name.

    Returns
    -------
    dict
    """
    body = {"format": FORMAT, "dobsmc_version": dobsmc_version(), "study": study,
            "certificates": list(entries)}
    return {**body, "sha256": sha256_of(body)}


def write_certificate_file(path: str | Path, document: Mapping[str, Any]) -> Path:
    """Write a document from :func:`certificate_document` as UTF-8 JSON, atomically.

    The text goes to a temporary file in the same folder (``.NAME.tmp-<pid>``),
    is flushed and fsynced, and is renamed to ``path``: an interrupted write
    leaves the previous complete file or none, and removes the temporary file.

    Parameters
    ----------
    path : str or Path
    document : mapping

    Returns
    -------
    Path
    """
    path = Path(path)
    data = (json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    done = False
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        done = True
    finally:
        if not done:
            try:
                tmp.unlink()
            except FileNotFoundError:
                pass
    return path
