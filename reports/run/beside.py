"""Two independent stages of a study at once: one in a forked worker process, the other here.

A study's certificates and its simulation do not depend on each other, and
the machines the toolkit runs on have two cores: :func:`beside` runs the
certificates (and the derivation) in a child process while this process
simulates, so that the study takes the longer of the two instead of their
sum.

The worker is a ``fork`` of this process. It inherits everything already
built (nothing is sent to it), runs its stage and sends the result back
pickled through a pipe, then ends with ``os._exit`` (no cleanup of this
process's open files or folders runs in it). What comes back is the value
the same call returns here, unchanged: the computation is the same code on
the same inputs. Anything that keeps the worker's result from arriving — no
``fork`` on this platform, a single usable CPU, an exception in the worker,
a worker killed by a signal, a result that does not pickle — runs the stage
here after the other one instead, as the study ran before: the worker is an
acceleration, never a second source of results or of errors.
"""

from __future__ import annotations

import copyreg
import os
import pickle
import signal
import sys
import time
import types
from typing import Callable, TypeVar

__all__ = ["beside", "can_fork"]

A = TypeVar("A")
B = TypeVar("B")


def _mapping_proxy(items: dict) -> types.MappingProxyType:
    return types.MappingProxyType(items)


# frozen results hold read-only views of dicts; pickle them as the dict they show
copyreg.pickle(types.MappingProxyType, lambda proxy: (_mapping_proxy, (dict(proxy),)))


def can_fork() -> bool:
    """True where a worker process helps: Linux's ``fork``, and at least two CPUs this process may use."""
    if sys.platform != "linux" or not hasattr(os, "fork") or os.environ.get("DOBSMC_SERIAL"):
        return False
    try:
        return len(os.sched_getaffinity(0)) >= 2
    except (AttributeError, OSError):
        return (os.cpu_count() or 1) >= 2


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def beside(worker: Callable[[], A], here: Callable[[], B]) -> tuple[A, float, B, bool]:
    """``worker()`` in a forked child process while ``here()`` runs in this one; both results.

    Parameters
    ----------
    worker : callable
        The stage for the child; its result must pickle. It must not need
        anything ``here`` does (they run at the same time).
    here : callable
        The stage for this process.

    Returns
    -------
    tuple
        ``(worker's result, worker's wall time [s], here's result, True
        when the worker ran in a child process)``. When it could not
        (:func:`can_fork` is False, or the child's result did not arrive),
        ``worker`` runs here after ``here``: the same results, and False.

    Raises
    ------
    Exception
        What ``worker`` raises, from running it here (the child's exception
        is never re-raised: it is re-computed, so it is the genuine one);
        else what ``here`` raises, once the child has been stopped — the
        error the two stages raise in sequence.

    Examples
    --------
    >>> beside(lambda: 6 * 7, lambda: "here")[::2]
    (42, 'here')
    """
    if not can_fork():
        return *_timed(worker), here(), False
    sys.stdout.flush()
    sys.stderr.flush()
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: compute, send, end without unwinding the parent's frames
        try:
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.close(read_end)
            try:
                data = pickle.dumps(_timed(worker), protocol=pickle.HIGHEST_PROTOCOL)
            except BaseException:  # noqa: BLE001 - the parent re-runs the stage and meets the error itself
                data = b""
            with os.fdopen(write_end, "wb") as out:
                out.write(data)
        finally:
            os._exit(0)
    os.close(write_end)
    try:
        mine = here()
    except BaseException as error:
        os.kill(pid, signal.SIGKILL)
        os.close(read_end)
        os.waitpid(pid, 0)
        if isinstance(error, Exception):
            worker()  # in sequence the worker's stage came first: its error, if any, is the one to report
        raise
    try:
        data = _read_all(read_end)
    finally:
        os.close(read_end)
        os.waitpid(pid, 0)
    try:
        value, seconds = pickle.loads(data) if data else (None, None)
    except Exception:  # noqa: BLE001 - a result that does not arrive whole is computed here
        seconds = None
    if seconds is None:
        return *_timed(worker), mine, False
    return value, seconds, mine, True


def _timed(call: Callable[[], A]) -> tuple[A, float]:
    start = time.perf_counter()
    value = call()
    return value, time.perf_counter() - start
