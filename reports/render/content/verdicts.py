"""The verdict table (one row per controller, best value per column marked) and the worst case per disturbance.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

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
        ``""`` when dimensionless.
    lower_is_better : bool
    """

    key: str
    title: str
    unit: str
    lower_is_better: bool = True


@dataclass(frozen=True, slots=True)
class Cell:
    """One table value.

    Attributes
    ----------
    text : str
        As printed (``"—"``: does not exist, see the legend).
    value : float or None
    best : bool
        The best value of its column.
    """

    text: str
    value: float | None
    best: bool = False


#: The verdict table's metric columns.
VERDICT_COLUMNS = (
    Column("itae", "ITAE", "s²"),
    Column("iae", "IAE", "s"),
    Column("overshoot", "overshoot", "%"),
    Column("settling_time", "settling", "s"),
    Column("recovery_time", "recovery", "s"),
    Column("tv_u", "TV(u)", ""),
    Column("peak_u", "peak |u|", ""),
)

#: The per-disturbance table's columns.
METRICS_COLUMNS = (
    Column("iae", "IAE", "s"), Column("ise", "ISE", "s"), Column("itae", "ITAE", "s²"),
    Column("overshoot", "OS", "%"), Column("settling_time", "Ts", "s"), Column("steady_state_error", "|e_ss|", ""),
    Column("peak_u", "peak |u|", ""), Column("tv_u", "TV(u)", ""), Column("peak_dev", "dev", ""),
    Column("recovery_time", "Trec", "s"), Column("dob_rms", "DOB rms", ""),
)

#: The verdict cell's words per status (``results.json``'s ``status``): the runner's own words.
STATUS_LABELS = {status.value: status.text for status in Status}

#: The verdict cell's words for ``continuous_only`` when the digital proof was skipped.
SKIPPED_LABEL = "continuous-time loop certified; digital proof skipped (--no-digital-proof): tested, not proven"

