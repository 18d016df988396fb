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

Every recorded field is re-proved or the file is invalid: the key sets are
exact (a field check cannot re-prove may not be recorded), every derived
field is compared with its recomputation (closed loop with
``leading_bounds``, vertex and segment results, method, the reason of a
certified entry, the whole reaching result, the Lyapunov ``P`` with its
dimension, vertex count, decay rate and reason), entry names are unique and
match their inputs. Only the ``informative`` block (labelled so) and the
solver's provenance strings are not claims; they are type-checked.
Reading is bounded (:func:`parse_certificate`): nesting depth, no
``NaN``/``Infinity``, finite floats, and number lengths are checked before
any conversion; malformed content is reported as one-line problems, never
an exception.
"""

from __future__ import annotations

import hashlib
import json
import os
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping, Sequence

from design.interval import IntervalPoly
from design.plant import IntervalPlant
from design.polynomial import Poly

from .certify import EDGE_THEOREM_NOT_RUN, Certificate, ReachingSpec
from .closed_loop import DisturbanceObserver, LinearController, closed_loop, shift
from .errors import DobsmcError, EdgeTheoremLimit, VerifyError
from .kharitonov import Counterexample
from .lyapunov import LyapunovOutcome
from .reaching import ReachingCertificate
from .routh import is_hurwitz
from .segments import decide_segments
from .verdict import Verdict

__all__ = [
    "FORMAT", "CheckResult", "dobsmc_version", "canonical_json", "sha256_of",
    "certificate_entry", "not_verified_entry", "counterexample_json", "lyapunov_json", "reaching_inputs_json",
    "reaching_result_json", "certificate_document", "write_certificate_file",
    "check_certificate", "load_certificate", "parse_certificate", "json_nesting_depth", "CertificateUnreadable",
    "MAX_JSON_DEPTH", "MAX_NUMBER_CHARS",
]

#: Format tag of a certificate file.
FORMAT = "dobsmc-certificates/1"

#: The note on an entry's ``informative`` block: its numbers are not claims.
INFORMATIVE_NOTE = "numerical (floating point), not part of the proof"

#: Largest nesting depth of ``[``/``{`` accepted in a certificate file (checked before parsing).
MAX_JSON_DEPTH = 64

#: Longest number accepted, in characters: a rational string ``"p/q"`` or a JSON number literal.
MAX_NUMBER_CHARS = 2000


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
    result : verify.reaching.ReachingCertificate or None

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


_reaching_inputs, _reaching_result = reaching_inputs_json, reaching_result_json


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


_counterexample, _lyapunov = counterexample_json, lyapunov_json


def _closed_loop_json(loop) -> dict | None:
    if loop is None:
        return None
    return {"F1": _qs(loop.F1.coeffs), "F2": _qs(loop.F2.coeffs), "degree": loop.degree,
            "leading_bounds": _qs(loop.leading_bounds)}


def _vertices_json(seg) -> list | None:
    if seg is None:
        return None
    return [{"label": v.label, "num": _qs(v.num.coeffs), "den": _qs(v.den.coeffs), "hurwitz": v.hurwitz}
            for v in seg.vertices]


def _segments_json(seg) -> list | None:
    if seg is None:
        return None
    return [{"label": r.label, "hurwitz": r.decision.hurwitz, "reason": r.decision.reason,
             "unstable_lambda": None if r.decision.unstable_lambda is None else _q(r.decision.unstable_lambda)}
            for r in seg.segments]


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
        "closed_loop": _closed_loop_json(loop),
        "vertices": _vertices_json(seg),
        "vertices_alone_pass": None if seg is None else seg.vertices_alone_pass,
        "segments": _segments_json(seg),
        "counterexample": _counterexample(cert.counterexample),
        "lyapunov": _lyapunov(cert.lyapunov),
        "reaching": _reaching_result(cert.reaching),
        "informative": {
            "note": INFORMATIVE_NOTE,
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


class CertificateUnreadable(ValueError):
    """A certificate file that is not (bounded, finite) JSON: ``dobsmc check`` exit code 2."""


def json_nesting_depth(text: str, limit: int = MAX_JSON_DEPTH) -> int:
    """The nesting depth of ``[`` and ``{`` in JSON text, counted without parsing.

    Brackets inside strings are skipped (with their escapes). The scan stops
    as soon as the depth exceeds ``limit`` and returns ``limit + 1``, so a
    hostile file costs one linear pass and no recursion.

    Parameters
    ----------
    text : str
        JSON text (need not be valid).
    limit : int
        Depth beyond which counting stops.

    Returns
    -------
    int
        The maximum depth, or ``limit + 1`` if it is larger than ``limit``.

    Examples
    --------
    >>> json_nesting_depth('{"a": [1, [2, "]]]"]]}')
    3
    >>> json_nesting_depth("[" * 100000, limit=64)
    65
    """
    depth = deepest = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > limit:
                    return limit + 1
        elif ch in "]}":
            depth -= 1
    return deepest


def _reject_constant(name: str) -> None:
    raise CertificateUnreadable(f"the JSON constant {name} is not allowed: every number must be finite")


def _float_literal(text: str) -> float:
    if len(text) > MAX_NUMBER_CHARS:
        raise CertificateUnreadable(f"a number literal of {len(text)} characters (at most {MAX_NUMBER_CHARS})")
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise CertificateUnreadable(f"the number {text[:40]} is not a finite float")
    return value


def _int_literal(text: str) -> int:
    if len(text) > MAX_NUMBER_CHARS:
        raise CertificateUnreadable(f"a number literal of {len(text)} characters (at most {MAX_NUMBER_CHARS})")
    return int(text)


def parse_certificate(text: str) -> Any:
    """Parse certificate JSON with its limits: nesting depth, finite numbers, bounded literals.

    Parameters
    ----------
    text : str
        The file's text.

    Returns
    -------
    object
        The parsed JSON value.

    Raises
    ------
    CertificateUnreadable
        Nesting deeper than :data:`MAX_JSON_DEPTH`, a ``NaN``/``Infinity``
        literal, a number that overflows a float or is longer than
        :data:`MAX_NUMBER_CHARS`, or text that is not JSON.

    Examples
    --------
    >>> parse_certificate('{"a": ["1/2"]}')
    {'a': ['1/2']}
    >>> parse_certificate('[NaN]')
    Traceback (most recent call last):
    ...
    verify.certificate.CertificateUnreadable: the JSON constant NaN is not allowed: every number must be finite
    """
    if json_nesting_depth(text) > MAX_JSON_DEPTH:
        raise CertificateUnreadable(f"nested deeper than {MAX_JSON_DEPTH} levels of [ and {{")
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_float_literal,
                          parse_int=_int_literal)
    except CertificateUnreadable:
        raise
    except (ValueError, RecursionError) as e:  # json.JSONDecodeError is a ValueError
        raise CertificateUnreadable(f"not JSON: {e}") from e


class _Malformed(ValueError):
    """A field of the certificate has the wrong type, shape or size."""


_RATIONAL_CHARS = frozenset("-/0123456789")
REACHING_METHOD = "sliding-mode reaching condition (verify.reaching)"
_REACHING_SUFFIX = " + sliding-mode reaching condition outside the layer"
_NOT_VERIFIED_KEYS = frozenset({"name", "type", "inputs", "inputs_sha256", "verdict", "certified", "method",
                                "reason", "counterexample"})
_ENTRY_KEYS = _NOT_VERIFIED_KEYS | {"closed_loop", "vertices", "vertices_alone_pass", "segments", "lyapunov",
                                    "reaching", "informative"}
_INPUT_KEYS = frozenset({"plant", "controller", "reaching", "dob", "margin", "samples", "seed", "lmi_margin"})
_REACHING_KEYS = frozenset({"surface", "integral", "switching_gain", "d_max", "eta", "output_bounds",
                            "error_bound", "switching", "boundary_layer", "initial_surface", "u_max", "lpf_tau",
                            "nominal"})
_DOCUMENT_KEYS = frozenset({"format", "dobsmc_version", "study", "certificates", "sha256"})
_INFORMATIVE_FLOATS = ("sampled_max_real_root_on_segments", "stability_margin_estimate",
                       "falsification_max_real_part")


def _keys(value: Any, allowed: frozenset, field: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _Malformed(f"{field}: must be an object, got {type(value).__name__}")
    extra = sorted(set(value) - allowed)
    missing = sorted(allowed - set(value))
    if extra or missing:
        raise _Malformed(f"{field}: " + "; ".join(
            ([f"unknown keys {extra} (not re-provable, so not allowed)"] if extra else [])
            + ([f"missing keys {missing}"] if missing else [])))
    return value


def _rational(value: Any, field: str) -> Fraction:
    if not isinstance(value, str):
        raise _Malformed(f"{field}: must be a rational string like \"811/5000\", got {type(value).__name__}")
    if len(value) > MAX_NUMBER_CHARS:
        raise _Malformed(f"{field}: a number of {len(value)} characters (at most {MAX_NUMBER_CHARS})")
    if not value or not set(value) <= _RATIONAL_CHARS:
        raise _Malformed(f"{field}: {value[:40]!r} is not a rational string \"p\" or \"p/q\"")
    try:
        x = Fraction(value)
    except (ValueError, ZeroDivisionError) as e:  # Fraction("p/0") and malformed text: documented failures
        raise _Malformed(f"{field}: {value[:40]!r} is not a rational string: {e}") from e
    if str(x) != value:
        raise _Malformed(f"{field}: {value[:40]!r} is not in lowest terms (expected {str(x)[:40]!r})")
    return x


def _rationals(value: Any, field: str) -> list[Fraction]:
    if not isinstance(value, list):
        raise _Malformed(f"{field}: must be a list of rational strings, got {type(value).__name__}")
    return [_rational(v, f"{field}[{i}]") for i, v in enumerate(value)]


def _opt_rational(value: Any, field: str) -> Fraction | None:
    return None if value is None else _rational(value, field)


def _poly(values: Any, field: str) -> Poly:
    return Poly(_rationals(values, field), field)


def _text(value: Any, field: str) -> str:
    if not isinstance(value, str):
        raise _Malformed(f"{field}: must be a string, got {type(value).__name__}")
    return value


def _count(value: Any, field: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise _Malformed(f"{field}: must be an integer >= 0, got {value!r}"[:200])
    return value


def _finite_or_none(value: Any, field: str) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value \
            or value in (float("inf"), float("-inf")):
        raise _Malformed(f"{field}: must be a finite number or null")


def _plant(p: Any) -> IntervalPlant:
    p = _keys(p, frozenset({"num_lower", "num_upper", "den_lower", "den_upper"}), "inputs.plant")
    return IntervalPlant(
        IntervalPoly(_rationals(p["num_lower"], "inputs.plant.num_lower"),
                     _rationals(p["num_upper"], "inputs.plant.num_upper"), "plant.num",
                     leading_may_vanish=True),  # a numerator may lose degree (IntervalPlant)
        IntervalPoly(_rationals(p["den_lower"], "inputs.plant.den_lower"),
                     _rationals(p["den_upper"], "inputs.plant.den_upper"), "plant.den"))


def _reaching_spec(r: Any):
    from .certify import ReachingSpec

    r = _keys(r, _REACHING_KEYS, "inputs.reaching")
    if r["nominal"] != "box centre":
        raise _Malformed("inputs.reaching.nominal: must be \"box centre\"")
    f = "inputs.reaching."
    return ReachingSpec(_rationals(r["surface"], f + "surface"), _rational(r["integral"], f + "integral"),
                        _rational(r["switching_gain"], f + "switching_gain"), _rational(r["d_max"], f + "d_max"),
                        _rational(r["eta"], f + "eta"), _rationals(r["output_bounds"], f + "output_bounds"),
                        _opt_rational(r["error_bound"], f + "error_bound"), _text(r["switching"], f + "switching"),
                        _opt_rational(r["boundary_layer"], f + "boundary_layer"),
                        _opt_rational(r["initial_surface"], f + "initial_surface"),
                        _opt_rational(r["u_max"], f + "u_max"), _opt_rational(r["lpf_tau"], f + "lpf_tau"))


def _differs(recorded: Any, expected: Mapping[str, Any]) -> list[str]:
    if not isinstance(recorded, Mapping):
        return ["(the whole block)"]
    keys = set(recorded) | set(expected)
    return sorted(k for k in keys if recorded.get(k, ...) != expected.get(k, ...))


def _check_not_verified(entry: Mapping[str, Any], where: str) -> list[str]:
    problems = []
    _keys(entry, _NOT_VERIFIED_KEYS, where)
    name, kind = _text(entry["name"], "name"), _text(entry["type"], "type")
    _text(entry["reason"], "reason")
    if entry["inputs"] != {"controller": {"name": name, "type": kind}}:
        problems.append(f"{where}: a not-verified entry's inputs must be exactly its controller's name and type")
    if entry["verdict"] != Verdict.NOT_CERTIFIED.value or entry["certified"] is not False:
        problems.append(f"{where}: an entry without a method can only be not_certified")
    if entry["counterexample"] is not None:
        problems.append(f"{where}: a counterexample without a method")
    return problems


def _check_lyapunov_block(lyap: Any, inputs: Mapping[str, Any], plant: IntervalPlant, loop, where: str) -> list[str]:
    lmi = _opt_rational(inputs["lmi_margin"], "inputs.lmi_margin")
    if lmi is not None and lmi <= 0:
        raise _Malformed("inputs.lmi_margin: must be > 0")
    if lmi is None or loop is None:
        return [] if lyap is None else [f"{where}: a Lyapunov result without a Lyapunov search in the inputs "
                                        "(lmi_margin) or without a linear loop"]
    if lyap is None:
        return [f"{where}: inputs ask for a Lyapunov search (lmi_margin) but the result is missing"]
    if not isinstance(lyap, Mapping):
        raise _Malformed("lyapunov: must be an object or null")
    verdict = lyap.get("verdict")
    if verdict == Verdict.NOT_CERTIFIED.value:
        short = frozenset({"verdict", "reason", "P"})
        full = short | {"decay_rate", "margin", "solver", "solver_version", "solver_status", "vertex_count",
                        "margin_found"}
        _keys(lyap, short if set(lyap) == short else full, "lyapunov")
        _text(lyap["reason"], "lyapunov.reason")
        problems = []
        if lyap["P"] is not None or lyap.get("decay_rate") is not None:
            problems.append(f"{where}: a not-certified Lyapunov result carries P or a decay rate")
        if "margin" in lyap and _rational(lyap["margin"], "lyapunov.margin") != lmi:
            problems.append(f"{where}: the Lyapunov margin differs from inputs.lmi_margin")
        return problems
    if verdict != Verdict.CERTIFIED.value:
        return [f"{where}: Lyapunov verdict {str(verdict)[:40]!r}; only certified or not_certified"]
    _keys(lyap, frozenset({"verdict", "reason", "P", "decay_rate", "margin", "solver", "solver_version",
                           "solver_status", "vertex_count", "margin_found"}), "lyapunov")
    from .errors import VerifyError
    from .lyapunov import certified_reason, check_decay_rate, check_lyapunov, closed_loop_vertex_matrices

    for key in ("solver", "solver_version", "solver_status"):
        _text(lyap[key], f"lyapunov.{key}")
    _finite_or_none(lyap["margin_found"], "lyapunov.margin_found")
    P = lyap["P"]
    if P is None:
        return [f"{where}: a certified Lyapunov result without P"]
    if not isinstance(P, list) or not all(isinstance(row, list) for row in P):
        raise _Malformed("lyapunov.P: must be a list of rows")
    P = [_rationals(row, f"lyapunov.P[{i}]") for i, row in enumerate(P)]
    try:
        vertices = closed_loop_vertex_matrices(plant, loop.F2.coeffs, loop.F1.coeffs)
    except VerifyError as e:
        return [f"{where}: a certified Lyapunov result for a loop it does not apply to: {e}"]
    size = vertices.plant_states + vertices.controller_states
    if len(P) != size or any(len(row) != size for row in P):
        return [f"{where}: Lyapunov P is {len(P)}×{len(P[0]) if P else 0}; the loop's realization is {size}×{size}"]
    problems = []
    margin = _rational(lyap["margin"], "lyapunov.margin")
    if margin != lmi:
        problems.append(f"{where}: the Lyapunov margin differs from inputs.lmi_margin")
    if not check_lyapunov(vertices, P, margin):
        problems.append(f"{where}: the Lyapunov matrix P fails the exact re-check")
    if _count(lyap["vertex_count"], "lyapunov.vertex_count") != len(vertices.matrices):
        problems.append(f"{where}: Lyapunov vertex_count differs from the recomputed "
                        f"{len(vertices.matrices)} corners of the normalized box")
    decay = _opt_rational(lyap["decay_rate"], "lyapunov.decay_rate")
    if decay is not None and not check_decay_rate(vertices, P, decay):
        problems.append(f"{where}: the Lyapunov decay rate fails the exact re-check (AᵀP + PA + γP ≺ 0)")
    if lyap["reason"] != certified_reason(len(vertices.matrices), decay, True):
        problems.append(f"{where}: the Lyapunov reason differs from what the recomputed result states")
    return problems


def _check_counterexample(cx: Any, plant: IntervalPlant, loop, margin: Fraction, where: str) -> list[str]:
    import numpy as np

    cx = _keys(cx, frozenset({"num", "den", "root", "source", "lambda"}), "counterexample")
    num, den = _poly(cx["num"], "counterexample.num"), _poly(cx["den"], "counterexample.den")
    _text(cx["source"], "counterexample.source")
    _opt_rational(cx["lambda"], "counterexample.lambda")
    root = cx["root"]
    if not isinstance(root, list) or len(root) != 2:
        raise _Malformed("counterexample.root: must be [re, im]")
    for i, x in enumerate(root):
        _finite_or_none(x, f"counterexample.root[{i}]")
        if x is None:
            raise _Malformed(f"counterexample.root[{i}]: must be a number")
    if not (plant.num.contains(num) and plant.den.contains(den)):
        return [f"{where}: the counterexample plant is not inside the box"]
    delta = loop.delta(num, den)
    if is_hurwitz(shift(delta, margin)):
        return [f"{where}: the counterexample's closed loop is stable (exact Routh)"]
    roots = np.roots([float(c) for c in delta.coeffs])
    z = complex(root[0], root[1])
    if roots.size == 0 or np.min(np.abs(roots - z)) > 1e-6 * (1 + abs(z)):
        return [f"{where}: the counterexample's root {z:.6g} is not a root of its closed loop"]
    return []


def _check_entry(entry: Any, where: str) -> list[str]:
    if not isinstance(entry, Mapping):
        raise _Malformed("must be an object")
    if entry.get("inputs_sha256") != sha256_of(entry.get("inputs")):
        return [f"{where}: inputs_sha256 does not match the inputs"]
    try:
        verdict = Verdict(entry.get("verdict"))
    except ValueError as e:  # Verdict(value): not a member of the enum
        raise _Malformed(f"verdict: {e}") from e
    if entry.get("method") is None:
        return _check_not_verified(entry, where)
    _keys(entry, _ENTRY_KEYS, "entry")
    problems: list[str] = []
    if entry["certified"] is not verdict.is_certified:
        problems.append(f"{where}: 'certified' does not follow from the verdict")
    inputs = _keys(entry["inputs"], _INPUT_KEYS, "inputs")
    name, kind = _text(entry["name"], "name"), _text(entry["type"], "type")
    method, reason = _text(entry["method"], "method"), _text(entry["reason"], "reason")
    plant = _plant(inputs["plant"])
    margin = _rational(inputs["margin"], "inputs.margin")
    if margin < 0:
        raise _Malformed("inputs.margin: must be >= 0")
    _count(inputs["samples"], "inputs.samples"), _count(inputs["seed"], "inputs.seed")

    redone = None
    if inputs["reaching"] is not None:
        redone = _reaching_spec(inputs["reaching"]).decide(plant)
        differ = _differs(entry["reaching"], _reaching_result(redone))
        if differ:
            problems.append(f"{where}: the reaching-condition result differs from the exact recomputation "
                            f"({', '.join(differ)})")
    elif entry["reaching"] is not None:
        problems.append(f"{where}: a reaching result without reaching inputs")

    c = inputs["controller"]
    linear = isinstance(c, Mapping) and "num" in c
    c = _keys(c, frozenset({"name", "type", "num", "den", "description"} if linear else {"name", "type"}),
              "inputs.controller")
    if c["name"] != name or c["type"] != kind:
        problems.append(f"{where}: the entry's name or type differs from its inputs' controller")
    info = _keys(entry["informative"], frozenset({"note", *_INFORMATIVE_FLOATS, "falsification_samples",
                                                  "timings_s"}), "informative")
    if info["note"] != INFORMATIVE_NOTE:
        problems.append(f"{where}: informative.note must say the numbers are not part of the proof")
    for key in _INFORMATIVE_FLOATS:
        _finite_or_none(info[key], f"informative.{key}")
    timings = info["timings_s"]
    if not isinstance(timings, Mapping):
        raise _Malformed("informative.timings_s: must be an object")
    for k, v in timings.items():
        _finite_or_none(v, f"informative.timings_s.{k}")

    if not linear:
        if redone is None:
            return problems + [f"{where}: neither a linear controller nor a reaching condition"]
        for key in ("closed_loop", "vertices", "vertices_alone_pass", "segments", "counterexample", "lyapunov"):
            if entry[key] is not None:
                problems.append(f"{where}: {key} without a linear controller")
        if inputs["dob"] is not None:
            problems.append(f"{where}: a DOB without a linear loop")
        if any(info[k] is not None for k in (*_INFORMATIVE_FLOATS, "falsification_samples")):
            problems.append(f"{where}: informative loop figures without a linear loop")
        if verdict is not redone.verdict or method != REACHING_METHOD or reason != redone.reason:
            problems.append(f"{where}: verdict, method or reason differ from the recomputed reaching condition")
        return problems

    controller = LinearController(_poly(c["num"], "inputs.controller.num"), _poly(c["den"], "inputs.controller.den"),
                                  kind, _text(c["description"], "inputs.controller.description"))
    d = inputs["dob"]
    dob = None
    if d is not None:
        d = _keys(d, frozenset({"pn_num", "pn_den", "q_num", "q_den"}), "inputs.dob")
        dob = DisturbanceObserver(*(_poly(d[k], f"inputs.dob.{k}") for k in ("pn_num", "pn_den", "q_num", "q_den")))
    loop = closed_loop(plant, controller, dob=dob)
    differ = _differs(entry["closed_loop"], _closed_loop_json(loop))
    if differ:
        problems.append(f"{where}: the closed loop differs from its recomputation ({', '.join(differ)})")
    try:
        analysis, seg_error = decide_segments(loop, margin=margin), None
        expected_method = analysis.method
    except EdgeTheoremLimit as e:  # what certify reports as "not run"; anything else is a problem or a bug
        analysis, seg_error, expected_method = None, str(e), EDGE_THEOREM_NOT_RUN
    if redone is not None:
        expected_method += _REACHING_SUFFIX
    if method != expected_method:
        problems.append(f"{where}: method differs from the recomputed one ({expected_method!r})")
    if entry["segments"] != _segments_json(analysis):
        problems.append(f"{where}: per-segment results differ from the exact recomputation")
    if entry["vertices"] != _vertices_json(analysis):
        problems.append(f"{where}: per-vertex results differ from the exact recomputation")
    if entry["vertices_alone_pass"] is not (None if analysis is None else analysis.vertices_alone_pass):
        problems.append(f"{where}: vertices_alone_pass differs from the recomputation")
    if info["falsification_samples"] is not None:
        _count(info["falsification_samples"], "informative.falsification_samples")

    cx = entry["counterexample"]
    if verdict is Verdict.COUNTEREXAMPLE:
        if cx is None:
            problems.append(f"{where}: verdict counterexample without a counterexample")
        else:
            problems += _check_counterexample(cx, plant, loop, margin, where)
    elif cx is not None:
        problems.append(f"{where}: a counterexample with verdict {verdict.value}")
    if verdict is Verdict.CERTIFIED:
        if analysis is None or analysis.verdict is not Verdict.CERTIFIED:
            problems.append(f"{where}: certified, but the exact recomputation does not certify"
                            + (f" ({seg_error})" if seg_error else ""))
        elif redone is not None and not redone.verdict.is_certified:
            problems.append(f"{where}: certified, but the reaching condition does not hold")
        else:
            core = analysis.reason + " (exact)" + ("" if redone is None else f"; reaching: {redone.reason}")
            if not (reason == core or reason.startswith(core + " — ")
                    or reason.startswith(core + "; reaching condition not checked: ")):
                problems.append(f"{where}: the reason differs from what the recomputed result states")
    problems += _check_lyapunov_block(entry["lyapunov"], inputs, plant, loop, where)
    return problems


#: Largest certificate file read, in bytes.
MAX_CERTIFICATE_BYTES = 64 * 2**20


def load_certificate(path: str | Path) -> Any:
    """Read and parse a certificate file with its limits (:func:`parse_certificate`).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    object
        The parsed JSON value (a dict for a certificate).

    Raises
    ------
    OSError
        If the file cannot be read.
    CertificateUnreadable
        If it is larger than :data:`MAX_CERTIFICATE_BYTES`, not UTF-8, or not
        bounded, finite JSON.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        raw = fh.read(MAX_CERTIFICATE_BYTES + 1)
    if len(raw) > MAX_CERTIFICATE_BYTES:
        raise CertificateUnreadable(f"larger than {MAX_CERTIFICATE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise CertificateUnreadable(f"not UTF-8 text: {e}") from e
    return parse_certificate(text)


def check_certificate(source: str | Path | Mapping[str, Any]) -> CheckResult:
    """Re-verify a certificate file (or its parsed JSON) from its own contents.

    Every field is re-proved or the file is invalid: the digests; the exact
    key set of the document, of every entry and of its inputs (a field that
    cannot be re-proved may not be recorded); unique entry names matching
    their inputs; the closed loop (``F1``, ``F2``, degree,
    ``leading_bounds``), every vertex and segment result, the method, the
    verdict and the reason of a certified entry; a counterexample (inside the
    box, exact Routh, its root); the reaching-condition result field by field
    (needed gain, mismatch, surface polynomial and its Hurwitz property,
    time bound, saturation figures); a Lyapunov ``P`` (present, of the
    loop's dimension, exact LDLᵀ) and its decay rate. ``informative``
    numbers are type-checked only (finite or null) and say so.

    Parameters
    ----------
    source : str, Path or mapping
        A path to ``certificate.json``, or the parsed document.

    Returns
    -------
    CheckResult
        ``valid`` is False for any mismatch, malformed content or failed
        re-check; ``problems`` says what, one line each.

    Raises
    ------
    OSError
        If the file cannot be read.
    CertificateUnreadable
        (a ``ValueError``) If it is not bounded, finite JSON
        (:func:`parse_certificate`).
    """
    document = load_certificate(source) if isinstance(source, (str, Path)) else source
    if not isinstance(document, Mapping):
        return CheckResult(False, ("the certificate must be a JSON object",), ())
    problems: list[str] = []
    checked: list[str] = []
    try:
        body = {k: v for k, v in document.items() if k != "sha256"}
        if document.get("format") != FORMAT:
            problems.append(f"format is {str(document.get('format'))[:60]!r}, expected {FORMAT!r}")
        if document.get("sha256") != sha256_of(body):
            problems.append("sha256 does not match the file's contents (altered?)")
        extra = sorted(str(k)[:40] for k in set(document) - _DOCUMENT_KEYS)
        if extra:
            problems.append(f"unknown top-level keys {extra} (not re-provable, so not allowed)")
        for key in ("dobsmc_version", "study"):
            if not isinstance(document.get(key), str):
                problems.append(f"{key}: must be a string")
    except (ValueError, TypeError, RecursionError) as e:  # canonical JSON of a caller's mapping: json.dumps's failures
        return CheckResult(False, (f"malformed: {str(e)[:200]}",), ())
    entries = document.get("certificates")
    if not isinstance(entries, list) or not entries:
        problems.append("certificates: must be a non-empty list")
        entries = []
    names: dict[str, int] = {}
    for i, entry in enumerate(entries):
        where = f"certificates[{i}]"
        try:
            if isinstance(entry, Mapping):
                name = entry.get("name")
                where = f"certificates[{i}] ({str(name)[:60]})"
                if isinstance(name, str):
                    if name in names:
                        problems.append(f"{where}: duplicate name (also certificates[{names[name]}]); names "
                                        "must be unique")
                    names.setdefault(name, i)
            problems += _check_entry(entry, where)
            checked.append(f"{str(entry.get('name'))[:60]}: {str(entry.get('verdict'))[:40]}")
        except (_Malformed, DobsmcError, RecursionError) as e:  # a malformed field, or inputs dobsmc refuses
            detail = " ".join(str(e).split())[:300]
            problems.append(f"{where}: malformed or inconsistent: {detail}")
    return CheckResult(not problems, tuple(problems), tuple(checked))
