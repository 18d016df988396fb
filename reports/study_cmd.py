"""``dobsmc study``: the whole flow of a study — summary, certificates, simulation.

``dobsmc study STUDY.toml [--out DIR] [--json]``. Three functions, one job each:

- :func:`run_study` computes the :class:`~reports.result.StudyResult`
  (nothing printed, nothing written). *Everything is validated first*: the
  study file, every controller's closed loop (buildable DOB, degree
  invariance) and every run of the simulation batch; bad input raises
  :class:`~reports.errors.StudyError` (exit 2, one line). Every fully
  specified controller is certified over the whole plant family
  (:func:`reports.verify_cmd.verify_study`, the study's ``[verification]``
  tolerances); every controller whose gains are all given and whose type the
  simulator runs (pid, smc, msmc, pidsmc) is simulated on every Kharitonov
  vertex plant under every disturbance
  (:func:`reports.simulate_cmd.simulate_study`); the others are listed as
  skipped, with the reason.
- :func:`write_study` writes it into ``--out DIR`` or, without it,
  ``./dobsmc-out`` (:mod:`reports.outputs`: atomic files; the files of an
  earlier dobsmc run there are removed): ``certificate.json`` (re-checkable
  with ``dobsmc check``), ``trajectories.npz``, ``metrics.csv``,
  ``metrics.json`` and ``results.json`` (:meth:`StudyResult.to_json
  <reports.result.StudyResult.to_json>`, format ``dobsmc-results/1`` — the
  source of truth for any report).
- :func:`study_text` is what the command line prints (text, or with
  ``--json`` the ``results.json`` object).

The HTML and PDF reports of DESIGN.md are not rendered yet; the output says so.

Exit codes (:mod:`reports.exit_codes`): 0 every controller certified, 1 some
controller not certified, 2 bad input.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

from .errors import StudyError
from .outputs import OutputFolder, output_dir
from .result import (
    Computed, ControllerResult, PlantFamily, SimulationResult, SkippedController, StudyInfo, StudyResult, Timings,
    freeze,
)
from .builder import StudyValues, build_study
from .simulate_cmd import SIMULATED, simulate_study
from .study import Study
from .summary import study_summary, summary_lines
from .verify_cmd import verification_lines, verification_report, verify_study, write_study_certificate

__all__ = ["simulated_controllers", "run_study", "write_study", "study_text"]

def simulated_controllers(study: Study, values: StudyValues) -> tuple[tuple[Study, StudyValues] | None, list[dict]]:
    """The study and its values restricted to the controllers that can be simulated, and the skipped ones.

    Parameters
    ----------
    study : Study
    values : reports.builder.StudyValues
        The study's design values (:func:`reports.builder.build_study`).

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


def run_study(study: Study, *, progress: bool = False) -> StudyResult:
    """Run the whole flow of a loaded study: certify, simulate; nothing printed, nothing written.

    Parameters
    ----------
    study : Study
    progress : bool
        Show a progress bar on stderr while simulating.

    Returns
    -------
    StudyResult
        With :attr:`~reports.result.StudyResult.computed` (the certificates
        and trajectories :func:`write_study` writes); ``out`` None, no files.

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
    verification = verify_study(study, values=values)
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


def write_study(result: StudyResult, out: Path | None = None) -> StudyResult:
    """Write a study's files into an output folder; return the result with ``out`` and ``files``.

    Parameters
    ----------
    result : StudyResult
        From :func:`run_study` (its ``computed`` values are written).
    out : Path or None
        Output directory (created); None is
        :data:`reports.outputs.DEFAULT_OUT` (``./dobsmc-out``). Files an
        earlier dobsmc run left there are removed, every file is written
        atomically (:class:`reports.outputs.OutputFolder`).

    Returns
    -------
    StudyResult
        ``result`` with ``out`` (the folder) and ``files`` (the paths,
        ``results.json`` last), as written into ``results.json``.

    Raises
    ------
    StudyError
        Naming ``computed`` when ``result`` was read from JSON (it has no
        certificates or trajectories to write); nothing is written.
    OSError
        If the folder cannot be written.
    """
    computed = result.computed
    if computed is None:
        raise StudyError("computed", "is None: a result read from results.json has no certificates or "
                                     "trajectories to write; run the study")
    result.to_text()  # a value JSON cannot hold fails here, before anything is written
    folder_path = output_dir(out)
    with OutputFolder(folder_path, command="study", study=computed.study.name) as folder:
        if computed.simulation is not None:
            computed.simulation.write(folder)
        write_study_certificate(folder, computed.study, computed.verification)
        final = dataclasses.replace(result, out=str(folder_path),
                                    files=tuple(str(p) for p in folder.files) + (str(folder_path / "results.json"),))
        folder.write_text("results.json", final.to_text())
    return final


def study_text(result: StudyResult, *, as_json: bool = False) -> str:
    """What ``dobsmc study`` prints for a written result.

    Parameters
    ----------
    result : StudyResult
        From :func:`write_study` (with ``computed``).
    as_json : bool
        The ``results.json`` object instead of text.

    Returns
    -------
    str
    """
    if as_json:
        return json.dumps(result.to_json(), indent=1, allow_nan=False)
    computed = result.computed
    lines = summary_lines(result.study.to_json()) + ["", "robust stability over the whole family:"]
    lines += ["  " + line for line in verification_lines(computed.study, computed.verification)]
    sim = result.simulation
    if sim is not None:
        settings = sim.settings
        lines += ["", f"simulation: {len(sim.runs)} runs, {settings['horizon']:g} s at "
                      f"h = {settings['sample_time']:g} s in {sim.wall_time:.2f} s; "
                      "worst case over the vertex plants:", ""]
        lines += computed.simulation.table_lines()
    for s in result.skipped:
        lines.append(f"not simulated: {s.name} ({s.type}): {s.reason}")
    lines += ["", "report.html, report.pdf: not rendered (HTML and PDF reports are not built yet)"]
    lines.append(f"wrote {result.out}: " + ", ".join(Path(f).name for f in result.files))
    return "\n".join(lines)
