"""The re-check of a certificate file: every recorded field re-proved from the file alone.

:func:`check_certificate` re-verifies with verify's own exact code and no
design synthesis: it checks both digests (so a file altered in any number
fails), rebuilds the loop from the inputs, recomputes ``F1``, ``F2`` and
every vertex and segment decision exactly and compares them with the file,
re-checks a counterexample (inside the box, exact Routh of
``δ(s − margin)`` fails), the reaching-condition result, and a Lyapunov
``P`` (:mod:`verify.certificate.lyapunov`), and checks that the
verdict follows from the results.

Every recorded field is re-proved or the file is invalid: the key sets are
exact (a field check cannot re-prove may not be recorded), every derived
field is compared with its recomputation (closed loop with
``leading_bounds``, vertex and segment results, method, the reason of a
certified entry, the whole reaching result), entry names are unique and
match their inputs. Only the ``informative`` block (labelled so) and the
solver's provenance strings are not claims; they are type-checked.
Malformed content is reported as one-line problems, never an exception.
Assumes the document was read with the limits of
:mod:`verify.certificate.reader`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Mapping

from design.plant.interval_plant import IntervalPlant

from verify.certify import EDGE_THEOREM_NOT_RUN
from verify.digital.certify import CONTINUOUS_SCOPE
from verify.errors import DobsmcError, EdgeTheoremLimit
from verify.robust.closed_loop import DisturbanceObserver, LinearController, closed_loop, shift
from verify.robust.routh import is_hurwitz
from verify.robust.segments import decide_segments
from verify.verdict import Verdict
from .controller import entry_loop
from .digital import check_digital_block
from .fields import (
    Malformed, count, differs, exact_keys, finite_or_none, interval_plant, optional_rational, polynomial,
    rational, reaching_spec, text,
)
from .lyapunov import check_lyapunov_block
from .reader import load_certificate
from .writer import (
    FORMAT, INFORMATIVE_NOTE, closed_loop_json, reaching_result_json, segments_json, sha256_of, vertices_json,
)

__all__ = ["CheckResult", "check_certificate", "REACHING_METHOD"]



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
        One line per entry: ``"name: verdict (continuous-time loop; re-proved: …)"`` and, with a digital
        block, ``"; digital loop at h = …: verdict (re-proved: …; informative figures not checked)"``.
    """

    valid: bool
    problems: tuple[str, ...]
    checked: tuple[str, ...]


REACHING_METHOD = "sliding-mode reaching condition (verify.reaching)"
_REACHING_SUFFIX = " + sliding-mode reaching condition outside the layer"
_NOT_VERIFIED_KEYS = frozenset({"name", "type", "inputs", "inputs_sha256", "verdict", "certified", "method",
                                "reason", "counterexample"})
_ENTRY_KEYS = _NOT_VERIFIED_KEYS | {"closed_loop", "vertices", "vertices_alone_pass", "segments", "lyapunov",
                                    "reaching", "informative"}
_INPUT_KEYS = frozenset({"plant", "controller", "reaching", "dob", "margin", "samples", "seed", "lmi_margin"})
_DOCUMENT_KEYS = frozenset({"format", "dobsmc_version", "study", "certificates", "sha256"})
_INFORMATIVE_FLOATS = ("sampled_max_real_root_on_segments", "stability_margin_estimate",
                       "falsification_max_real_part")


def _check_not_verified(entry: Mapping[str, Any], where: str) -> list[str]:
    problems = []
    exact_keys(entry, _NOT_VERIFIED_KEYS, where)
    name, kind = text(entry["name"], "name"), text(entry["type"], "type")
    text(entry["reason"], "reason")
    if entry["inputs"] != {"controller": {"name": name, "type": kind}}:
        problems.append(f"{where}: a not-verified entry's inputs must be exactly its controller's name and type")
    if entry["verdict"] != Verdict.NOT_CERTIFIED.value or entry["certified"] is not False:
        problems.append(f"{where}: an entry without a method can only be not_certified")
    if entry["counterexample"] is not None:
        problems.append(f"{where}: a counterexample without a method")
    return problems


