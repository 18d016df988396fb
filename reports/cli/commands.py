"""What each ``dobsmc`` command does after parsing: call the runner, write the output folder, return the text.

Each ``run_*`` (and :func:`derive_output`, :func:`study_text`) returns the
text to print — plain, or one JSON object with ``--json`` — and
:mod:`reports.cli.app` prints it. Output folders (``--out DIR``, default
``./dobsmc-out``) follow :mod:`reports.output`.

Exit codes (:mod:`reports.cli.exit_codes`): ``verify`` 0 every controller
certified (the continuous-time loop and the digital loop at the sample time
both proven), 1 some not; ``check`` 0 valid, 1 invalid; ``simulate`` 0; bad
input raises :class:`~reports.study.errors.StudyError` (exit 2, nothing written).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from verify.certificate import check_certificate

from reports.output.folder import OutputFolder, output_dir
from reports.output.study_files import write_simulation, write_study_certificate
from reports.result.study_result import StudyResult
from reports.result.verification_json import verification_report
from reports.run.sample_time import sample_time_limits, search_seconds
from reports.run.simulate import search_payload, simulate_study
from reports.run.verify import digital_search, verify_study
from reports.study.specs import Study
from reports.study.summary import study_summary
from .exit_codes import EXIT_NOT_CERTIFIED, EXIT_OK
from .text import (legend_lines, ranking_lines, sample_time_lines, search_lines, summary_lines, verification_lines,
                   worst_case_lines)

__all__ = ["derive_output", "run_simulate", "run_verify", "run_check", "run_synth", "study_text", "shipped_text"]


def derive_output(study: Study, *, latex: bool = False, as_json: bool = False) -> str:
    """Render :func:`reports.run.derive.derive_sections` as text (default), LaTeX or JSON.

    Parameters
    ----------
    study : reports.study.specs.Study
    latex : bool
        LaTeX (one ``align*`` per section) instead of text.
    as_json : bool
        One JSON object (each entry with ``text`` and ``latex``, exact
        coefficients as strings, and ``timings_s``); wins over ``latex``.

    Returns
    -------
    str
    """
    from reports.render import render_json, render_latex, render_text  # sympy: imported for this command only
    from reports.run.derive import derive_sections

    derivation = derive_sections(study)
    title = f"dobsmc derive: {study.name}"
    if as_json:
        data = render_json(derivation.sections, title)
        data["timings_s"] = dict(derivation.timings)
        return json.dumps(data, indent=2) + "\n"
    if latex:
        return render_latex(derivation.sections, title)
    return render_text(derivation.sections, title)


def run_simulate(study, *, out: Path | None = None, as_json: bool = False, csv: bool = False,
                 progress: bool = False, full_trajectories: bool = False) -> tuple[int, str]:
    """Simulate a study; write the outputs into ``out``; return ``(exit_code, text)``.

    Parameters
    ----------
    study : reports.study.specs.Study
        A validated study.
    out : Path, optional
        Output directory (created); default :data:`reports.output.folder.DEFAULT_OUT`
        (``./dobsmc-out``). Files an earlier dobsmc run left there are
        removed (:class:`reports.output.folder.OutputFolder`); nothing is written
        when the study does not validate.
    as_json : bool
        Return one JSON object (metrics per run, worst case, settings, timing,
        and ``out``/``files``: the folder and the paths written).
    csv : bool
        Write ``trajectories.csv`` (long format) and ``runs.json`` instead of
        ``trajectories.npz``.
    progress : bool
        Show a progress bar while simulating.
    full_trajectories : bool
        Keep every sample in float64 (default float32 at plot resolution).

    Returns
    -------
    (int, str)
        Exit code and the text to print.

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
        written = write_simulation(folder, result, csv=csv, full_trajectories=full_trajectories)
        names = folder.names
    if as_json:
        return EXIT_OK, json.dumps({**result.payload(), "out": str(folder_path), "files": written},
                             indent=1, allow_nan=False)
    lines = [f"{study.name}: {len(runs)} runs ({len(study.controllers)} controllers × "
             f"({len(study.plant.family.vertices())} vertex plants + the nominal) × {max(1, len(study.disturbances))} disturbances), "
             f"{sim.horizon:g} s at h = {sim.sample_time:g} s in {traj.wall_time:.2f} s",
             "worst case over the vertex plants:", ""]
    lines += worst_case_lines(agg)
    if result.search is not None:
        lines += [""] + search_lines(search_payload(result.search))
    lines += [""] + legend_lines(study_summary(study), table.settings)
    lines += ["", f"wrote {folder_path}: " + ", ".join(names)]
    return EXIT_OK, "\n".join(lines)


