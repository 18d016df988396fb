"""The exit codes of the ``dobsmc`` command line, defined once.

``EXIT_OK`` = 0
    ``study``, ``verify``: every controller certified (the continuous-time loop and the digital loop at
    the sample time both proven); ``synth``: every gain
    certified; ``derive``, ``simulate``: done; ``check``: the certificate is
    valid.
``EXIT_NOT_CERTIFIED`` = 1
    ``study``, ``verify``: some controller is not certified; ``synth``: not
    certified or the solver failed; ``check``: the certificate is invalid.
    (A bug, an unexpected exception, also ends with 1, with its traceback.)
``EXIT_BAD_INPUT`` = 2
    Every command: bad input (an unreadable or invalid study, a command-line
    usage error) and a command not built yet; ``check``: an unreadable
    certificate. One line on stderr; nothing is written.

A command stopped by SIGTERM, SIGINT or SIGHUP exits with 128 + the signal
number (:func:`reports.cli.entry.main`).
"""

from __future__ import annotations

__all__ = ["EXIT_OK", "EXIT_NOT_CERTIFIED", "EXIT_BAD_INPUT", "exit_code"]

#: Done; every controller (or the certificate) certified / valid.
EXIT_OK = 0

#: Some controller not certified; an invalid certificate; synthesis failed.
EXIT_NOT_CERTIFIED = 1

#: Bad input: one line on stderr, nothing written.
EXIT_BAD_INPUT = 2


def exit_code(certified: bool) -> int:
    """The exit code of a command whose outcome is a verdict.

    Parameters
    ----------
    certified : bool
        Whether everything the command decided is certified (or valid).

    Returns
    -------
    int
        :data:`EXIT_OK` or :data:`EXIT_NOT_CERTIFIED`.
    """
    return EXIT_OK if certified else EXIT_NOT_CERTIFIED
