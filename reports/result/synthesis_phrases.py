"""A synthesis's JSON values as phrases: the gains, their bounds, a round's verdict and the limits re-checked.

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

__all__ = ["ROUND_VERDICTS", "gain_phrase", "bounds_phrase", "round_verdict", "limits_phrase", "joined_phrase"]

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


def _number(x: Any, fmt: str = "{:.6g}") -> str:
    return "—" if x is None else fmt.format(x)


def limits_phrase(c: Mapping[str, Any]) -> str:
    """The limits of one synthesized controller, re-checked, in words ("" without limits).

    The re-simulated worst overshoot and peak ``|u|``, the rigorous worst-case
    peaks over the box (or why they were not decided) and the limits active at
    the optimum.

    Parameters
    ----------
    c : mapping
        One controller of :func:`reports.result.synthesis_json.synthesis_json`.

    Returns
    -------
    str
    """
    obj, sim, peaks = c["objective"], c["simulation"], c.get("peaks")
    given = {k: v for k, v in obj["limits"].items() if v is not None}
    if not given:
        return ""
    parts = []
    for name, value in given.items():
        if name == "overshoot":
            worst = _number(sim.get("worst_overshoot"), "{:.4g}")
            parts.append(f"overshoot <= {value:g} % (re-simulated worst {worst} %)")
        elif name == "u_max":
            parts.append(f"|u| <= {value:g} (re-simulated worst peak |u| {_number(sim.get('worst_peak_u'), '{:.4g}')})")
        elif name == "settling_time":
            parts.append(f"settled by {value:g} s")
        elif peaks is not None:
            case = peaks["ms" if name == "ms_max" else "mt"]
            what = "Ms" if name == "ms_max" else "Mt"
            if case is None:
                parts.append(f"{what} <= {value:g} ({peaks['reason']})")
            elif not case["bounded"]:
                parts.append(f"{what} <= {value:g} (worst case over the box not bounded: {case['reason']})")
            else:
                parts.append(f"{what} <= {value:g} (worst case over the box <= {_number(case['bound'], '{:.4g}')}, "
                             "rigorous)")
    active = obj.get("active_limits") or []
    verdict = ""
    if peaks is not None:
        verdict = {True: "; peak limits proven met", False: "; a peak limit is EXCEEDED",
                   None: "; peak limits undecided"}[peaks["met"]]
    return f"{', '.join(parts)}; active at the optimum: {', '.join(active) or 'none'}{verdict}"


def joined_phrase(joined) -> str:
    """``"; starts 2, 3 stopped at iterations 9, 20 on meeting start 1's optimum"`` for a screening's ``joined``.

    ``joined`` holds ``(start, earlier start, iteration)`` (``design.synthesis.Screening.joined``, or
    its JSON lists); ``""`` when empty.

    Examples
    --------
    >>> joined_phrase([(2, 1, 9), (3, 1, 20)])
    "; starts 2, 3 stopped at iterations 9, 20 on meeting start 1's optimum"
    >>> joined_phrase([(3, 1, 20), (4, 2, 5)])
    "; start 3 stopped at iteration 20 on meeting start 1's optimum, start 4 at iteration 5 on meeting start 2's"
    >>> joined_phrase([])
    ''
    """
    groups: dict = {}
    for start, target, iteration in joined:
        groups.setdefault(int(target), []).append((int(start), int(iteration)))
    parts = []
    for n, (target, items) in enumerate(groups.items()):
        starts = ", ".join(str(s) for s, _ in items)
        its = ", ".join(str(i) for _, i in items)
        word, at = ("starts", "iterations") if len(items) > 1 else ("start", "iteration")
        if n == 0:
            parts.append(f"{word} {starts} stopped at {at} {its} on meeting start {target}'s optimum")
        else:
            parts.append(f"{word} {starts} at {at} {its} on meeting start {target}'s")
    return "; " + ", ".join(parts) if parts else ""
