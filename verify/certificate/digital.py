"""The digital-loop block of a certificate entry: its JSON, and its re-check from the file alone.

Each entry of ``certificate.json`` may carry ``"digital"``: the verdict on
the digital loop at the study's sample time (:mod:`verify.digital.certify`), with
the exact inputs it was decided from (plant box, the controller's discrete
law, DOB, ``h``) and what proves it:

* ``certified`` — the clock-dependent Lyapunov nodes ``P_0 … P_K``
  (rationals); the re-check rebuilds the flow matrices at every corner of
  the normalized box and the jump from the inputs
  (:func:`verify.digital.clock_dependent.box_flows`) and re-runs the exact LDLᵀ test
  (:func:`verify.digital.clock_dependent.check_clock_lyapunov`);
* ``counterexample`` — a plant of the box; the re-check confirms it lies in
  the box and recomputes its monodromy's spectral radius (floating point:
  ``e^{Fh}`` is not rational), which must be ``>= 1 + SCHUR_TOLERANCE`` and
  agree with the recorded ``|z|``;
* ``not_certified`` — nothing is claimed, so no proof may be recorded.
"""

from __future__ import annotations

from typing import Any


# _q, _qs, _f: the short names the serializers below read best with
from verify.digital.certify import DigitalCertificate, digital_scope
from verify.digital.clock_dependent import METHOD, box_flows, check_clock_lyapunov
from verify.digital.falsify import SCHUR_TOLERANCE
from verify.digital.loop import DigitalLaw, hybrid_loop, spectral_radius
from verify.robust.observer import DisturbanceObserver
from verify.verdict import Verdict
from .canonical import finite_float as _f, rational_string as _q, rational_strings as _qs, sha256_of
from .fields import (
    Malformed, count, exact_keys, finite_or_none, interval_plant, optional_rational, polynomial, rational,
    rationals, text,
)

__all__ = ["digital_json", "check_digital_block", "DIGITAL_NOTE"]

#: What the informative block of a digital entry is.
DIGITAL_NOTE = "informative figures of the search; not part of the proof"

_KEYS = frozenset({"scope", "inputs", "inputs_sha256", "verdict", "certified", "method", "reason",
                   "counterexample", "lyapunov", "informative"})
_INPUT_KEYS = frozenset({"plant", "sample_time", "law", "dob", "samples", "seed", "pieces"})
_LAW_KEYS = frozenset({"kind", "gains", "slope", "model_num", "model_den", "lpf_tau", "description"})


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


