"""The digital-loop block of a certificate entry: its JSON, and its re-check from the file alone.

Each entry of ``certificate.json`` may carry ``"digital"``: the verdict on
the digital loop at the study's sample time (:mod:`verify.digital.certify`), with
the exact inputs it was decided from (plant box, the controller's discrete
law, DOB, ``h``) and what proves it.

The block is bound to its own entry: the re-check rebuilds the discrete law
and the DOB from the *entry's* inputs (:func:`verify.certificate.controller.entry_loop`:
the controller parameters that also give the entry's ``Nc/Dc``), and refuses
a block whose ``inputs.law``, ``inputs.dob`` or ``inputs.plant`` differ from
them — a block proved for another controller is not this entry's.

Every text field is re-derived, or informative:

* ``scope`` is :func:`verify.digital.certify.digital_scope` of ``h``;
* ``method`` follows from the verdict and the proof kind (:data:`PROOF_KINDS`);
* ``reason`` is :func:`digital_reason` of (verdict, method, ``h``, the
  counterexample, the proof, the rebuilt law's reason) — the re-check
  recomputes it and compares;
* ``inputs.law.description`` is the rebuilt law's;
* ``informative.members_tested`` is recomputed
  (:func:`verify.digital.falsify.digital_member_count`); the other
  ``informative`` figures (largest ``|z|``, worst member, solver status and
  margin, timings, and the search's own sentence ``search_reason``) are
  labelled :data:`DIGITAL_NOTE` and only type-checked.

What proves each verdict:

* ``certified`` — the block's proof, by its ``method`` (:data:`PROOF_KINDS`):
  the clock-dependent Lyapunov nodes ``P_0 … P_K`` (rationals, key
  ``lyapunov``); the re-check rebuilds the flow matrices at every corner of
  the normalized box and the jump from the inputs
  (:func:`verify.digital.clock_dependent.box_flows`) and re-runs the exact LDLᵀ test
  (:func:`verify.digital.clock_dependent.check_clock_lyapunov`);
* ``counterexample`` — a plant of the box; the re-check confirms it lies in
  the box and recomputes its monodromy's spectral radius (floating point:
  ``e^{Fh}`` is not rational), which must be ``>= 1 + SCHUR_TOLERANCE`` and
  agree with the recorded ``|z|``;
* ``not_certified`` — nothing is claimed, so no proof may be recorded.

A new proof kind is one more :class:`ProofKind` in :data:`PROOF_KINDS` (its
method, the block key of its proof, its exact re-check and the sentence of
its certified reason) and its key in the block.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Mapping

# _q, _qs, _f: the short names the serializers below read best with
from design.plant.interval_plant import IntervalPlant

from verify.digital.certify import FALSIFICATION_METHOD, SUBDIVISION_METHOD, DigitalCertificate, digital_scope
from verify.digital.clock_dependent import METHOD, box_flows, check_clock_lyapunov
from verify.digital.enclosure import PRECISION, affine_flow, contraction_failure, instability_proven
from verify.digital.subdivision import box_of_path, covering_failure, member_scale, proof_summary
from verify.digital.falsify import SCHUR_TOLERANCE, DigitalCounterexample, digital_member_count
from verify.digital.loop import DigitalLaw, hybrid_loop, spectral_radius
from verify.errors import VerifyError
from verify.robust.observer import DisturbanceObserver
from verify.verdict import NotApplicable, Verdict
from .canonical import finite_float as _f, rational_string as _q, rational_strings as _qs, sha256_of
from .controller import EntryLoop
from .fields import (
    Malformed, count, exact_keys, finite_or_none, interval_plant, optional_rational, polynomial, rational,
    rationals, text,
)

__all__ = ["digital_json", "check_digital_block", "digital_reason", "DigitalCheck", "ProofKind", "PROOF_KINDS",
           "DIGITAL_NOTE"]

#: What the informative block of a digital entry is.
DIGITAL_NOTE = "informative figures of the search; not part of the proof"

_LAW_KEYS = frozenset({"kind", "gains", "slope", "model_num", "model_den", "lpf_tau", "description"})
_INPUT_KEYS = frozenset({"plant", "sample_time", "law", "dob", "samples", "seed", "pieces"})
_INFO_KEYS = frozenset({"note", "members_tested", "max_modulus", "worst_source", "solver_status", "margin_found",
                        "timings_s", "search_reason"})


@dataclass(frozen=True, slots=True)
class ProofKind:
    """One way a digital block proves ``certified``: its method, where its proof sits, how it is re-proved.

    Attributes
    ----------
    method : str
        The block's ``method`` when this proof certifies it.
    key : str
        The block key holding the proof (null unless this kind certifies).
    name : str
        What the proof is, for reasons ("a clock-dependent Lyapunov function").
    check : callable
        ``check(proof, law, plant, h, dob) -> list of str``: the problems of
        the recorded proof, re-proved exactly from the block's inputs (raises
        :class:`verify.certificate.fields.Malformed` for a malformed proof).
    summary : callable
        ``summary(proof) -> str``: the certified reason's sentence, from the
        proof's re-proved fields.
    json : callable
        ``json(certificate) -> dict``: the writer's record of the proof
        (from the :class:`verify.digital.certify.DigitalCertificate`).
    partial : bool
        The proof is also recorded, and re-proved, when the verdict is
        ``not_certified`` (what was proven before the budget ran out).
    reproof : str
        How ``check`` re-proves it, for its summary.
    """

    method: str
    key: str
    name: str
    check: Callable[..., list[str]]
    summary: Callable[[Mapping[str, Any]], str]
    json: Callable[[Any], dict]
    partial: bool = False
    reproof: str = "re-checked exactly"


def _clock_json(c) -> dict:
    sd = c.sampled_data
    return {"pieces": sd.pieces, "vertex_count": sd.vertex_count,
            "nodes": [[_qs(row) for row in P] for P in sd.nodes]}


def _clock_summary(lyap: Mapping[str, Any]) -> str:
    return (f"a clock-dependent Lyapunov function with {lyap['pieces']} linear piece(s) over each sample, "
            f"re-checked exactly at all {lyap['vertex_count']} corners of the normalized coefficient box")


def _clock_check(lyap: Any, law: DigitalLaw, plant: IntervalPlant, h: Fraction,
                 dob: DisturbanceObserver | None) -> list[str]:
    lyap = exact_keys(lyap, frozenset({"pieces", "vertex_count", "nodes"}), "digital.lyapunov")
    nodes_raw = lyap["nodes"]
    if not isinstance(nodes_raw, list) or len(nodes_raw) < 2:
        raise Malformed("digital.lyapunov.nodes: must be a list of at least two matrices")
    nodes = []
    for i, P in enumerate(nodes_raw):
        if not isinstance(P, list):
            raise Malformed(f"digital.lyapunov.nodes[{i}]: must be a matrix")
        nodes.append(tuple(tuple(rationals(row, f"digital.lyapunov.nodes[{i}]")) for row in P))
    problems = []
    if lyap["pieces"] != len(nodes) - 1:
        problems.append("digital.lyapunov.pieces must be the number of nodes minus one")
    flows, jump = box_flows(law, plant, h, dob=dob)
    if lyap["vertex_count"] != len(flows):
        problems.append(f"digital.lyapunov.vertex_count is not the number of box corners ({len(flows)})")
    failure = check_clock_lyapunov(flows, jump, h, nodes)
    if failure is not None:
        problems.append(f"the digital loop's Lyapunov certificate fails the exact re-check: {failure}")
    return problems


_SUBDIVISION_KEYS = frozenset({"coordinates", "precision", "leaves", "open", "uncovered"})
_LEAF_KEYS = frozenset({"path", "excluded", "form"})


def _subdivision_json(c) -> dict:
    sub = c.subdivision
    flow = affine_flow(c.law, c.plant, c.sample_time, dob=c.dob)
    record = {"coordinates": list(flow.names), "precision": PRECISION,
              "leaves": [{"path": b.path, "excluded": b.excluded,
                          "form": None if b.form is None else [_qs(Fraction(x) for x in row) for row in b.form]}
                         for b in sub.leaves],
              "open": [b.path for b in sub.open]}
    record["uncovered"] = _q(_uncovered(record, flow.lower, flow.upper))
    return record


def _leaf_counts(proof: Mapping[str, Any]) -> tuple[int, int]:
    excluded = sum(1 for leaf in proof["leaves"] if leaf["excluded"] is True)
    return len(proof["leaves"]) - excluded, excluded


def _uncovered(proof: Mapping[str, Any], lower, upper) -> Fraction:
    """The share of the normalized box's volume in the open sub-boxes, exact."""
    total = Fraction(0)
    for path in proof["open"]:
        lo, hi = box_of_path(lower, upper, path)
        v = Fraction(1)
        for a, b, A, B in zip(lo, hi, lower, upper):
            if B > A:
                v *= (b - a) / (B - A)
        total += v
    return total


