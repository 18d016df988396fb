"""The ``dobsmc`` command line: a thin shell over :mod:`reports`' functions.

Every command takes ``--json``. Bad input — a file that cannot be read,
invalid TOML, an invalid study — prints one line ``error: <message>`` on
stderr and exits with code 2, never a traceback.

Commands (see DESIGN.md): ``study``, ``derive``, ``synth``, ``simulate``,
``verify``, ``check``. ``synth`` validates its input and then reports that it
is not built yet (exit 2).
"""

from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path
from typing import Any, Callable, NoReturn, Optional

import typer

from .study import Study, load_study

__all__ = ["app", "main"]

#: Exit code for bad input (and for a command not built yet).
EXIT_BAD_INPUT = 2

app = typer.Typer(
    name="dobsmc",
    help="Design and certify DOB, PID and sliding-mode controllers for interval plants.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

STUDY_ARG = typer.Argument(..., metavar="STUDY.toml", help="Study file (TOML).", show_default=False)
JSON_OPT = typer.Option(False, "--json", help="Print one JSON object instead of text.")


def _fail(message: object) -> NoReturn:
    text = " ".join(str(message).split()) or "invalid input"
    typer.echo(f"error: {text}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def _load(path: Path) -> Study:
    try:
        return load_study(path)
    except OSError as e:
        _fail(f"cannot read {path}: {e.strerror or e}")
    except (ValueError, TypeError, tomllib.TOMLDecodeError) as e:
        _fail(e)


def _run(command: Callable[..., tuple[int, str]], target: Optional[Path], **kwargs: Any) -> NoReturn:
    """Call a ``run_*`` function; print its text and exit with its code (2 and one line on bad input)."""
    try:
        code, text = command(**kwargs)
    except OSError as e:
        _fail(f"cannot write to {target}: {e.strerror or e}")
    except (ValueError, TypeError) as e:
        _fail(e)
    typer.echo(text)
    raise typer.Exit(code)


def _not_built(command: str) -> NoReturn:
    typer.echo(f"dobsmc {command}: not built yet", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
def study(
    path: Path = STUDY_ARG,
    out: Optional[Path] = typer.Option(
        None, "--out", metavar="DIR", help="Directory for the outputs (created if needed)."
    ),
    as_json: bool = JSON_OPT,
) -> None:
    """Run the whole flow: summary, certificates and simulation of every controller."""
    from .study_cmd import run_study

    _run(run_study, out, study=_load(path), out=out, as_json=as_json,
         progress=not as_json and sys.stderr.isatty())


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
    except (ValueError, TypeError) as e:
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
    out: Optional[Path] = typer.Option(
        None, "--out", metavar="DIR", help="Directory for trajectories and metrics (default STUDY-simulation)."
    ),
    as_json: bool = JSON_OPT,
    csv: bool = typer.Option(False, "--csv", help="Write trajectories as CSV instead of NPZ."),
) -> None:
    """Simulate every controller under every disturbance; trajectories and metrics."""
    from .simulate_cmd import run_simulate

    _run(run_simulate, out, study=_load(path), out=out, as_json=as_json, csv=csv,
         progress=not as_json and sys.stderr.isatty())


@app.command()
def verify(
    path: Path = STUDY_ARG,
    as_json: bool = JSON_OPT,
    out: Optional[Path] = typer.Option(
        None, "--out", metavar="DIR", help="Directory for certificate.json (created if needed)."
    ),
    lyapunov: bool = typer.Option(False, "--lyapunov", help="Also search common quadratic Lyapunov functions."),
) -> None:
    """Certify every fully specified controller over the whole plant family."""
    from .verify_cmd import run_verify

    _run(run_verify, out, study=_load(path), as_json=as_json, out=out, lyapunov=lyapunov)


def _read_certificate(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        _fail(f"cannot read {path}: {e.strerror or e}")
    except (ValueError, TypeError) as e:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
        _fail(f"{path}: not a JSON certificate: {e}")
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
    """Re-verify a certificate file from its own contents."""
    from .verify_cmd import run_check

    _read_certificate(certificate)
    code, text = run_check(certificate, as_json=as_json)
    typer.echo(text)
    raise typer.Exit(code)


def main(argv: Optional[list[str]] = None) -> None:
    """Entry point of the ``dobsmc`` console script.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.
    """
    app(args=sys.argv[1:] if argv is None else argv, prog_name="dobsmc")
