"""The verdict table (one row per controller, best value per column marked) and the worst case per disturbance.

The best cells are those of ``results.json``'s ``simulation.best`` (and
``best_by_disturbance``), chosen by :mod:`reports.result.ranking` among the
controllers neither refuted nor chattering; a tie marks every ranked row with
the best value. The rows left out (``not_ranked``) keep their numbers, greyed,
with the reason in a footnote.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from design.simulation.metrics import CHATTER_RATE, UNITS
from reports.result.ranking import RANKED, is_best, worst_over
from reports.result.study_result import StudyResult
from reports.run.verify import Status

from .formatting import format_number


@dataclass(frozen=True, slots=True)
class Column:
    """A metric column: its key in the worst-case records, title, unit and which way is better.

    Attributes
    ----------
    key : str
        :data:`design.simulation.metrics.METRICS` name (``"itae"``).
    title : str
    unit : str
        :data:`design.simulation.metrics.UNITS` (``""``: a ratio).
    ranked : bool
        A :data:`reports.result.ranking.RANKED` metric (its best is marked).
    """

    key: str
    title: str
    unit: str
    ranked: bool = True


def _column(key: str, title: str) -> Column:
    return Column(key, title, UNITS[key], key in RANKED)


@dataclass(frozen=True, slots=True)
class Cell:
    """One table value.

    Attributes
    ----------
    text : str
        As printed (``"—"``: does not exist, see the legend).
    value : float or None
    best : bool
        The best value of its column among the ranked controllers.
    """

    text: str
    value: float | None
    best: bool = False


#: The verdict table's metric columns.
VERDICT_COLUMNS = tuple(_column(k, t) for k, t in (
    ("itae", "ITAE"), ("iae", "IAE"), ("overshoot", "overshoot"), ("settling_time", "settling"),
    ("recovery_time", "recovery"), ("tv_u", "TV(u)"), ("peak_u", "peak |u|")))

#: The per-disturbance table's columns: every metric.
METRICS_COLUMNS = tuple(_column(k, t) for k, t in (
    ("iae", "IAE"), ("ise", "ISE"), ("itae", "ITAE"), ("itse", "ITSE"), ("overshoot", "OS"),
    ("rise_time", "Tr"), ("settling_time", "Ts"), ("error_before_disturbance", "|e(t_d⁻)|"),
    ("final_error", "|e(T)|"), ("peak_u", "peak |u|"), ("energy_u", "∫u²"), ("tv_u", "TV(u)"),
    ("tv_rate_u", "TV rate"), ("hf_share_u", "HF share"), ("peak_dev", "dev"), ("recovery_time", "Trec"),
    ("dob_lag_rms", "DOB lag")))

#: The verdict cell's words per status (``results.json``'s ``status``): the runner's own words.
STATUS_LABELS = {status.value: status.text for status in Status}

#: The verdict cell's words for ``continuous_only`` when the digital proof was skipped.
SKIPPED_LABEL = "continuous-time loop certified; digital proof skipped (--no-digital-proof): tested, not proven"



@dataclass(frozen=True, slots=True)
class VerdictRow:
    """One controller's verdict and worst-case metrics.

    Attributes
    ----------
    controller, type : str
    dob : bool
        Inside the DOB loop.
    lpf_tau : str or None
        The low-pass filter's time constant [s] as printed, None without.
    certified : bool
        Both loops proven (the continuous-time loop and the digital loop at
        ``h``): the only green verdict.
    verdict : str
        ``certified``, ``counterexample`` or ``not_certified``.
    status : str
        ``certified``, ``counterexample``, ``continuous_only`` or
        ``not_certified`` (:class:`reports.run.verify.Status`).
    status_text : str
        The verdict cell's words: :data:`STATUS_LABELS`, naming
        ``--no-digital-proof`` when the digital proof was skipped.
    how : str
        ``"segments"``, ``"Lyapunov"``, ``"reaching"``, ``"vertices"`` or
        ``"—"`` (not certified).
    method : str
        The method as the verifier names it (``""`` if none).
    scope : str
        ``"global"``, ``"local"`` or ``"—"`` for the continuous-time loop,
        followed (when decided) by the digital loop's scope and verdict,
        ``"global (continuous-time loop); digital loop at h = 1 ms: counterexample (|z| = 4.27)"``.
    scope_detail : str
        The verifier's scope sentence, then the digital loop's reason.
    reason : str
    cells : tuple of Cell
        One per :attr:`VerdictTable.columns`.
    simulated : bool
        False: the controller was not simulated (cells all ``"—"``).
    not_ranked : str
        Why the row takes no part in the ranking (refuted, chattering), ``""``
        when it does; its numbers are printed greyed.
    mark : str
        The row's footnote marker (``"1"``), ``""`` when ranked.
    """

    controller: str
    type: str
    dob: bool
    lpf_tau: str | None
    certified: bool
    verdict: str
    status: str
    status_text: str
    how: str
    method: str
    scope: str
    scope_detail: str
    reason: str
    cells: tuple[Cell, ...]
    simulated: bool
    not_ranked: str = ""
    mark: str = ""


@dataclass(frozen=True, slots=True)
class SampleTimeRow:
    """One controller's digital loop bracketed in ``h`` (``--max-sample-time``), as printed.

    Attributes
    ----------
    controller : str
    certified_h_max : str
        The largest ``h`` [ms] the sound whole-box test certified; ``"none"``
        if it certified none it tried, ``"—"`` if nothing was searched (no
        linear digital loop).
    counterexample_h_min : str
        The smallest ``h`` [ms] with a counterexample plant; ``"none ≤ 100"``
        if none was found up to the searched range's end (100 ms), ``"—"`` if
        nothing was searched.
    at_study_h : str
        What is known at the study's own ``h``: ``"certified (whole-box
        test)"`` or ``"not certified (whole-box test)"`` (the search ran the
        test there), ``"counterexample"``, ``"certified"`` (the verdict's own
        certificate) or ``"not probed"``.
    note : str
        The smaller ``h`` the test did not certify (not monotone in ``h``), or
        why there is no certified ``h``; ``""`` when there is nothing to add.
    reason : str
        How the search went (:attr:`reports.run.sample_time.SampleTimeLimit.reason`).
    """

    controller: str
    certified_h_max: str
    counterexample_h_min: str
    at_study_h: str
    note: str
    reason: str


@dataclass(frozen=True, slots=True)
class SampleTimeTable:
    """The sample-time limits of every controller's digital loop (present only with ``--max-sample-time``).

    Attributes
    ----------
    sample_time : str
        The study's ``h`` [ms].
    rows : tuple of SampleTimeRow
    note : str
        What the two sample times mean.
    footnote : str
        When a row is certified at the study's ``h`` by the search while the
        verdict there is falsification alone: what that means; ``""`` otherwise.
    """

    sample_time: str
    rows: tuple[SampleTimeRow, ...]
    note: str
    footnote: str = ""


#: What the sample-time table's two columns mean.
SAMPLE_TIME_NOTE = ("Largest certified h: the largest sample time at which the sound whole-box test certified the "
                    "digital loop (the command held over each sample, the controller's discrete laws and filters) "
                    "stable for every plant of the box, found by doubling from the study's h, then bisection; at "
                    "the study's h it is the verdict table's answer. Smallest counterexample h: the smallest "
                    "sample time probed at which a plant of the box has an unstable digital loop (a pole with "
                    "|z| ≥ 1): a counterexample at that h, not a claim about the h around it. Between the two "
                    "neither was shown. The proof has a budget per sample time: the note names the smaller sample "
                    "times it did not certify.")


def _ms(h: float | None) -> str:
    return "—" if h is None else f"{h * 1000:.3g}"


def _sample_times(result: StudyResult) -> SampleTimeTable | None:
    """The sample-time table from the verification rows' ``digital.max_sample_time``; None when none has one."""
    rows = []
    h_study, falsified_only = None, False
    for c in result.controllers:
        digital = c.row.get("digital") or {}
        limit = digital.get("max_sample_time")
        if limit is None:
            continue
        h_study = digital["sample_time"]
        short = lambda h: float(f"{h:.3g}")  # noqa: E731  (the search's sample times are 3-digit decimals)
        probed = {short(p["sample_time"]): p["certified"] for p in limit.get("probes", [])}
        h_max, h_bad = limit["certified_h_max"], limit["counterexample_h_min"]
        if digital["verdict"] == "counterexample":
            at_h = "counterexample"
        elif short(h_study) in probed:
            at_h = "certified (whole-box test)" if probed[short(h_study)] else "not certified (whole-box test)"
        else:
            at_h = "certified" if digital["verdict"] == "certified" else "not probed"
        failed = limit.get("not_certified_below", [])
        if failed:
            note = (f"not certified at {', '.join(_ms(h) for h in failed)} ms, below the largest certified h "
                    "(the proof's budget ran out there)")
        elif h_max is None:
            note = (f"not certified at any h tried ({', '.join(_ms(h) for h in sorted(probed))} ms)" if probed
                    else limit["reason"])
        else:
            note = ""
        falsified_only |= at_h.startswith("certified (") and digital["verdict"] != "certified"
        scan = limit.get("range")
        certified_text = "none" if h_max is None and probed else _ms(h_max)
        refuted_text = f"none ≤ {scan[1] * 1000:.3g}" if h_bad is None and scan else _ms(h_bad)
        rows.append(SampleTimeRow(c.name, certified_text, refuted_text, at_h, note, limit["reason"]))
    if not rows:
        return None
    footnote = (f"“certified (whole-box test)” at the study's h = {_ms(h_study)} ms: the search ran the whole-box "
                "test there; the verdict table's digital loop was decided by falsification alone, because the "
                "study ran with --no-digital-proof (without it the proof is searched and certificate.json "
                "records it)."
                if falsified_only else "")
    return SampleTimeTable(_ms(h_study), tuple(rows), SAMPLE_TIME_NOTE, footnote)


