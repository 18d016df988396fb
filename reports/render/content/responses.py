"""The saved trajectories and the time-response figure data (min/max envelopes per time bin, the drawn plant).

The envelope of a controller under a disturbance is the min/max over every
simulated plant of the group (the Kharitonov vertex plants and the nominal
plant); the drawn line is the run labelled ``plant = "nominal"`` (the box
centre, :data:`reports.run.simulate.NOMINAL`). Results written before the
nominal run existed fall back to the worst-IAE vertex plant.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from reports.result.study_result import StudyResult

from .sections import PLOT_POINTS
from .equations import _slug


@dataclass(frozen=True, slots=True)
class Trajectories:
    """The saved trajectories, as the report reads them.

    Attributes
    ----------
    time : numpy.ndarray
        Shape ``(samples,)`` [s].
    signals : mapping of str to numpy.ndarray
        ``y, u, u_c, d, d_hat, s``, each ``(runs, samples)``.
    labels : tuple of mapping
        Per run: ``controller, type, lpf, dob, disturbance, plant``.
    """

    time: np.ndarray
    signals: Mapping[str, np.ndarray]
    labels: tuple[Mapping[str, Any], ...]


def read_trajectories(path: str | Path) -> Trajectories:
    """Read ``trajectories.npz`` through :func:`reports.output.trajectories_file.read_trajectories`.

    Parameters
    ----------
    path : str or Path
        The file, or the output folder holding it.
    """
    from reports.output.trajectories_file import read_trajectories as read_file

    time, signals, records = read_file(path)
    names = records.dtype.names
    labels = tuple({k: (v.item() if isinstance(v, np.generic) else v) for k, v in zip(names, row)}
                   for row in records.tolist())
    return Trajectories(time, signals, labels)


@dataclass(frozen=True, slots=True)
class Band:
    """A min/max band over plants and over each time bin, and a line drawn in it.

    Attributes
    ----------
    low, high : numpy.ndarray
        Per bin, the min/max over the bin's samples and every plant.
    line : numpy.ndarray or None
        The drawn member's mean per bin (None: no line).
    line_low, line_high : numpy.ndarray or None
        The drawn member's own min/max per bin (its chattering band).
    """

    low: np.ndarray
    high: np.ndarray
    line: np.ndarray | None = None
    line_low: np.ndarray | None = None
    line_high: np.ndarray | None = None


@dataclass(frozen=True, slots=True)
class PeakMark:
    """An extreme a panel marks instead of (or beside) drawing it: a clipped peak, or one between plotted samples.

    Attributes
    ----------
    time : float
        Where it is drawn [s] (the bin of the plotted extreme).
    value : float
        The extreme, signed, in the signal's units.
    clipped : bool
        True: the value lies outside the panel's ``limits`` (drawn at the
        edge). False: it lies inside, but between the plotted samples (the
        full-rate peak of the tables).
    label : str
        The value as the panel prints it.
    """

    time: float
    value: float
    clipped: bool
    label: str


@dataclass(frozen=True, slots=True)
class ResponsePanel:
    """One panel of a response figure.

    Attributes
    ----------
    quantity : str
        ``"output"``, ``"control"`` or ``"dob"``.
    ylabel : str
    band : Band
        Over every plant (``"dob"``: the estimate d̂).
    reference : float or None
        The set point (output panel).
    truth : numpy.ndarray or None
        The true disturbance per bin (``"dob"`` panel).
    limits : tuple of float
        The y range drawn, ``(low, high)``: everything drawn, with a margin,
        unless a peak would flatten the panel (then ``marks`` says where it is cut).
    marks : tuple of PeakMark
        Extremes outside ``limits`` (clipped) or missing from the plotted samples.
    """

    quantity: str
    ylabel: str
    band: Band
    reference: float | None = None
    truth: np.ndarray | None = None
    limits: tuple[float, float] = (0.0, 1.0)
    marks: tuple[PeakMark, ...] = ()


@dataclass(frozen=True, slots=True)
class ResponseFigure:
    """The responses of one controller to one disturbance, over every simulated plant.

    Attributes
    ----------
    id : str
        Stable id: ``"fig-response-<controller>-<disturbance>"``.
    controller, disturbance : str
    caption : str
    time : numpy.ndarray
        Bin centres [s].
    panels : tuple of ResponsePanel
    plants : int
        Plants in the envelope (the nominal plant included when it was simulated).
    line_label : str
        What the drawn line is (``"nominal plant"``, or the named vertex).
    disturbance_start : float or None
        [s].
    line_name : str
        The drawn plant in a legend: ``"nominal plant"`` or ``"drawn plant"``.
    vertex_plants : int
        Vertex plants in the envelope.
    stride : int
        The plotted samples are every ``stride``-th simulated sample (1: all;
        ``trajectories.npz`` keeps plot resolution unless ``--full-trajectories``).
    """

    id: str
    controller: str
    disturbance: str
    caption: str
    time: np.ndarray
    panels: tuple[ResponsePanel, ...]
    plants: int
    line_label: str
    disturbance_start: float | None
    line_name: str = "drawn plant"
    vertex_plants: int = 0
    stride: int = 1


#: The ``plant`` label of the nominal run (:data:`reports.run.simulate.NOMINAL`; the content reads saved files only).
NOMINAL = "nominal"


def _envelope_of(plants: int, vertices: int) -> str:
    """``"9 simulated plants (8 vertex plants and the nominal)"``; ``"8 simulated plants"`` without a nominal run."""
    return f"{plants} simulated plants" + (f" ({vertices} vertex plants and the nominal)" if vertices < plants else "")


def _bins(n: int, points: int) -> np.ndarray:
    return np.linspace(0, n, min(points, n) + 1).astype(int)


def _reduce(x: np.ndarray, edges: np.ndarray, how: str) -> np.ndarray:
    """Per-bin min, max or mean of ``x`` (last axis)."""
    fn = {"min": np.minimum.reduceat, "max": np.maximum.reduceat, "mean": np.add.reduceat}[how]
    out = fn(x, edges[:-1], axis=-1)
    if how == "mean":
        out = out / np.diff(edges)
    return out.astype(np.float32)


#: A peak is clipped when it lies more than this many robust spans (2nd–98th percentile of the band) beyond them.
CLIP_SPANS = 1.0
#: A full-rate peak above the plotted samples by more than this share of the panel's height is marked.
VISIBLE = 0.02


def _pad(lo: float, hi: float, frac: float = 0.06) -> tuple[float, float]:
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    return lo - frac * span, hi + frac * span


def _range(*arrays) -> tuple[float, float]:
    vals = [np.asarray(a, dtype=float) for a in arrays if a is not None]
    return min(float(np.min(v)) for v in vals), max(float(np.max(v)) for v in vals)


def control_limits(time: np.ndarray, band: Band,
                   peak: float | None) -> tuple[tuple[float, float], tuple[PeakMark, ...]]:
    """The y range of a control-signal panel and the extremes it marks.

    Everything drawn is inside the range, and so is the full-rate peak
    ``peak`` (signed like the plotted extreme), unless an extreme lies more
    than :data:`CLIP_SPANS` robust spans (the band's 2nd to 98th percentile)
    beyond them: then the axis stops just past the robust range and the
    extreme is marked at the edge with its value (clipped). A peak inside
    the range but visibly above every plotted sample (by more than
    :data:`VISIBLE` of the panel's height: it fell between the samples
    kept) is marked where it belongs.

    Parameters
    ----------
    time : numpy.ndarray
        Bin centres [s].
    band : Band
        The panel's band over every plant (and its drawn line).
    peak : float or None
        The largest |u| over the group's runs at full rate (``peak_u``); None: the plotted samples only.

    Returns
    -------
    ((float, float), tuple of PeakMark)
    """
    lo_d, hi_d = _range(band.low, band.high, band.line_low, band.line_high, band.line)
    i_hi, i_lo = int(np.argmax(band.high)), int(np.argmin(band.low))
    plotted = max(abs(lo_d), abs(hi_d))
    extra = peak is not None and peak > plotted * (1 + 1e-6) + 1e-12
    if extra:
        if abs(hi_d) >= abs(lo_d):
            hi_d = float(peak)
        else:
            lo_d = -float(peak)
    lo_r, hi_r = float(np.percentile(band.low, 2)), float(np.percentile(band.high, 98))
    span = max(hi_r - lo_r, 1e-9 * max(abs(hi_r), abs(lo_r), 1.0))
    clip_hi, clip_lo = hi_d > hi_r + CLIP_SPANS * span, lo_d < lo_r - CLIP_SPANS * span
    lo = lo_r - 0.15 * span if clip_lo else lo_d
    hi = hi_r + 0.15 * span if clip_hi else hi_d
    margin = 0.06 * (hi - lo if hi > lo else max(abs(hi), 1.0))  # on the sides not cut, of the span shown
    lo, hi = (lo if clip_lo else lo - margin), (hi if clip_hi else hi + margin)
    marks = []
    if clip_hi:
        marks.append(PeakMark(float(time[i_hi]), hi_d, True, f"{hi_d:.3g}"))
    if clip_lo:
        marks.append(PeakMark(float(time[i_lo]), lo_d, True, f"{lo_d:.3g}"))
    if extra and not (clip_hi if abs(hi_d) >= abs(lo_d) else clip_lo) and peak - plotted > VISIBLE * (hi - lo):
        v = hi_d if abs(hi_d) >= abs(lo_d) else lo_d
        marks.append(PeakMark(float(time[i_hi if v > 0 else i_lo]), v, False, f"peak {v:.3g}"))
    return (lo, hi), tuple(marks)


def _peaks(result: StudyResult) -> dict[tuple[str, str], float]:
    """The largest ``peak_u`` per (controller, disturbance) over every run and the tables' worst case."""
    out: dict[tuple[str, str], float] = {}
    sim = result.simulation
    if sim is None:
        return out
    for r in sim.runs:
        v = r.metric("peak_u")
        if v is not None:
            out[(r.controller, r.disturbance)] = max(out.get((r.controller, r.disturbance), 0.0), float(v))
    for w in sim.worst_case:
        v = dict(w.worst).get("peak_u")
        if v is not None:
            out[(w.controller, w.disturbance)] = max(out.get((w.controller, w.disturbance), 0.0), float(v))
    return out


def _responses(result: StudyResult, traj: Trajectories, points: int = PLOT_POINTS) -> tuple[ResponseFigure, ...]:
    summary = result.study.summary
    ref = summary.get("simulation", {}).get("reference")
    starts = {d["name"]: d.get("start") for d in summary.get("disturbances", [])}
    worst_iae: dict[tuple[str, str], tuple[float, str]] = {}
    if result.simulation is not None:
        for r in result.simulation.runs:
            v = r.metric("iae")
            key = (r.controller, r.disturbance)
            if v is not None and (key not in worst_iae or v > worst_iae[key][0]):
                worst_iae[key] = (v, r.plant)
    peaks = _peaks(result)
    h = summary.get("simulation", {}).get("sample_time")
    stride = max(1, round(float(traj.time[1] - traj.time[0]) / h)) if h and traj.time.size > 1 else 1
    edges = _bins(traj.time.size, points)
    t = _reduce(traj.time, edges, "mean")
    groups: dict[tuple[str, str], list[int]] = {}
    for i, lab in enumerate(traj.labels):
        groups.setdefault((lab["controller"], lab["disturbance"]), []).append(i)
    figures = []
    for (ctrl, dist), idx in groups.items():
        plants = [traj.labels[i]["plant"] for i in idx]
        vertices = sum(p != NOMINAL for p in plants)
        if NOMINAL in plants:
            line_i, line_label = idx[plants.index(NOMINAL)], "nominal plant"
        else:
            worst_plant = worst_iae.get((ctrl, dist), (None, plants[0]))[1]
            line_i = idx[plants.index(worst_plant)] if worst_plant in plants else idx[0]
            line_label = f"worst-IAE vertex {traj.labels[line_i]['plant']} (the nominal plant is not simulated)"
        panels = []
        for q, sig, ylabel in (("output", "y", "output y"), ("control", "u", "control u"),
                               ("dob", "d_hat", "disturbance")):
            if sig not in traj.signals:
                continue
            x = np.asarray(traj.signals[sig])[idx]
            if q == "dob" and not np.any(np.isfinite(x)) or (q == "dob" and not any(
                    traj.labels[i].get("dob") in (True, "True", "true", 1) for i in idx)):
                continue
            x = np.nan_to_num(x)
            line = np.asarray(traj.signals[sig])[line_i]
            band = Band(_reduce(x, edges, "min").min(axis=0), _reduce(x, edges, "max").max(axis=0),
                        _reduce(line, edges, "mean"), _reduce(line, edges, "min"), _reduce(line, edges, "max"))
            truth = (_reduce(np.asarray(traj.signals["d"])[line_i], edges, "mean")
                     if q == "dob" and "d" in traj.signals else None)
            reference = ref if q == "output" else None
            if q == "control":
                limits, marks = control_limits(t, band, peaks.get((ctrl, dist)))
            else:
                drawn = (band.low, band.high, truth, None if reference is None else [reference])
                limits, marks = _pad(*_range(*drawn)), ()
            panels.append(ResponsePanel(q, ylabel, band, reference, truth, limits, marks))
        cap = (f"{ctrl} under the {dist} disturbance: band = min/max over {_envelope_of(len(idx), vertices)}; "
               f"line = {line_label}" + (" (the centre of the coefficient box)" if NOMINAL in plants else "") + ".")
        figures.append(ResponseFigure(f"fig-response-{_slug(ctrl)}-{_slug(dist)}", ctrl, dist, cap, t, tuple(panels),
                                      len(idx), line_label, starts.get(dist),
                                      "nominal plant" if NOMINAL in plants else "drawn plant", vertices, stride))
    return tuple(figures)


@dataclass(frozen=True, slots=True)
class ResponseGroup:
    """The response figures of every controller under one disturbance (drawn as one figure).

    Attributes
    ----------
    id : str
        Stable id: ``"fig-responses-<disturbance>"``.
    disturbance : str
    figures : tuple of ResponseFigure
        One per controller, in the study's order (variants side by side).
    caption : str
    """

    id: str
    disturbance: str
    figures: tuple[ResponseFigure, ...]
    caption: str


#: Why d̂ differs from d on a vertex plant (the response figures' captions).
DOB_NOTE = ("The DOB estimates the lumped disturbance, the true d plus the model mismatch (P − Pn) acting on u, "
            "filtered by Q: on a plant P ≠ Pn, d̂ differs from d even in steady state, so the d̂ band is wider than d.")


def _ordinal(n: int) -> str:
    """``21st``, ``2nd``, ``13th``."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _response_groups(responses: Sequence[ResponseFigure]) -> tuple[ResponseGroup, ...]:
    by: dict[str, list[ResponseFigure]] = {}
    for f in responses:
        by.setdefault(f.disturbance, []).append(f)
    out = []
    for dist, figs in by.items():
        nominal = all(f.line_name == "nominal plant" for f in figs)
        line = ("the nominal plant (the centre of the coefficient box)" if nominal else
                "the worst-IAE vertex plant of each controller (the nominal plant is not simulated)")
        marks = [(f.controller, m) for f in figs for p in f.panels for m in p.marks]
        clipped = [f"{c} ({m.label})" for c, m in marks if m.clipped]
        between = [f"{c} ({m.label.removeprefix('peak ')})" for c, m in marks if not m.clipped]
        notes = ""
        if clipped:
            notes += (" The u axis is cut for readability where a peak would flatten the panel; the peak is marked ▲ "
                      f"at the edge with its value: {', '.join(clipped)}.")
        if between:
            notes += (" ▲ peak: the full-rate peak |u| of the tables, which falls between the plotted samples: "
                      f"{', '.join(between)}.")
        if any(p.quantity == "dob" for f in figs for p in f.panels):
            notes += " " + DOB_NOTE
        if figs[0].stride > 1:
            notes += (f" Drawn from every {_ordinal(figs[0].stride)} simulated sample (trajectories.npz; the tables "
                      "use every sample): chattering faster than that can show as a slower oscillation; "
                      "--full-trajectories keeps every sample.")
        shown = "output y, control u" + (", DOB estimate d̂ against the true d" if any(
            p.quantity == "dob" for f in figs for p in f.panels) else "")
        out.append(ResponseGroup(f"fig-responses-{_slug(dist)}", dist, tuple(figs), (
            f"{dist} disturbance: per controller (rows) {shown}; "
            f"light band = min/max over the {_envelope_of(figs[0].plants, figs[0].vertex_plants)}, "
            f"dark = {line} (for u: its mean per plotted bin as a line, its own min/max behind it as a darker band, "
            f"which chattering widens).{notes}")))
    return tuple(out)
