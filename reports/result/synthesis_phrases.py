"""A synthesis's JSON values as phrases: the gains, their bounds and a round's verdict.

Both ``dobsmc synth``'s text (:mod:`reports.cli.synth_text`) and the
report's "Synthesized gains" section (:mod:`reports.render.content.synthesis`)
read the JSON of :func:`reports.result.synthesis_json.synthesis_json`; these
functions are the words and brackets they share, so the two cannot drift
apart. How a number inside a bound is written is the caller's choice (the
text prints the exact decimal, the report rounds it for reading).
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any, Callable, Mapping

__all__ = ["ROUND_VERDICTS", "gain_phrase", "bounds_phrase", "round_verdict"]

#: What a refinement round's ``certified`` (True, False or None) says.
ROUND_VERDICTS: Mapping[bool | None, str] = MappingProxyType({
    True: "certified: the continuous-time loop and the digital loop at h proven",
    False: "not certified",
    None: "not checked",
})


def gain_phrase(value: Any) -> str:
    """A synthesized gain: its exact decimal, or ``[a, b]`` for a surface's list of them.

    Parameters
    ----------
    value : str or list of str
        A gain of the synthesis JSON (exact decimals as strings).

    Returns
    -------
    str

    Examples
    --------
    >>> gain_phrase("2.5"), gain_phrase(["1", "0.25"])
    ('2.5', '[1, 0.25]')
    """
    return "[" + ", ".join(value) + "]" if isinstance(value, (list, tuple)) else str(value)


def bounds_phrase(value: Any, number: Callable[[Any], str] = str) -> str:
    """A free gain's bounds ``[lower, upper]``; ``"fixed"`` for a given gain; a list of them for a surface.

    Parameters
    ----------
    value : None, [lower, upper] or list of those
        The bounds of one gain in the synthesis JSON (None: the entry is given).
    number : callable
        How one bound is written (default ``str``: the exact decimal as stored).

    Returns
    -------
    str

    Examples
    --------
    >>> bounds_phrase(["0", "10000"]), bounds_phrase([["1", "2"], None]), bounds_phrase(None)
    ('[0, 10000]', '[[1, 2], fixed]', 'fixed')
    """
    if value is None:
        return "fixed"
    if isinstance(value[0], (list, tuple)) or value[0] is None:
        return "[" + ", ".join(bounds_phrase(v, number) for v in value) + "]"
    return f"[{number(value[0])}, {number(value[1])}]"


def round_verdict(certified: bool | None) -> str:
    """What a refinement round's verdict says (:data:`ROUND_VERDICTS`).

    Parameters
    ----------
    certified : bool or None
        The round's ``certified``: None when the round's gains were not checked.

    Returns
    -------
    str

    Examples
    --------
    >>> round_verdict(None)
    'not checked'
    """
    return ROUND_VERDICTS[certified]
