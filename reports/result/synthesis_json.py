"""The JSON form of a study's gain synthesis: ``dobsmc synth --json`` and the ``synthesis`` part of ``results.json``.

:func:`synthesis_json` turns a :class:`reports.run.synth.StudySynthesis` into
JSON data: per synthesized controller the gains (exact decimals as strings,
``"7.4845"``; a fraction that is no finite decimal as ``"p/q"``), the gain
bounds, the certificate's verdict, the optimization's objective, the costs
per scenario plant (the optimization's, and the batch simulator's of the
same weighted cost), every refinement round, the solver's statistics and
timings, and the re-simulation at the study's sample time (the ITAE of every
vertex plant under every disturbance, and the worst case, as ``dobsmc
simulate`` reports it). A number that is not finite is ``null``.
:func:`gain_text` is the one decimal form of a synthesized gain (the same
text ``synthesized.toml`` holds).
"""

from __future__ import annotations

import math

from fractions import Fraction
from typing import Any, Mapping

from design.control.gains import FreeGain

from .json_values import exact_strings, metric_value as _finite
from .verification_json import verify_json

__all__ = ["gain_text", "gain_value_json", "synthesis_json", "controller_synthesis_json"]


def gain_text(x: Fraction) -> str:
    """An exact number as text: its finite decimal (``"7.4845"``, ``"50.0"``) or, if it has none, ``"p/q"``.

    The decimal is exact: ``Fraction(gain_text(x)) == x`` for every ``x``.

    Parameters
    ----------
    x : Fraction or int

    Returns
    -------
    str

    Examples
    --------
    >>> gain_text(Fraction(14969, 2000)), gain_text(Fraction(50)), gain_text(Fraction(1, 3))
    ('7.4845', '50.0', '1/3')
    """
    x = Fraction(x)
    d, twos, fives = x.denominator, 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1:
        return f"{x.numerator}/{x.denominator}"
    places = max(twos, fives, 1)
    scaled = abs(x.numerator) * 10 ** places // x.denominator
    digits = str(scaled).rjust(places + 1, "0")
    whole, frac = digits[:-places], digits[-places:].rstrip("0") or "0"
    return f"{'-' if x < 0 else ''}{whole}.{frac}"


def gain_value_json(value: Any) -> Any:
    """A gain as JSON: :func:`gain_text` of a number, a list of them for a surface ``c``; a float as a float."""
    if isinstance(value, (tuple, list)):
        return [gain_value_json(v) for v in value]
    if isinstance(value, (Fraction, int)) and not isinstance(value, bool):
        return gain_text(Fraction(value))
    return _finite(value)


def _bounds(controller, names: tuple[str, ...]) -> dict[str, Any]:
    out = {}
    for name in names:
        gain = getattr(controller, name)
        entries = gain if isinstance(gain, tuple) else (gain,)
        pairs = [[gain_text(g.lower), gain_text(g.upper)] if isinstance(g, FreeGain) else None for g in entries]
        out[name] = pairs if isinstance(gain, tuple) else pairs[0]
    return out


def _tf(tf) -> dict[str, list[str]]:
    return {"num": exact_strings(tf.num.coeffs), "den": exact_strings(tf.den.coeffs)}


def _solver(info) -> dict[str, Any] | None:
    if info is None:
        return None
    return {"name": info.name, "version": info.version, "interface": info.interface,
            "interface_version": info.interface_version, "status": info.status, "iterations": info.iterations,
            "solve_time": _finite(info.solve_time)}


def _floats(mapping: Mapping[str, Any] | None) -> dict[str, Any]:
    if mapping is None:
        return {}
    return {str(k): ([_finite(x) for x in v] if isinstance(v, (tuple, list)) else _finite(v))
            for k, v in mapping.items()}


def _worst_case(case) -> dict[str, Any] | None:
    if case is None:
        return None
    return {"value": _finite(case.value), "bound": _finite(case.bound), "bounded": bool(case.bounded),
            "frequency": None if not math.isfinite(case.frequency) else float(case.frequency),
            "num": [float(x) for x in case.num], "den": [float(x) for x in case.den], "segment": str(case.segment),
            "lam": _finite(case.lam), "reason": str(case.reason)}


def _peaks(c) -> dict[str, Any] | None:
    """The peak limits of one synthesized controller: the rigorous re-check and the optimization's grid."""
    check = c.peaks
    syn = c.synthesis
    if check is None:
        return None
    grid = dict(getattr(syn, "grid_peaks", {}))
    return {"ms_max": check.ms_max, "mt_max": check.mt_max, "met": check.met, "reason": check.reason,
            "ms": _worst_case(check.ms), "mt": _worst_case(check.mt),
            "grid": {"ms": _finite(grid.get("ms", math.nan)), "mt": _finite(grid.get("mt", math.nan)),
                     "plants": int(getattr(syn, "peak_plants", 0)),
                     "frequencies": int(getattr(syn, "peak_frequencies", 0))}}


