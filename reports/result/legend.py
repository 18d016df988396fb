"""What each metric means and the time window it covers: the one legend the text, HTML and PDF print.

The units are :data:`design.simulation.metrics.UNITS`; the ranking rule is
:mod:`reports.result.ranking`'s. :func:`metric_legend` fills in the study's
own numbers (the first disturbance onset, the horizon, the band, the cutoff).

Examples
--------
>>> rows = metric_legend([{"start": 2.0}], 10.0, {"band": 0.02, "cutoff": 50.0, "tail": 0.05})
>>> [window for key, _, window in rows if key == "error_before_disturbance"]
['[1.9, 2) s: the last 5 % of [0, 2) s, just before the first disturbance starts']
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from design.simulation.metrics import CHATTER_RATE, METRICS

__all__ = ["metric_legend"]


def _g(x: float) -> str:
    return f"{x:.6g}"


def metric_legend(disturbances: Iterable[Mapping[str, Any]], horizon: float | None,
                  settings: Mapping[str, Any]) -> tuple[tuple[str, str, str], ...]:
    """``(metric, definition, window)`` for every :data:`design.simulation.metrics.METRICS` name, in that order.

    Parameters
    ----------
    disturbances : iterable of mapping
        The study summary's disturbances (their ``start`` [s]).
    horizon : float or None
        The simulated horizon T [s].
    settings : mapping
        The metrics' ``band``, ``cutoff`` [Hz] and ``tail`` (defaults 0.02, 50, 0.05).
    """
    band = float(settings.get("band", 0.02))
    cutoff = float(settings.get("cutoff", 50.0))
    tail = float(settings.get("tail", 0.05))
    starts = [float(d["start"]) for d in disturbances if d.get("start") is not None]
    td = min(starts) if starts else None
    pct = f"{tail * 100:g} %"
    if horizon is None:
        whole, before, last, final = "whole horizon", "before the first disturbance", "", "end of the horizon"
    else:
        whole = f"[0, {_g(horizon)}] s, the whole horizon"
        if td is not None and 0 < td < horizon:
            before = f"[0, {_g(td)}) s, before the first disturbance starts"
            last = (f"[{_g(td * (1 - tail))}, {_g(td)}) s: the last {pct} of [0, {_g(td)}) s, just before the first "
                    "disturbance starts")
        else:
            before = f"[0, {_g(horizon)}] s, the whole horizon (no disturbance before its end)"
            last = f"[{_g(horizon * (1 - tail))}, {_g(horizon)}] s: the last {pct} of the horizon"
        final = f"[{_g(horizon * (1 - tail))}, {_g(horizon)}] s: the last {pct} of the horizon"
    after = "from each disturbance onset to the next (the worst over onsets)"
    rows = {
        "iae": ("∫|e| dt, e = r − y", whole),
        "ise": ("∫e² dt", whole),
        "itae": ("∫t·|e| dt", whole),
        "itse": ("∫t·e² dt", whole),
        "overshoot": ("100·max(0, max y − r)/|r|", before),
        "rise_time": ("10 % to 90 % of r (interpolated); — : 90 % never reached", before),
        "settling_time": (f"first time after which |e| ≤ {band:g}·|r| for the rest of the window; — : never "
                          "settles in it", before),
        "error_before_disturbance": ("|mean e|: the error left just before the disturbance (not a steady state "
                                     "when the response is still moving)", last),
        "final_error": ("|mean e|: the error left at the end, after the disturbances", final),
        "peak_u": ("max |u| at the plant input (after the LPF and the DOB)", whole),
        "energy_u": ("∫u² dt, the control energy", whole),
        "tv_u": ("Σ|u[k+1] − u[k]|, the total variation of u", whole),
        "tv_rate_u": (f"TV(u)/(T·max|u|): how many times per second u sweeps its whole range; the worst run above "
                      f"{CHATTER_RATE:g} /s marks the controller as chattering (not ranked); not ranked itself",
                      whole),
        "hf_share_u": (f"share of the power of u − mean u above {cutoff:g} Hz (0 to 1); not ranked", whole),
        "peak_dev": ("max |e| after a disturbance onset", after),
        "recovery_time": (f"time from the onset until |e| stays within {band:g}·|r|; — : not within the window",
                          after),
        "dob_lag_rms": ("rms of d̂ − d_l: the DOB's estimate against the lumped disturbance d_l = Pn⁻¹P·(u + d) − u it "
                        "estimates (the true d plus the model mismatch; d_l = d on the nominal plant), i.e. the Q "
                        "filter's lag and the noise it passes; — : no DOB; a diagnostic of the observer, not ranked",
                        whole),
    }
    return tuple((k, *rows[k]) for k in METRICS)
