"""Certificate files: everything needed to re-check a verdict, and the re-check.

A certificate file (``certificate.json``) holds one or more certificates::

    {"format": "dobsmc-certificates/1", "dobsmc_version": "...",
     "certificates": [ {...}, ... ], "sha256": "<of the canonical JSON of the rest>"}

Each certificate holds its exact **inputs** — the plant's coefficient bounds,
the controller's ``Nc/Dc`` (low-pass filter folded in), the DOB's ``Pn`` and
``Q``, the margin and the falsification and LMI settings — as rational strings
(``"811/5000"``), the SHA-256 of their canonical JSON, and the **results**:
method, ``F1`` and ``F2``, per-vertex and per-segment exact results, the
counterexample, the Lyapunov ``P`` as rationals when one was found, and
numerical, informative margins.

:func:`check_certificate` re-verifies from the file alone, with verify's own
exact code and no design synthesis: it checks both digests (so a file altered
in any number fails), rebuilds the loop from the inputs, recomputes ``F1``,
``F2`` and every vertex and segment decision exactly and compares them with
the file, re-checks a counterexample (inside the box, exact Routh of
``δ(s − margin)`` fails) and a Lyapunov ``P`` (exact LDLᵀ), and checks that the
verdict follows from the results. Canonical JSON: ``sort_keys``, separators
``(",", ":")``, UTF-8, ``ensure_ascii=False``.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping, Sequence

from design.interval import IntervalPoly
from design.plant import IntervalPlant
from design.polynomial import Poly

from .certify import Certificate
from .closed_loop import DisturbanceObserver, LinearController, closed_loop, shift
from .routh import is_hurwitz
from .segments import decide_segments
from .verdict import Verdict

__all__ = [
    "FORMAT", "CheckResult", "dobsmc_version", "canonical_json", "sha256_of",
    "certificate_entry", "not_verified_entry", "certificate_document", "write_certificate_file",
    "check_certificate",
]

#: Format tag of a certificate file.
FORMAT = "dobsmc-certificates/1"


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


def canonical_json(value: Any) -> str:
    """Canonical JSON text (sorted keys, no spaces) used for the digests."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def sha256_of(value: Any) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``value``."""
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def _q(x: Fraction) -> str:
    return str(Fraction(x))


def _qs(values: Sequence[Fraction]) -> list[str]:
    return [_q(v) for v in values]


def _f(x: float | None) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if x == x and abs(x) != float("inf") else None


def _reaching_inputs(spec) -> dict | None:
    if spec is None:
        return None
    opt = lambda v: None if v is None else _q(v)
    return {"surface": _qs(spec.surface), "integral": _q(spec.integral), "switching_gain": _q(spec.switching_gain),
            "d_max": _q(spec.d_max), "eta": _q(spec.eta), "output_bounds": _qs(spec.output_bounds),
            "error_bound": opt(spec.error_bound), "switching": spec.switching,
            "boundary_layer": opt(spec.boundary_layer), "initial_surface": opt(spec.initial_surface),
            "nominal": "box centre"}


def _reaching_result(result) -> dict | None:
    if result is None:
        return None
    opt = lambda v: None if v is None else _q(v)
    return {"verdict": result.verdict.value, "reason": result.reason, "surface_hurwitz": result.surface_hurwitz,
            "surface_polynomial": _qs(result.surface_polynomial), "k_needed": _q(result.k_needed),
            "k_given": _q(result.k_given), "max_mismatch": _q(result.max_mismatch),
            "reaching_time_bound": opt(result.reaching_time_bound), "vertex_count": result.vertex_count}


def _inputs(cert: Certificate, kind: str) -> dict:
    loop = cert.loop
    P = cert.plant
    dob = None if loop is None else loop.dob
    return {
        "plant": {"num_lower": _qs(P.num.lower), "num_upper": _qs(P.num.upper),
                  "den_lower": _qs(P.den.lower), "den_upper": _qs(P.den.upper)},
        "controller": {"name": cert.name, "type": kind} if loop is None else {
            "name": cert.name, "type": kind, "num": _qs(loop.controller.num.coeffs),
            "den": _qs(loop.controller.den.coeffs), "description": loop.controller.description},
        "reaching": _reaching_inputs(cert.reaching_spec),
        "dob": None if dob is None else {"pn_num": _qs(dob.pn_num.coeffs), "pn_den": _qs(dob.pn_den.coeffs),
                                         "q_num": _qs(dob.q_num.coeffs), "q_den": _qs(dob.q_den.coeffs)},
        "margin": _q(cert.margin),
        "samples": cert.samples,
        "seed": cert.seed,
        "lmi_margin": None if cert.lmi_margin is None else _q(cert.lmi_margin),
    }