def digital_json(c: DigitalCertificate) -> dict:
    """The ``"digital"`` block of a certificate entry.

    Parameters
    ----------
    c : DigitalCertificate

    Returns
    -------
    dict
        JSON-ready; exact numbers as rational strings.
    """
    inputs = _inputs(c)
    cx = c.counterexample
    sd = c.sampled_data
    fals = c.falsification
    return {
        "scope": c.scope, "inputs": inputs, "inputs_sha256": sha256_of(inputs),
        "verdict": c.verdict.value, "certified": c.certified, "method": c.method, "reason": c.reason,
        "counterexample": None if cx is None or not c.verdict is Verdict.COUNTEREXAMPLE else {
            "num": _qs(cx.num), "den": _qs(cx.den), "source": cx.source, "modulus": _f(cx.modulus),
            "pole": [cx.pole.real, cx.pole.imag]},
        "lyapunov": None if sd is None or not sd.certified else {
            "pieces": sd.pieces, "vertex_count": sd.vertex_count,
            "nodes": [[_qs(row) for row in P] for P in sd.nodes]},
        "informative": {"note": DIGITAL_NOTE,
                        "members_tested": None if fals is None else fals.members,
                        "max_modulus": None if fals is None else _f(fals.max_modulus),
                        "worst_source": None if fals is None else fals.worst_source,
                        "solver_status": None if sd is None else sd.solver_status,
                        "margin_found": None if sd is None else _f(sd.margin_found),
                        "timings_s": {k: _f(v) for k, v in c.timings.items()}},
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


def check_digital_block(block: Any, where: str) -> list[str]:
    """The problems of an entry's ``"digital"`` block, one line each (empty when it is re-proved).

    Parameters
    ----------
    block : object
        The parsed block.
    where : str
        The entry's label.

    Returns
    -------
    list of str

    Raises
    ------
    verify.certificate.fields.Malformed
        A field with the wrong type, shape or size.
    """
    # alike in docstring only: check_lyapunov_block re-proves another block; the field readers are shared
    # (verify.certificate.fields)
    block = exact_keys(block, _KEYS, "digital")
    if block["inputs_sha256"] != sha256_of(block["inputs"]):
        return [f"{where}: digital.inputs_sha256 does not match the inputs"]
    try:
        verdict = Verdict(block["verdict"])
    except ValueError as e:
        raise Malformed(f"digital.verdict: {e}") from e
    problems = []
    if block["certified"] is not verdict.is_certified:
        problems.append(f"{where}: digital 'certified' does not follow from the verdict")
    inputs = exact_keys(block["inputs"], _INPUT_KEYS, "digital.inputs")
    plant = interval_plant(inputs["plant"])
    h = rational(inputs["sample_time"], "digital.inputs.sample_time")
    if h <= 0:
        raise Malformed("digital.inputs.sample_time: must be > 0")
    if block["scope"] != digital_scope(h):
        problems.append(f"{where}: digital.scope must be {digital_scope(h)!r}")
    count(inputs["samples"], "digital.inputs.samples"), count(inputs["seed"], "digital.inputs.seed")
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
    text(block["reason"], "digital.reason")
    info = exact_keys(block["informative"], frozenset({"note", "members_tested", "max_modulus", "worst_source",
                                                       "solver_status", "margin_found", "timings_s"}),
                      "digital.informative")
    if info["note"] != DIGITAL_NOTE:
        problems.append(f"{where}: digital.informative.note must say the figures are not part of the proof")
    for k in ("max_modulus", "margin_found"):
        finite_or_none(info[k], f"digital.informative.{k}")
    cx, lyap = block["counterexample"], block["lyapunov"]
    if verdict is Verdict.CERTIFIED:
        if law is None or lyap is None:
            return problems + [f"{where}: a certified digital loop needs its law and its Lyapunov nodes"]
        if block["method"] != METHOD:
            problems.append(f"{where}: digital.method must be {METHOD!r}")
        lyap = exact_keys(lyap, frozenset({"pieces", "vertex_count", "nodes"}), "digital.lyapunov")
        nodes_raw = lyap["nodes"]
        if not isinstance(nodes_raw, list) or len(nodes_raw) < 2:
            raise Malformed("digital.lyapunov.nodes: must be a list of at least two matrices")
        nodes = []
        for i, P in enumerate(nodes_raw):
            if not isinstance(P, list):
                raise Malformed(f"digital.lyapunov.nodes[{i}]: must be a matrix")
            nodes.append(tuple(tuple(rationals(row, f"digital.lyapunov.nodes[{i}]")) for row in P))
        if lyap["pieces"] != len(nodes) - 1:
            problems.append(f"{where}: digital.lyapunov.pieces must be the number of nodes minus one")
        flows, jump = box_flows(law, plant, h, dob=dob)
        if lyap["vertex_count"] != len(flows):
            problems.append(f"{where}: digital.lyapunov.vertex_count is not the number of box corners ({len(flows)})")
        failure = check_clock_lyapunov(flows, jump, h, nodes)
        if failure is not None:
            problems.append(f"{where}: the digital loop's Lyapunov certificate fails the exact re-check: {failure}")
        if cx is not None:
            problems.append(f"{where}: a certified digital loop with a counterexample")
        return problems
    if lyap is not None:
        problems.append(f"{where}: Lyapunov nodes recorded for a digital loop that is not certified")
    if verdict is Verdict.NOT_CERTIFIED:
        if cx is not None:
            problems.append(f"{where}: a counterexample recorded for a not-certified digital loop")
        return problems
    if cx is None or law is None:
        return problems + [f"{where}: a digital counterexample verdict needs the law and the counterexample"]
    cx = exact_keys(cx, frozenset({"num", "den", "source", "modulus", "pole"}), "digital.counterexample")
    num, den = polynomial(cx["num"], "digital.counterexample.num"), polynomial(cx["den"], "digital.counterexample.den")
    text(cx["source"], "digital.counterexample.source")
    finite_or_none(cx["modulus"], "digital.counterexample.modulus")
    if not (plant.num.contains(num) and plant.den.contains(den)):
        return problems + [f"{where}: the digital counterexample plant is not inside the box"]
    rho, _ = spectral_radius(hybrid_loop(law, num, den, h, dob=dob))
    if rho < 1 + SCHUR_TOLERANCE:
        problems.append(f"{where}: the digital counterexample's loop is stable (|z| = {rho:.6g})")
    elif cx["modulus"] is None or abs(rho - cx["modulus"]) > 1e-6 * rho:
        problems.append(f"{where}: the digital counterexample's |z| = {cx['modulus']} differs from its "
                        f"recomputation {rho:.6g}")
    return problems
