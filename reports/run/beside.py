"""Two independent stages of a study at once: one in a forked worker process, the other here.

A study's certificates and its simulation do not depend on each other, and
the machines the toolkit runs on have two cores: :func:`beside` runs the
certificates (and the derivation) in a child process while this process
simulates, so that the study takes the longer of the two instead of their
sum. :func:`share` balances the two: independent calls (one per
controller's verification) are claimed one at a time by the worker from its
start and by this process once its own stage has returned, so that neither
waits for the other while a call is left.

The worker is a ``fork`` of this process. It inherits everything already
built (nothing is sent to it), runs its stage and sends the result back
pickled through a pipe, then ends with ``os._exit`` (no cleanup of this
process's open files or folders runs in it). What comes back is the value
the same call returns here, unchanged: the computation is the same code on
the same inputs. Anything that keeps the worker's result from arriving — no
``fork`` on this platform, a single usable CPU, an exception in the worker,
a worker killed by a signal, a result that does not pickle, a worker that
stalls (no CPU used for :data:`STALL` seconds: a lock or a thread pool the
fork did not copy) — runs the stage here after the other one instead, as the
study ran before: the worker is an acceleration, never a second source of
results or of errors.
"""

from __future__ import annotations

import copyreg
import os
import pickle
import select
import signal
import sys
import time
import types
from typing import Callable, NoReturn, Sequence, TypeVar

from design import stop

__all__ = ["beside", "share", "can_fork"]

A = TypeVar("A")
T = TypeVar("T")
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


#: A worker that uses no CPU for this long [s] while its result is awaited is stuck (a lock or a thread pool
#: that the fork did not copy): it is stopped and its stage runs here. Every stage it runs computes throughout.
STALL = 10.0


def _cpu_ticks(pid: int) -> int | None:
    """The process's user + system CPU time in clock ticks (Linux ``/proc``), None once it is gone."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])  # utime, stime: fields 14 and 15
    except (OSError, ValueError, IndexError):
        return None


def _read_result(fd: int, pid: int) -> bytes | None:
    """Everything the worker writes until it closes the pipe; None if it stalls for :data:`STALL` seconds."""
    chunks, ticks, still = [], _cpu_ticks(pid), time.monotonic()
    while True:
        ready, _, _ = select.select([fd], [], [], 1.0)
        if ready:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                return b"".join(chunks)
            chunks.append(chunk)
            still = time.monotonic()
            continue
        now = _cpu_ticks(pid)
        if now != ticks:
            ticks, still = now, time.monotonic()
        elif time.monotonic() - still > STALL:
            return None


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
    pid = None
    try:
        # A termination signal during the fork has its handler run in the at-fork callbacks (logging's
        # lock release), which print its exception and drop it: deferred, it is raised here instead.
        with stop.deferred():
            pid = os.fork()
            if pid == 0:
                _child(worker, read_end, write_end)
    except BaseException:
        if pid is not None:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        os.close(read_end)
        os.close(write_end)
        raise
    os.close(write_end)
    try:
        mine = here()
    except BaseException as error:
        os.kill(pid, signal.SIGKILL)
        os.close(read_end)
        os.waitpid(pid, 0)
        if isinstance(error, Exception) and not stop.pending():
            worker()  # in sequence the worker's stage came first: its error, if any, is the one to report
        raise  # (after a requested stop, design.stop, the error is the stop's: nothing more runs)
    try:
        data = _read_result(read_end, pid)
        if data is None:  # stuck: stop it; the stage runs here below
            os.kill(pid, signal.SIGKILL)
            data = b""
    except BaseException:  # a signal while waiting (SIGTERM, SIGINT): the child's result is no longer wanted
        os.kill(pid, signal.SIGKILL)
        raise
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


def _child(worker: Callable[[], A], read_end: int, write_end: int) -> NoReturn:
    """The forked child: compute, send, end without unwinding the parent's frames."""
    try:
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            if hasattr(signal, name):
                signal.signal(getattr(signal, name), signal.SIG_DFL)
        os.close(read_end)
        try:
            data = pickle.dumps(_timed(worker), protocol=pickle.HIGHEST_PROTOCOL)
        except BaseException:  # noqa: BLE001 - the parent re-runs the stage and meets the error itself
            data = b""
        with os.fdopen(write_end, "wb") as out:
            out.write(data)
    finally:
        os._exit(0)


def _timed(call: Callable[[], A]) -> tuple[A, float]:
    start = time.perf_counter()
    value = call()
    return value, time.perf_counter() - start


#: Bytes per claim of :func:`share`: one task's index, big-endian.
_CLAIM = 4
#: The claims are written before the fork into one pipe, which holds this many bytes at least on Linux.
_PIPE_BYTES = 1 << 16


def share(tasks: Sequence[Callable[[], T]], here: Callable[[], B], *, fork: bool = True
          ) -> tuple[list[T], list[float], B, float | None]:
    """``here()`` in this process, and independent ``tasks`` shared between a forked worker and this one.

    The worker starts on the tasks at once; this process joins in when
    ``here()`` has returned. Each task runs exactly once: its index is claimed
    from a pipe both processes read (a read of :data:`_CLAIM` bytes from a
    Linux pipe is atomic), so that the two finish together up to one task.
    What the worker computed comes back through :func:`beside`; a task whose
    result does not arrive (the worker failed, stalled or could not start)
    runs here afterwards — so an exception a task raises is raised here,
    from the genuine call.

    Parameters
    ----------
    tasks : sequence of callable
        Calls that depend on nothing ``here`` or another task does; their results must pickle.
    here : callable
        This process's own stage.
    fork : bool
        False runs everything here: ``here()``, then the tasks in order.

    Returns
    -------
    tuple
        ``(each task's result, each task's wall seconds — both in the tasks'
        order —, here's result, the worker's wall seconds or None when no
        worker ran)``.

    Examples
    --------
    >>> results, seconds, mine, worker = share([lambda: 1, lambda: 2, lambda: 3], lambda: "here")
    >>> results, mine, len(seconds)
    ([1, 2, 3], 'here', 3)
    """
    n = len(tasks)
    if not fork or n == 0 or n * _CLAIM > _PIPE_BYTES or not can_fork():
        mine = here()
        done = {i: _timed(task) for i, task in enumerate(tasks)}
        return [done[i][0] for i in range(n)], [done[i][1] for i in range(n)], mine, None
    read_end, write_end = os.pipe()
    try:
        os.write(write_end, b"".join(i.to_bytes(_CLAIM, "big") for i in range(n)))
    finally:
        os.close(write_end)  # no writer left: an empty pipe reads as its end, and no read waits

    def claimed() -> dict[int, tuple[T, float]]:
        done = {}
        while claim := os.read(read_end, _CLAIM):
            i = int.from_bytes(claim, "big")
            done[i] = _timed(tasks[i])
        return done

    try:
        theirs, worker, (mine, ours), forked = beside(claimed, lambda: (here(), claimed()))
    finally:
        os.close(read_end)
    done = {**ours, **theirs}
    for i in range(n):  # a task claimed by a worker whose result did not arrive
        if i not in done:
            done[i] = _timed(tasks[i])
    return [done[i][0] for i in range(n)], [done[i][1] for i in range(n)], mine, worker if forked else None
