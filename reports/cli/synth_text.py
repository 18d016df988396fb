"""The plain-text form ``dobsmc synth`` prints: per synthesized controller the gains, costs, rounds and verdict.

:func:`synthesis_lines` renders the JSON data of a synthesis
(:func:`reports.result.synthesis_json.synthesis_json`) — the same numbers
``--json`` prints — as lines of text; ``dobsmc study`` prints them too.
"""

from __future__ import annotations

from typing import Any, Mapping

from reports.result.json_values import solver_label
from reports.result.synthesis_phrases import bounds_phrase, gain_phrase, joined_phrase, limits_phrase, round_verdict

__all__ = ["synthesis_lines", "scenario_table_lines"]


def _num(x: Any, fmt: str = "{:.6g}") -> str:
    return "—" if x is None else fmt.format(x)


def scenario_table_lines(scenarios: list[Mapping[str, Any]]) -> list[str]:
    """The re-simulated ITAE as a table: one row per vertex plant, one column per disturbance.

    Parameters
    ----------
    scenarios : list of mapping
        ``{"plant", "disturbance", "itae"}`` per run.

    Returns
    -------
    list of str
    """
    plants = list(dict.fromkeys(s["plant"] for s in scenarios))
    disturbances = list(dict.fromkeys(s["disturbance"] for s in scenarios))
    cell = {(s["plant"], s["disturbance"]): _num(s["itae"], "{:.4g}") for s in scenarios}
    rows = [[p] + [cell.get((p, d), "—") for d in disturbances] for p in plants]
    head = ["plant"] + disturbances
    widths = [max(len(h), *(len(r[j]) for r in rows)) for j, h in enumerate(head)]
    line = lambda cells: "  ".join(c.ljust(w) if j == 0 else c.rjust(w)  # noqa: E731
                                   for j, (c, w) in enumerate(zip(cells, widths)))
    return [line(head)] + [line(r) for r in rows]


def _limit_lines(c: Mapping[str, Any]) -> list[str]:
    """The limits re-checked (:func:`reports.result.synthesis_phrases.limits_phrase`), one line or none."""
    phrase = limits_phrase(c)
    return [f"  limits: {phrase}"] if phrase else []


def _controller_lines(c: Mapping[str, Any]) -> list[str]:
    # the controller's verdict names its kind (counterexample, not certified); the report's table only
    # says certified or not: two phrasings on purpose, not one helper
    verdict = "certified" if c["certified"] else c["verdict"].replace("_", " ")
    lines = [f"{c['name']} ({c['type']}{', with DOB' if c['dob'] else ''}): {verdict} — {c['reason']}"]
    if not c["success"]:
        lines.append(f"  the synthesis FAILED (IPOPT status {c['status']}): {c['synthesis_reason']}")
    lines.append("  gains: " + ", ".join(f"{k} = {gain_phrase(v)}" for k, v in c["gains"].items())
                 + "   (bounds " + ", ".join(f"{k} {bounds_phrase(v)}" for k, v in c["bounds"].items()) + ")")
    for nb in c.get("narrowed") or ():
        lines.append(f"  bound narrowed: {nb['field']}: declared [{nb['declared'][0]:g}, {nb['declared'][1]:g}], "
                     f"effective [{nb['effective'][0]:g}, {nb['effective'][1]:.6g}]: {nb['reason']}")
    obj = c["objective"]
    w = obj["weights"]
    terms = " + ".join(f"{v:g}·{k.upper() if k == 'itae' else k}" for k, v in w.items() if v)
    limits = ", ".join(f"{k} <= {v:g}" for k, v in obj["limits"].items() if v is not None)
    lines.append(f"  objective: worst case of {terms} over {len(c['scenario_costs'])} scenario runs = "
                 f"{_num(obj['worst_cost'])} (optimization at h = {obj['sample_time']:g} s"
                 + (f"; limits {limits}" if limits else "") + f"); warm start {_num(c['warm_start_cost'])}")
    lines += _limit_lines(c)
    sc = c.get("screening")
    if sc is not None:
        best = "—" if not sc["best_scores"] or sc["best_scores"][0] is None else f"{sc['best_scores'][0]:.6g}"
        lines.append(f"  search: {sc['points']} candidates screened ({sc['scorer']}, {sc['seconds']:.2f} s), "
                     f"{sc['feasible']} feasible, best screened {best}; {len(sc['solved'])} starts solved "
                     f"({', '.join(sc['origins'])}): {sc['reached_best']} reached the best value "
                     f"(within {sc['tolerance']:g} relative){joined_phrase(sc.get('joined', ()))}")
    s = c["solver"]
    if s is not None:
        t = c["timings"]
        split = ", ".join(f"{k} {_num(v, '{:.2f}')} s" for k, v in t.items() if v)  # stages that ran here
        lines.append(f"  solver: {solver_label(s)}; {split}")
    if c["surrogate"]:
        lines.append(f"  surrogate: {c['surrogate']}")
    lines.append(f"  rounds ({len(c['rounds'])}):")
    for r in c["rounds"]:
        cert = round_verdict(r["certified"])
        cx = "" if r["counterexample"] is None else "; counterexample added: num=[" + ", ".join(
            r["counterexample"]["num"]) + "], den=[" + ", ".join(r["counterexample"]["den"]) + "]" + (
            "" if r.get("frequency") is None else f" (its peak at ω = {r['frequency']:.4g} rad/s: plant and frequency "
            "join the peak constraints)")
        lines.append(f"    {r['index']}: {r['scenarios']} scenarios, worst {_num(r['worst_cost'])}, {r['status']}, "
                     f"{_num(r['iterations'], '{}')} iterations, {cert}{cx}")
    sim = c["simulation"]
    worst = sim["worst"]
    where = "" if worst is None else f": plant {worst['plant']}, disturbance {worst['disturbance']}"
    lines.append(f"  simulated at h = {sim['sample_time']:g} s (dobsmc simulate): worst-case ITAE "
                 f"{_num(sim['worst_itae'])}{where}; ITAE per scenario:")
    lines += ["    " + row for row in scenario_table_lines(sim["scenarios"])]
    return lines


def synthesis_lines(data: Mapping[str, Any], given: list[str] | None = None) -> list[str]:
    """The text of a synthesis.

    Parameters
    ----------
    data : mapping
        :func:`reports.result.synthesis_json.synthesis_json`.
    given : list of str, optional
        Names of the controllers whose gains were all given (listed as not synthesized).

    Returns
    -------
    list of str
    """
    lines = [f"synthesis: {c['infeasible_reason']}" + (f" [{c['name']}]" if len(data["controllers"]) > 1 else "")
             for c in data["controllers"] if c.get("feasible") is False]
    for c in data["controllers"]:
        if c.get("feasible") is not False:  # no report of an unstable iterate
            lines += _controller_lines(c)
    for name in given or ():
        lines.append(f"{name}: every gain given; nothing to synthesize")
    if not data["controllers"]:
        lines.append("nothing to synthesize: every gain of every controller is given")
    t = data["timings"]
    lines.append("time: " + ", ".join(f"{k} {_num(v, '{:.2f}')} s" for k, v in t.items()))
    return lines
