"""The study runner: the whole flow of a study — summary, certificates, simulation — as one frozen result.

:func:`run_study` computes the :class:`~reports.result.study_result.StudyResult`
(nothing printed, nothing written). *Everything is validated first*: the
study file, every controller's closed loop (buildable DOB, degree
invariance) and every run of the simulation batch; bad input raises
:class:`~reports.study.errors.StudyError` (exit 2, one line). Every fully
specified controller is certified over the whole plant family
(:func:`reports.run.verify.verify_study`, the study's ``[verification]``
tolerances); every controller whose gains are all given and whose type the
simulator runs (pid, smc, msmc, pidsmc) is simulated on every Kharitonov
vertex plant under every disturbance
(:func:`reports.run.simulate.simulate_study`); the others are listed as
skipped, with the reason (:func:`simulated_controllers`).

:func:`reports.output.study_files.write_study` writes the result's files;
:func:`reports.cli.commands.study_text` is what the command line prints.
"""

from __future__ import annotations

import dataclasses
import time

from ..result.study_result import (
    Computed, ControllerResult, PlantFamily, SimulationResult, SkippedController, StudyInfo, StudyResult, Timings,
    freeze,
)
from ..result.verification_json import verification_report
from ..study.builder import StudyValues, build_study
from ..study.specs import Study
from ..study.summary import study_summary
from .simulate import SIMULATED, simulate_study
from .verify import verify_study

__all__ = ["simulated_controllers", "run_study"]


def simulated_controllers(study: Study, values: StudyValues) -> tuple[tuple[Study, StudyValues] | None, list[dict]]:
    """The study and its values restricted to the controllers that can be simulated, and the skipped ones.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues
        The study's design values (:func:`reports.study.builder.build_study`).

    Returns
    -------
    ((Study, StudyValues) or None, list of dict)
        ``None`` when no controller can be simulated; each skipped controller
        as ``{"name", "type", "reason"}``.
    """
    keep, skipped = [], []
    for spec, c in zip(study.controllers, values.controllers):
        free = c.value.free_gains()
        if free:
            skipped.append({"name": c.name, "type": c.type,
                            "reason": f"gains not given ({', '.join(free)}); run `dobsmc synth` first"})
        elif not isinstance(c.value, SIMULATED):
            skipped.append({"name": c.name, "type": c.type,
                            "reason": f"type {c.type!r} is not simulated (pid, smc, msmc, pidsmc are)"})
        else:
            keep.append((spec, c))
    if not keep:
        return None, skipped
    return (dataclasses.replace(study, controllers=tuple(s for s, _ in keep)),
            dataclasses.replace(values, controllers=tuple(c for _, c in keep))), skipped


def run_study(study: Study, *, progress: bool = False, lyapunov: bool = False) -> StudyResult:
    """Run the whole flow of a loaded study: certify, simulate; nothing printed, nothing written.

    Parameters
    ----------
    study : Study
    progress : bool
        Show a progress bar on stderr while simulating.
    lyapunov : bool
        Also search common quadratic Lyapunov functions (:func:`reports.run.verify.verify_study`).

    Returns
    -------
    StudyResult
        With :attr:`~reports.result.study_result.StudyResult.computed` (the certificates
        and trajectories :func:`reports.output.study_files.write_study` writes); ``out`` None, no files.

    Raises
    ------
    StudyError
        Bad input (exit 2).

    Examples
    --------
    >>> from reports import load_study, run_study  # doctest: +SKIP
    >>> result = run_study(load_study("examples/paper-third-order.toml"))  # doctest: +SKIP
    >>> [(c.name, c.certified) for c in result.controllers]  # doctest: +SKIP
    [('PID', True), ('SMC', False), ('M-SMC', True), ('PID-SMC', True)]
    """
    start = time.perf_counter()
    values = build_study(study)
    verification = verify_study(study, values=values, lyapunov=lyapunov)
    verified = time.perf_counter()
    to_simulate, skipped = simulated_controllers(study, values)
    simulation = None
    if to_simulate is not None:
        sim_study, sim_values = to_simulate
        simulation = simulate_study(sim_study, values=sim_values, progress=progress)
    done = time.perf_counter()
    report = verification_report(study, verification)
    return StudyResult(
        study=StudyInfo(study.name, study.source, freeze(study_summary(study))),
        family=PlantFamily.of(study.plant.family),
        controllers=tuple(ControllerResult(freeze(row)) for row in report["controllers"]),
        notes=tuple(report["notes"]),
        simulation=None if simulation is None else SimulationResult.from_json(simulation.payload()),
        skipped=tuple(SkippedController(s["name"], s["type"], s["reason"]) for s in skipped),
        timings=Timings(verified - start, None if simulation is None else done - verified, done - start),
        computed=Computed(study, verification, simulation),
    )