def _subdivision_summary(proof: Mapping[str, Any]) -> str:
    proven, excluded = _leaf_counts(proof)
    summary = proof_summary(proven, excluded, len(proof["open"]), float(Fraction(proof["uncovered"])))
    return summary if not proof["open"] else f"the proof's budget ran out: {summary}"


def _subdivision_check(proof: Any, law: DigitalLaw, plant: IntervalPlant, h: Fraction,
                       dob: DisturbanceObserver | None) -> list[str]:
    proof = exact_keys(proof, _SUBDIVISION_KEYS, "digital.subdivision")
    for key in ("leaves", "open"):
        if not isinstance(proof[key], list):
            raise Malformed(f"digital.subdivision.{key}: must be a list")
    if isinstance(proof["precision"], bool) or not isinstance(proof["precision"], int) or \
            not 53 <= proof["precision"] <= 4096:
        raise Malformed("digital.subdivision.precision: must be an integer of bits from 53 to 4096")
    flow = affine_flow(law, plant, h, dob=dob)
    if proof["coordinates"] != list(flow.names):
        return [f"digital.subdivision.coordinates must be {list(flow.names)}"]
    leaves = [exact_keys(leaf, _LEAF_KEYS, f"digital.subdivision.leaves[{i}]")
              for i, leaf in enumerate(proof["leaves"])]
    paths = []
    for i, leaf in enumerate(leaves):
        paths.append(text(leaf["path"], f"digital.subdivision.leaves[{i}].path") if leaf["path"] != "" else "")
        if not isinstance(leaf["excluded"], bool):
            raise Malformed(f"digital.subdivision.leaves[{i}].excluded: must be true or false")
    for i, path in enumerate(proof["open"]):
        if not isinstance(path, str):
            raise Malformed(f"digital.subdivision.open[{i}]: must be a bisection path")
    try:
        why = covering_failure(paths + list(proof["open"]))
    except VerifyError as e:
        raise Malformed(f"digital.subdivision: {e}") from e
    if why is not None:
        return [f"digital.subdivision: {why}"]
    problems = []
    n = flow.size
    for i, (leaf, path) in enumerate(zip(leaves, paths)):
        try:
            lo, hi = box_of_path(flow.lower, flow.upper, path)
        except VerifyError as e:
            raise Malformed(f"digital.subdivision.leaves[{i}].path: {e}") from e
        if leaf["excluded"]:
            if leaf["form"] is not None:
                problems.append(f"digital.subdivision.leaves[{i}]: an excluded sub-box with a form")
            elif member_scale(plant, flow.den_count, lo, hi) is not None:
                problems.append(f"digital.subdivision.leaves[{i}] ({path or 'the box'}) is excluded, but it holds "
                                "members of the family")
            continue
        form = leaf["form"]
        if not isinstance(form, list) or len(form) != n:
            raise Malformed(f"digital.subdivision.leaves[{i}].form: must be a {n}×{n} matrix")
        S = [rationals(row, f"digital.subdivision.leaves[{i}].form") for row in form]
        if any(len(row) != n for row in S):
            raise Malformed(f"digital.subdivision.leaves[{i}].form: must be a {n}×{n} matrix")
        failure = contraction_failure(flow, lo, hi, S, precision=proof["precision"])
        if failure is not None:
            problems.append(f"digital.subdivision.leaves[{i}] ({path or 'the box'}): the quadratic form fails the "
                            f"ball-arithmetic re-proof: {failure}")
    uncovered = _uncovered(proof, flow.lower, flow.upper)
    if rational(proof["uncovered"], "digital.subdivision.uncovered") != uncovered:
        problems.append(f"digital.subdivision.uncovered must be {_q(uncovered)} (the open sub-boxes' share of the box)")
    return problems


