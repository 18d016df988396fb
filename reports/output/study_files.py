"""The files of a study's results, written into an output folder.

- :func:`write_simulation`: ``trajectories.npz`` (float32 at plot resolution
  by default, every sample in float64 with ``full_trajectories``; its layout
  and its reader, :func:`reports.output.trajectories_file.read_trajectories`,
  are in :mod:`reports.output.trajectories_file`) or ``trajectories.csv`` and
  ``runs.json`` (``time`` and per run ``y, u, u_c, d, d_hat, s`` plus the run
  labels), ``metrics.csv`` and ``metrics.json`` (per run and worst case,
  computed at the full rate);
- :func:`write_study_certificate`: ``certificate.json``, one file with every
  controller (re-checkable with ``dobsmc check``);
- :func:`write_study`: all of a :class:`~reports.result.study_result.StudyResult`'s
  files, ``results.json`` last (format ``dobsmc-results/1`` — the source of
  truth for any report). It computes nothing: the certificate document and
  the derivations are the result's (:func:`reports.run.study.run_study`
  computed them), and this only serializes and renders them.

Every file is written atomically into an open :class:`~reports.output.folder.OutputFolder`
(:mod:`reports.output.folder`: the files of an earlier dobsmc run there are removed).
"""

from __future__ import annotations

import csv as _csv
import dataclasses
import json
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from verify.certificate import write_certificate_file

from reports.result.certificate_document import study_certificate_document
from reports.result.study_result import StudyResult
from reports.run.simulate import StudySimulation
from reports.run.verify import ControllerVerification
from reports.study.errors import StudyError
from reports.study.specs import Study
from .folder import OutputFolder, output_dir
from .trajectories_file import kept_samples, trajectory_arrays

__all__ = ["write_simulation", "write_study_certificate", "study_report_content", "write_report_html",
           "write_study"]


def write_simulation(folder: OutputFolder, simulation: StudySimulation, *, csv: bool = False,
                     full_trajectories: bool = False) -> list[str]:
    """Write a study's trajectories and metrics atomically into an open output folder.

    Parameters
    ----------
    folder : reports.output.folder.OutputFolder
        Inside its ``with`` block.
    simulation : reports.run.simulate.StudySimulation
    csv : bool
        Write ``trajectories.csv`` and ``runs.json`` instead of
        ``trajectories.npz``.
    full_trajectories : bool
        Every sample in float64; default float32 at plot resolution
        (:data:`reports.output.trajectories_file.PLOT_POINTS` samples per run
        at most). The metrics are computed at the full rate either way.

    Returns
    -------
    list of str
        The paths written.
    """
    traj, table = simulation.trajectories, simulation.metrics
    labels = traj.describe()
    before = len(folder.names)
    if csv:
        def trajectories(fh) -> None:
            w = _csv.writer(fh)
            w.writerow(["run", "time", "y", "u", "u_c", "d", "d_hat", "s"])
            idx, _ = kept_samples(traj.time.size, full=full_trajectories)
            for i in range(len(traj.runs)):
                block = np.column_stack([np.full(idx.size, i), traj.time[idx], traj.y[i, idx], traj.u[i, idx],
                                         traj.u_c[i, idx], traj.d[i, idx], traj.d_hat[i, idx], traj.s[i, idx]])
                for row in block:
                    w.writerow([int(row[0])] + [repr(float(v)) for v in row[1:]])
        folder.write_csv("trajectories.csv", trajectories)
        folder.write_text("runs.json", json.dumps(labels, indent=1) + "\n")
    else:
        folder.save_npz("trajectories.npz", **trajectory_arrays(traj, full=full_trajectories))
    records = table.as_records()

    def metrics(fh) -> None:
        w = _csv.DictWriter(fh, fieldnames=list(records[0]))
        w.writeheader()
        w.writerows(records)
    folder.write_csv("metrics.csv", metrics)
    folder.write_json("metrics.json", simulation.payload())
    return [str(p) for p in folder.files[before:]]


def write_study_certificate(folder: OutputFolder, study: Study, results: tuple[ControllerVerification, ...]) -> Path:
    """Write ``certificate.json`` (one file, every controller) atomically into an open output folder.

    Parameters
    ----------
    folder : reports.output.folder.OutputFolder
        Inside its ``with`` block.
    study : Study
    results : tuple of ControllerVerification
        From :func:`reports.run.verify.verify_study`.

    Returns
    -------
    Path
        The certificate's path.
    """
    return _write_certificate_document(folder, study_certificate_document(study, results))


def _write_certificate_document(folder: OutputFolder, document) -> Path:
    """Write a ``certificate.json`` document atomically into an open output folder; its path."""
    return folder.write_path("certificate.json", lambda tmp: write_certificate_file(tmp, document))


def study_report_content(result: StudyResult, certificate):
    """The report's content model of a fresh study result and its certificate document.

    Parameters
    ----------
    result : StudyResult
        With ``computed`` (the trajectories and the derivations are read from
        memory; nothing is recomputed).
    certificate : mapping
        ``certificate.json``'s document, parsed.

    Returns
    -------
    reports.render.content.ReportContent
    """
    from reports.render.content import Trajectories, equations_of, report_content

    computed = result.computed
    trajectories = None
    if computed.simulation is not None:
        traj = computed.simulation.trajectories
        signals = {k: getattr(traj, k) for k in ("y", "u", "u_c", "d", "d_hat", "s")
                   if getattr(traj, k, None) is not None}
        trajectories = Trajectories(traj.time, signals, tuple(traj.describe()))
    derivation = computed.derivation
    equations = derivation.equations if derivation.equations is not None else equations_of(derivation.sections)
    return report_content(result, trajectories=trajectories, certificate=certificate, equations=equations)


