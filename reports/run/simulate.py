"""The simulate runner: every controller of a study on every vertex plant and the nominal plant under every disturbance.

:func:`study_runs` turns a study's design values (:func:`reports.study.builder.build_study`) into the batch of
:class:`design.simulation.simulate.Run` (controllers as configured — each with its own
LPF and DOB setting — × the Kharitonov vertex plants and the nominal plant ×
disturbances; one run without disturbance if the study lists none). The
nominal plant is the centre of the coefficient box, labelled
``plant = "nominal"`` (:data:`NOMINAL`): the reports draw it inside the
envelope over the vertex plants. :func:`simulate_study` simulates the batch
and computes the metrics of every run and their worst case over the *vertex*
plants only (the nominal run is listed with its metrics but takes no part in
the worst case), as a frozen :class:`StudySimulation`; nothing is printed or
written (the files are written by :mod:`reports.output.study_files`, the
table printed by :mod:`reports.cli`). Measurement noise
(``simulation.noise_std``) is the same seeded band-limited signal in every run
(common random numbers), band-limited to 100 Hz or a quarter of the sample
rate, whichever is lower.

With ``simulation.search > 0`` :func:`simulate_study` then searches the
coefficient box for plants worse than the vertices
(:func:`design.simulation.interior.search_interior`, one run template per
controller × disturbance, the vertex metrics taken from the batch above):
:attr:`StudySimulation.search`. The vertex worst cases are unchanged; the
search's worst found is a lower bound on the true worst case over the box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from design.control.values import MSMC, PID, PIDSMC, SMC
from design.simulation.disturbances import BandLimitedNoise
from design.simulation.interior import SEARCHED, InteriorSearch, search_interior
from design.errors import DesignError
from design.simulation.metrics import Aggregate, MetricsTable, compute_metrics, worst_case
from design.simulation.simulate import Run, Trajectories, simulate

from reports.study.builder import BuiltController, StudyValues, build_study
from reports.study.errors import StudyError

__all__ = ["SIMULATED", "NOMINAL", "SEARCH_LABELS", "study_runs", "vertex_metrics", "search_templates",
           "search_payload", "StudySimulation", "simulate_study"]

#: How the two worst cases of ``simulation.search`` are named wherever they are shown.
SEARCH_LABELS = {"vertex": "vertices", "search": "search (lower bound on the true worst case)"}

#: The controller values the batch simulator runs.
SIMULATED = (PID, SMC, MSMC, PIDSMC)

#: The ``plant`` label of the run on the nominal plant (the box centre); vertex labels read ``N:K1/D:K2``.
NOMINAL = "nominal"


def _simulated(c: BuiltController) -> None:
    """Refuse a controller the simulator cannot run: a free gain, or a type it does not simulate."""
    free = c.value.free_gains()
    if free:
        raise StudyError(
            f"{c.path}.{free[0]}",
            "is not given; simulation needs every gain (run `dobsmc synth` first or give it in the study)",
        )
    if not isinstance(c.value, SIMULATED):
        raise StudyError(
            f"{c.path}.type",
            f"{c.type!r} cannot be simulated yet; the simulator runs pid, smc, msmc and pidsmc",
        )


def study_runs(values: StudyValues) -> list[Run]:
    """The batch of runs of a study's design values (see the module docstring).

    Parameters
    ----------
    values : reports.study.builder.StudyValues
        From :func:`reports.study.builder.build_study`.

    Returns
    -------
    list of design.simulation.simulate.Run
    """
    family = values.plant
    nominal = family.nominal()
    sim = values.simulation
    noise = None
    if sim.noise_std > 0:
        noise = BandLimitedNoise(sim.noise_std, min(100.0, 0.25 / sim.sample_time), sim.seed)
    disturbances = list(values.disturbances) or [("none", None)]
    plants = [(v.tf, v.label) for v in family.vertices()] + [(nominal, NOMINAL)]
    runs = []
    for c in values.controllers:
        _simulated(c)
        strategy = c.strategy(values.dob)
        for plant, label in plants:
            for dname, dist in disturbances:
                runs.append(Run(plant, strategy, dist, sim.reference, noise, nominal, labels=(
                    ("controller", c.name), ("type", c.type), ("lpf", c.lpf is not None),
                    ("dob", c.dob), ("disturbance", dname), ("plant", label))))
    return runs


def vertex_metrics(table: MetricsTable) -> MetricsTable:
    """The rows of a metrics table that belong to vertex plants (every run but the nominal one).

    Parameters
    ----------
    table : design.simulation.metrics.MetricsTable
        The metrics of :func:`study_runs`' batch.

    Returns
    -------
    design.simulation.metrics.MetricsTable
        The same columns and settings, without the runs labelled
        ``plant = "nominal"``.
    """
    keep = [i for i, lab in enumerate(table.labels) if lab.get("plant") != NOMINAL]
    values = np.asarray(table.values)[keep].reshape(len(keep), len(table.names))
    values.setflags(write=False)
    return MetricsTable(table.names, values, tuple(table.labels[i] for i in keep),
                        tuple(table.onsets[i] for i in keep), table.settings)


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _payload(traj, table, agg, search) -> dict:
    out = {
        "runs": [{k: _clean(v) for k, v in r.items()} for r in table.as_records()],
        "worst_case": [{k: _clean(v) for k, v in r.items()} for r in agg.as_records()],
        "settings": {**table.settings, "sample_time": traj.sample_time, "horizon": traj.horizon},
        "timing": {"wall_time": traj.wall_time, "step_time": traj.step_time, "runs": len(traj.runs)},
    }
    if search is not None:
        out["search"] = search_payload(search)
    return out


def search_templates(runs) -> list[Run]:
    """One run template per controller × disturbance for the interior search: the nominal run without its
    ``plant`` label (the search replaces the plant).

    Parameters
    ----------
    runs : sequence of design.simulation.simulate.Run
        :func:`study_runs`' batch.

    Returns
    -------
    list of design.simulation.simulate.Run
    """
    return [replace(r, labels=tuple((k, v) for k, v in r.labels if k != "plant"))
            for r in runs if r.describe().get("plant") == NOMINAL]


def _vertex_values(templates, family, table: MetricsTable, metrics) -> np.ndarray:
    """The table's metrics of every template on every vertex plant: ``(templates, vertices, metrics)``."""
    rows = {(lab["controller"], lab["disturbance"], lab["plant"]): i for i, lab in enumerate(table.labels)}
    cols = [table.names.index(m) for m in metrics]
    values = np.asarray(table.values)
    return np.array([[values[rows[(t.describe()["controller"], t.describe()["disturbance"], v.label)], cols]
                      for v in family.vertices()] for t in templates]).reshape(len(templates), -1, len(cols))


