"""The ``dobsmc`` command line: a thin shell over :mod:`reports`' functions.

Every command takes ``--json``. Bad input — a file that cannot be read,
invalid TOML, an invalid study — prints one line ``error: <message>`` on
stderr and exits with code 2, never a traceback.

Commands (see DESIGN.md): ``study``, ``derive``, ``synth``, ``simulate``,
``verify``, ``check``. ``synth`` validates its input and then reports that it
is not built yet (exit 2).

Output folders (:mod:`reports.outputs`): ``study``, ``simulate`` and
``verify`` write into ``--out DIR`` or, without it, ``./dobsmc-out``, and name
the folder on stdout (``wrote DIR: ...``; ``"out"`` and ``"files"`` with
``--json``). ``derive`` and ``check`` write nothing. SIGTERM, SIGINT (and
SIGHUP) become an exception in the main thread, so a run stopped by one
removes its temporary files and leaves only complete files; it prints one
line ``error: interrupted by SIGTERM`` and exits with 128 + the signal number.
"""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Any, Callable, NoReturn, Optional

import typer

from design.errors import DobsmcError

from .exit_codes import EXIT_BAD_INPUT, exit_code
from .outputs import output_dir
from .study import Study, load_study

__all__ = ["app", "main", "Interrupted"]


app = typer.Typer(
    name="dobsmc",
    help="Design and certify DOB, PID and sliding-mode controllers for interval plants.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

STUDY_ARG = typer.Argument(..., metavar="STUDY.toml", help="Study file (TOML).", show_default=False)
JSON_OPT = typer.Option(False, "--json", help="Print one JSON object instead of text.")
OUT_HELP = ("Output folder (created if needed; default ./dobsmc-out). The files an earlier dobsmc run "
            "wrote there are removed; other files are left alone.")


def _fail(message: object) -> NoReturn:
    text = " ".join(str(message).split()) or "invalid input"
    typer.echo(f"error: {text}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def _load(path: Path) -> Study:
    try:
        return load_study(path)
    except OSError as e:
        _fail(f"cannot read {path}: {e.strerror or e}")
    except DobsmcError as e:  # the loader turns bad TOML, non-UTF-8 text and limits into StudyError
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


def _not_built(command: str) -> NoReturn:
    typer.echo(f"dobsmc {command}: not built yet", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def study(
    path: Path = STUDY_ARG,
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help=OUT_HELP, show_default=False),
    as_json: bool = JSON_OPT,
) -> None:
    """Run the whole flow: summary, certificates and simulation of every controller.

    Writes results.json, certificate.json, trajectories.npz, metrics.csv and
    metrics.json into --out DIR, or ./dobsmc-out without it, and names the
    folder on the last line (in "out" and "files" with --json).
    """
    from .study_cmd import run_study, study_text, write_study

    study_ = _load(path)

    def command() -> tuple[int, str]:
        result = write_study(run_study(study_, progress=not as_json and sys.stderr.isatty()), out)
        return exit_code(result.certified), study_text(result, as_json=as_json)

    _run(command, output_dir(out))


@app.command()
def derive(
    path: Path = STUDY_ARG,
    as_json: bool = JSON_OPT,
    latex: bool = typer.Option(False, "--latex", help="Print LaTeX instead of text."),
) -> None:
    """Derive the symbolic closed-loop functions and equivalent controls."""
    from .derive_cmd import derive_output

    study_ = _load(path)
    try:
        text = derive_output(study_, latex=latex, as_json=as_json)
    except DobsmcError as e:  # bad input only; any other exception is a bug
        _fail(e)
    typer.echo(text, nl=False)


@app.command()
def synth(path: Path = STUDY_ARG, as_json: bool = JSON_OPT) -> None:
    """Synthesize the gains of every controller whose gains are not given."""
    _load(path)
    _not_built("synth")


@app.command()
def simulate(
    path: Path = STUDY_ARG,
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help=OUT_HELP, show_default=False),
    as_json: bool = JSON_OPT,
    csv: bool = typer.Option(False, "--csv", help="Write trajectories as CSV instead of NPZ."),
) -> None:
    """Simulate every controller under every disturbance; trajectories and metrics.

    Writes trajectories.npz (or trajectories.csv and runs.json), metrics.csv
    and metrics.json into --out DIR, or ./dobsmc-out without it, and names the
    folder on the last line (in "out" and "files" with --json).
    """
    from .simulate_cmd import run_simulate

    _run(run_simulate, output_dir(out), study=_load(path), out=out, as_json=as_json, csv=csv,
         progress=not as_json and sys.stderr.isatty())


@app.command()
def verify(
    path: Path = STUDY_ARG,
    as_json: bool = JSON_OPT,
    out: Optional[Path] = typer.Option(None, "--out", metavar="DIR", help=OUT_HELP, show_default=False),
    lyapunov: bool = typer.Option(False, "--lyapunov", help="Also search common quadratic Lyapunov functions."),
) -> None:
    """Certify every fully specified controller over the whole plant family.

    Writes certificate.json into --out DIR, or ./dobsmc-out without it, and
    names the folder on the last line (in "out" and "files" with --json).
    """
    from .verify_cmd import run_verify

    _run(run_verify, output_dir(out), study=_load(path), as_json=as_json, out=out, lyapunov=lyapunov)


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


@app.command()
def check(
    certificate: Path = typer.Argument(
        ..., metavar="CERTIFICATE.json", help="Certificate file (JSON).", show_default=False
    ),
    as_json: bool = JSON_OPT,
) -> None:
    """Re-verify a certificate file from its own contents (0 valid, 1 invalid, 2 unreadable)."""
    from .verify_cmd import run_check

    document = _read_certificate(certificate)
    code, text = run_check(certificate, as_json=as_json, document=document)
    typer.echo(text)
    raise typer.Exit(code)


class Interrupted(BaseException):
    """A termination signal, raised in the main thread so that ``finally`` blocks clean up.

    A ``BaseException`` (like ``KeyboardInterrupt``), so that no
    ``except Exception`` swallows it.

    Parameters
    ----------
    signum : int
        The signal number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def name(self) -> str:
        """The signal's name (``"SIGTERM"``)."""
        try:
            return signal.Signals(self.signum).name
        except ValueError:  # not a member of signal.Signals
            return f"signal {self.signum}"


#: The signals turned into :class:`Interrupted` while the command line runs.
#: click's ClickException, the base of every command-line usage error (unknown
#: option, missing argument). typer re-exports only its subclass BadParameter;
#: older typer versions raise click's own classes, newer ones a vendored copy.
_CommandLineError: type[Exception] = next(
    c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException"
)


def _usage_error(error: Exception) -> NoReturn:
    """One line for a command-line usage error, with the command's ``--help`` hint; exit 2."""
    message = " ".join(str(error.format_message()).split())
    if message:  # empty for a bare ``dobsmc``: the help has been printed already
        ctx = getattr(error, "ctx", None)
        command = ctx.command_path if ctx is not None else "dobsmc"
        typer.echo(f"error: {message} (see '{command} --help')", err=True)
    sys.exit(getattr(error, "exit_code", EXIT_BAD_INPUT))


INTERRUPT_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGINT", "SIGHUP") if hasattr(signal, name))


def _install_signal_handlers() -> dict:
    """Raise :class:`Interrupted` on the first termination signal; ignore repeats during clean-up."""
    state = {"raised": False}

    def handler(signum, frame) -> None:
        if state["raised"]:
            return
        state["raised"] = True
        raise Interrupted(signum)

    previous = {}
    for signum in INTERRUPT_SIGNALS:
        try:
            previous[signum] = signal.signal(signum, handler)
        except (ValueError, OSError):  # not the main thread, or not settable here
            pass
    return previous


def main(argv: Optional[list[str]] = None) -> None:
    """Entry point of the ``dobsmc`` console script.

    A SIGTERM, SIGINT or SIGHUP stops the command: its temporary files are
    removed (complete files stay), one line ``error: interrupted by SIGNAL``
    goes to stderr, and the exit code is 128 + the signal number.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.
    """
    previous = _install_signal_handlers()
    try:
        code = app(args=sys.argv[1:] if argv is None else argv, prog_name="dobsmc", standalone_mode=False)
    except _CommandLineError as e:
        _usage_error(e)
    except Interrupted as e:
        try:
            typer.echo(f"error: interrupted by {e.name}", err=True)
        except (OSError, ValueError):
            pass
        sys.exit(128 + e.signum)
    finally:
        for signum, old in previous.items():
            if old is not None:
                try:
                    signal.signal(signum, old)
                except (ValueError, OSError):
                    pass
    sys.exit(code if isinstance(code, int) else 0)