#: Metrics for which None means "never within the window" (worse than any value), not "does not apply".
_NONE_IS_WORST = {"settling_time", "recovery_time", "rise_time"}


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
        ``h``): the only green verdict, and the only rows whose values can be
        marked best.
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
    """

    columns: tuple[Column, ...]
    rows: tuple[VerdictRow, ...]
    note: str
    sample_times: SampleTimeTable | None = None


@dataclass(frozen=True, slots=True)
class MetricsRow:
    """The worst case of one controller under one disturbance.

    Attributes
    ----------
    controller, disturbance : str
    members : int
        Plants in the group.
    cells : tuple of Cell
    """

    controller: str
    disturbance: str
    members: int
    cells: tuple[Cell, ...]


@dataclass(frozen=True, slots=True)
class MetricsTable:
    """Worst case per controller × disturbance; best marked per column within each disturbance.

    Attributes
    ----------
    columns : tuple of Column
    rows : tuple of MetricsRow
    """

    columns: tuple[Column, ...]
    rows: tuple[MetricsRow, ...]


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


def _worse(key: str, a: float | None, b: float | None) -> float | None:
    """The worse of two worst-case values (None: never within the window, for settling/recovery)."""
    if key in _NONE_IS_WORST and (a is None or b is None):
        return None
    if a is None:
        return b
    if b is None:
        return a
    return max(a, b)


def _mark_best(columns: Sequence[Column], values: Sequence[Sequence[float | None]]) -> list[list[Cell]]:
    rows = [[Cell(format_number(v), v) for v in r] for r in values]
    for j, col in enumerate(columns):
        present = [r[j] for r in values if r[j] is not None]
        if len(present) < 2 and len(values) > 1 and len(present) == 0:
            continue
        if not present:
            continue
        best = min(present) if col.lower_is_better else max(present)
        for i, r in enumerate(values):
            if r[j] is not None and r[j] == best:
                rows[i][j] = Cell(rows[i][j].text, r[j], True)
    return rows


def _verdicts(result: StudyResult) -> VerdictTable:
    worst: dict[str, dict[str, float | None]] = {}
    sim = result.simulation
    if sim is not None:
        for w in sim.worst_case:
            acc = worst.setdefault(w.controller, {})
            values = dict(w.worst)
            for col in VERDICT_COLUMNS:
                v = values.get(col.key)
                acc[col.key] = v if col.key not in acc else _worse(col.key, acc[col.key], v)
    names = [c.name for c in result.controllers]
    values = [[worst[n].get(col.key) if n in worst else None for col in VERDICT_COLUMNS] for n in names]
    # only a certified controller (both loops proven) can be best: the others' values are printed, never marked
    eligible = [v for c, v in zip(result.controllers, values) if c.name in worst and c.certified]
    marked = iter(_mark_best(VERDICT_COLUMNS, eligible))
    rows = []
    for c, vals in zip(result.controllers, values):
        simulated = c.name in worst
        if simulated and c.certified:
            cells = tuple(next(marked))
        elif simulated:
            cells = tuple(Cell(format_number(v), v) for v in vals)
        else:
            cells = tuple(Cell("—", None) for _ in VERDICT_COLUMNS)
        lpf = c.row.get("lpf_tau")
        continuous = (c.row.get("continuous") or {}).get("certified", c.certified)
        scope, detail = _scope(c.scope) if continuous else "—", c.scope or ""
        digital = c.row.get("digital")
        if digital:  # every verdict names its loop: the continuous-time one, and the digital one at h
            tag = f"{digital['scope']}: {digital['verdict'].replace('_', ' ')}"
            cx = digital.get("counterexample")
            if cx:
                tag += f" (|z| = {cx['modulus']:.3g})"
            scope = f"{scope} (continuous-time loop); {tag}"
            detail = f"{detail}; {digital['reason']}" if detail else digital["reason"]
        rows.append(VerdictRow(
            controller=c.name, type=c.type, dob=bool(c.row.get("dob")), lpf_tau=None if lpf is None else format_number(lpf),
            certified=bool(c.certified), verdict=c.verdict, status=c.status, status_text=_status_label(c),
            how=_how(c.method) if continuous else "—",
            method=c.method or "", scope=scope, scope_detail=detail,
            reason=c.reason or "", cells=cells, simulated=simulated))
    members = sim.worst_case[0].members if sim is not None and sim.worst_case else 0
    dists = sorted({w.disturbance for w in sim.worst_case}) if sim is not None else []
    note = (f"worst case over {members} vertex plants × {len(dists)} disturbances "
            f"({', '.join(dists)}); best value per column among the certified controllers (both loops proven) "
            "in bold" if sim is not None else "nothing was simulated")
    return VerdictTable(VERDICT_COLUMNS, tuple(rows), note, _sample_times(result))


def _status_label(c) -> str:
    """The verdict cell's words of one controller row (:data:`STATUS_LABELS`, :data:`SKIPPED_LABEL`)."""
    if c.status == "continuous_only" and c.row.get("digital_proof") == "skipped":
        return SKIPPED_LABEL
    return STATUS_LABELS.get(c.status, c.status.replace("_", " "))


def _metrics(result: StudyResult) -> MetricsTable:
    sim = result.simulation
    if sim is None:
        return MetricsTable(METRICS_COLUMNS, ())
    rows: list[MetricsRow] = []
    by_dist: dict[str, list] = {}
    for w in sim.worst_case:
        by_dist.setdefault(w.disturbance, []).append(w)
    order = {w.disturbance: i for i, w in reversed(list(enumerate(sim.worst_case)))}
    for dist in sorted(by_dist, key=order.get):
        group = by_dist[dist]
        vals = [[dict(w.worst).get(col.key) for col in METRICS_COLUMNS] for w in group]
        vals = [[abs(v) if v is not None and col.key == "steady_state_error" else v
                 for v, col in zip(r, METRICS_COLUMNS)] for r in vals]
        for w, cells in zip(group, _mark_best(METRICS_COLUMNS, vals)):
            rows.append(MetricsRow(w.controller, w.disturbance, w.members, tuple(cells)))
    return MetricsTable(METRICS_COLUMNS, tuple(rows))
