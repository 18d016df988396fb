"""``dobsmc simulate``: every controller of a study on every vertex plant under every disturbance.

:func:`study_runs` turns a study's design values (:func:`reports.builder.build_study`) into the batch of
:class:`design.simulate.Run` (Kharitonov vertex plants × controllers as
configured — each with its own LPF and DOB setting — × disturbances; one run
without disturbance if the study lists none); :func:`run_simulate` simulates
it, computes the metrics and their worst case over the plant members, writes
into the output folder (``--out DIR``, default ``./dobsmc-out``; :mod:`reports.outputs`)

- ``trajectories.npz`` (or ``trajectories.csv`` with ``csv=True``): ``time``
  and per run ``y, u, u_c, d, d_hat, s`` plus the run labels;
- ``metrics.csv`` and ``metrics.json`` (per run and worst case),

and returns the text (or JSON) to print. Measurement noise
(``simulation.noise_std``) is the same seeded band-limited signal in every run
(common random numbers), band-limited to 100 Hz or a quarter of the sample
rate, whichever is lower.
"""

from __future__ import annotations

import csv as _csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from design.controller_values import MSMC, PID, PIDSMC, SMC
from design.disturbances import BandLimitedNoise
from design.errors import DesignError
from design.metrics import Aggregate, MetricsTable, compute_metrics, worst_case
from design.simulate import Run, Trajectories, simulate

from .builder import BuiltController, StudyValues, build_study
from .errors import StudyError
from .exit_codes import EXIT_OK
from .outputs import OutputFolder, output_dir

__all__ = ["study_runs", "StudySimulation", "simulate_study", "run_simulate", "TABLE_COLUMNS"]

#: The controller values the batch simulator runs.
SIMULATED = (PID, SMC, MSMC, PIDSMC)

