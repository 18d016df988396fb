"""The cases of ``benchmarks/simulation.py``: which runs, which horizon, which sample time, which signals.

A library of the simulation benchmark (importable, so the benchmark can be
re-run unchanged on any engine): :func:`case_runs` returns the batch of one
case as :class:`design.simulation.batch.Run` values, :data:`CASES` the cases.

The runs come from the shipped third-order study
(``examples/paper-third-order.toml``: ``24/(s³ + 9 s² + 26 s + 24)``, every
coefficient ±20 %, its DOB ``Q = 1/(0.02 s + 1)³``, its 12 controllers — PID,
SMC, M-SMC and PID-surface SMC, each with the DOB, without it and with the
low-pass filter — and its 5 disturbances), built the way ``reports/run``
builds them (:func:`reports.study.builder.build_study`, each controller's
:meth:`strategy`, the box centre as the sliding laws' model). The study's
numerator is a constant interval, so its 4 × 4 Kharitonov pairings are 2 × 4 =
8 distinct vertex plants (:meth:`design.plant.interval_plant.IntervalPlant.vertices`);
the runs use those 8.

Run ``i`` of a batch is controller ``i mod 12``, disturbance ``i mod 5`` and
vertex ``(i + ⌊i/120⌋) mod 8``: the map is a bijection of ``0 … 479`` onto the
12 × 5 × 8 combinations, and every prefix mixes laws, filters, DOB and
disturbances (the first 8 runs are 8 different controllers). Beyond 480 the
combinations repeat with the reference raised by 0.05 per round (1.0, 1.05,
…), so every run of a 10,000-run batch is distinct while the number of
distinct linear structures stays the study's (8 plants × {plain, LPF, DOB,
LPF + DOB} as the controllers use them).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

__all__ = ["Case", "CASES", "STUDY", "study_parts", "mixed_runs", "case_runs"]

#: The study the runs come from.
STUDY = Path(__file__).resolve().parents[2] / "examples" / "paper-third-order.toml"


@dataclass(frozen=True, slots=True)
class Case:
    """One benchmark case.

    Parameters
    ----------
    name : str
        The case's name (``--only NAME``).
    runs : int
        Runs in the batch.
    horizon : float
        Simulated time [s].
    sample_time : float
        Controller sample time h [s].
    record : tuple of str
        The signals recorded (:data:`design.simulation.trajectories.SIGNALS`).
    quick_runs, quick_horizon : int, float
        The smaller batch and horizon of ``--quick`` (a smoke run).
    """

    name: str
    runs: int
    horizon: float
    sample_time: float
    record: tuple = ("y",)
    quick_runs: int = 8
    quick_horizon: float = 1.0

    def samples(self, quick: bool = False) -> int:
        """Samples ``K`` of the horizon (the trajectories have ``K + 1``)."""
        return int(round(self.settings(quick)[1] / self.sample_time))

    def settings(self, quick: bool = False) -> tuple:
        """``(runs, horizon, sample_time, record)``, shortened with ``quick``."""
        if quick:
            return min(self.runs, self.quick_runs), min(self.horizon, self.quick_horizon), self.sample_time, \
                self.record
        return self.runs, self.horizon, self.sample_time, self.record

    def output_bytes(self, quick: bool = False) -> int:
        """Bytes of the recorded outputs: ``8 · runs · (K + 1)`` per signal."""
        runs = self.settings(quick)[0]
        return 8 * runs * (self.samples(quick) + 1) * len(self.record)


#: The cases, in the order the benchmark runs them.
CASES = {c.name: c for c in (
    Case("8 runs", 8, 10.0, 1e-3),
    Case("64 runs", 64, 10.0, 1e-3),
    Case("320 runs", 320, 10.0, 1e-3),
    Case("1,280 runs", 1280, 10.0, 1e-3, quick_runs=64),
    Case("10,000 runs", 10000, 10.0, 1e-3, quick_runs=256),
    Case("8 runs x 1000 s", 8, 1000.0, 1e-3, quick_horizon=20.0),
    Case("8 runs, h = 1e-5", 8, 10.0, 1e-5, quick_horizon=0.2),
    Case("10,000 runs, y and u", 10000, 10.0, 1e-3, record=("y", "u"), quick_runs=256),
)}


@lru_cache(maxsize=1)
def study_parts():
    """The study's controllers, vertex plants, disturbances, nominal plant and reference, built once.

    Returns
    -------
    tuple
        ``(controllers, vertices, disturbances, nominal, reference)``: controllers as
        ``(name, type, lpf, dob, Strategy)``, vertices as ``(label, TransferFunction)``,
        disturbances as ``(name, profile)``.
    """
    from reports.study.builder import build_study
    from reports.study.loader import load_study

    values = build_study(load_study(STUDY))
    controllers = tuple((c.name, c.type, c.lpf is not None, c.dob, c.strategy(values.dob))
                        for c in values.controllers)
    vertices = tuple((v.label, v.tf) for v in values.plant.vertices())
    return controllers, vertices, tuple(values.disturbances), values.plant.nominal(), values.simulation.reference


def mixed_runs(n: int) -> list:
    """``n`` runs of the study, mixed as the module docstring says.

    Parameters
    ----------
    n : int
        Runs wanted (>= 0).

    Returns
    -------
    list of design.simulation.batch.Run
    """
    from design.simulation.batch import Run

    controllers, vertices, disturbances, nominal, reference = study_parts()
    nc, nd, nv = len(controllers), len(disturbances), len(vertices)
    period = nc * nd * nv
    runs = []
    for i in range(n):
        name, kind, lpf, dob, strategy = controllers[i % nc]
        dname, dist = disturbances[i % nd]
        vlabel, plant = vertices[(i + (i % period) // (nc * nd)) % nv]
        rounds = i // period
        runs.append(Run(plant, strategy, dist, reference + 0.05 * rounds, nominal=nominal, labels=(
            ("controller", name), ("type", kind), ("lpf", lpf), ("dob", dob), ("disturbance", dname),
            ("plant", vlabel), ("round", rounds))))
    return runs


def case_runs(name: str, quick: bool = False) -> tuple[list, float, float, tuple]:
    """The batch of a case and its settings.

    Parameters
    ----------
    name : str
        A key of :data:`CASES`.
    quick : bool
        The ``--quick`` (smoke-run) version.

    Returns
    -------
    runs, horizon, sample_time, record
        What to pass to ``simulate(runs, horizon=, sample_time=, record=)``.
    """
    n, horizon, h, record = CASES[name].settings(quick)
    return mixed_runs(n), horizon, h, record