def _check_counterexample(cx: Any, plant: IntervalPlant, loop, margin: Fraction, where: str) -> list[str]:
    import numpy as np

    cx = exact_keys(cx, frozenset({"num", "den", "root", "source", "lambda"}), "counterexample")
    num, den = polynomial(cx["num"], "counterexample.num"), polynomial(cx["den"], "counterexample.den")
    text(cx["source"], "counterexample.source")
    optional_rational(cx["lambda"], "counterexample.lambda")
    root = cx["root"]
    if not isinstance(root, list) or len(root) != 2:
        raise Malformed("counterexample.root: must be [re, im]")
    for i, x in enumerate(root):
        finite_or_none(x, f"counterexample.root[{i}]")
        if x is None:
            raise Malformed(f"counterexample.root[{i}]: must be a number")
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


def _check_entry(entry: Any, where: str) -> tuple[list[str], str]:
    """The problems of one entry, and what its digital block's re-check re-proved ("" without one)."""
    if not isinstance(entry, Mapping):
        raise Malformed("must be an object")
    # the loop each verdict is about: the entry's own is the continuous-time loop; "digital" is the loop
    # at the sample time, re-checked by its own rules (verify.certificate.digital)
    entry = dict(entry)
    scoped: list[str] = []
    reproved = ""
    if "scope" in entry and entry.pop("scope") != CONTINUOUS_SCOPE:
        scoped.append(f"{where}: an entry's scope must be {CONTINUOUS_SCOPE!r}")
    if "digital" in entry:
        digital = entry.pop("digital")
        # the digital block is bound to this entry: its law and DOB are rebuilt from the entry's own inputs
        # (the controller parameters, which _check_continuous_entry binds to the entry's Nc/Dc)
        digital_check = check_digital_block(digital, where, entry_loop(entry.get("inputs"), entry.get("type")))
        scoped += digital_check.problems
        reproved = digital_check.reproved
        # both verdicts are about the same family: a digital block proved on another box is not this entry's
        own, theirs = entry.get("inputs"), digital.get("inputs") if isinstance(digital, Mapping) else None
        if isinstance(own, Mapping) and "plant" in own and isinstance(theirs, Mapping) \
                and theirs.get("plant") != own["plant"]:
            scoped.append(f"{where}: digital.inputs.plant is not the entry's plant box")
    return scoped + _check_continuous_entry(entry, where), reproved


def _continuous_reproved(entry: Mapping[str, Any]) -> str:
    """What the re-check of an entry's continuous-time part re-proves, for the summary line."""
    if entry.get("method") is None:
        return "not verified; nothing claimed"
    parts = []
    if entry.get("closed_loop") is not None:
        parts.append("closed loop, vertex and segment decisions exact")
    if entry.get("reaching") is not None:
        parts.append("reaching condition")
    if isinstance(entry.get("lyapunov"), Mapping) and entry["lyapunov"].get("P") is not None:
        parts.append("Lyapunov P exact")
    return "re-proved: " + ", ".join(parts + ["method, verdict, reason"])