#: The proof kinds of a certified digital block, by method.
PROOF_KINDS: dict[str, ProofKind] = {
    METHOD: ProofKind(METHOD, "lyapunov", "clock-dependent Lyapunov function", _clock_check, _clock_summary,
                      _clock_json),
    SUBDIVISION_METHOD: ProofKind(SUBDIVISION_METHOD, "subdivision", "subdivision proof", _subdivision_check,
                                  _subdivision_summary, _subdivision_json, partial=True,
                                  reproof="re-proved in ball arithmetic on every sub-box, which tile the box"),
}


def digital_reason(verdict: Verdict, method: str | None, h: Fraction, *, law_reason: str | None = None,
                   counterexample: DigitalCounterexample | None = None,
                   proof: Mapping[str, Any] | None = None) -> str:
    """The reason of a digital block: a function of what the block proves (the re-check recomputes it).

    Parameters
    ----------
    verdict : Verdict
    method : str or None
        None when the controller has no discrete law (``law_reason`` says why).
    h : Fraction
        The sample time [s].
    law_reason : str, optional
        Why there is no discrete law (method None).
    counterexample : DigitalCounterexample, optional
        For ``COUNTEREXAMPLE``.
    proof : mapping, optional
        For ``CERTIFIED``: the proof's record (``PROOF_KINDS[method].key``).

    Returns
    -------
    str
        ``"digital loop at h = … certified: …"``, ``"… not certified: …"``, or
        the counterexample's message; never a figure of the search (those are
        informative).
    """
    scope = digital_scope(h)
    if method is None:
        return f"{scope} not certified: {law_reason}"
    if verdict is Verdict.COUNTEREXAMPLE:
        return counterexample.message
    if method == FALSIFICATION_METHOD:
        return (f"{scope} not certified: falsification only (vertices, segment points, box samples; its figures are "
                "informative); the whole-box proof was skipped (--no-digital-proof; without it the loop is "
                "proven over the whole box)")
    kind = PROOF_KINDS[method]
    if verdict is Verdict.CERTIFIED:
        return f"{scope} certified: {kind.summary(proof)}"
    if kind.partial and proof is not None:
        return f"{scope} not certified: {kind.summary(proof)}"
    return (f"{scope} not certified: no {kind.name} passed the exact re-check (the condition is sufficient, not "
            "necessary; the search's figures are informative)")


