"""The ``dobsmc`` typer app: one command per step of the flow, a thin shell over :mod:`reports`' functions.

Every command takes ``--json``. Bad input — a file that cannot be read,
invalid TOML, an invalid study — prints one line ``error: <message>`` on
stderr and exits with code 2, never a traceback.

Commands (see DESIGN.md): ``study``, ``derive``, ``synth``, ``simulate``,
``verify``, ``check``; ``dobsmc --version`` prints the installed version.
``study`` without an argument runs the shipped third-order study, ``study
NAME`` a shipped study by name, ``study --list`` names them
(:mod:`reports.study.shipped`). ``synth`` synthesizes the gains a study
leaves out and writes ``synthesized.toml``.

Output folders (:mod:`reports.output`): ``study``, ``synth``, ``simulate`` and
``verify`` write into ``--out DIR`` or, without it, ``./dobsmc-out``, and name
the folder on stdout (``wrote DIR: ...``; ``"out"`` and ``"files"`` with
``--json``). ``derive`` and ``check`` write nothing. SIGTERM, SIGINT (and
SIGHUP) become an exception in the main thread (:func:`reports.cli.entry.main`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable, NoReturn, Optional

import typer
from typer.core import TyperCommand, TyperGroup

from design.errors import DobsmcError

from reports.output.folder import output_dir
from reports.study.loader import load_study
from reports.study.specs import Study
from .exit_codes import EXIT_BAD_INPUT, exit_code
from .timing import time_before_command

__all__ = ["app"]


def _flags_without_metavar(params: list) -> list:
    """Blank the type typer shows beside an on/off flag (``--json <bool>``): a flag takes no value."""
    for param in params:
        if getattr(param, "is_flag", False) and param.metavar is None:
            param.metavar = ""
    return params


class _Group(TyperGroup):
    """The ``dobsmc`` group: its flags (``--version``, ``--help``) shown without a value type."""

    def get_params(self, ctx):  # noqa: D102 - typer's
        return _flags_without_metavar(super().get_params(ctx))


class _Command(TyperCommand):
    """A ``dobsmc`` command: its flags (``--json``, ``--list``, ``--help``, …) shown without a value type."""

    def get_params(self, ctx):  # noqa: D102 - typer's
        return _flags_without_metavar(super().get_params(ctx))


app = typer.Typer(
    name="dobsmc",
    cls=_Group,
    help="Design and certify DOB, PID and sliding-mode controllers for interval plants.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

def _version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"dobsmc {version('dobsmc')}")
        except PackageNotFoundError:  # the source tree, not installed
            typer.echo("dobsmc (not installed)")
        raise typer.Exit(0)


@app.callback()
def _main(
    show_version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                      help="Print the installed version and exit."),
) -> None:
    """Design and certify DOB, PID and sliding-mode controllers for interval plants."""


STUDY_ARG = typer.Argument(..., metavar="STUDY.toml", show_default=False,
                           help="Study file (TOML), or the name of a shipped study (dobsmc study --list).")
JSON_OPT = typer.Option(False, "--json", help="Print one JSON object instead of text.")
OUT_HELP = ("Output folder (created if needed; default ./dobsmc-out). The files an earlier dobsmc run "
            "wrote there are removed; other files are left alone.")
# the options several commands take, defined once so that their flags and help stay the same
OUT_OPT = typer.Option(None, "--out", metavar="DIR", help=OUT_HELP, show_default=False)
LYAPUNOV_OPT = typer.Option(False, "--lyapunov", help="Also search common quadratic Lyapunov functions.")
NO_DIGITAL_PROOF_OPT = typer.Option(
    False, "--no-digital-proof",
    help="Skip the whole-box proof of the digital loop at the sample time: the digital loop is only tested "
         "(falsified at the vertex, segment and sampled plants), so no controller is certified (exit 1); a "
         "digital counterexample is still found.")
DIGITAL_CERTIFICATE_OPT = typer.Option(
    False, "--digital-certificate",
    help="The default, kept for old scripts (no effect): the digital loop at the sample time is proven over "
         "the whole box.")
FULL_TRAJECTORIES_OPT = typer.Option(
    False, "--full-trajectories",
    help="Keep every sample of every signal in float64 (default: float32 at plot resolution).")


def _fail(message: object) -> NoReturn:
    text = " ".join(str(message).split()) or "invalid input"
    typer.echo(f"error: {text}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def _digital_mode(no_digital_proof: bool, digital_certificate: bool, max_sample_time: bool = False) -> str:
    """The runners' ``digital`` mode: ``"certify"`` (the default), ``"falsify"`` with ``--no-digital-proof``."""
    if no_digital_proof and digital_certificate:
        _fail("--no-digital-proof and --digital-certificate contradict each other: --digital-certificate asks for "
              "the whole-box proof of the digital loop (the default), --no-digital-proof skips it")
    if no_digital_proof and max_sample_time:
        _fail("--no-digital-proof and --max-sample-time contradict each other: the largest certified sample time "
              "is found by the whole-box proof, which --no-digital-proof skips")
    return "falsify" if no_digital_proof else "certify"