@dataclass(frozen=True, slots=True)
class VerdictTable:
    """The verdict table (first in the report).

    Attributes
    ----------
    columns : tuple of Column
    rows : tuple of VerdictRow
    note : str
        What the metric cells are (worst case over what).
    sample_times : SampleTimeTable or None
        The digital loops' sample-time limits (``--max-sample-time``); None
        when they were not searched.
    footnotes : tuple of (str, str, str)
        ``(mark, controller, reason)`` of every row not ranked.
    """

    columns: tuple[Column, ...]
    rows: tuple[VerdictRow, ...]
    note: str
    sample_times: SampleTimeTable | None = None
    footnotes: tuple[tuple[str, str, str], ...] = ()


@dataclass(frozen=True, slots=True)
class MetricsRow:
    """The worst case of one controller under one disturbance.

    Attributes
    ----------
    controller, disturbance : str
    members : int
        Plants in the group.
    cells : tuple of Cell
    mark : str
        The controller's footnote marker when it is not ranked (greyed), ``""``.
    """

    controller: str
    disturbance: str
    members: int
    cells: tuple[Cell, ...]
    mark: str = ""


@dataclass(frozen=True, slots=True)
class MetricsTable:
    """Worst case per controller × disturbance; best marked per column within each disturbance.

    Attributes
    ----------
    columns : tuple of Column
    rows : tuple of MetricsRow
    footnotes : tuple of (str, str, str)
        ``(mark, controller, reason)`` of every controller not ranked (the verdict table's).
    """

    columns: tuple[Column, ...]
    rows: tuple[MetricsRow, ...]
    footnotes: tuple[tuple[str, str, str], ...] = ()


