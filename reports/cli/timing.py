"""How long the process ran before the command started: the interpreter's start and the imports.

``dobsmc study`` measures its total from the start of the command
(:attr:`reports.result.study_result.Timings.total`); :func:`process_age` is
the time before it, reported as ``timings.imports``, so that the two add up
to the command's wall time.
"""

from __future__ import annotations

import os
import time

__all__ = ["process_age"]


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