def _load(argument: Path | str) -> Study:
    """Read the study a command names: a file, or a shipped study's name (as ``dobsmc study`` takes)."""
    try:
        return load_study(str(argument))
    except DobsmcError as e:  # the loader turns a missing file, bad TOML, non-UTF-8 text and limits into StudyError
        _fail(e)


def _run(command: Callable[..., tuple[int, str]], target: Optional[Path], **kwargs: Any) -> NoReturn:
    """Call a ``run_*`` function; print its text and exit with its code (2 and one line on bad input)."""
    try:
        code, text = command(**kwargs)
    except OSError as e:
        _fail(f"cannot write {e.filename or target}: {e.strerror or e}")
    except DobsmcError as e:  # bad input only; any other exception is a bug: traceback, exit 1
        _fail(e)
    typer.echo(text)
    raise typer.Exit(code)


@app.command(cls=_Command)
def study(
    name_or_path: Optional[str] = typer.Argument(
        None, metavar="[STUDY.toml | NAME]", show_default=False,
        help="Study file (TOML), or the name of a shipped study (see --list); default the paper's "
             "third-order study (paper-third-order)."),
    out: Optional[Path] = OUT_OPT,
    as_json: bool = JSON_OPT,
    list_: bool = typer.Option(False, "--list", help="Name the shipped studies and exit."),
    lyapunov: bool = LYAPUNOV_OPT,
    full_trajectories: bool = FULL_TRAJECTORIES_OPT,
    no_digital_proof: bool = NO_DIGITAL_PROOF_OPT,
    digital_certificate: bool = DIGITAL_CERTIFICATE_OPT,
    max_sample_time: bool = typer.Option(
        False, "--max-sample-time",
        help="Per controller, the largest certified and the smallest refuted sample time of its digital loop "
             "(in results.json and the reports); its first probe is the whole-box proof at the study's h "
             "(not with --no-digital-proof)."),
) -> None:
    """Run the whole flow: summary, certificates, simulation and both reports of every controller.

    A controller is certified when both loops are proven: the continuous-time
    loop and the digital loop at the study's sample time (proven over the
    whole box; --no-digital-proof skips that proof, and a controller whose
    continuous-time loop is certified is then "continuous-time loop
    certified; digital loop tested, not proven", exit 1). Without an
    argument, runs the shipped third-order study of the paper;
    NAME runs a shipped study (--list names them). Exit 0 every controller
    certified, 1 some not, 2 bad input.

    Writes into --out DIR, or ./dobsmc-out without it: report.html (the
    report, one self-contained page that opens offline), report.pdf (the
    same report, typeset), results.json (every number of the study, the
    source of truth for both reports), certificate.json (re-check it with
    dobsmc check), derivation.json (the symbolic closed-loop functions),
    trajectories.npz (the signals), metrics.csv and metrics.json (per run
    and worst case); names the folder on the last line (in "out" and
    "files" with --json).
    """
    from reports.output.study_files import write_study
    from reports.run.study import run_study
    from reports.study.shipped import DEFAULT_STUDY
    from .commands import shipped_text, study_text

    if list_:
        if name_or_path is not None:
            _fail("--list takes no study argument")
        typer.echo(shipped_text(as_json=as_json))
        raise typer.Exit(0)
    digital = _digital_mode(no_digital_proof, digital_certificate, max_sample_time)
    started = time.perf_counter()  # the command's total is measured from here
    imports = time_before_command(started)
    study_ = _load(DEFAULT_STUDY if name_or_path is None else name_or_path)

    def command() -> tuple[int, str]:
        result = write_study(run_study(study_, progress=not as_json and sys.stderr.isatty(), lyapunov=lyapunov,
                                       digital=digital, max_sample_time=max_sample_time),
                             out, full_trajectories=full_trajectories, started=started, imports=imports)
        return exit_code(result.certified), study_text(result, as_json=as_json)

    _run(command, output_dir(out))


@app.command(cls=_Command)
def derive(
    path: Path = STUDY_ARG,
    as_json: bool = JSON_OPT,
    latex: bool = typer.Option(False, "--latex", help="Print LaTeX instead of text."),
) -> None:
    """Derive the symbolic closed-loop functions and equivalent controls."""
    from .commands import derive_output

    study_ = _load(path)
    try:
        text = derive_output(study_, latex=latex, as_json=as_json)
    except DobsmcError as e:  # bad input only; any other exception is a bug
        _fail(e)
    typer.echo(text, nl=False)


def _load_text(argument: Path | str) -> tuple[Study, str]:
    """The study a command names and its text, exactly as read (for ``synthesized.toml``)."""
    from reports.study.loader import loads_study
    from reports.study.shipped import locate_study

    try:
        location = locate_study(str(argument))
        data = location.path.read_bytes()
        return loads_study(data, source=location.source), data.decode("utf-8")
    except OSError as e:
        _fail(f"cannot read {argument}: {e.strerror or e}")
    except UnicodeDecodeError as e:
        _fail(f"{argument}: not UTF-8 text ({e.reason} at byte {e.start})")
    except DobsmcError as e:
        _fail(e)