def _law_json(law: DigitalLaw | None) -> dict | None:
    if law is None:
        return None
    return {"kind": law.kind, "gains": _qs(law.gains), "slope": _q(law.slope),
            "model_num": None if law.model_num is None else _qs(law.model_num.coeffs),
            "model_den": None if law.model_den is None else _qs(law.model_den.coeffs),
            "lpf_tau": None if law.lpf_tau is None else _q(law.lpf_tau), "description": law.description}


def _inputs(c: DigitalCertificate) -> dict:
    P, dob = c.plant, c.dob
    return {"plant": {"num_lower": _qs(P.num.lower), "num_upper": _qs(P.num.upper),
                      "den_lower": _qs(P.den.lower), "den_upper": _qs(P.den.upper)},
            "sample_time": _q(c.sample_time), "law": _law_json(c.law),
            "dob": None if dob is None else {"pn_num": _qs(dob.pn_num.coeffs), "pn_den": _qs(dob.pn_den.coeffs),
                                             "q_num": _qs(dob.q_num.coeffs), "q_den": _qs(dob.q_den.coeffs)},
            "samples": c.samples, "seed": c.seed, "pieces": list(c.pieces)}


def digital_json(c: DigitalCertificate, loop: EntryLoop) -> dict:
    """The ``"digital"`` block of a certificate entry.

    Parameters
    ----------
    c : DigitalCertificate
    loop : verify.certificate.controller.EntryLoop
        What the entry's inputs rebuild (:func:`verify.certificate.controller.entry_loop`);
        ``c`` must be of that law and DOB.

    Returns
    -------
    dict
        JSON-ready; exact numbers as rational strings.

    Raises
    ------
    VerifyError
        If ``c`` is not the digital loop of the entry's controller.
    """
    bound = None if isinstance(loop.law, NotApplicable) else loop.law
    if c.law != bound or (loop.dob_recorded and c.dob != loop.dob):
        raise VerifyError("digital", "the digital certificate is not of the entry's controller and DOB "
                                     f"(law {c.law!r}, the entry's {loop.law!r})")
    inputs = _inputs(c)
    cx = c.counterexample if c.verdict is Verdict.COUNTEREXAMPLE else None
    sd = c.sampled_data
    fals = c.falsification
    proofs = {kind.key: None for kind in PROOF_KINDS.values()}
    proof = None
    kind = PROOF_KINDS.get(c.method)
    if kind is not None and (c.verdict is Verdict.CERTIFIED or (kind.partial and c.verdict is Verdict.NOT_CERTIFIED)):
        proof = proofs[kind.key] = kind.json(c)
    reason = digital_reason(c.verdict, c.method, c.sample_time, counterexample=cx, proof=proof,
                            law_reason=loop.law.reason if bound is None else None)
    return {
        "scope": c.scope, "inputs": inputs, "inputs_sha256": sha256_of(inputs),
        "verdict": c.verdict.value, "certified": c.certified, "method": c.method, "reason": reason,
        "counterexample": None if cx is None else {
            "num": _qs(cx.num), "den": _qs(cx.den), "source": cx.source, "modulus": _f(cx.modulus),
            "pole": [cx.pole.real, cx.pole.imag]},
        **proofs,
        "informative": {"note": DIGITAL_NOTE,
                        "members_tested": None if fals is None else fals.members,
                        "max_modulus": None if fals is None else _f(fals.max_modulus),
                        "worst_source": None if fals is None else fals.worst_source,
                        "solver_status": None if sd is None else sd.solver_status,
                        "margin_found": None if sd is None else _f(sd.margin_found),
                        "timings_s": {k: _f(v) for k, v in c.timings.items()},
                        "search_reason": c.reason},
    }