def run_verify(study: Study, *, as_json: bool, out: Path | None, lyapunov: bool = False,
               digital: str = "certify", max_sample_time: bool = False) -> tuple[int, str]:
    """Run ``dobsmc verify`` on a loaded study.

    Parameters
    ----------
    study : Study
    as_json : bool
        Print the JSON object instead of text.
    out : Path or None
        Directory for ``certificate.json`` (created if needed); None is
        :data:`reports.output.folder.DEFAULT_OUT` (``./dobsmc-out``). Files an
        earlier dobsmc run left there are removed
        (:class:`reports.output.folder.OutputFolder`).
    lyapunov : bool
        Also search Lyapunov certificates.
    digital : {"certify", "falsify"}
        How the digital loop at the sample time is decided
        (:func:`reports.run.verify.verify_study`): ``"certify"`` (default)
        proves it over the whole box, ``"falsify"`` (``--no-digital-proof``)
        tests it only, and no controller is then certified.
    max_sample_time : bool
        Also find, per controller, the largest certified and the smallest
        refuted sample time (:func:`reports.run.sample_time.sample_time_limits`);
        implies ``digital="certify"``.

    Returns
    -------
    (int, str)
        Exit code and the text to print on stdout.

    Raises
    ------
    StudyError
        Bad input (exit 2; nothing written).
    OSError
        If ``out`` cannot be written.
    """
    # the search takes the verdict table's whole-box proof at the study's h as its first probe
    start = time.perf_counter()
    results = verify_study(study, lyapunov=lyapunov, digital="certify" if max_sample_time else digital)
    limits = sample_time_limits(study, results, seconds=search_seconds(time.perf_counter() - start)) \
        if max_sample_time else {}
    folder_path = output_dir(out)
    with OutputFolder(folder_path, command="verify", study=study.name) as folder:
        path = write_study_certificate(folder, study, results)
    data = verification_report(study, results, {k: v.json() for k, v in limits.items()} or None)
    if as_json:
        text = json.dumps({**data, "out": str(folder_path), "files": [str(path)]}, indent=2)
    else:
        lines = verification_lines(study, results)
        extra = sample_time_lines(data["controllers"])
        lines += [""] + extra if extra else []
        text = "\n".join(lines + [f"wrote {folder_path}: {path.name}"])
    code = EXIT_OK if all(r.certified for r in results) else EXIT_NOT_CERTIFIED
    return code, text


