"""The re-check of a certificate's Lyapunov block: ``P`` re-proved in exact arithmetic.

A certified block must carry ``P`` of the loop's realization's dimension
(:func:`verify.lyapunov.quadratic.closed_loop_vertex_matrices`, rebuilt from the
file's inputs), pass the exact LDLᵀ re-check of ``P ≻ margin·I`` and
``−(AᵢᵀP + PAᵢ) ≻ margin·I`` at every corner of the normalized coefficient
box (:func:`verify.lyapunov.quadratic.check_lyapunov`), record the recomputed vertex
count and reason, and a decay rate that passes its own exact re-check. A
not-certified block may carry no ``P`` and no decay rate. The margin must
be the inputs' ``lmi_margin``. The solver's provenance strings are
type-checked only: they are not claims.
"""

from __future__ import annotations

from typing import Any, Mapping

from design.plant.interval_plant import IntervalPlant

from verify.errors import VerifyError
from verify.lyapunov.quadratic import certified_reason, check_decay_rate, check_lyapunov, closed_loop_vertex_matrices
from verify.verdict import Verdict
from .fields import Malformed, count, exact_keys, finite_or_none, optional_rational, rational, rationals, text

__all__ = ["check_lyapunov_block"]


def check_lyapunov_block(lyap: Any, inputs: Mapping[str, Any], plant: IntervalPlant, loop, where: str) -> list[str]:
    """The problems of an entry's ``lyapunov`` block, one line each (empty when it is re-proved).

    Parameters
    ----------
    lyap : object
        The recorded block (parsed JSON), or None.
    inputs : mapping
        The entry's inputs (``lmi_margin`` is read).
    plant : IntervalPlant
        The plant rebuilt from the inputs.
    loop : ClosedLoop or None
        The loop rebuilt from the inputs; None without a linear controller.
    where : str
        The entry's label for the problem lines.

    Returns
    -------
    list of str

    Raises
    ------
    verify.certificate.fields.Malformed
        A field of the block has the wrong type, shape or size.
    """
    lmi = optional_rational(inputs["lmi_margin"], "inputs.lmi_margin")
    if lmi is not None and lmi <= 0:
        raise Malformed("inputs.lmi_margin: must be > 0")
    if lmi is None or loop is None:
        return [] if lyap is None else [f"{where}: a Lyapunov result without a Lyapunov search in the inputs "
                                        "(lmi_margin) or without a linear loop"]
    if lyap is None:
        return [f"{where}: inputs ask for a Lyapunov search (lmi_margin) but the result is missing"]
    if not isinstance(lyap, Mapping):
        raise Malformed("lyapunov: must be an object or null")
    verdict = lyap.get("verdict")
    if verdict == Verdict.NOT_CERTIFIED.value:
        short = frozenset({"verdict", "reason", "P"})
        full = short | {"decay_rate", "margin", "solver", "solver_version", "solver_status", "vertex_count",
                        "margin_found"}
        exact_keys(lyap, short if set(lyap) == short else full, "lyapunov")
        text(lyap["reason"], "lyapunov.reason")
        problems = []
        if lyap["P"] is not None or lyap.get("decay_rate") is not None:
            problems.append(f"{where}: a not-certified Lyapunov result carries P or a decay rate")
        if "margin" in lyap and rational(lyap["margin"], "lyapunov.margin") != lmi:
            problems.append(f"{where}: the Lyapunov margin differs from inputs.lmi_margin")
        return problems
    if verdict != Verdict.CERTIFIED.value:
        return [f"{where}: Lyapunov verdict {str(verdict)[:40]!r}; only certified or not_certified"]
    exact_keys(lyap, frozenset({"verdict", "reason", "P", "decay_rate", "margin", "solver", "solver_version",
                           "solver_status", "vertex_count", "margin_found"}), "lyapunov")
    for key in ("solver", "solver_version", "solver_status"):
        text(lyap[key], f"lyapunov.{key}")
    finite_or_none(lyap["margin_found"], "lyapunov.margin_found")
    P = lyap["P"]
    if P is None:
        return [f"{where}: a certified Lyapunov result without P"]
    if not isinstance(P, list) or not all(isinstance(row, list) for row in P):
        raise Malformed("lyapunov.P: must be a list of rows")
    P = [rationals(row, f"lyapunov.P[{i}]") for i, row in enumerate(P)]
    try:
        vertices = closed_loop_vertex_matrices(plant, loop.F2.coeffs, loop.F1.coeffs)
    except VerifyError as e:
        return [f"{where}: a certified Lyapunov result for a loop it does not apply to: {e}"]
    size = vertices.plant_states + vertices.controller_states
    if len(P) != size or any(len(row) != size for row in P):
        return [f"{where}: Lyapunov P is {len(P)}×{len(P[0]) if P else 0}; the loop's realization is {size}×{size}"]
    problems = []
    margin = rational(lyap["margin"], "lyapunov.margin")
    if margin != lmi:
        problems.append(f"{where}: the Lyapunov margin differs from inputs.lmi_margin")
    if not check_lyapunov(vertices, P, margin):
        problems.append(f"{where}: the Lyapunov matrix P fails the exact re-check")
    if count(lyap["vertex_count"], "lyapunov.vertex_count") != len(vertices.matrices):
        problems.append(f"{where}: Lyapunov vertex_count differs from the recomputed "
                        f"{len(vertices.matrices)} corners of the normalized box")
    decay = optional_rational(lyap["decay_rate"], "lyapunov.decay_rate")
    if decay is not None and not check_decay_rate(vertices, P, decay):
        problems.append(f"{where}: the Lyapunov decay rate fails the exact re-check (AᵀP + PA + γP ≺ 0)")
    if lyap["reason"] != certified_reason(len(vertices.matrices), decay, True):
        problems.append(f"{where}: the Lyapunov reason differs from what the recomputed result states")
    return problems