def _law(d: Any) -> DigitalLaw | None:
    if d is None:
        return None
    d = exact_keys(d, _LAW_KEYS, "digital.inputs.law")
    opt_poly = lambda v, f: None if v is None else polynomial(v, f)
    return DigitalLaw(text(d["kind"], "digital.inputs.law.kind"), tuple(rationals(d["gains"], "digital.inputs.law.gains")),
                      rational(d["slope"], "digital.inputs.law.slope"),
                      opt_poly(d["model_num"], "digital.inputs.law.model_num"),
                      opt_poly(d["model_den"], "digital.inputs.law.model_den"),
                      optional_rational(d["lpf_tau"], "digital.inputs.law.lpf_tau"),
                      text(d["description"], "digital.inputs.law.description"))


def _law_differences(recorded: DigitalLaw, rebuilt: DigitalLaw) -> list[str]:
    return [k for k in ("kind", "gains", "slope", "model_num", "model_den", "lpf_tau", "description")
            if getattr(recorded, k) != getattr(rebuilt, k)]


@dataclass(frozen=True, slots=True)
class DigitalCheck:
    """Outcome of :func:`check_digital_block`.

    Attributes
    ----------
    problems : tuple of str
        One line each; empty when the block is re-proved.
    reproved : str
        What the re-check re-proved, for ``dobsmc check``'s summary.
    """

    problems: tuple[str, ...]
    reproved: str


def _reproved(verdict: Verdict, method: str | None, no_law: bool) -> str:
    bound = ("no discrete law (the entry binds none), scope, method, reason" if no_law else
             "law and DOB rebuilt from the entry's controller, scope, method, reason, plants tested")
    if verdict is Verdict.CERTIFIED:
        proof = f"{PROOF_KINDS[method].name} {PROOF_KINDS[method].reproof}" if method in PROOF_KINDS else "no proof"
    elif verdict is Verdict.COUNTEREXAMPLE:
        proof = ("the counterexample plant is in the box, its |z| recomputed and its instability proven in ball "
                 "arithmetic")
    else:
        proof = "nothing claimed"
    return f"re-proved: {bound}; {proof}; informative figures not checked"