def run_synth(study: Study, *, text: str, out: Path | None = None, as_json: bool = False,
              progress: bool = False, digital: str = "certify") -> tuple[int, str]:
    """Run ``dobsmc synth``: synthesize every free gain, write ``synthesized.toml``; return ``(exit_code, text)``.

    Parameters
    ----------
    study : Study
        A validated study.
    text : str
        The study file's text (``synthesized.toml`` is this text with the gains filled in).
    out : Path or None
        Output folder (created); None is :data:`reports.output.folder.DEFAULT_OUT`.
        Files an earlier dobsmc run left there are removed; nothing is written
        on bad input.
    as_json : bool
        Print one JSON object (:func:`reports.result.synthesis_json.synthesis_json`
        with ``study``, ``source``, ``out`` and ``files``).
    progress : bool
        Show the synthesis's progress on stderr.
    digital : {"certify", "falsify"}
        How each candidate's digital loop at the sample time is decided
        (:func:`reports.run.synth.synthesize_study`'s ``digital_proof``):
        ``"falsify"`` (``--no-digital-proof``) skips its proof.

    Returns
    -------
    (int, str)
        0 every synthesized controller certified (both loops proven; or nothing to synthesize),
        1 a controller not certified or its solver failed; the text to print.
        ``synthesized.toml`` is written unless a solver failed (then
        ``synthesis.json`` alone records the status and the best point found).

    Raises
    ------
    StudyError
        Bad input (exit 2; nothing written).
    OSError
        If the folder cannot be written.
    """
    from reports.output.synthesized_toml import write_synthesized
    from reports.result.synthesis_json import synthesis_json
    from reports.run.synth import progress_display, synthesize_study
    from .synth_text import synthesis_lines

    proof = digital_search(digital)
    if progress:
        with progress_display(f"synthesizing {study.name}") as say:
            result = synthesize_study(study, progress=say, digital_proof=proof)
    else:
        result = synthesize_study(study, digital_proof=proof)
    data = synthesis_json(result)
    folder_path = output_dir(out)
    failed = [c.name for c in result.controllers if not c.success]
    with OutputFolder(folder_path, command="synth", study=study.name) as folder:
        if not failed:  # a solver that failed gives its status and best point (synthesis.json), not a design
            write_synthesized(folder, text, result)
        folder.write_json("synthesis.json", {"study": study.name, "source": study.source, **data})
        files = [str(p) for p in folder.files]
        names = folder.names
    code = EXIT_OK if result.certified else EXIT_NOT_CERTIFIED
    if as_json:
        return code, json.dumps({"study": study.name, "source": study.source, **data, "out": str(folder_path),
                                 "files": files}, indent=1, allow_nan=False)
    synthesized = {c.name for c in result.controllers}
    given = [c.name for c in study.controllers if c.name not in synthesized]
    vertices = len(study.plant.family.vertices())
    head = [f"{study.name}: {len(result.controllers)} controller{'s' if len(result.controllers) != 1 else ''} "
            f"synthesized (minimax over {vertices} vertex plants × {max(1, len(study.disturbances))} "
            "disturbances, refined by verify's counterexamples)", ""]
    tail = [f"synthesized.toml not written: the solver failed for {', '.join(failed)}"] if failed else []
    body = synthesis_lines(data, given)
    first = [line for line in body if line.startswith("synthesis: no gain")]
    if first:  # said first, in one line each, before anything else
        body = [line for line in body if line not in first]
        head = first + [""] + head
    lines = head + body + [""] + tail + [f"wrote {folder_path}: " + ", ".join(names)]
    return code, "\n".join(lines)


def run_check(path: Path, *, as_json: bool, document: dict | None = None) -> tuple[int, str]:
    """Run ``dobsmc check`` on a certificate file.

    Parameters
    ----------
    path : Path
        The file (read with :func:`verify.certificate.load_certificate` unless
        ``document`` is given).
    as_json : bool
        Print ``{"valid", "problems", "checked"}`` instead of text.
    document : dict, optional
        The file's parsed contents, when the caller has read it already.

    Returns
    -------
    (int, str)
        Exit code (0 valid, 1 invalid) and the text to print; every problem is
        one line.

    Raises
    ------
    OSError, ValueError
        Unreadable file or not bounded, finite JSON
        (:class:`verify.certificate.CertificateUnreadable`; the caller maps
        them to exit 2).
    """
    result = check_certificate(path if document is None else document)
    problems = [" ".join(p.split()) for p in result.problems]
    if as_json:
        text = json.dumps({"valid": result.valid, "problems": problems,
                           "checked": list(result.checked)}, indent=2)
    else:
        head = "valid" if result.valid else "INVALID"
        text = "\n".join([f"{path}: {head}", *(f"  {c}" for c in result.checked),
                          *(f"  problem: {p}" for p in problems)])
    return (EXIT_OK if result.valid else EXIT_NOT_CERTIFIED), text