def _how(method: str | None) -> str:
    if not method:
        return "—"
    m = method.lower()
    if "lyapunov" in m:
        return "Lyapunov"
    if "reaching" in m:
        return "reaching"
    if "segment" in m:
        return "segments"
    if "vert" in m or "kharitonov" in m:
        return "vertices"
    return method


def _scope(scope: str | None) -> str:
    if not scope:
        return "—"
    return "global" if scope.startswith("global") else ("local" if scope.startswith("local") else scope)


def _cells(columns: Sequence[Column], values: Mapping[str, float | None], best: Mapping[str, float | None],
           ranked: bool) -> tuple[Cell, ...]:
    """One row's cells; a ranked row's value equal to its column's best value is marked."""
    return tuple(Cell(format_number(values.get(col.key)), values.get(col.key),
                      ranked and col.ranked and is_best(col.key, values.get(col.key), best.get(col.key)))
                 for col in columns)


def _best_value(names: Mapping[str, str | None], worst: Mapping[str, Mapping[str, float | None]]) -> dict:
    """The best value per metric: the worst case of the controller ``results.json`` names best."""
    out = {}
    for key, name in names.items():
        if name is not None and name in worst:
            v = worst[name].get(key)
            out[key] = None if v is None else abs(v)
    return out


def _footnotes(result: StudyResult) -> tuple[tuple[str, str, str], ...]:
    sim = result.simulation
    if sim is None:
        return ()
    return tuple((str(i), name, why) for i, (name, why) in enumerate(sim.ranking.excluded, start=1))


