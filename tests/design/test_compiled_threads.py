"""The compiled engine's threads: nothing returns, or unwinds, while a thread still writes into the caller's arrays.

The C drivers write through raw pointers into output arrays the main thread
owns. If the main thread left ``_run_all`` early (a failed call, or
``dobsmc``'s SIGTERM handler raising in the main thread while it waits), those
arrays would be freed under a running thread: a segmentation fault. These
tests stop the main thread in both ways and check that every call had ended
by the time the exception arrived.
"""

import os
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from design.simulation import compiled


class _Stop(BaseException):
    """What a termination handler raises (like ``reports.cli.entry.Interrupted``)."""


def _slow(ended: threading.Event, seconds: float = 0.4) -> None:
    time.sleep(seconds)
    ended.set()


def _boom() -> None:
    raise RuntimeError("the compiled law failed")


def test_a_failed_call_is_raised_only_after_every_other_call_ended():
    ended = threading.Event()
    with ThreadPoolExecutor(2) as pool:
        with pytest.raises(RuntimeError, match="compiled law failed"):
            compiled._run_all(pool, [(_boom,), (_slow, ended)])
        assert ended.is_set()


@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="needs signal.setitimer")
def test_signals_while_waiting_are_raised_only_after_every_call_ended():
    ended = threading.Event()
    raised = []

    def handler(signum, frame):
        raised.append(time.monotonic())
        raise _Stop(signum)

    previous = signal.signal(signal.SIGALRM, handler)
    try:
        with ThreadPoolExecutor(2) as pool:
            signal.setitimer(signal.ITIMER_REAL, 0.05, 0.05)  # a signal every 50 ms, during the wait and its clean-up
            try:
                with pytest.raises(_Stop):
                    compiled._run_all(pool, [(_slow, ended), (_slow, threading.Event(), 0.1)])
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0, 0)
            assert ended.is_set()
    finally:
        signal.signal(signal.SIGALRM, previous)
    assert len(raised) >= 2  # the first stopped the wait, later ones came during the clean-up's wait


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_steps_on_threads_of_its_own():
    parent_pool = compiled._pool()
    pid = os.fork()
    if pid == 0:  # the child: the parent's threads are not here; a pool of its own must run the call
        ok = False
        try:
            ended = threading.Event()
            pool = compiled._pool()
            if pool is not parent_pool:
                compiled._run_all(pool, [(_slow, ended, 0.01)])
                ok = ended.is_set()
        finally:
            os._exit(0 if ok else 1)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