def study_text(result: StudyResult, *, as_json: bool = False) -> str:
    """What ``dobsmc study`` prints for a written result.

    Parameters
    ----------
    result : StudyResult
        From :func:`reports.output.study_files.write_study` (with ``computed``).
    as_json : bool
        The ``results.json`` object instead of text.

    Returns
    -------
    str
    """
    if as_json:
        return json.dumps(result.to_json(), indent=1, allow_nan=False)
    computed = result.computed
    lines = summary_lines(result.study.to_json())
    if result.synthesis is not None:
        from reports.result.json_values import thaw
        from .synth_text import synthesis_lines

        lines += ["", "synthesized gains (the study below is the synthesized one):"]
        lines += ["  " + line for line in synthesis_lines(thaw(result.synthesis))]
    lines += ["", "robust stability over the whole family:"]
    lines += ["  " + line for line in verification_lines(computed.study, computed.verification)]
    limits = sample_time_lines([c.row for c in result.controllers])
    lines += ["", *limits] if limits else []
    sim = result.simulation
    if sim is not None:
        settings = sim.settings
        lines += ["", f"simulation: {len(sim.runs)} runs, {settings['horizon']:g} s at "
                      f"h = {settings['sample_time']:g} s in {sim.wall_time:.2f} s; "
                      "worst case over the vertex plants:", ""]
        lines += worst_case_lines(computed.simulation.worst_case, sim.ranking)
        if sim.search is not None:
            lines += [""] + search_lines(sim.search)
        lines += [""] + ranking_lines(sim.ranking)
        lines += [""] + legend_lines(result.study.to_json(), settings)
    for s in result.skipped:
        lines.append(f"not simulated: {s.name} ({s.type}): {s.reason}")
    missing = [n for n in ("report.html", "report.pdf") if n not in {Path(f).name for f in result.files}]
    if missing:
        lines += ["", f"{', '.join(missing)}: not rendered"]
    lines.append(timing_line(result.timings))
    lines.append(f"wrote {result.out}: " + ", ".join(Path(f).name for f in result.files))
    return "\n".join(lines)


def timing_line(t) -> str:
    """The ``time:`` line of ``dobsmc study``: every stage that ran, the total, and the time before the command.

    Parameters
    ----------
    t : reports.result.study_result.Timings

    Returns
    -------
    str

    Examples
    --------
    >>> from reports.result.study_result import Timings
    >>> timing_line(Timings(1.0, 0.5, 4.0, render_html=1.0, write=2.0))
    'time: verify 1.00 s, simulate 0.50 s, report.html 1.00 s, all files 2.00 s; total 4.00 s'
    >>> timing_line(Timings(1.0, None, 2.0, imports=0.75))[-66:]
    'total 2.00 s (and 0.75 s before it: interpreter start and imports)'
    >>> timing_line(Timings(1.0, 0.5, 2.0, derive=0.25, worker=1.25))[:98]
    'time: simulate 0.50 s, verify 1.00 s and derive 0.25 s shared with a second process (its wall 1.25'
    """
    stages = (("synthesize", t.synthesize), ("verify", t.verify), ("simulate", t.simulate), ("derive", t.derive),
              ("report.html", t.render_html), ("report.pdf", t.render_pdf), ("all files", t.write))
    parts = [f"{k} {v:.2f} s" for k, v in stages if v is not None]
    if t.worker is not None:  # verify and derive overlapped the simulation: say so, or the stages exceed the total
        parts = [f"simulate {t.simulate:.2f} s, verify {t.verify:.2f} s and derive {t.derive:.2f} s shared with a "
                 f"second process (its wall {t.worker:.2f} s)"] + parts[3:]  # a worker runs only without synthesis
    text = "time: " + ", ".join(parts) + f"; total {t.total:.2f} s"
    if t.imports is not None:
        text += f" (and {t.imports:.2f} s before it: interpreter start and imports)"
    return text


def shipped_text(*, as_json: bool = False) -> str:
    """What ``dobsmc study --list`` prints: each shipped study's name and description.

    Parameters
    ----------
    as_json : bool
        ``{"studies": [{"name", "description"}], "default"}`` instead of text.

    Returns
    -------
    str
    """
    from reports.study.shipped import DEFAULT_STUDY, shipped_studies

    studies = shipped_studies()
    if as_json:
        return json.dumps({"studies": [{"name": s.name, "description": s.description} for s in studies],
                           "default": DEFAULT_STUDY}, indent=1)
    width = max(len(s.name) for s in studies)
    lines = [f"{s.name.ljust(width)}  {s.description}" + ("  (default)" if s.name == DEFAULT_STUDY else "")
             for s in studies]
    return "\n".join(lines + ["", "run one with: dobsmc study NAME [--out DIR]"])
