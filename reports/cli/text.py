"""The plain-text forms ``dobsmc`` prints: a study's summary, its verification, the simulation's worst cases.

Each function renders data computed elsewhere (:func:`reports.study.summary.study_summary`,
:func:`reports.run.verify.verify_study`, :func:`reports.run.simulate.simulate_study`) as lines of text.
"""

from __future__ import annotations

import math
import textwrap
from typing import Any, Mapping

from design.simulation.metrics import UNITS, Aggregate

from reports.result.legend import metric_legend
from reports.result.ranking import Ranking, is_best
from reports.result.verification_json import verification_notes
from reports.run.robustness import LOOP
from reports.run.verify import SKIP_FLAG, ControllerVerification
from reports.study.specs import Study

__all__ = ["summary_lines", "verification_lines", "sample_time_lines", "TABLE_COLUMNS", "worst_case_lines",
           "ranking_lines", "legend_lines", "SEARCH_LINES", "search_lines"]


def _said(verdict) -> str:
    """A verdict as the text says it: ``certified``, ``counterexample``, ``not certified``."""
    return verdict.text


def _decimal(x: float) -> str:
    return f"{x:.6g}"


def _interval_list(bounds: list[list[float]]) -> str:
    """Intervals as decimals, ``[19.2, 28.8]`` (the exact rationals stay in the JSON); a point as one number."""
    return ", ".join(f"[{_decimal(a)}, {_decimal(b)}]" if a != b else _decimal(a) for a, b in bounds)


def _params(params: Mapping[str, Any]) -> str:
    shown = []
    for k, v in params.items():
        if v is None:
            continue
        if isinstance(v, list):
            v = "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v) + "]"
        elif isinstance(v, float):
            v = f"{v:g}"
        shown.append(f"{k}={v}")
    return ", ".join(shown)


def summary_lines(summary: Mapping[str, Any]) -> list[str]:
    """Render :func:`reports.study.summary.study_summary`'s data as lines of text.

    Parameters
    ----------
    summary : mapping
        As returned by :func:`reports.study.summary.study_summary`.

    Returns
    -------
    list of str
    """
    plant = summary["plant"]
    lines = [
        f"study: {summary['name']} ({summary['source']})",
        f"plant ({plant['form']} form, order {plant['order']}, relative degree {plant['relative_degree']}), "
        "descending powers of s:",
        f"  num: {_interval_list(plant['num_bounds']['float'])}",
        f"  den: {_interval_list(plant['den_bounds']['float'])}",
        f"vertices: {summary['vertices']['reason']}",
    ]
    dob = summary["dob"]
    if dob is None:
        lines.append("dob: none")
    elif dob["q_num"] is not None:
        lines.append(f"dob: explicit Q, relative degree {dob['q_relative_degree']}")
    else:
        lines.append(
            f"dob: Q of order {dob['q_order']}, tau {dob['q_tau']:g} s, relative degree "
            f"{dob['q_relative_degree']}, {dob['q_coefficients']}"
            + ("" if dob["pn_given"] else "; Pn = box centre")
        )
    lines.append(f"controllers ({len(summary['controllers'])}):")
    for c in summary["controllers"]:
        extras = [f"lpf_tau={c['lpf_tau']:g}"] if c["lpf_tau"] is not None else []
        extras += [f"u_max={c['u_max']:g}"] if c["u_max"] is not None else []
        missing = ", ".join(c["missing_gains"]) if c["missing_gains"] else "none"
        given = ", ".join(x for x in [_params(c["params"]), *extras] if x)
        lines.append(
            f"  {c['name']} [{c['type']}{', with DOB' if c['dob'] else ''}]: {given or '-'}; "
            f"to synthesize: {missing}"
        )
    lines.append(f"disturbances ({len(summary['disturbances'])}):")
    for d in summary["disturbances"]:
        lines.append(f"  {d['name']} [{d['type']}]: start={d['start']:g}, offset={d['offset']:g}, {_params(d['params'])}")
    sim = summary["simulation"]
    lines.append(
        f"simulation: horizon {sim['horizon']:g} s, reference {sim['reference']:g}, "
        f"sample time {sim['sample_time']:g} s, noise std {sim['noise_std']:g}, seed {sim['seed']}, "
        + (f"interior search {sim['search']} plants × {sim['search_rounds']} round(s)" if sim.get("search")
           else "no interior search")
    )
    ver = summary["verification"]
    lines.append(
        f"verification: margin {ver['margin']:g}, {ver['samples']} samples (seed {ver['seed']}), "
        f"lmi_margin {ver['lmi_margin']:g}"
    )
    return lines