def check_digital_block(block: Any, where: str, loop: EntryLoop) -> DigitalCheck:
    """The problems of an entry's ``"digital"`` block (none when it is re-proved and bound to the entry).

    Parameters
    ----------
    block : object
        The parsed block.
    where : str
        The entry's label.
    loop : verify.certificate.controller.EntryLoop
        The law and DOB rebuilt from the entry's own inputs
        (:func:`verify.certificate.controller.entry_loop`).

    Returns
    -------
    DigitalCheck

    Raises
    ------
    verify.certificate.fields.Malformed
        A field with the wrong type, shape or size.
    """
    keys = frozenset({"scope", "inputs", "inputs_sha256", "verdict", "certified", "method", "reason",
                      "counterexample", "informative", *(k.key for k in PROOF_KINDS.values())})
    block = exact_keys(block, keys, "digital")
    if block["inputs_sha256"] != sha256_of(block["inputs"]):
        return DigitalCheck((f"{where}: digital.inputs_sha256 does not match the inputs",), "")
    try:
        verdict = Verdict(block["verdict"])
    except ValueError as e:
        raise Malformed(f"digital.verdict: {e}") from e
    method = block["method"]
    problems = [p if p.startswith(where) else f"{where}: {p}"
                for p in _check(block, verdict, method, loop)]
    return DigitalCheck(tuple(problems), _reproved(verdict, method, isinstance(loop.law, NotApplicable)))


