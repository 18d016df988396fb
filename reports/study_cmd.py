"""``dobsmc study``: the whole flow of a study — summary, certificates, simulation.

``dobsmc study STUDY.toml [--out DIR] [--json]``

1. *Everything is validated before anything is written*: the study file, every
   controller's closed loop (buildable DOB, degree invariance) and every run
   of the simulation batch. Bad input is exit 2 with one line; ``DIR`` is not
   created.
2. Every fully specified controller is certified over the whole plant family
   (:func:`reports.verify_cmd.verify_study`, the study's ``[verification]``
   tolerances).
3. Every controller whose gains are all given and whose type the simulator
   runs (pid, smc, msmc, pidsmc) is simulated on every Kharitonov vertex plant
   under every disturbance (:func:`reports.simulate_cmd.simulate_study`);
   the others are listed as skipped, with the reason.
4. Into ``--out DIR`` or, without it, ``./dobsmc-out`` (:mod:`reports.outputs`:
   atomic files; the files of an earlier dobsmc run there are removed; the
   folder is named on stdout): ``results.json`` (the summary, the verification
   object of ``dobsmc verify --json`` and the simulation's metrics per run and
   worst case — the source of truth for any report), ``certificate.json``
   (re-checkable with ``dobsmc check``), ``trajectories.npz``,
   ``metrics.csv`` and ``metrics.json``.

The HTML and PDF reports of DESIGN.md are not rendered yet; the output says so.

Exit codes: 0 every controller certified, 1 some controller not certified,
2 bad input.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from .exit_codes import EXIT_NOT_CERTIFIED, EXIT_OK
from .outputs import OutputFolder, output_dir
from .simulate_cmd import StudySimulation, simulate_study
from .study import Study
from .summary import study_summary, summary_lines
from .verify_cmd import (
    ControllerVerification, verification_lines, verification_report, verify_study, write_study_certificate,
)

__all__ = ["SIMULATED_TYPES", "simulated_controllers", "run_study"]

#: Controller types the batch simulator runs.
SIMULATED_TYPES = frozenset({"pid", "smc", "msmc", "pidsmc"})


def simulated_controllers(study: Study) -> tuple[Study | None, list[dict]]:
    """The study restricted to the controllers that can be simulated, and the skipped ones.

    Parameters
    ----------
    study : Study

    Returns
    -------
    (Study or None, list of dict)
        ``None`` when no controller can be simulated; each skipped controller
        as ``{"name", "type", "reason"}``.
    """
    keep, skipped = [], []
    for spec in study.controllers:
        missing = spec.missing_gains()
        if missing:
            skipped.append({"name": spec.name, "type": spec.type,
                            "reason": f"gains not given ({', '.join(missing)}); run `dobsmc synth` first"})
        elif spec.type not in SIMULATED_TYPES:
            skipped.append({"name": spec.name, "type": spec.type,
                            "reason": f"type {spec.type!r} is not simulated (pid, smc, msmc, pidsmc are)"})
        else:
            keep.append(spec)
    if not keep:
        return None, skipped
    return dataclasses.replace(study, controllers=tuple(keep)), skipped


def _results(study: Study, verification: tuple[ControllerVerification, ...],
             simulation: StudySimulation | None, skipped: list[dict]) -> dict:
    return {
        "study": study_summary(study),
        "verification": verification_report(study, verification),
        "simulation": None if simulation is None else {**simulation.payload(), "skipped": skipped},
        "reports": {"html": None, "pdf": None, "note": "HTML and PDF rendering are not built yet"},
    }


def run_study(study: Study, *, out: Path | None, as_json: bool, progress: bool = False) -> tuple[int, str]:
    """Run the whole flow of a loaded study.

    Parameters
    ----------
    study : Study
    out : Path or None
        Output directory (created only after everything validated); None is
        :data:`reports.outputs.DEFAULT_OUT` (``./dobsmc-out``). Files an
        earlier dobsmc run left there are removed, every file is written
        atomically (:class:`reports.outputs.OutputFolder`).
    as_json : bool
        Print the ``results.json`` object instead of text.
    progress : bool
        Show a progress bar while simulating.

    Returns
    -------
    (int, str)
        Exit code (0 all certified, 1 some not) and the text to print.

    Raises
    ------
    StudyError
        Bad input (exit 2); nothing is written.
    OSError
        If ``out`` cannot be written.
    """
    verification = verify_study(study)
    to_simulate, skipped = simulated_controllers(study)
    simulation = None if to_simulate is None else simulate_study(to_simulate, progress=progress)
    results = _results(study, verification, simulation, skipped)
    results_text = json.dumps(results, indent=1, allow_nan=False) + "\n"  # fails before anything is written
    folder_path = output_dir(out)
    with OutputFolder(folder_path, command="study", study=study.name) as folder:
        if simulation is not None:
            simulation.write(folder)
        write_study_certificate(folder, study, verification)
        folder.write_text("results.json", results_text)
        written = [str(p) for p in folder.files]
        names = folder.names
    code = EXIT_OK if all(r.certified for r in verification) else EXIT_NOT_CERTIFIED
    if as_json:
        return code, json.dumps({**results, "out": str(folder_path), "files": written}, indent=1, allow_nan=False)
    lines = summary_lines(results["study"]) + ["", "robust stability over the whole family:"]
    lines += ["  " + line for line in verification_lines(study, verification)]
    if simulation is not None:
        traj = simulation.trajectories
        lines += ["", f"simulation: {len(simulation.runs)} runs, {study.simulation.horizon:g} s at "
                      f"h = {study.simulation.sample_time:g} s in {traj.wall_time:.2f} s; "
                      "worst case over the vertex plants:", ""]
        lines += simulation.table_lines()
    for s in skipped:
        lines.append(f"not simulated: {s['name']} ({s['type']}): {s['reason']}")
    lines += ["", "report.html, report.pdf: not rendered (HTML and PDF reports are not built yet)"]
    lines.append(f"wrote {folder_path}: " + ", ".join(names))
    return code, "\n".join(lines)