def _text(results: tuple[ControllerVerification, ...]) -> list[str]:
    lines = []
    for r in results:
        c = r.certificate
        if c is None:
            lines.append(f"{r.spec.name} ({r.spec.type}): {r.status_text} — {r.why}")
            lines += _digital_lines(r)
            continue
        lines.append(f"{r.spec.name} ({r.spec.type}): {r.status_text} — {r.why}")
        lines.append(f"  continuous-time loop: {_said(c.verdict)}")
        lines.append(f"  method: {c.method}")
        if c.counterexample is not None:
            cx = c.counterexample
            lines.append(f"  counterexample: num={[float(x) for x in cx.num]}, den={[float(x) for x in cx.den]}, "
                         f"root={cx.root:.6g}")
            if c.vertices_alone_pass:
                lines.append("  note: every vertex plant is stable — checking vertices alone would have passed")
        if c.lyapunov is not None:
            lyap = c.lyapunov
            lines.append(f"  lyapunov: {lyap.reason}" if not lyap.applicable
                         else f"  lyapunov: {_said(lyap.verdict)} — {lyap.reason}")
        if c.reaching is not None:
            rc = c.reaching
            bound = "" if rc.reaching_time_bound is None else f", reaching time <= {float(rc.reaching_time_bound):.4g} s"
            lines.append(f"  reaching: K = {float(rc.k_given):g}, needed {float(rc.k_needed):.6g} "
                         f"(eta {float(rc.eta):g}, |d| <= {float(rc.d_max):g}){bound}; assumes the states stay in "
                         f"|y^(i)| <= {[float(y) for y in rc.region.output_bounds]}")
        lines += _digital_lines(r)
        lines += robustness_lines(r.robustness)
    return lines


def _ratio(w, unit: str = "") -> str:
    """A worst case's value, ``∞`` when infinite (no crossover)."""
    return "∞" if not math.isfinite(w.value) else f"{w.value:.3g}{unit}"


def radius_text(rob) -> str:
    """The stability radius in words: ``ρ = 1.72: tolerates ±34.4 % where ±20 % is declared``.

    Parameters
    ----------
    rob : reports.run.robustness.Robustness
    """
    rho = rob.radius.value
    if not math.isfinite(rho):
        return "no scaling of the box destabilizes the loop"
    text = f"ρ = {rho:.3g} (the box scaled about its centre)"
    if rob.tolerance is not None:
        tol = 100 * rob.tolerance
        text = f"ρ = {rho:.3g}: tolerates ±{rho * tol:.3g} % where ±{tol:.3g} % is declared"
    return text


def robustness_lines(rob) -> list[str]:
    """One controller's robust-performance lines (none without a linear loop).

    Parameters
    ----------
    rob : reports.run.robustness.Robustness or None
    """
    if rob is None:
        return []
    lines = []
    m = rob.margins
    if m is None:
        lines.append(f"  margins ({LOOP}): not computed — {rob.reason}")
    else:
        lines.append(f"  margins ({LOOP}, worst case over the box): Ms {_ratio(m.ms)}, Mt {_ratio(m.mt)}, "
                     f"gain margin {_ratio(m.gain_margin)}, phase margin {_ratio(m.phase_margin, '°')}, "
                     f"disk margin {_ratio(m.disk_margin)}")
    lines.append(f"  stability radius: {radius_text(rob)}")
    return lines


def _digital_lines(r: ControllerVerification) -> list[str]:
    """The digital loop's lines of one controller (none when it was not decided)."""
    d = r.digital
    if d is None:
        return []
    lines = [f"  {d.scope}: {_said(d.verdict)}" + ("" if d.method is None else f" (method: {d.method})")]
    if r.digital_proof_skipped and d.law is not None and d.verdict.value != "counterexample":
        lines.append(f"  digital proof skipped ({SKIP_FLAG}): {d.scope} tested, not proven")
    cx = d.counterexample
    if cx is not None and d.verdict.value == "counterexample":
        lines.append(f"  digital counterexample ({cx.source}): num={[float(x) for x in cx.num]}, "
                     f"den={[float(x) for x in cx.den]}, |z| = {cx.modulus:.6g} (pole {cx.pole:.6g})")
    if r.to_prove:
        lines.append(f"  to prove it: {r.to_prove}")
    return lines