def _check(block: Mapping[str, Any], verdict: Verdict, method: Any, loop: EntryLoop) -> list[str]:
    problems = []
    if block["certified"] is not verdict.is_certified:
        problems.append("digital 'certified' does not follow from the verdict")
    inputs = exact_keys(block["inputs"], _INPUT_KEYS, "digital.inputs")
    plant = interval_plant(inputs["plant"])
    h = rational(inputs["sample_time"], "digital.inputs.sample_time")
    if h <= 0:
        raise Malformed("digital.inputs.sample_time: must be > 0")
    if block["scope"] != digital_scope(h):
        problems.append(f"digital.scope must be {digital_scope(h)!r}")
    samples = count(inputs["samples"], "digital.inputs.samples")
    count(inputs["seed"], "digital.inputs.seed")
    pieces = inputs["pieces"]
    if not isinstance(pieces, list) or not all(isinstance(k, int) and not isinstance(k, bool) and k >= 1
                                               for k in pieces):
        raise Malformed("digital.inputs.pieces: must be a list of integers >= 1")
    law = _law(inputs["law"])
    d = inputs["dob"]
    dob = None
    if d is not None:
        d = exact_keys(d, frozenset({"pn_num", "pn_den", "q_num", "q_den"}), "digital.inputs.dob")
        dob = DisturbanceObserver(*(polynomial(d[k], f"digital.inputs.dob.{k}")
                                    for k in ("pn_num", "pn_den", "q_num", "q_den")))
    reason = text(block["reason"], "digital.reason")
    if method is not None:
        text(method, "digital.method")
    info = exact_keys(block["informative"], _INFO_KEYS, "digital.informative")
    if info["note"] != DIGITAL_NOTE:
        problems.append("digital.informative.note must say the figures are not part of the proof")
    for k in ("max_modulus", "margin_found"):
        finite_or_none(info[k], f"digital.informative.{k}")
    for k in ("worst_source", "solver_status", "search_reason"):
        if info[k] is not None:
            text(info[k], f"digital.informative.{k}")

    # bound to the entry: the law and the DOB are the ones the entry's own inputs rebuild
    no_law = isinstance(loop.law, NotApplicable)
    if no_law:
        if law is not None:
            return problems + [f"digital.inputs.law is recorded, but the entry's controller has none "
                               f"({loop.law.reason})"]
    elif law is None:
        return problems + ["digital.inputs.law is missing; the entry's controller has a discrete law"]
    else:
        differ = _law_differences(law, loop.law)
        if differ:
            return problems + [f"digital.inputs.law differs from the law rebuilt from the entry's controller "
                               f"({', '.join(differ)})"]
    if loop.dob_recorded and dob != loop.dob:
        return problems + ["digital.inputs.dob is not the entry's DOB"
                           + (" (the entry has none)" if loop.dob is None else
                              " (the block has none)" if dob is None else "")]

    expected_members = None if law is None else digital_member_count(plant, samples=samples)
    if info["members_tested"] != expected_members:
        problems.append(f"digital.informative.members_tested must be {expected_members} (the vertices, segment "
                        "points and box samples of the inputs)")

    # the method follows from the verdict and the proof kind
    allowed = ({None} if law is None
               else {FALSIFICATION_METHOD, SUBDIVISION_METHOD} if verdict is Verdict.COUNTEREXAMPLE
               else set(PROOF_KINDS) if verdict is Verdict.CERTIFIED else {FALSIFICATION_METHOD, *PROOF_KINDS})
    if method not in allowed:
        return problems + [f"digital.method {str(method)[:80]!r} does not go with verdict {verdict.value} "
                           f"(allowed: {sorted(map(str, allowed))})"]
    if law is None and verdict is not Verdict.NOT_CERTIFIED:
        return problems + ["a digital verdict other than not_certified without a discrete law"]
    for kind in PROOF_KINDS.values():
        recorded_for = {Verdict.CERTIFIED, Verdict.NOT_CERTIFIED} if kind.partial else {Verdict.CERTIFIED}
        if block[kind.key] is not None and not (verdict in recorded_for and method == kind.method):
            problems.append(f"digital.{kind.key}: a proof recorded for a digital loop it does not certify")
    cx = block["counterexample"]
    if cx is not None and verdict is not Verdict.COUNTEREXAMPLE:
        problems.append(f"a counterexample recorded for a {verdict.value} digital loop")

    counterexample, proof = None, None
    if verdict is Verdict.CERTIFIED:
        kind = PROOF_KINDS[method]
        proof = block[kind.key]
        if proof is None:
            return problems + [f"a certified digital loop needs its proof (digital.{kind.key})"]
        problems += kind.check(proof, law, plant, h, dob)
        if kind.partial and proof.get("open"):
            problems.append(f"a certified digital loop with sub-boxes left open (digital.{kind.key}.open)")
    elif verdict is Verdict.NOT_CERTIFIED and method in PROOF_KINDS and PROOF_KINDS[method].partial:
        proof = block[PROOF_KINDS[method].key]
        if proof is not None:
            problems += PROOF_KINDS[method].check(proof, law, plant, h, dob)
    elif verdict is Verdict.COUNTEREXAMPLE:
        if cx is None:
            return problems + ["a digital counterexample verdict needs the counterexample"]
        cx = exact_keys(cx, frozenset({"num", "den", "source", "modulus", "pole"}), "digital.counterexample")
        num = polynomial(cx["num"], "digital.counterexample.num")
        den = polynomial(cx["den"], "digital.counterexample.den")
        source = text(cx["source"], "digital.counterexample.source")
        finite_or_none(cx["modulus"], "digital.counterexample.modulus")
        pole = cx["pole"]
        if not isinstance(pole, list) or len(pole) != 2:
            raise Malformed("digital.counterexample.pole: must be [re, im]")
        for i, x in enumerate(pole):
            finite_or_none(x, f"digital.counterexample.pole[{i}]")
        if not (plant.num.contains(num) and plant.den.contains(den)):
            return problems + ["the digital counterexample plant is not inside the box"]
        loop_at = hybrid_loop(law, num, den, h, dob=dob)
        rho, _ = spectral_radius(loop_at)
        if rho < 1 + SCHUR_TOLERANCE:
            return problems + [f"the digital counterexample's loop is stable (|z| = {rho:.6g})"]
        if not instability_proven(loop_at):
            return problems + ["the digital counterexample's instability is not proven in ball arithmetic"]
        if cx["modulus"] is None or abs(rho - cx["modulus"]) > 1e-6 * rho:
            return problems + [f"the digital counterexample's |z| = {cx['modulus']} differs from its "
                               f"recomputation {rho:.6g}"]
        counterexample = DigitalCounterexample(num.coeffs, den.coeffs, source, cx["modulus"],
                                               complex(*(x or 0.0 for x in pole)), h)
    expected = digital_reason(verdict, method, h, law_reason=loop.law.reason if no_law else None,
                              counterexample=counterexample, proof=proof)
    if reason != expected:
        problems.append(f"digital.reason is not what the block proves; it must read {expected[:160]!r}")
    return problems