def search_payload(search: InteriorSearch) -> dict:
    """The JSON data of an interior search (``results.json``'s ``simulation.search``).

    Parameters
    ----------
    search : design.simulation.interior.InteriorSearch

    Returns
    -------
    dict
        ``{"labels", "settings", "non_finite", "simulations", "runs", "timing", "cases"}``; each case
        ``{"controller", "disturbance", "metric", "vertex": {"value", "plant"},
        "search": {"value", "plant": {"num", "den", "coordinates"}}, "improved"}``
        (a value that is not finite is None).
    """
    cases = []
    for c in search.cases:
        lab = c.describe()
        cases.append({
            "controller": lab["controller"], "disturbance": lab["disturbance"], "metric": c.metric,
            "vertex": {"value": _clean(c.vertex_value), "plant": c.vertex_label},
            "search": {"value": _clean(c.value), "plant": {"num": list(c.plant.num), "den": list(c.plant.den),
                                                            "coordinates": list(c.plant.coordinates)}},
            "improved": c.improved,
        })
    return {
        "labels": dict(SEARCH_LABELS),
        "settings": {"samples": search.samples, "rounds": search.rounds, "directions": search.directions,
                     "probes": search.probes, "seed": search.seed, "metrics": list(search.metrics),
                     "coordinates": list(search.coordinates)},
        "non_finite": search.non_finite, "simulations": search.simulations, "runs": search.runs,
        "timing": {"wall_time": search.wall_time},
        "cases": cases,
    }