def verification_lines(study: Study, results: tuple[ControllerVerification, ...]) -> list[str]:
    """The text ``dobsmc verify`` prints.

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification

    Returns
    -------
    list of str
    """
    return _text(results) + [f"note: {n}" for n in verification_notes(study)]


def sample_time_lines(rows: list[Mapping[str, Any]]) -> list[str]:
    """The ``--max-sample-time`` lines: per controller, the largest certified and the smallest refuted ``h``.

    Parameters
    ----------
    rows : list of mapping
        The controller rows of ``verify --json`` (or ``results.json``'s
        ``verification.controllers``); those without ``digital.max_sample_time``
        are left out.

    Returns
    -------
    list of str
        Empty when no row carries it.
    """
    found = [(r["name"], r["digital"]["max_sample_time"]) for r in rows
             if (r.get("digital") or {}).get("max_sample_time") is not None]
    if not found:
        return []
    return (["sample time of the digital loop (largest h certified over the whole box; smallest h at which a "
             "plant of the box has an unstable digital loop):"]
            + [f"  {name}: {limit['reason']}" for name, limit in found])


#: Columns of the printed worst-case table: (metric, header, format); the units are
#: :data:`design.simulation.metrics.UNITS`, printed in the legend.
TABLE_COLUMNS = (
    ("iae", "IAE", "{:.4g}"), ("ise", "ISE", "{:.4g}"), ("itae", "ITAE", "{:.4g}"), ("itse", "ITSE", "{:.4g}"),
    ("overshoot", "OS", "{:.3g}"), ("rise_time", "Tr", "{:.3g}"), ("settling_time", "Ts", "{:.3g}"),
    ("error_before_disturbance", "|e(td-)|", "{:.2g}"), ("final_error", "|e(T)|", "{:.2g}"),
    ("peak_u", "max|u|", "{:.3g}"), ("energy_u", "∫u²", "{:.4g}"), ("tv_u", "TV(u)", "{:.4g}"),
    ("tv_rate_u", "TVrate", "{:.3g}"), ("hf_share_u", "HF", "{:.2f}"), ("peak_dev", "dev", "{:.3g}"),
    ("recovery_time", "Trec", "{:.3g}"), ("dob_lag_rms", "DOBlag", "{:.2g}"),
)


def _fmt(fmt: str, v: float) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def worst_case_lines(agg: Aggregate, ranking: Ranking | None = None) -> list[str]:
    """The printed worst-case table: one row per controller and disturbance, :data:`TABLE_COLUMNS`.

    Parameters
    ----------
    agg : design.simulation.metrics.Aggregate
        The worst case over the vertex plants (:attr:`reports.run.simulate.StudySimulation.worst_case`).
    ranking : reports.result.ranking.Ranking, optional
        The study's ranking: the best value per disturbance and column gets a
        ``*`` (ties all), a controller not ranked a footnote marker ``(1)``.

    Returns
    -------
    list of str
    """
    head = ["controller", "disturbance"] + [h for _, h, _ in TABLE_COLUMNS]
    marks = {name: f" ({i})" for i, (name, _) in enumerate(ranking.excluded, start=1)} if ranking else {}
    best_by = {d: dict(b) for d, b in ranking.by_disturbance} if ranking else {}
    records = agg.as_records()
    worst = {(str(r["controller"]), str(r["disturbance"])): r for r in records}
    rows = []
    for rec in records:
        name, dist = str(rec["controller"]), str(rec["disturbance"])
        chosen = best_by.get(dist, {})
        cells = []
        for m, _, f in TABLE_COLUMNS:
            text = _fmt(f, rec[m])
            winner = chosen.get(m)
            value = rec[m] if rec[m] is None or rec[m] == rec[m] else None
            if winner is not None and name not in marks and is_best(m, value, _comparable_best(m, worst, winner, dist)):
                text += "*"
            cells.append(text)
        rows.append([name + marks.get(name, ""), dist] + cells)
    widths = [max(len(h), *(len(r[j]) for r in rows)) if rows else len(h) for j, h in enumerate(head)]
    line = lambda cells: "  ".join(c.rjust(w) if j > 1 else c.ljust(w) for j, (c, w) in enumerate(zip(cells, widths)))
    return [line(head), line(["-" * w for w in widths])] + [line(r) for r in rows]


def _comparable_best(metric: str, worst: Mapping, winner: str, dist: str) -> float | None:
    v = worst.get((winner, dist), {}).get(metric)
    return None if v is None or v != v else abs(v)