def _counterexample(cx: dict | None) -> dict | None:
    if cx is None:
        return None
    root = complex(cx["root"])
    return {"num": _qs(cx["num"]), "den": _qs(cx["den"]), "root": [root.real, root.imag],
            "source": cx.get("source", ""), "lambda": None if cx.get("lambda") is None else _q(cx["lambda"])}


def _lyapunov(lyap: object) -> dict | None:
    if lyap is None:
        return None
    if isinstance(lyap, str):
        return {"verdict": Verdict.NOT_CERTIFIED.value, "reason": lyap, "P": None}
    P = getattr(lyap, "P", None)
    return {
        "verdict": lyap.verdict.value, "reason": lyap.reason,
        "P": None if P is None or not lyap.verdict.is_certified else [_qs(row) for row in P],
        "margin": _q(lyap.margin), "solver": lyap.solver, "solver_version": lyap.solver_version,
        "solver_status": lyap.solver_status, "vertex_count": lyap.vertex_count,
        "margin_found": _f(lyap.margin_found),
    }


def certificate_entry(cert: Certificate, *, kind: str) -> dict:
    """The JSON object of one certificate.

    Parameters
    ----------
    cert : Certificate
    kind : str
        The controller's study type (``pid``, ``tf``, ``msmc``, …).

    Returns
    -------
    dict
        JSON-ready; exact numbers as rational strings.
    """
    inputs = _inputs(cert, kind)
    seg = cert.segments
    loop = cert.loop
    return {
        "name": cert.name,
        "type": kind,
        "inputs": inputs,
        "inputs_sha256": sha256_of(inputs),
        "verdict": cert.verdict.value,
        "certified": cert.certified,
        "method": cert.method,
        "reason": cert.reason,
        "closed_loop": None if loop is None else {
            "F1": _qs(loop.F1.coeffs), "F2": _qs(loop.F2.coeffs), "degree": loop.degree,
            "leading_bounds": _qs(loop.leading_bounds)},
        "vertices": None if seg is None else [
            {"label": v.label, "num": _qs(v.num.coeffs), "den": _qs(v.den.coeffs), "hurwitz": v.hurwitz}
            for v in seg.vertices],
        "vertices_alone_pass": None if seg is None else seg.vertices_alone_pass,
        "segments": None if seg is None else [
            {"label": r.label, "hurwitz": r.decision.hurwitz, "reason": r.decision.reason,
             "unstable_lambda": None if r.decision.unstable_lambda is None else _q(r.decision.unstable_lambda)}
            for r in seg.segments],
        "counterexample": _counterexample(cert.counterexample),
        "lyapunov": _lyapunov(cert.lyapunov),
        "reaching": _reaching_result(cert.reaching),
        "informative": {
            "note": "numerical (floating point), not part of the proof",
            "sampled_max_real_root_on_segments": None if seg is None else _f(seg.sampled_max_real_root),
            "stability_margin_estimate": None if seg is None else _f(-seg.sampled_max_real_root),
            "falsification_samples": None if cert.falsification is None else cert.falsification.samples,
            "falsification_max_real_part": None if cert.falsification is None else _f(cert.falsification.max_real_part),
            "timings_s": {k: _f(v) for k, v in cert.timings.items()},
        },
    }