def write_report_html(folder: OutputFolder, content, figures=None) -> dict[str, str]:
    """Write ``derivation.json`` (the equations) and ``report.html`` atomically into an open output folder.

    ``derivation.json`` keeps the equations so that
    :func:`reports.render.html.html_from_folder` re-renders the report from
    the saved files alone.

    Parameters
    ----------
    folder : reports.output.folder.OutputFolder
        Inside its ``with`` block.
    content : reports.render.content.ReportContent
    figures : mapping of str to str, optional
        SVG per figure id (:func:`reports.render.figures.figure_svgs`); None draws them.

    Returns
    -------
    dict of str to str
        The figures (SVG per figure id), for the PDF to reuse.
    """
    from reports.render.content import equations_to_json
    from reports.render.html import figure_svgs, render_html

    folder.write_json("derivation.json", equations_to_json(content.equations))
    figures = figure_svgs(content) if figures is None else figures
    folder.write_text("report.html", render_html(content, figures))
    return figures


def write_study(result: StudyResult, out: Path | None = None, *, full_trajectories: bool = False,
                started: float | None = None, imports: float | None = None) -> StudyResult:
    """Write a study's files into an output folder; return the result with ``out`` and ``files``.

    Parameters
    ----------
    result : StudyResult
        From :func:`reports.run.study.run_study`: its ``computed`` values — the
        trajectories, the certificate document, the derivations — are written
        and rendered as they are; nothing is computed here.
    out : Path or None
        Output directory (created); None is
        :data:`reports.output.folder.DEFAULT_OUT` (``./dobsmc-out``). Files an
        earlier dobsmc run left there are removed, every file is written
        atomically (:class:`reports.output.folder.OutputFolder`).
    full_trajectories : bool
        ``trajectories.npz`` with every sample in float64 (default float32 at
        plot resolution; :func:`write_simulation`).
    started : float, optional
        ``time.perf_counter()`` at the command's start: the result's
        ``timings.total`` is then measured from it to the last file;
        default the run's total plus this writing.
    imports : float, optional
        Seconds before the command's start (``timings.imports``).

    Returns
    -------
    StudyResult
        ``result`` with ``out`` (the folder), ``files`` (the paths,
        ``results.json`` last) and its timings completed (``write``,
        ``render_html``, ``render_pdf``, ``total``), as written into
        ``results.json``.

    Raises
    ------
    StudyError
        Naming ``computed`` when ``result`` was read from JSON (it has no
        certificates or trajectories to write), or ``computed.derivation`` /
        ``computed.certificate`` when the result lacks them; nothing is written.
    OSError
        If the folder cannot be written.
    """
    computed = result.computed
    if computed is None:
        raise StudyError("computed", "is None: a result read from results.json has no certificates or "
                                     "trajectories to write; run the study")
    for name in ("derivation", "certificate"):
        if getattr(computed, name) is None:
            raise StudyError(f"computed.{name}", "is None: the result carries no report content to write; "
                                                 "run the study with reports.run_study")
    t0 = time.perf_counter()
    folder_path = output_dir(out)
    # the content reads the certificate as certificate.json will hold it (the same JSON, before it is written),
    # so that the PDF can be typeset while the other files are written: Typst's compiler releases the GIL, a
    # thread is enough (a forked process would inherit Typst's thread pool without its threads, and hang)
    content = study_report_content(result, json.loads(json.dumps(computed.certificate, allow_nan=False)))

    from reports.render.figures import figure_svgs

    drawn = time.perf_counter()
    figures = figure_svgs(content)  # drawn once, for both reports
    drawing = time.perf_counter() - drawn

    def typeset():
        from reports.render.pdf import render_pdf

        start = time.perf_counter()
        return render_pdf(content, figures), time.perf_counter() - start

    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="dobsmc-pdf") as pool:
        pdf_job = pool.submit(typeset)
        # a value JSON cannot hold fails here, before anything is written (compact: the same check, faster)
        data = result.to_json()
        json.dumps(data, allow_nan=False)
        with OutputFolder(folder_path, command="study", study=computed.study.name) as folder:
            try:
                if computed.simulation is not None:
                    write_simulation(folder, computed.simulation, full_trajectories=full_trajectories)
                _write_certificate_document(folder, computed.certificate)
                start = time.perf_counter()
                write_report_html(folder, content, figures)
                html_seconds = drawing + time.perf_counter() - start  # the figures belong to report.html
            except BaseException:
                pdf_job.cancel()
                raise
            head = result.head_text(data)  # results.json but what the writing adds, while the PDF is typeset
            pdf, pdf_seconds = pdf_job.result()
            folder.write_bytes("report.pdf", pdf)
            t3 = time.perf_counter()
            t = result.timings
            run = t.total if t.run is None else t.run
            timings = dataclasses.replace(t, run=run, write=t3 - t0, render_html=html_seconds,
                                          render_pdf=pdf_seconds,
                                          total=(run + t3 - t0) if started is None else t3 - started,
                                          imports=t.imports if imports is None else imports)
            final = dataclasses.replace(result, out=str(folder_path), timings=timings,
                                        files=(*map(str, folder.files), str(folder_path / "results.json")))
            folder.write_text("results.json", final.to_text(head=head))
    return final
