"""How long the process ran before the command started: the interpreter's start and the imports.

``dobsmc study`` measures its total from the start of the command
(:attr:`reports.result.study_result.Timings.total`); :func:`process_age` is
the time before it, reported as ``timings.imports``, so that the two add up
to the command's wall time.
"""

from __future__ import annotations

import os
import time

__all__ = ["process_age", "time_before_command", "EXEC_SLACK"]

#: An interpreter starts in well under this [s]: a process older than its imports by more was started
#: before this interpreter, by a program that then ran it in its place (``bash -c "… && dobsmc study"``
#: execs its last command).
EXEC_SLACK = 1.0


def process_age() -> float | None:
    """Seconds since this process started, or None where the platform does not tell (Linux's ``/proc`` does).

    Returns
    -------
    float or None
        Resolution one clock tick (10 ms on most Linux systems).
    """
    try:
        with open("/proc/self/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()  # after the command name, field 3 on
        start = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22, starttime: clock ticks since boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - start
    except (OSError, ValueError, IndexError, AttributeError):
        return None
    return age if age >= 0 else None


def time_before_command(started: float) -> float | None:
    """Seconds from the interpreter's start to ``started`` (a ``time.perf_counter()``): the process's age, or
    the time since :mod:`reports` began to import when the process is older than that by more than
    :data:`EXEC_SLACK` (its start time is then that of the program it replaced).

    Parameters
    ----------
    started : float
        ``time.perf_counter()`` at the command's start.

    Returns
    -------
    float or None
        None where neither is known.
    """
    import reports

    since_imports = started - getattr(reports, "_import_started", started)
    age = process_age()
    if age is None:
        return since_imports if since_imports > 0 else None
    age -= time.perf_counter() - started  # the age at ``started``
    return since_imports if age - since_imports > EXEC_SLACK else age