def not_verified_entry(name: str, kind: str, reason: str) -> dict:
    """The JSON object of a controller that was not verified (e.g. gains not given).

    Parameters
    ----------
    name, kind : str
        The controller's label and type.
    reason : str
        Why it was not verified.

    Returns
    -------
    dict
    """
    inputs = {"controller": {"name": name, "type": kind}}
    return {"name": name, "type": kind, "inputs": inputs, "inputs_sha256": sha256_of(inputs),
            "verdict": Verdict.NOT_CERTIFIED.value, "certified": False, "method": None, "reason": reason,
            "counterexample": None}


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
    """Write a document from :func:`certificate_document` as UTF-8 JSON.

    Parameters
    ----------
    path : str or Path
    document : mapping

    Returns
    -------
    Path
    """
    path = Path(path)
    path.write_text(json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n", encoding="utf-8")
    return path


# --------------------------------------------------------------------------- re-check


@dataclass(frozen=True, slots=True)
class CheckResult:
    """Outcome of :func:`check_certificate`.

    Attributes
    ----------
    valid : bool
        True iff every check passed.
    problems : tuple of str
        What failed (empty when valid).
    checked : tuple of str
        ``"name: verdict"`` of every certificate re-checked.
    """

    valid: bool
    problems: tuple[str, ...]
    checked: tuple[str, ...]


def _poly(values: Sequence[str], field: str) -> Poly:
    if not isinstance(values, list) or not all(isinstance(v, str) for v in values):
        raise ValueError(f"{field}: must be a list of rational strings")
    return Poly([Fraction(v) for v in values], field)


def _check_entry(entry: Mapping[str, Any], where: str) -> list[str]:
    problems: list[str] = []
    inputs = entry.get("inputs")
    if entry.get("inputs_sha256") != sha256_of(inputs):
        problems.append(f"{where}: inputs_sha256 does not match the inputs")
    verdict = Verdict(entry.get("verdict"))
    if entry.get("certified") is not verdict.is_certified:
        problems.append(f"{where}: 'certified' does not follow from the verdict")
    if entry.get("method") is None:
        if verdict is not Verdict.NOT_CERTIFIED:
            problems.append(f"{where}: a verdict without a method")
        return problems
    plant = IntervalPlant(
        IntervalPoly([Fraction(v) for v in inputs["plant"]["num_lower"]],
                     [Fraction(v) for v in inputs["plant"]["num_upper"]], "plant.num"),
        IntervalPoly([Fraction(v) for v in inputs["plant"]["den_lower"]],
                     [Fraction(v) for v in inputs["plant"]["den_upper"]], "plant.den"))
    margin = Fraction(inputs["margin"])
    r_in = inputs.get("reaching")
    if r_in is not None:
        from .certify import ReachingSpec

        opt = lambda v: None if v is None else Fraction(v)
        spec = ReachingSpec([Fraction(x) for x in r_in["surface"]], Fraction(r_in["integral"]),
                            Fraction(r_in["switching_gain"]), Fraction(r_in["d_max"]), Fraction(r_in["eta"]),
                            [Fraction(x) for x in r_in["output_bounds"]], opt(r_in["error_bound"]),
                            r_in["switching"], opt(r_in["boundary_layer"]), opt(r_in["initial_surface"]))
        redone = spec.decide(plant)
        recorded = entry.get("reaching") or {}
        if recorded.get("verdict") != redone.verdict.value or recorded.get("k_needed") != _q(redone.k_needed):
            problems.append(f"{where}: the reaching-condition result differs from the exact recomputation")
        if verdict is Verdict.CERTIFIED and not redone.verdict.is_certified:
            problems.append(f"{where}: certified, but the reaching condition does not hold")
    elif entry.get("reaching") is not None:
        problems.append(f"{where}: a reaching result without reaching inputs")
    c = inputs["controller"]
    if "num" not in c:
        if r_in is None:
            problems.append(f"{where}: neither a linear controller nor a reaching condition")
        if entry.get("segments") is not None or entry.get("counterexample") is not None:
            problems.append(f"{where}: segment results without a linear controller")
        return problems
    controller = LinearController(_poly(c["num"], "controller.num"), _poly(c["den"], "controller.den"),
                                  c.get("type", "tf"), c.get("description", ""))
    d = inputs.get("dob")
    dob = None if d is None else DisturbanceObserver(*(_poly(d[k], f"dob.{k}") for k in ("pn_num", "pn_den", "q_num", "q_den")))
    loop = closed_loop(plant, controller, dob=dob)
    cl = entry.get("closed_loop") or {}
    if cl.get("F1") != _qs(loop.F1.coeffs) or cl.get("F2") != _qs(loop.F2.coeffs) or cl.get("degree") != loop.degree:
        problems.append(f"{where}: F1, F2 or the degree differ from the recomputed closed loop")
    if entry.get("segments") is not None:
        analysis = decide_segments(loop, margin=margin)
        if not str(entry.get("method")).startswith(analysis.method):
            problems.append(f"{where}: method differs from the recomputed one")
        recorded = [(s.get("label"), s.get("hurwitz")) for s in entry["segments"]]
        recomputed = [(r.label, r.decision.hurwitz) for r in analysis.segments]
        if recorded != recomputed:
            problems.append(f"{where}: per-segment results differ from the exact recomputation")
        rv = [(v.get("label"), v.get("hurwitz")) for v in entry.get("vertices") or []]
        if rv != [(v.label, v.hurwitz) for v in analysis.vertices]:
            problems.append(f"{where}: per-vertex results differ from the exact recomputation")
        if entry.get("vertices_alone_pass") is not analysis.vertices_alone_pass:
            problems.append(f"{where}: vertices_alone_pass differs from the recomputation")
        if verdict is Verdict.CERTIFIED and analysis.verdict is not Verdict.CERTIFIED:
            problems.append(f"{where}: certified, but the exact recomputation does not certify")
    elif verdict is Verdict.CERTIFIED:
        problems.append(f"{where}: certified without segment results")
    cx = entry.get("counterexample")
    if verdict is Verdict.COUNTEREXAMPLE:
        if cx is None:
            problems.append(f"{where}: verdict counterexample without a counterexample")
        else:
            num, den = _poly(cx["num"], "counterexample.num"), _poly(cx["den"], "counterexample.den")
            if not (plant.num.contains(num) and plant.den.contains(den)):
                problems.append(f"{where}: the counterexample plant is not inside the box")
            elif is_hurwitz(shift(loop.delta(num, den), margin)):
                problems.append(f"{where}: the counterexample's closed loop is stable (exact Routh)")
    elif cx is not None:
        problems.append(f"{where}: a counterexample with verdict {verdict.value}")
    lyap = entry.get("lyapunov")
    if lyap is not None and lyap.get("P") is not None:
        from .lyapunov import check_lyapunov, closed_loop_vertex_matrices

        vertices = closed_loop_vertex_matrices(plant, loop.F2.coeffs, loop.F1.coeffs)
        if not check_lyapunov(vertices, [[Fraction(x) for x in row] for row in lyap["P"]], Fraction(lyap["margin"])):
            problems.append(f"{where}: the Lyapunov matrix P fails the exact re-check")
    return problems


def check_certificate(source: str | Path | Mapping[str, Any]) -> CheckResult:
    """Re-verify a certificate file (or its parsed JSON) from its own contents.

    Parameters
    ----------
    source : str, Path or mapping
        A path to ``certificate.json``, or the parsed document.

    Returns
    -------
    CheckResult
        ``valid`` is False for any mismatch, malformed content or failed
        re-check; ``problems`` says what.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If it is not JSON.
    """
    if isinstance(source, (str, Path)):
        document = json.loads(Path(source).read_text(encoding="utf-8"))
    else:
        document = source
    if not isinstance(document, Mapping):
        return CheckResult(False, ("the certificate must be a JSON object",), ())
    problems: list[str] = []
    checked: list[str] = []
    body = {k: v for k, v in document.items() if k != "sha256"}
    if document.get("format") != FORMAT:
        problems.append(f"format is {document.get('format')!r}, expected {FORMAT!r}")
    if document.get("sha256") != sha256_of(body):
        problems.append("sha256 does not match the file's contents (altered?)")
    entries = document.get("certificates")
    if not isinstance(entries, list) or not entries:
        problems.append("certificates: must be a non-empty list")
        entries = []
    for i, entry in enumerate(entries):
        where = f"certificates[{i}]"
        try:
            if not isinstance(entry, Mapping):
                raise ValueError("must be an object")
            where = f"certificates[{i}] ({entry.get('name')})"
            problems += _check_entry(entry, where)
            checked.append(f"{entry.get('name')}: {entry.get('verdict')}")
        except (ValueError, TypeError, KeyError, ZeroDivisionError, AttributeError) as e:
            problems.append(f"{where}: malformed or inconsistent: {e}")
    return CheckResult(not problems, tuple(problems), tuple(checked))