def controller_synthesis_json(c, *, sample_time: float, opt_sample_time: float) -> dict[str, Any]:
    """The JSON data of one :class:`reports.run.synth.ControllerSynthesis`.

    Parameters
    ----------
    c : reports.run.synth.ControllerSynthesis
    sample_time : float
        The study's sample time [s] (the re-simulation's).
    opt_sample_time : float
        The optimization's sample time [s].

    Returns
    -------
    dict
    """
    syn, problem = c.synthesis, c.synthesis.problem
    cert = c.verification.certificate
    worst = c.worst_scenario
    weights, limits = problem.weights, problem.limits
    return {
        "name": c.name, "type": c.spec.type, "path": c.path, "dob": bool(c.spec.dob), "lpf_tau": c.spec.lpf_tau,
        "free_gains": list(problem.free_gains),
        "bounds": _bounds(problem.controller, problem.free_gains),
        "gains": {k: gain_value_json(v) for k, v in syn.gains.items()},
        "success": bool(syn.success), "status": str(syn.status),
        "certified": c.certified, "verdict": c.verification.verdict.value,
        "method": None if cert is None else cert.method, "reason": c.verification.why,
        "synthesis_reason": str(syn.reason),
        "feasible": getattr(syn, "feasible", None),
        "infeasible_reason": str(getattr(syn, "infeasible_reason", "")),
        "screening": None if getattr(syn, "screening", None) is None else syn.screening.as_dict(),
        "narrowed": [nb.as_dict() for nb in getattr(syn, "narrowed", ())],
        "verification": verify_json((c.verification,))["controllers"][0],
        "objective": {
            "weights": {"itae": weights.itae, "effort": weights.effort, "chattering": weights.chattering},
            "limits": {"overshoot": limits.overshoot, "settling_time": limits.settling_time, "u_max": limits.u_max,
                       "ms_max": limits.ms_max, "mt_max": limits.mt_max},
            "worst_cost": _finite(syn.worst_cost), "sample_time": opt_sample_time,
            "active_limits": list(getattr(syn, "active_limits", ())),
        },
        "peaks": _peaks(c),
        "warm_start": _floats(syn.warm_start), "warm_start_cost": _finite(syn.warm_start_cost),
        "scenario_costs": [{"label": s.label, "disturbance": s.disturbance, "source": s.source,
                            "cost": _finite(s.cost), **_tf(s.plant)} for s in syn.scenario_costs],
        "simulated_costs": [{"label": s.label, "disturbance": s.disturbance, "source": s.source,
                             "cost": _finite(s.cost)} for s in getattr(syn, "simulated", ())],
        "rounds": [{
            "index": r.index, "scenarios": r.scenarios, "gains": {k: gain_value_json(v) for k, v in r.gains.items()},
            "worst_cost": _finite(r.worst_cost), "status": str(r.status), "iterations": r.iterations,
            "certified": r.certified, "reason": r.reason,
            "counterexample": None if r.counterexample is None else _tf(r.counterexample),
            "frequency": getattr(r, "frequency", None),
        } for r in syn.rounds],
        "solver": _solver(syn.solver),
        "timings": {k: _finite(v) for k, v in syn.timings.items()},
        "surrogate": syn.surrogate,
        "simulation": {
            "sample_time": sample_time,
            "scenarios": [{"plant": s.plant, "disturbance": s.disturbance, "itae": _finite(s.itae),
                           "overshoot": _finite(s.overshoot), "peak_u": _finite(s.peak_u)}
                          for s in c.scenarios],
            "worst_itae": _finite(c.worst_itae),
            "worst_overshoot": _finite(c.worst_overshoot), "worst_peak_u": _finite(c.worst_peak_u),
            "worst": None if worst is None else {"plant": worst.plant, "disturbance": worst.disturbance},
        },
    }


def synthesis_json(result) -> dict[str, Any]:
    """The JSON data of a :class:`reports.run.synth.StudySynthesis`.

    Parameters
    ----------
    result : reports.run.synth.StudySynthesis

    Returns
    -------
    dict
        ``{"certified", "options", "controllers": [...], "timings"}``;
        ``certified`` is true iff every synthesized controller was
        synthesized successfully and is certified.
    """
    study = result.study
    s = study.synthesis
    h = study.simulation.sample_time
    opt_h = h if s.sample_time is None else s.sample_time
    return {
        "certified": result.certified,
        "options": {"weights": dict(s.weights), "limits": dict(s.limits), "starts": s.starts, "seed": s.seed,
                    "max_rounds": s.max_rounds, "max_iter": s.max_iter, "sample_time": opt_h,
                    "decay_margin": s.decay_margin},
        "controllers": [controller_synthesis_json(c, sample_time=h, opt_sample_time=opt_h)
                        for c in result.controllers],
        "timings": {k: _finite(v) for k, v in result.timings.items()},
    }
