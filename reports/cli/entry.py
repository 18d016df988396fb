"""``dobsmc``'s entry point: run the typer app, turn termination signals and usage errors into exit codes.

SIGTERM, SIGINT (and SIGHUP) become an exception in the main thread
(:class:`Interrupted`), so a run stopped by one removes its temporary files
and leaves only complete files; it prints one line
``error: interrupted by SIGTERM`` and exits with 128 + the signal number. A
command-line usage error is one line with the command's ``--help`` hint, exit 2.
"""

from __future__ import annotations

import os
import signal
import sys
from typing import NoReturn, Optional

import typer

from design import stop
from .app import app
from .exit_codes import EXIT_BAD_INPUT

__all__ = ["main", "console", "Interrupted", "INTERRUPT_SIGNALS"]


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
        interrupted = Interrupted(signum)
        stop.request(interrupted)
        if stop.deferring():  # inside a native call that would swallow it: raised when the call returns
            return
        raise interrupted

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
        _interrupted(e)
    except Exception:
        # native code (CasADi) turned the signal's exception into an error of its own: the stop is the cause
        if isinstance(stop.requested(), Interrupted):
            _interrupted(stop.requested())
        raise
    finally:
        stop.clear()  # handled above; a later in-process call starts without it
        for signum, old in previous.items():
            if old is not None:
                try:
                    signal.signal(signum, old)
                except (ValueError, OSError):
                    pass
    sys.exit(code if isinstance(code, int) else 0)


def _interrupted(e: Interrupted) -> NoReturn:
    """The one line of a command stopped by a signal, and its exit code 128 + the signal number."""
    try:
        typer.echo(f"error: interrupted by {e.name}", err=True)
    except (OSError, ValueError):
        pass
    sys.exit(128 + e.signum)


def _keep_freed_memory() -> None:
    """Let glibc's allocator keep freed memory for the next array instead of returning it to the system.

    A study allocates and frees arrays of a few MB thousands of times (the
    simulation's signals, the metrics' temporaries). By default glibc maps
    each block above a threshold of its own and unmaps it when freed, and it
    gives the top of its heap back once 128 KB are free, so every new array
    is fresh memory that faults in page by page: about 280,000 minor page
    faults per ``dobsmc study``, 0.3-0.8 s of system time. With blocks up to
    32 MB (glibc's largest threshold) taken from the heap and the heap kept,
    half of those faults go. Nothing changes but where the memory comes from;
    on a C library without ``mallopt`` this does nothing.
    """
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # <malloc.h>
    mallopt(M_MMAP_THRESHOLD, 32 << 20)
    mallopt(M_TRIM_THRESHOLD, 1 << 30)


def console() -> NoReturn:
    """The ``dobsmc`` console script: :func:`main`, then the process ends without the interpreter's teardown.

    Once a command has returned, every file it wrote is complete and closed,
    and what it printed is flushed here; freeing the modules and objects of a
    study (about 0.45 s after ``dobsmc study``) would change nothing a user
    sees. An exception that is not an exit (a bug) ends the process as Python
    does, with its traceback.
    """
    _keep_freed_memory()
    try:
        main()
    except SystemExit as e:
        code = e.code
    else:  # pragma: no cover - main always exits
        code = 0
    if code is not None and not isinstance(code, int):  # sys.exit("message"): printed, exit 1
        print(code, file=sys.stderr)
        code = 1
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed or broken pipe: nothing more reaches the reader
            pass
    os._exit(code or 0)
