"""The overlay figure data: the output of every controller on one axis per plant, the paper's Figs 18–21.

Per disturbance, one panel for the nominal plant (when it was simulated) and
one for the worst vertex plant: the vertex plant whose largest IAE over the
controllers is the largest (full-rate metrics of ``results.json``). The lines
are the saved trajectories' bin means (:mod:`.responses`).

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reports.result.study_result import StudyResult

from .equations import _slug
from .responses import NOMINAL, Trajectories, _bins, _pad, _range, _reduce
from .sections import PLOT_POINTS


@dataclass(frozen=True, slots=True)
class OverlayPanel:
    """One plant's outputs of every controller, on one axis.

    Attributes
    ----------
    plant : str
        The run's plant label (``"nominal"`` or a vertex label).
    title : str
        What the panel shows, e.g. ``"nominal plant (box centre)"``.
    lines : tuple of numpy.ndarray
        Output y per controller (in :attr:`OverlayFigure.controllers` order), mean per plotted bin.
    """

    plant: str
    title: str
    lines: tuple[np.ndarray, ...]


@dataclass(frozen=True, slots=True)
class OverlayFigure:
    """The output of every controller under one disturbance on one axis per plant (the paper's Figs 18–21).

    Attributes
    ----------
    id : str
        Stable id: ``"fig-overlay-<disturbance>"``.
    disturbance : str
    controllers : tuple of str
        In the study's order; one line each.
    time : numpy.ndarray
        Bin centres [s].
    panels : tuple of OverlayPanel
        The nominal plant (when simulated), then the worst vertex plant.
    worst_plant : str
        The vertex plant with the largest worst-case IAE over the controllers.
    worst_iae : float
        That IAE [y·s] (full-rate, from the simulation's metrics).
    worst_controller : str
        The controller it belongs to.
    reference : float or None
    disturbance_start : float or None
        [s].
    limits : tuple of float
        The y range drawn (every line inside).
    caption : str
    """

    id: str
    disturbance: str
    controllers: tuple[str, ...]
    time: np.ndarray
    panels: tuple[OverlayPanel, ...]
    worst_plant: str
    worst_iae: float
    worst_controller: str
    reference: float | None
    disturbance_start: float | None
    limits: tuple[float, float]
    caption: str


def _overlays(result: StudyResult, traj: Trajectories, points: int = 2 * PLOT_POINTS) -> tuple[OverlayFigure, ...]:
    """Per disturbance, y of every controller on the nominal plant and on the worst vertex plant.

    The worst vertex plant of a disturbance is the vertex plant whose largest
    IAE over the controllers is the largest (IAE from the full-rate metrics).
    """
    if result.simulation is None:
        return ()
    summary = result.study.summary
    ref = summary.get("simulation", {}).get("reference")
    starts = {d["name"]: d.get("start") for d in summary.get("disturbances", [])}
    iae: dict[tuple[str, str], tuple[float, str]] = {}  # (disturbance, plant) -> worst IAE over controllers
    for r in result.simulation.runs:
        v = r.metric("iae")
        if v is not None and r.plant != NOMINAL and v > iae.get((r.disturbance, r.plant), (-1.0, ""))[0]:
            iae[(r.disturbance, r.plant)] = (float(v), r.controller)
    row = {(lab["controller"], lab["disturbance"], lab["plant"]): i for i, lab in enumerate(traj.labels)}
    order = [c.name for c in result.controllers]
    edges = _bins(traj.time.size, points)
    t = _reduce(traj.time, edges, "mean")
    y = np.asarray(traj.signals["y"])
    figures = []
    for dist in dict.fromkeys(lab["disturbance"] for lab in traj.labels):
        present = {c for (c, d, _) in row if d == dist}
        ctrls = [c for c in order if c in present]
        candidates = {p: v for (d, p), v in iae.items() if d == dist and all((c, d, p) in row for c in ctrls)}
        if not ctrls or not candidates:
            continue
        worst = max(candidates, key=lambda p: candidates[p][0])
        worst_iae, worst_ctrl = candidates[worst]
        panels = []
        if all((c, dist, NOMINAL) in row for c in ctrls):
            panels.append(OverlayPanel(NOMINAL, "nominal plant (box centre)", tuple(
                _reduce(y[row[(c, dist, NOMINAL)]], edges, "mean") for c in ctrls)))
        panels.append(OverlayPanel(worst, f"worst vertex plant {worst}", tuple(
            _reduce(y[row[(c, dist, worst)]], edges, "mean") for c in ctrls)))
        lo, hi = _range(*(line for p in panels for line in p.lines), None if ref is None else [ref])
        cap = (f"{dist} disturbance: output y of every controller on one axis, on the "
               + ("nominal plant (left) and on the " if panels[0].plant == NOMINAL else "")
               + f"worst vertex plant {worst}" + (" (right)" if len(panels) > 1 else "")
               + f": the vertex plant with the largest worst-case IAE over the controllers "
               f"({worst_iae:.3g} y·s, {worst_ctrl}); as the paper's Figs 18–21 compare the strategies.")
        figures.append(OverlayFigure(f"fig-overlay-{_slug(dist)}", dist, tuple(ctrls), t, tuple(panels), worst,
                                     worst_iae, worst_ctrl, ref, starts.get(dist), _pad(lo, hi), cap))
    return tuple(figures)
