"""The report's "Synthesized gains" section: the gains the study left out, their costs and refinement rounds.

Part of :mod:`reports.render.content` (see its docstring for the whole
model). Read from ``results.json``'s ``synthesis`` part alone
(:func:`reports.result.synthesis_json.synthesis_json`): per synthesized
controller the gains (exact decimals, as ``synthesized.toml`` holds them)
and their bounds, the verdict, the optimization's objective, the ITAE of
every vertex plant under every disturbance re-simulated at the study's
sample time (the worst marked), and every counterexample-guided round.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Mapping

from reports.result.json_values import solver_label
from reports.result.study_result import StudyResult
from reports.result.synthesis_phrases import bounds_phrase, gain_phrase, limits_phrase, round_verdict
from .formatting import format_number, format_poly

__all__ = ["ScenarioRow", "SynthesisRound", "SynthesizedController", "SynthesisContent", "synthesis_content"]


@dataclass(frozen=True, slots=True)
class ScenarioRow:
    """One vertex plant's re-simulated ITAE, one cell per disturbance.

    Attributes
    ----------
    plant : str
        The vertex plant's label.
    cells : tuple of str
        ITAE per disturbance (``"—"``: a run that diverged).
    worst : tuple of bool
        Per cell: the controller's worst case.
    """

    plant: str
    cells: tuple[str, ...]
    worst: tuple[bool, ...]


@dataclass(frozen=True, slots=True)
class SynthesisRound:
    """One solve-and-certify round.

    Attributes
    ----------
    index : int
    scenarios : int
        Scenario runs optimized over (vertex plants and counterexamples × disturbances).
    worst_cost : str
        The objective after the round.
    status : str
        IPOPT's status.
    iterations : str
    verdict : str
        The certifier's answer after the round: both loops proven (the
        continuous-time loop and the digital loop at h), ``"not certified"`` or ``"not checked"``.
    counterexample : str
        The plant added to the scenarios, or ``"—"``.
    """

    index: int
    scenarios: int
    worst_cost: str
    status: str
    iterations: str
    verdict: str
    counterexample: str


@dataclass(frozen=True, slots=True)
class SynthesizedController:
    """The synthesis of one controller.

    Attributes
    ----------
    controller, type : str
    dob : bool
    gains : tuple of (str, str)
        Gain name and value (exact decimal).
    bounds : tuple of (str, str)
        Gain name and its bounds.
    certified : bool
    success : bool
        The solver converged.
    status : str
        IPOPT's status of the final round.
    reason : str
        The verdict's reason.
    objective : str
        What was minimized, in words, with the limits re-checked
        (:func:`reports.result.synthesis_phrases.limits_phrase`).
    worst_cost, warm_start_cost : str
        The objective at the synthesized gains and at the classical warm start.
    worst_itae : str
        The worst re-simulated ITAE, at the study's sample time.
    worst_scenario : str
        Its plant and disturbance.
    sample_time : str
        The study's sample time (the re-simulation's).
    disturbances : tuple of str
        The columns of :attr:`scenarios`.
    scenarios : tuple of ScenarioRow
    rounds : tuple of SynthesisRound
    solver : str
        Solver, version, interface, status and iterations.
    timings : str
        Seconds per stage.
    surrogate : str or None
        How sign() was smoothed for the optimization.
    """

    controller: str
    type: str
    dob: bool
    gains: tuple[tuple[str, str], ...]
    bounds: tuple[tuple[str, str], ...]
    certified: bool
    success: bool
    status: str
    reason: str
    objective: str
    worst_cost: str
    warm_start_cost: str
    worst_itae: str
    worst_scenario: str
    sample_time: str
    disturbances: tuple[str, ...]
    scenarios: tuple[ScenarioRow, ...]
    rounds: tuple[SynthesisRound, ...]
    solver: str
    timings: str
    surrogate: str | None = None


@dataclass(frozen=True, slots=True)
class SynthesisContent:
    """The "Synthesized gains" section.

    Attributes
    ----------
    note : str
        How the gains were obtained.
    controllers : tuple of SynthesizedController
    """

    note: str
    controllers: tuple[SynthesizedController, ...]


def _bound(x: Any) -> str:
    return format_number(float(x))


def _objective(c: Mapping[str, Any]) -> str:
    obj = c["objective"]
    names = {"itae": "ITAE", "effort": "effort ∫u²dt", "chattering": "chattering Σ|Δu|"}
    terms = " + ".join(f"{v:g}·{names[k]}" for k, v in obj["weights"].items() if v)
    limits = ", ".join(f"{k.replace('_', ' ')} ≤ {v:g}" for k, v in obj["limits"].items() if v is not None)
    checked = limits_phrase(c)
    return (f"worst case over {len(c['scenario_costs'])} scenario runs of {terms}, at h = {obj['sample_time']:g} s"
            + (f"; limits {limits}" if limits else "") + (f"; re-checked: {checked}" if checked else ""))


def _scenarios(sim: Mapping[str, Any]) -> tuple[tuple[str, ...], tuple[ScenarioRow, ...]]:
    runs = sim["scenarios"]
    plants = list(dict.fromkeys(s["plant"] for s in runs))
    disturbances = tuple(dict.fromkeys(s["disturbance"] for s in runs))
    value = {(s["plant"], s["disturbance"]): s["itae"] for s in runs}
    worst = sim["worst"]
    rows = []
    for p in plants:
        cells = tuple(format_number(value.get((p, d))) for d in disturbances)
        marks = tuple(worst is not None and worst["plant"] == p and worst["disturbance"] == d for d in disturbances)
        rows.append(ScenarioRow(p, cells, marks))
    return disturbances, tuple(rows)


def _round(r: Mapping[str, Any]) -> SynthesisRound:
    verdict = round_verdict(r["certified"])
    cx = r["counterexample"]
    added = "—" if cx is None else (f"({format_poly([Fraction(x) for x in cx['num']])}) / "
                                    f"({format_poly([Fraction(x) for x in cx['den']])})")
    if cx is not None and r.get("frequency") is not None:  # a peak-limit counterexample: its plant and frequency
        added += f", its peak at ω = {format_number(r['frequency'])} rad/s joins the peak constraints"
    return SynthesisRound(r["index"], r["scenarios"], format_number(r["worst_cost"]), r["status"],
                          "—" if r["iterations"] is None else str(r["iterations"]), verdict, added)


def _controller(c: Mapping[str, Any]) -> SynthesizedController:
    sim = c["simulation"]
    disturbances, rows = _scenarios(sim)
    worst = sim["worst"]
    s = c["solver"]
    solver = "—" if s is None else solver_label(s)
    # a stage that did not run here (e.g. the re-simulation, done by the study runner) is left out
    timings = ", ".join(f"{k} {v:.2f} s" for k, v in c["timings"].items() if v)
    return SynthesizedController(
        controller=c["name"], type=c["type"], dob=c["dob"],
        gains=tuple((k, gain_phrase(v)) for k, v in c["gains"].items()),
        bounds=tuple((k, bounds_phrase(v, _bound)) for k, v in c["bounds"].items()),
        certified=c["certified"], success=c["success"], status=c["status"], reason=c["reason"],
        objective=_objective(c), worst_cost=format_number(c["objective"]["worst_cost"]),
        warm_start_cost=format_number(c["warm_start_cost"]), worst_itae=format_number(sim["worst_itae"]),
        worst_scenario="—" if worst is None else f"{worst['plant']}, {worst['disturbance']}",
        sample_time=f"{sim['sample_time']:g} s", disturbances=disturbances, scenarios=rows,
        rounds=tuple(_round(r) for r in c["rounds"]), solver=solver, timings=timings, surrogate=c["surrogate"])


#: What the section says of how the gains were obtained.
NOTE = ("The gains the study leaves out, synthesized by dobsmc: the worst case of the weighted cost over every "
        "Kharitonov vertex plant and disturbance is minimized (CasADi + IPOPT, the simulator's own sampled-data "
        "loop traced); verify then decides the whole box, and a counterexample plant it returns joins the "
        "scenarios for the next round. The ITAE below is re-simulated by the batch simulator at the study's "
        "sample time; the largest value is marked.")


def synthesis_content(result: StudyResult) -> SynthesisContent | None:
    """The "Synthesized gains" section of a study result, None when nothing was synthesized.

    Parameters
    ----------
    result : StudyResult
        Its :attr:`~reports.result.study_result.StudyResult.synthesis` is read.

    Returns
    -------
    SynthesisContent or None
    """
    data = result.synthesis
    if data is None or not data["controllers"]:
        return None
    return SynthesisContent(NOTE, tuple(_controller(c) for c in data["controllers"]))