@dataclass(frozen=True, slots=True)
class StudySimulation:
    """The simulation of a study: its runs, trajectories, metrics and their worst case.

    Attributes
    ----------
    runs : tuple of design.simulation.simulate.Run
        Every vertex plant and the nominal plant (:func:`study_runs`).
    trajectories : design.simulation.simulate.Trajectories
    metrics : design.simulation.metrics.MetricsTable
        One row per run, the nominal runs included.
    worst_case : design.simulation.metrics.Aggregate
        Worst case over the vertex plants (the nominal runs excluded), by
        controller and disturbance.
    search : design.simulation.interior.InteriorSearch or None
        The search of the box interior per controller × disturbance × metric
        (its worst found a lower bound on the true worst case); None when
        ``simulation.search = 0``.
    """

    runs: tuple[Run, ...]
    trajectories: Trajectories
    metrics: MetricsTable
    worst_case: Aggregate
    search: InteriorSearch | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "runs", tuple(self.runs))
        for name, kind in (("trajectories", Trajectories), ("metrics", MetricsTable), ("worst_case", Aggregate)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"StudySimulation.{name}: must be a {kind.__module__}.{kind.__name__}, "
                                f"got {type(getattr(self, name)).__name__}")
        if self.search is not None and not isinstance(self.search, InteriorSearch):
            raise TypeError(f"StudySimulation.search: must be a design.simulation.interior.InteriorSearch or None, "
                            f"got {type(self.search).__name__}")

    def payload(self) -> dict:
        """JSON-ready metrics per run, worst case, settings and timing (``metrics.json``).

        Returns
        -------
        dict
            ``{"runs", "worst_case", "settings", "timing"}`` and, with a
            search, ``"search"`` (:func:`search_payload`); a metric that is
            not finite is None. :class:`reports.result.simulation_result.SimulationResult`
            reads it.
        """
        return _payload(self.trajectories, self.metrics, self.worst_case, self.search)


def simulate_study(study, *, values: StudyValues | None = None, progress: bool = False) -> StudySimulation:
    """Simulate every run of a study and compute its metrics; writes nothing.

    Parameters
    ----------
    study : reports.study.specs.Study
    values : reports.study.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.study.builder.build_study`); built here otherwise.
    progress : bool
        Show a progress bar while simulating.

    Returns
    -------
    StudySimulation

    Raises
    ------
    StudyError
        A controller that cannot be simulated, a disturbance edge off the
        sample grid, an unbuildable DOB.
    """
    values = build_study(study) if values is None else values
    runs = study_runs(values)
    sim = study.simulation
    try:
        traj = simulate(runs, horizon=sim.horizon, sample_time=sim.sample_time, progress=progress,
                        memory_budget=sim.memory_budget)
    except DesignError as e:  # the engine names its argument ``runs``; the study's key is ``run``
        raise (e.rebase("runs", "run") if e.field else e.at("simulation")) from e
    table = compute_metrics(traj)
    search = None
    if sim.search > 0:
        templates = search_templates(runs)
        try:
            search = search_interior(values.plant, templates, horizon=sim.horizon, sample_time=sim.sample_time,
                                     metrics=SEARCHED, samples=sim.search, rounds=sim.search_rounds,
                                     directions=sim.search_directions, probes=sim.search, seed=sim.seed,
                                     vertex_values=_vertex_values(templates, values.plant, table, SEARCHED),
                                     memory_budget=sim.memory_budget)
        except DesignError as e:  # the search's batches are its own: name the key that made them
            raise StudyError("simulation.search", f"= {sim.search}: the search's batch is refused "
                                                  f"({e.field}: {e.detail}); lower it or set 0") from e
    return StudySimulation(tuple(runs), traj, table,
                           worst_case(vertex_metrics(table), by=("controller", "disturbance")), search)