def _check_continuous_entry(entry: Mapping[str, Any], where: str) -> list[str]:
    if entry.get("inputs_sha256") != sha256_of(entry.get("inputs")):
        return [f"{where}: inputs_sha256 does not match the inputs"]
    try:
        verdict = Verdict(entry.get("verdict"))
    except ValueError as e:  # Verdict(value): not a member of the enum
        raise Malformed(f"verdict: {e}") from e
    if entry.get("method") is None:
        return _check_not_verified(entry, where)
    exact_keys(entry, _ENTRY_KEYS, "entry")
    problems: list[str] = []
    if entry["certified"] is not verdict.is_certified:
        problems.append(f"{where}: 'certified' does not follow from the verdict")
    inputs = exact_keys(entry["inputs"], _INPUT_KEYS, "inputs")
    name, kind = text(entry["name"], "name"), text(entry["type"], "type")
    method, reason = text(entry["method"], "method"), text(entry["reason"], "reason")
    plant = interval_plant(inputs["plant"])
    margin = rational(inputs["margin"], "inputs.margin")
    if margin < 0:
        raise Malformed("inputs.margin: must be >= 0")
    count(inputs["samples"], "inputs.samples"), count(inputs["seed"], "inputs.seed")

    redone = None
    if inputs["reaching"] is not None:
        redone = reaching_spec(inputs["reaching"]).decide(plant)
        differ = differs(entry["reaching"], reaching_result_json(redone))
        if differ:
            problems.append(f"{where}: the reaching-condition result differs from the exact recomputation "
                            f"({', '.join(differ)})")
    elif entry["reaching"] is not None:
        problems.append(f"{where}: a reaching result without reaching inputs")

    c = inputs["controller"]
    linear = isinstance(c, Mapping) and "num" in c
    c = exact_keys(c, frozenset({"name", "type", "num", "den", "description", "parameters"} if linear
                                else {"name", "type"}), "inputs.controller")
    if c["name"] != name or c["type"] != kind:
        problems.append(f"{where}: the entry's name or type differs from its inputs' controller")
    info = exact_keys(entry["informative"], frozenset({"note", *_INFORMATIVE_FLOATS, "falsification_samples",
                                                  "timings_s"}), "informative")
    if info["note"] != INFORMATIVE_NOTE:
        problems.append(f"{where}: informative.note must say the numbers are not part of the proof")
    for key in _INFORMATIVE_FLOATS:
        finite_or_none(info[key], f"informative.{key}")
    timings = info["timings_s"]
    if not isinstance(timings, Mapping):
        raise Malformed("informative.timings_s: must be an object")
    for k, v in timings.items():
        finite_or_none(v, f"informative.timings_s.{k}")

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

    controller = LinearController(polynomial(c["num"], "inputs.controller.num"), polynomial(c["den"], "inputs.controller.den"),
                                  kind, text(c["description"], "inputs.controller.description"))
    if c["parameters"] is not None:
        # the parameters the digital law is rebuilt from must give this loop's Nc/Dc
        rebuilt = entry_loop(inputs, kind).linear
        differ = [k for k in ("num", "den", "description") if getattr(rebuilt, k) != getattr(controller, k)]
        if differ:
            problems.append(f"{where}: inputs.controller.parameters do not give the entry's controller "
                            f"({', '.join(differ)} differ)")
    d = inputs["dob"]
    dob = None
    if d is not None:
        d = exact_keys(d, frozenset({"pn_num", "pn_den", "q_num", "q_den"}), "inputs.dob")
        dob = DisturbanceObserver(*(polynomial(d[k], f"inputs.dob.{k}") for k in ("pn_num", "pn_den", "q_num", "q_den")))
    loop = closed_loop(plant, controller, dob=dob)
    differ = differs(entry["closed_loop"], closed_loop_json(loop))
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
    if entry["segments"] != segments_json(analysis):
        problems.append(f"{where}: per-segment results differ from the exact recomputation")
    if entry["vertices"] != vertices_json(analysis):
        problems.append(f"{where}: per-vertex results differ from the exact recomputation")
    if entry["vertices_alone_pass"] is not (None if analysis is None else analysis.vertices_alone_pass):
        problems.append(f"{where}: vertices_alone_pass differs from the recomputation")
    if info["falsification_samples"] is not None:
        count(info["falsification_samples"], "informative.falsification_samples")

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
    problems += check_lyapunov_block(entry["lyapunov"], inputs, plant, loop, where)
    return problems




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
    sample_times: dict[str, str] = {}  # a study has one sample time: every digital block is at it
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
            entry_problems, digital_reproved = _check_entry(entry, where)
            problems += entry_problems
            line = (f"{str(entry.get('name'))[:60]}: {Verdict.words(entry.get('verdict'))[:40]} ({CONTINUOUS_SCOPE}; "
                    f"{_continuous_reproved(entry)})")
            digital = entry.get("digital")
            if isinstance(digital, Mapping):
                line += (f"; {str(digital.get('scope'))[:60]}: {Verdict.words(digital.get('verdict'))[:40]} "
                         f"({digital_reproved})")
                inputs = digital.get("inputs")
                if isinstance(inputs, Mapping):
                    sample_times.setdefault(str(inputs.get("sample_time"))[:40], where)
            checked.append(line)
        except (Malformed, DobsmcError, RecursionError) as e:  # a malformed field, or inputs dobsmc refuses
            detail = " ".join(str(e).split())[:300]
            problems.append(f"{where}: malformed or inconsistent: {detail}")
    if len(sample_times) > 1:
        problems.append(f"digital blocks at different sample times {sorted(sample_times)} "
                        f"({', '.join(sample_times.values())}); a study's digital loops share its one sample time")
    return CheckResult(not problems, tuple(problems), tuple(checked))