@app.command(cls=_Command)
def synth(
    path: Path = STUDY_ARG,
    out: Optional[Path] = OUT_OPT,
    as_json: bool = JSON_OPT,
    no_digital_proof: bool = NO_DIGITAL_PROOF_OPT,
    digital_certificate: bool = DIGITAL_CERTIFICATE_OPT,
) -> None:
    """Synthesize every gain the study leaves out: minimax over the vertex plants, certified.

    Each candidate is certified as dobsmc verify certifies it: the
    continuous-time loop and the digital loop at the study's sample time,
    both proven (--no-digital-proof skips the digital proof: no controller is
    then certified); a counterexample plant of either loop joins the
    scenarios of the next round. Writes synthesized.toml (the study with the
    gains filled in, its comments kept) and synthesis.json into --out DIR, or
    ./dobsmc-out without it. Exit 0 every synthesized controller certified,
    1 not certified or the solver failed, 2 bad input.
    """
    from .commands import run_synth

    digital = _digital_mode(no_digital_proof, digital_certificate)
    study_, text = _load_text(path)
    _run(run_synth, output_dir(out), study=study_, text=text, out=out, as_json=as_json,
         progress=not as_json and sys.stderr.isatty(), digital=digital)


@app.command(cls=_Command)
def simulate(
    path: Path = STUDY_ARG,
    out: Optional[Path] = OUT_OPT,
    as_json: bool = JSON_OPT,
    csv: bool = typer.Option(False, "--csv", help="Write trajectories as CSV instead of NPZ."),
    full_trajectories: bool = FULL_TRAJECTORIES_OPT,
) -> None:
    """Simulate every controller under every disturbance; trajectories and metrics.

    Writes trajectories.npz (or trajectories.csv and runs.json), metrics.csv
    and metrics.json into --out DIR, or ./dobsmc-out without it, and names the
    folder on the last line (in "out" and "files" with --json).
    """
    from .commands import run_simulate

    _run(run_simulate, output_dir(out), study=_load(path), out=out, as_json=as_json, csv=csv,
         progress=not as_json and sys.stderr.isatty(), full_trajectories=full_trajectories)


@app.command(cls=_Command)
def verify(
    path: Path = STUDY_ARG,
    as_json: bool = JSON_OPT,
    out: Optional[Path] = OUT_OPT,
    lyapunov: bool = LYAPUNOV_OPT,
    no_digital_proof: bool = NO_DIGITAL_PROOF_OPT,
    digital_certificate: bool = DIGITAL_CERTIFICATE_OPT,
    max_sample_time: bool = typer.Option(
        False, "--max-sample-time",
        help="Per controller, the largest certified and the smallest refuted sample time of its digital loop; "
             "its first probe is the whole-box proof at the study's h (not with --no-digital-proof)."),
) -> None:
    """Certify every fully specified controller over the whole plant family.

    Both loops are decided: the continuous-time loop, and the digital loop at
    the study's sample time (falsified at the vertex, segment and sampled
    plants, then proven over the whole box). Certified (exit 0) means both
    are proven. --no-digital-proof skips the digital proof: a controller
    whose continuous-time loop is certified is then "continuous-time loop
    certified; digital loop tested, not proven" (exit 1). Writes
    certificate.json into --out DIR, or ./dobsmc-out without it, and names
    the folder on the last line (in "out" and "files" with --json).
    """
    from .commands import run_verify

    digital = _digital_mode(no_digital_proof, digital_certificate, max_sample_time)
    _run(run_verify, output_dir(out), study=_load(path), as_json=as_json, out=out, lyapunov=lyapunov,
         digital=digital, max_sample_time=max_sample_time)


def _read_certificate(path: Path) -> dict[str, Any]:
    """The parsed certificate, or exit 2 with one line (unreadable, not bounded finite JSON, not an object)."""
    from verify.certificate import CertificateUnreadable, load_certificate

    try:
        data = load_certificate(path)
    except OSError as e:
        _fail(f"cannot read {path}: {e.strerror or e}")
    except CertificateUnreadable as e:
        _fail(f"{path}: unreadable certificate: {str(e)[:300]}")
    if not isinstance(data, dict):
        _fail(f"{path}: a certificate must be a JSON object, got {type(data).__name__}")
    return data


@app.command(cls=_Command)
def check(
    certificate: Path = typer.Argument(
        ..., metavar="CERTIFICATE.json", help="Certificate file (JSON).", show_default=False
    ),
    as_json: bool = JSON_OPT,
) -> None:
    """Re-verify a certificate file from its own contents (0 valid, 1 invalid, 2 unreadable)."""
    from .commands import run_check

    document = _read_certificate(certificate)
    code, text = run_check(certificate, as_json=as_json, document=document)
    typer.echo(text)
    raise typer.Exit(code)
