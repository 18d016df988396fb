"""A stop requested while native code held the interpreter: kept here until Python code can raise it.

A termination signal's handler (``dobsmc``'s raises ``Interrupted``) runs
where the interpreter next checks for signals. Inside an IPOPT solve that is
CasADi's own check or a Python callback of the NLP, and CasADi turns the
exception into a failed evaluation or a stopped solve
(``NonIpopt_Exception_Thrown``): the stop would be lost, and the synthesis
would go on and write its results. So the handler also :func:`request`\\ s
the stop, and inside :func:`deferred` (around such a call) only requests it;
the call's end raises it (:func:`raise_pending`), and a callback that meets
a pending stop fails at once (:func:`pending`), so that the solver ends.
Where native code turns the stop into an error of its own (CasADi raises a
``RuntimeError`` when a signal lands in a callback it is constructing), the
command line reads the stop from :func:`requested`.

Examples
--------
>>> pending()
False
>>> request(KeyboardInterrupt())
>>> try:
...     raise_pending()
... except KeyboardInterrupt:
...     print("stopped")
stopped
>>> clear(); pending()
False
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

__all__ = ["request", "pending", "requested", "raise_pending", "clear", "deferred", "deferring"]

_requested: list[BaseException] = []
_depth = [0]


@contextmanager
def deferred() -> Iterator[None]:
    """Inside, a signal handler that asks :func:`deferring` only requests its stop; it is raised on leaving.

    For a native call that would swallow the handler's exception (and print its traceback) wherever the
    interpreter ran the handler: an IPOPT solve, the construction of its NLP's callbacks.
    """
    _depth[0] += 1
    try:
        yield
    finally:
        _depth[0] -= 1
    raise_pending()


def deferring() -> bool:
    """Whether the code running is inside :func:`deferred`."""
    return _depth[0] > 0


def request(stop: BaseException) -> None:
    """Keep ``stop`` (the first one requested) until :func:`raise_pending` raises it."""
    if not _requested:
        _requested.append(stop)


def pending() -> bool:
    """Whether a stop has been requested and not cleared."""
    return bool(_requested)


def requested() -> BaseException | None:
    """The requested stop, or None."""
    return _requested[0] if _requested else None


def raise_pending() -> None:
    """Raise the requested stop, if any (it stays requested: every later check raises it too)."""
    if _requested:
        raise _requested[0]


def clear() -> None:
    """Forget a requested stop (for a caller that has handled it, and for tests)."""
    _requested.clear()