def _verdicts(result: StudyResult) -> VerdictTable:
    sim = result.simulation
    per: dict[str, list] = {}
    for w in (sim.worst_case if sim is not None else ()):
        per.setdefault(w.controller, []).append(dict(w.worst))
    worst = {n: worst_over(v, [col.key for col in VERDICT_COLUMNS] + list(RANKED)) for n, v in per.items()}
    best = _best_value(dict(sim.ranking.best), worst) if sim is not None else {}
    footnotes = _footnotes(result)
    marks = {name: (mark, why) for mark, name, why in footnotes}
    rows = []
    for c in result.controllers:
        simulated = c.name in worst
        mark, why = marks.get(c.name, ("", ""))
        if simulated:
            cells = _cells(VERDICT_COLUMNS, worst[c.name], best, not mark)
        else:
            cells = tuple(Cell("—", None) for _ in VERDICT_COLUMNS)
        lpf = c.row.get("lpf_tau")
        continuous = (c.row.get("continuous") or {}).get("certified", c.certified)
        scope, detail = _scope(c.scope) if continuous else "—", c.scope or ""
        digital = c.row.get("digital")
        if digital:  # every verdict names its loop: the continuous-time one, and the digital one at h
            tag = f"{digital['scope']}: {STATUS_LABELS.get(digital['verdict'], digital['verdict'])}"
            cx = digital.get("counterexample")
            if cx:
                tag += f" (|z| = {cx['modulus']:.3g})"
            scope = f"{scope} (continuous-time loop); {tag}"
            detail = f"{detail}; {digital['reason']}" if detail else digital["reason"]
        rows.append(VerdictRow(
            controller=c.name, type=c.type, dob=bool(c.row.get("dob")),
            lpf_tau=None if lpf is None else format_number(lpf),
            certified=bool(c.certified), verdict=c.verdict, status=c.status, status_text=_status_label(c),
            how=_how(c.method) if continuous else "—",
            method=c.method or "", scope=scope, scope_detail=detail,
            reason=c.reason or "", cells=cells, simulated=simulated, not_ranked=why, mark=mark))
    members = sim.worst_case[0].members if sim is not None and sim.worst_case else 0
    dists = sorted({w.disturbance for w in sim.worst_case}) if sim is not None else []
    note = (f"worst case over {members} vertex plants × {len(dists)} disturbances "
            f"({', '.join(dists)}); best value per column in bold, among the controllers neither refuted "
            f"(a counterexample to the continuous-time or the digital loop) nor chattering (TV(u)/(T·max|u|) above "
            f"{CHATTER_RATE:g} /s); the others are greyed, with the reason in a footnote"
            if sim is not None else "nothing was simulated")
    return VerdictTable(VERDICT_COLUMNS, tuple(rows), note, _sample_times(result), footnotes)


def _status_label(c) -> str:
    """The verdict cell's words of one controller row (:data:`STATUS_LABELS`, :data:`SKIPPED_LABEL`)."""
    if c.status == "continuous_only" and c.row.get("digital_proof") == "skipped":
        return SKIPPED_LABEL
    return STATUS_LABELS.get(c.status, c.status.replace("_", " "))


def _metrics(result: StudyResult) -> MetricsTable:
    sim = result.simulation
    if sim is None:
        return MetricsTable(METRICS_COLUMNS, ())
    footnotes = _footnotes(result)
    marks = {name: mark for mark, name, _ in footnotes}
    by_dist: dict[str, list] = {}
    for w in sim.worst_case:
        by_dist.setdefault(w.disturbance, []).append(w)
    best_by = dict(sim.ranking.by_disturbance)
    rows: list[MetricsRow] = []
    for dist, group in by_dist.items():  # in the order first met: the study's
        worst = {w.controller: dict(w.worst) for w in group}
        best = _best_value(dict(best_by.get(dist, ())), worst)
        for w in group:
            mark = marks.get(w.controller, "")
            rows.append(MetricsRow(w.controller, w.disturbance, w.members,
                                   _cells(METRICS_COLUMNS, worst[w.controller], best, not mark), mark))
    return MetricsTable(METRICS_COLUMNS, tuple(rows), footnotes)