#: Columns of the printed worst-case table: (metric, header, format).
TABLE_COLUMNS = (
    ("iae", "IAE", "{:.4g}"), ("ise", "ISE", "{:.4g}"), ("itae", "ITAE", "{:.4g}"),
    ("overshoot", "OS%", "{:.3g}"), ("settling_time", "Ts[s]", "{:.3g}"),
    ("steady_state_error", "|ess|", "{:.2g}"), ("peak_u", "max|u|", "{:.3g}"),
    ("tv_u", "TV(u)", "{:.4g}"), ("peak_dev", "dev", "{:.3g}"), ("recovery_time", "Trec[s]", "{:.3g}"),
    ("dob_rms", "DOB rms", "{:.2g}"),
)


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
    values : reports.builder.StudyValues
        From :func:`reports.builder.build_study`.

    Returns
    -------
    list of design.simulate.Run
    """
    family = values.plant
    nominal = family.nominal()
    sim = values.simulation
    noise = None
    if sim.noise_std > 0:
        noise = BandLimitedNoise(sim.noise_std, min(100.0, 0.25 / sim.sample_time), sim.seed)
    disturbances = list(values.disturbances) or [("none", None)]
    runs = []
    for c in values.controllers:
        _simulated(c)
        strategy = c.strategy(values.dob)
        for vertex in family.vertices():
            for dname, dist in disturbances:
                runs.append(Run(vertex.tf, strategy, dist, sim.reference, noise, nominal, labels=(
                    ("controller", c.name), ("type", c.type), ("lpf", c.lpf is not None),
                    ("dob", c.dob), ("disturbance", dname), ("plant", vertex.label))))
    return runs


def _fmt(fmt: str, v: float) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def _table(agg) -> list[str]:
    by = list(agg.by)
    head = ["controller", "disturbance"] + [h for _, h, _ in TABLE_COLUMNS]
    rows = []
    for rec in agg.as_records():
        rows.append([str(rec["controller"]), str(rec["disturbance"])] +
                    [_fmt(f, rec[m]) for m, _, f in TABLE_COLUMNS])
    widths = [max(len(h), *(len(r[j]) for r in rows)) if rows else len(h) for j, h in enumerate(head)]
    line = lambda cells: "  ".join(c.rjust(w) if j > 1 else c.ljust(w) for j, (c, w) in enumerate(zip(cells, widths)))
    del by
    return [line(head), line(["-" * w for w in widths])] + [line(r) for r in rows]


def _write_outputs(folder: OutputFolder, traj, table, agg, as_csv: bool) -> list[str]:
    """Write trajectories and metrics atomically into an open output folder; return the paths."""
    labels = traj.describe()
    before = len(folder.names)
    if as_csv:
        def trajectories(fh) -> None:
            w = _csv.writer(fh)
            w.writerow(["run", "time", "y", "u", "u_c", "d", "d_hat", "s"])
            for i in range(len(traj.runs)):
                block = np.column_stack([np.full(traj.time.size, i), traj.time, traj.y[i], traj.u[i], traj.u_c[i],
                                         traj.d[i], traj.d_hat[i], traj.s[i]])
                for row in block:
                    w.writerow([int(row[0])] + [repr(float(v)) for v in row[1:]])
        folder.write_csv("trajectories.csv", trajectories)
        folder.write_text("runs.json", json.dumps(labels, indent=1) + "\n")
    else:
        folder.save_npz("trajectories.npz", time=traj.time, y=traj.y, u=traj.u, u_c=traj.u_c, d=traj.d,
                        d_hat=traj.d_hat, s=traj.s, labels=np.array(json.dumps(labels)))
    records = table.as_records()

    def metrics(fh) -> None:
        w = _csv.DictWriter(fh, fieldnames=list(records[0]))
        w.writeheader()
        w.writerows(records)
    folder.write_csv("metrics.csv", metrics)
    folder.write_json("metrics.json", _payload(traj, table, agg))
    return [str(p) for p in folder.files[before:]]


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _payload(traj, table, agg) -> dict:
    return {
        "runs": [{k: _clean(v) for k, v in r.items()} for r in table.as_records()],
        "worst_case": [{k: _clean(v) for k, v in r.items()} for r in agg.as_records()],
        "settings": {**table.settings, "sample_time": traj.sample_time, "horizon": traj.horizon},
        "timing": {"wall_time": traj.wall_time, "step_time": traj.step_time, "runs": len(traj.runs)},
    }


@dataclass(frozen=True, slots=True)
class StudySimulation:
    """The simulation of a study: its runs, trajectories, metrics and their worst case.

    Attributes
    ----------
    runs : tuple of design.simulate.Run
    trajectories : design.simulate.Trajectories
    metrics : design.metrics.MetricsTable
    worst_case : design.metrics.Aggregate
        Worst case over the vertex plants, by controller and disturbance.
    """

    runs: tuple[Run, ...]
    trajectories: Trajectories
    metrics: MetricsTable
    worst_case: Aggregate

    def __post_init__(self) -> None:
        object.__setattr__(self, "runs", tuple(self.runs))
        for name, kind in (("trajectories", Trajectories), ("metrics", MetricsTable), ("worst_case", Aggregate)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"StudySimulation.{name}: must be a {kind.__module__}.{kind.__name__}, "
                                f"got {type(getattr(self, name)).__name__}")

    def payload(self) -> dict:
        """JSON-ready metrics per run, worst case, settings and timing (``metrics.json``).

        Returns
        -------
        dict
            ``{"runs", "worst_case", "settings", "timing"}``; a metric that
            is not finite is None. :class:`reports.result.SimulationResult`
            reads it.
        """
        return _payload(self.trajectories, self.metrics, self.worst_case)

    def write(self, folder: OutputFolder, *, csv: bool = False) -> list[str]:
        """Write trajectories and metrics atomically into an open output folder.

        Parameters
        ----------
        folder : reports.outputs.OutputFolder
            Inside its ``with`` block.
        csv : bool
            Write ``trajectories.csv`` and ``runs.json`` instead of
            ``trajectories.npz``.

        Returns
        -------
        list of str
            The paths written.
        """
        return _write_outputs(folder, self.trajectories, self.metrics, self.worst_case, csv)

    def table_lines(self) -> list[str]:
        """The printed worst-case table."""
        return _table(self.worst_case)


def simulate_study(study, *, values: StudyValues | None = None, progress: bool = False) -> StudySimulation:
    """Simulate every run of a study and compute its metrics; writes nothing.

    Parameters
    ----------
    study : reports.study.Study
    values : reports.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.builder.build_study`); built here otherwise.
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
    runs = study_runs(build_study(study) if values is None else values)
    sim = study.simulation
    try:
        traj = simulate(runs, horizon=sim.horizon, sample_time=sim.sample_time, progress=progress,
                        memory_budget=sim.memory_budget)
    except DesignError as e:  # the engine names its argument ``runs``; the study's key is ``run``
        raise (e.rebase("runs", "run") if e.field else e.at("simulation")) from e
    table = compute_metrics(traj)
    return StudySimulation(tuple(runs), traj, table, worst_case(table, by=("controller", "disturbance")))


def run_simulate(study, *, out: Path | None = None, as_json: bool = False, csv: bool = False,
                 progress: bool = False) -> tuple[int, str]:
    """Simulate a study; write the outputs into ``out``; return ``(exit_code, text)``.

    Parameters
    ----------
    study : reports.study.Study
        A validated study.
    out : Path, optional
        Output directory (created); default :data:`reports.outputs.DEFAULT_OUT`
        (``./dobsmc-out``). Files an earlier dobsmc run left there are
        removed (:class:`reports.outputs.OutputFolder`); nothing is written
        when the study does not validate.
    as_json : bool
        Return one JSON object (metrics per run, worst case, settings, timing,
        and ``out``/``files``: the folder and the paths written).
    csv : bool
        Write ``trajectories.csv`` (long format) and ``runs.json`` instead of
        ``trajectories.npz``.
    progress : bool
        Show a progress bar while simulating.

    Raises
    ------
    StudyError
        A controller that cannot be simulated (gains missing, type ``tf``), a
        disturbance edge off the sample grid, an unbuildable DOB.
    OSError
        If the folder cannot be written.
    """
    result = simulate_study(study, progress=progress)
    runs, traj, table, agg = result.runs, result.trajectories, result.metrics, result.worst_case
    sim = study.simulation
    folder_path = output_dir(out)
    with OutputFolder(folder_path, command="simulate", study=study.name) as folder:
        written = _write_outputs(folder, traj, table, agg, csv)
        names = folder.names
    if as_json:
        return EXIT_OK, json.dumps({**_payload(traj, table, agg), "out": str(folder_path), "files": written},
                             indent=1, allow_nan=False)
    lines = [f"{study.name}: {len(runs)} runs ({len(study.controllers)} controllers × "
             f"{len(study.plant.family.vertices())} vertex plants × {max(1, len(study.disturbances))} disturbances), "
             f"{sim.horizon:g} s at h = {sim.sample_time:g} s in {traj.wall_time:.2f} s",
             "worst case over the vertex plants:", ""]
    lines += _table(agg)
    lines += ["", f"wrote {folder_path}: " + ", ".join(names)]
    return EXIT_OK, "\n".join(lines)