#: Improved cases of the interior search printed at most (the largest relative increases; all are in results.json).
SEARCH_LINES = 10


def search_lines(search: Mapping[str, Any] | None) -> list[str]:
    """The interior search under the worst-case table: one line per case above the vertices (at most
    :data:`SEARCH_LINES`, the largest relative increases first); nothing without a search.

    Parameters
    ----------
    search : mapping or None
        :func:`reports.run.simulate.search_payload`'s data.

    Returns
    -------
    list of str

    Examples
    --------
    >>> case = {"controller": "PID", "disturbance": "step", "metric": "itae", "improved": True,
    ...         "vertex": {"value": 2.0, "plant": "N:K1/D:K2"}, "search": {"value": 2.5, "plant": {}}}
    >>> search_lines({"cases": [case], "labels": {"search": "search (lower bound on the true worst case)"}})[1]
    '  PID / step: itae 2.5 (+25 %; vertices: 2 at N:K1/D:K2)'
    """
    if search is None:
        return []
    improved = [c for c in search["cases"] if c["improved"]]
    label = search["labels"]["search"]
    if not improved:
        return [f"{label}: no plant of the box worse than the vertices in {len(search['cases'])} cases"]

    def rise(c) -> float:
        v, w = c["vertex"]["value"], c["search"]["value"]
        return math.inf if v in (None, 0) else (w - v) / abs(v)

    improved.sort(key=rise, reverse=True)
    lines = [f"{label}: {len(improved)} of {len(search['cases'])} cases above the vertices"
             + (f", the {SEARCH_LINES} largest:" if len(improved) > SEARCH_LINES else ":")]
    for c in improved[:SEARCH_LINES]:
        v, w = c["vertex"]["value"], c["search"]["value"]
        up = "" if v in (None, 0) else f"+{100 * rise(c):.2g} %; "
        lines.append(f"  {c['controller']} / {c['disturbance']}: {c['metric']} {w:.4g} "
                     f"({up}vertices: {_fmt('{:.4g}', v)} at {c['vertex']['plant']})")
    return lines


def ranking_lines(ranking: Ranking) -> list[str]:
    """The ranking under the worst-case table: the best controller per metric over every disturbance, and why
    the others are not ranked (:mod:`reports.result.ranking`).

    Parameters
    ----------
    ranking : reports.result.ranking.Ranking

    Returns
    -------
    list of str
    """
    headers = {m: h for m, h, _ in TABLE_COLUMNS}
    best = "; ".join(f"{headers.get(m, m)}: {name}" for m, name in ranking.best if name is not None)
    lines = ["best worst case over every disturbance (* above: per disturbance), among the controllers neither "
             "refuted nor chattering:"]
    lines += textwrap.wrap(best or "none ranked", 116, initial_indent="  ", subsequent_indent="  ")
    lines += [f"  ({i}) {name}: not ranked, {why}" for i, (name, why) in enumerate(ranking.excluded, start=1)]
    return lines


def legend_lines(summary: Mapping[str, Any], settings: Mapping[str, Any] | None = None) -> list[str]:
    """The metric legend printed under the worst-case table: meaning, unit and the window each metric covers.

    Parameters
    ----------
    summary : mapping
        As returned by :func:`reports.study.summary.study_summary` (its
        disturbances' ``start`` and the simulation's ``horizon``).
    settings : mapping, optional
        The metrics' settings (``band``, ``cutoff``, ``tail``; defaults when not given).

    Returns
    -------
    list of str
    """
    horizon = summary["simulation"]["horizon"]
    headers = {m: h for m, h, _ in TABLE_COLUMNS}
    rows = metric_legend(summary["disturbances"], horizon, settings or {})
    width = max(len(headers[k]) for k, _, _ in rows)
    starts = sorted({float(d["start"]) for d in summary["disturbances"] if d.get("start") is not None})
    if starts and 0 < starts[0] < horizon:
        window = (f"the set-point window is [0, t_d), before the first disturbance starts (t_d = {starts[0]:g} s); "
                  f"the horizon is [0, {horizon:g}] s")
    else:
        window = f"the set-point window is the whole horizon [0, {horizon:g}] s (no disturbance before its end)"
    return ["legend (worst = the largest value over the vertex plants; y, u: the study's units of the output and "
            f"the plant input; {window}):"] + [
        f"  {headers[k].ljust(width)}  {definition} [{UNITS[k] or '—'}]; {window}" for k, definition, window in rows]
