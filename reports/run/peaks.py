"""The rigorous re-check of a synthesized PID's frequency-domain limits over the whole coefficient box.

:func:`check_peaks` recomputes the controller's loop as the verifier does
(:func:`verify.robust.linear_controller.linear_controller`,
:func:`verify.robust.closed_loop.closed_loop`, with verify's observer of the
study's DOB when the controller runs with it) and bounds the worst-case
peaks ``sup_ω sup_box |S(jω)|`` and ``|T(jω)|`` rigorously
(:func:`verify.robust.margins.robust_margins`: branch and bound over the
generalized Kharitonov segments and the frequency axis). A limit is met
when its rigorous bound is at most the limit, violated when the bound
exceeds it (the plant and frequency where the bound is attained are the
counterexample the synthesis adds to its peak constraints), and undecided
when no bound could be established (the reason says why). The bounds
assume the continuous-time loop robustly stable, which the certifier
proves first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

__all__ = ["PeakCheck", "check_peaks"]


@dataclass(frozen=True, slots=True)
class PeakCheck:
    """The worst-case ``Ms``, ``Mt`` of one controller over the box, against its limits.

    Attributes
    ----------
    ms_max, mt_max : float or None
        The limits (None: not limited).
    ms, mt : verify.robust.margins.WorstCase or None
        The rigorous worst cases (``value`` attained at ``num/den`` and
        ``frequency``, ``bound >= value``); None when not computed.
    reason : str
        One sentence: how the limits were decided, or why not.
    """

    ms_max: float | None
    mt_max: float | None
    ms: Any
    mt: Any
    reason: str

    def _state(self, limit, case) -> bool | None:
        if limit is None:
            return True
        if case is None or not case.bounded or not math.isfinite(case.bound):
            return None
        return case.bound <= limit

    @property
    def met(self) -> bool | None:
        """True iff every given limit is proven met, False if one is exceeded by its bound, None if undecided."""
        states = [self._state(self.ms_max, self.ms), self._state(self.mt_max, self.mt)]
        if False in states:
            return False
        return None if None in states else True

    def violation(self) -> tuple[str, float, Any] | None:
        """The first limit whose rigorous bound exceeds it: ``(name, limit, worst case)``, or None."""
        for name, limit, case in (("ms_max", self.ms_max, self.ms), ("mt_max", self.mt_max, self.mt)):
            if self._state(limit, case) is False:
                return name, limit, case
        return None


def _describe(name: str, limit: float, case) -> str:
    what = {"ms_max": "Ms", "mt_max": "Mt"}[name]
    if case is None or not case.bounded:
        why = "" if case is None else f": {case.reason}"
        return f"worst-case {what} not bounded{why}"
    rel = "<=" if case.bound <= limit else ">"
    return (f"worst-case {what} <= {case.bound:.4g} (rigorous bound; {case.value:.4g} attained at "
            f"ω = {case.frequency:.4g} rad/s) {rel} {name} = {limit:g}")


def check_peaks(built, plant, observer, ms_max: float | None, mt_max: float | None) -> PeakCheck | None:
    """The rigorous worst-case peaks of ``built`` over ``plant``'s box, against ``ms_max`` and ``mt_max``.

    Parameters
    ----------
    built : reports.study.builder.BuiltController
        A PID with every gain given.
    plant : design.plant.interval_plant.IntervalPlant
    observer : verify.robust.observer.DisturbanceObserver or None
        verify's observer of the study's DOB (used when ``built.dob``).
    ms_max, mt_max : float or None

    Returns
    -------
    PeakCheck or None
        None when neither limit is given.
    """
    if ms_max is None and mt_max is None:
        return None
    from verify.robust.closed_loop import closed_loop
    from verify.robust.linear_controller import linear_controller

    try:
        from verify.robust.margins import robust_margins
    except ModuleNotFoundError as e:  # only the module itself missing; an import error inside it is a bug
        if e.name != "verify.robust.margins":
            raise
        return PeakCheck(ms_max, mt_max, None, None, "not re-checked: verify.robust.margins is not available")
    loop = closed_loop(plant, linear_controller(built.value, plant, lpf=built.lpf),
                       dob=observer if built.dob else None)
    margins = robust_margins(loop)
    parts = [_describe(name, limit, case) for name, limit, case in
             (("ms_max", ms_max, margins.ms), ("mt_max", mt_max, margins.mt)) if limit is not None]
    return PeakCheck(ms_max, mt_max, margins.ms, margins.mt, "; ".join(parts) + " (over the whole box)")
