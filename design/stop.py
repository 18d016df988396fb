"""A stop requested while native code held the interpreter: kept here until Python code can raise it.

A termination signal's handler (``dobsmc``'s raises ``Interrupted``) runs
where the interpreter next checks for signals. Inside an IPOPT solve that is
CasADi's own check or a Python callback of the NLP, and CasADi turns the
exception into a failed evaluation or a stopped solve
(``NonIpopt_Exception_Thrown``): the stop would be lost, and the synthesis
would go on and write its results. So the handler also :func:`request`\\ s
the stop, and code that calls such a solver raises it when the call returns
(:func:`raise_pending`); a callback that meets a pending stop fails at once
(:func:`pending`), so that the solver ends.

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

__all__ = ["request", "pending", "raise_pending", "clear"]

_requested: list[BaseException] = []


def request(stop: BaseException) -> None:
    """Keep ``stop`` (the first one requested) until :func:`raise_pending` raises it."""
    if not _requested:
        _requested.append(stop)


def pending() -> bool:
    """Whether a stop has been requested and not cleared."""
    return bool(_requested)


def raise_pending() -> None:
    """Raise the requested stop, if any (it stays requested: every later check raises it too)."""
    if _requested:
        raise _requested[0]


def clear() -> None:
    """Forget a requested stop (for a caller that has handled it, and for tests)."""
    _requested.clear()
