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
    """

    quantity: str
    ylabel: str
    band: Band
    reference: float | None = None
    truth: np.ndarray | None = None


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
            truth = _reduce(np.asarray(traj.signals["d"])[line_i], edges, "mean") if q == "dob" and "d" in traj.signals \
                else None
            panels.append(ResponsePanel(q, ylabel, band, ref if q == "output" else None, truth))
        cap = (f"{ctrl} under the {dist} disturbance: band = min/max over {_envelope_of(len(idx), vertices)}; "
               f"line = {line_label}" + (" (the centre of the coefficient box)" if NOMINAL in plants else "") + ".")
        figures.append(ResponseFigure(f"fig-response-{_slug(ctrl)}-{_slug(dist)}", ctrl, dist, cap, t, tuple(panels),
                                      len(idx), line_label, starts.get(dist),
                                      "nominal plant" if NOMINAL in plants else "drawn plant", vertices))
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


def _response_groups(responses: Sequence[ResponseFigure]) -> tuple[ResponseGroup, ...]:
    by: dict[str, list[ResponseFigure]] = {}
    for f in responses:
        by.setdefault(f.disturbance, []).append(f)
    out = []
    for dist, figs in by.items():
        nominal = all(f.line_name == "nominal plant" for f in figs)
        line = ("the nominal plant (the centre of the coefficient box)" if nominal else
                "the worst-IAE vertex plant of each controller (the nominal plant is not simulated)")
        out.append(ResponseGroup(f"fig-responses-{_slug(dist)}", dist, tuple(figs), (
            f"{dist} disturbance: per controller (rows) output y, control u, DOB estimate d̂ against the true d; "
            f"light band = min/max over the {_envelope_of(figs[0].plants, figs[0].vertex_plants)}, "
            f"dark = {line}.")))
    return tuple(out)
