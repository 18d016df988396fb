"""The study-file schema: one declarative table per section and type.

Every key a study may contain is declared here, once, with its validator
(:mod:`reports.study.fields`) and default. Adding a per-type key for a
controller or disturbance is one line in :data:`CONTROLLER_TYPES` or
:data:`DISTURBANCE_TYPES`; parsing, unknown-key errors (which list the
allowed keys) and the summary follow from the table. The rules that involve
several keys of one table (``post_check``) sit next to their table.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping

from design import DesignError, TransferFunction
from design import limits

from .errors import StudyError, show
from .fields import (
    OPTIONAL, REQUIRED, Context, Field, boolean, choice, integer, join, number, number_list, number_or_list, table,
    text,
)

__all__ = [
    "REQUIRED", "OPTIONAL", "Field", "Context", "ControllerType", "DisturbanceType",
    "CONTROLLER_COMMON", "CONTROLLER_TYPES", "DISTURBANCE_COMMON",
    "DISTURBANCE_TYPES", "SIMULATION", "VERIFICATION", "SYNTHESIS", "SYNTHESIS_WEIGHTS", "SYNTHESIS_LIMITS",
    "FALSIFICATION_EDGE_FRACTION", "BALANCING_SWEEPS",
    "DERIVATIVE_FILTER", "BOUNDARY_LAYER", "FREE_GAIN_UPPER", "FREE_GAIN_POSITIVE_LOWER", "POSITIVE_GAINS",
    "gain_bounds_table", "gain_start_table", "check_gain_tables",
]

# --------------------------------------------------------------------------- controllers


PostCheck = Callable[[dict, frozenset, str, Context], dict]


@dataclass(frozen=True, slots=True)
class ControllerType:
    """The schema of one controller type.

    Parameters
    ----------
    default_name : str
        Name used when ``name`` is left out (suffixed ``" 2"``, ``" 3"``… when repeated).
    fields : mapping of str to Field
        The per-type keys (the common keys are in :data:`CONTROLLER_COMMON`).
    post_check : callable, optional
        ``post_check(params, given_keys, path, context) -> params`` for rules
        involving several keys or the plant; may drop keys that do not apply.
    """

    default_name: str
    fields: Mapping[str, Field]
    post_check: PostCheck | None = None

    @property
    def gains(self) -> tuple[str, ...]:
        """The keys that are synthesized when left out, in schema order."""
        return tuple(k for k, f in self.fields.items() if f.gain)


def _forbid(given: frozenset, keys: tuple[str, ...], path: str, reason: str) -> None:
    for key in keys:
        if key in given:
            raise StudyError(join(path, key), f"is not allowed {reason}")


def _pid_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    if params["form"] == "parallel":
        _forbid(given, ("ti", "td"), path, 'with form = "parallel" (use kp, ki, kd)')
        drop = ("ti", "td")
    else:
        _forbid(given, ("ki", "kd"), path, 'with form = "ideal" (use kp, ti, td)')
        drop = ("ki", "kd")
    if params["anti_windup"] != "back_calculation":
        _forbid(given, ("kt",), path, 'unless anti_windup = "back_calculation"')
    return {k: v for k, v in params.items() if k not in drop}


def _surface_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    c = params.get("c")
    r = ctx.relative_degree
    if r < 1:
        raise StudyError(
            join(path, "type"),
            f"sliding-mode control needs a plant of relative degree >= 1, the plant has {r}",
        )
    if c is None:
        # relative degree 1: S = e, there is no surface coefficient to synthesize
        return {**params, "c": ()} if r == 1 else params
    where = join(path, "c")
    if isinstance(c, float):
        if r != 2:
            raise StudyError(
                where,
                f"a single number is the surface S = c·e + ė for relative degree 2, but the plant "
                f"has relative degree {r}; give a list of {max(r - 1, 0)} positive numbers",
            )
        c = (c,)
    elif len(c) != r - 1:
        raise StudyError(
            where,
            f"has {len(c)} entries, but the plant has relative degree {r}; "
            f"the surface needs r − 1 = {r - 1} positive coefficients",
        )
    return {**params, "c": c}


def _msmc_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    params = _surface_check(params, given, path, ctx)
    if params["switching"] == "sigmoid":
        _forbid(given, ("phi",), path, 'with switching = "sigmoid" (use epsilon)')
        drop, key = "phi", "epsilon"
    else:
        _forbid(given, ("epsilon",), path, 'with switching = "tanh" (use phi)')
        drop, key = "epsilon", "phi"
    out = {k: v for k, v in params.items() if k != drop}
    if out[key] is None:
        out[key] = BOUNDARY_LAYER
    return out


def _pidsmc_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    if ctx.relative_degree < 2:
        raise StudyError(
            join(path, "type"),
            f"the PID surface S = lambda1·e + lambda2·∫e + lambda3·ė needs a plant of relative degree >= 2 "
            f"(u must not appear in S itself); the plant has relative degree {ctx.relative_degree}",
        )
    return params


def _tf_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    num, den = params["num"], params["den"]
    try:
        tf = TransferFunction(num, den)
    except DesignError as e:
        raise StudyError(join(path, e.field or "den"), e.detail) from e
    if not tf.is_proper:
        raise StudyError(
            join(path, "num"),
            f"has degree {tf.num.degree} but den has degree {tf.den.degree}; "
            "a tf controller must be proper (deg num <= deg den)",
        )
    return params


_GE0 = number(0)
_GT0 = number(0, strict=True)

#: The derivative-filter bandwidth ``n`` [rad/s] of a PID that leaves it out
#: (the one place this default is declared; design's values require ``n``).
DERIVATIVE_FILTER = 100.0
#: The boundary layer of a sliding law that leaves it out: M-SMC's ``epsilon``
#: (sigmoid) or ``phi`` (tanh), PID-SMC's ``phi``.
BOUNDARY_LAYER = 0.01
#: The bounds of a gain left out of the study, the free gain synthesis fills
#: in: ``[0, FREE_GAIN_UPPER]``, or ``[FREE_GAIN_POSITIVE_LOWER,
#: FREE_GAIN_UPPER]`` for a gain that must be > 0 (``ti``, ``lambda3``, ``c``).
FREE_GAIN_UPPER = 10_000
FREE_GAIN_POSITIVE_LOWER = 1e-6
#: The gains that must be > 0 (a free one's default lower bound is
#: :data:`FREE_GAIN_POSITIVE_LOWER`, a given lower bound must be > 0).
POSITIVE_GAINS = frozenset({"ti", "lambda3", "c"})


# --------------------------------------------------------------------------- gain bounds and starts


def _pair(value: object, path: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise StudyError(path, f"must be an interval [lower, upper] of two finite numbers, got {show(value)}")
    lower, upper = (number()(v, f"{path}[{i}]") for i, v in enumerate(value))
    if lower > upper:
        raise StudyError(path, f"has lower {lower:g} > upper {upper:g}; an interval is [lower, upper]")
    return lower, upper


def gain_bounds_table(value: object, path: str) -> dict[str, tuple]:
    """Validator of a controller's ``bounds`` table: gain name → ``[lower, upper]``.

    A surface ``c`` takes one interval for every entry or a list of
    intervals, one per entry (``c = [[0.5, 20], [1, 50]]``). Which names are
    allowed, and the signs, are checked by :func:`check_gain_tables`.

    Parameters
    ----------
    value : object
        The parsed ``bounds`` value.
    path : str
        Its key path.

    Returns
    -------
    dict
        ``(lower, upper)`` floats per gain; for a list of intervals a tuple of them.
    """
    if not isinstance(value, dict):
        raise StudyError(path, f"must be a table of gain = [lower, upper], e.g. {{ kp = [0, 50] }}, got {show(value)}")
    out: dict[str, tuple] = {}
    for key, interval in value.items():
        where = join(path, key)
        if isinstance(interval, (list, tuple)) and interval and all(isinstance(v, (list, tuple)) for v in interval):
            out[key] = tuple(_pair(v, f"{where}[{i}]") for i, v in enumerate(interval))
        else:
            out[key] = _pair(interval, where)
    return out


def gain_start_table(value: object, path: str) -> dict[str, float | tuple[float, ...]]:
    """Validator of a controller's ``start`` table: gain name → initial guess (a list for a surface ``c``).

    Parameters
    ----------
    value : object
        The parsed ``start`` value.
    path : str
        Its key path.

    Returns
    -------
    dict
    """
    if not isinstance(value, dict):
        raise StudyError(path, f"must be a table of gain = number, e.g. {{ kp = 2.0 }}, got {show(value)}")
    return {key: number_or_list()(v, join(path, key)) for key, v in value.items()}


def _default_bounds(gain: str) -> tuple[float, float]:
    return (FREE_GAIN_POSITIVE_LOWER if gain in POSITIVE_GAINS else 0.0), float(FREE_GAIN_UPPER)


def check_gain_tables(params: Mapping[str, object], bounds: Mapping[str, tuple], start: Mapping[str, object],
                      gains: tuple[str, ...], path: str, kind: str, entries: int | None = None) -> None:
    """Check a controller's ``bounds`` and ``start`` against its gains.

    Every key must name a gain of the controller that is left out (free);
    bounds of a gain that must be > 0 (:data:`POSITIVE_GAINS`) have a lower
    bound > 0, others >= 0; a start lies within its bounds (given or
    default). For a surface ``c`` with ``entries`` free coefficients, a list
    of intervals or starts has that many entries.

    Parameters
    ----------
    params : mapping
        The controller's per-type values, free gains as None.
    bounds, start : mapping
        From :func:`gain_bounds_table` and :func:`gain_start_table`.
    gains : tuple of str
        The gains this controller has (its form's), in schema order.
    path : str
        The controller's key path (``controller[0]``).
    kind : str
        Its type, for messages.
    entries : int, optional
        The number of surface coefficients ``c`` (``r − 1``); None: not checked.

    Raises
    ------
    StudyError
        Naming ``path.bounds.KEY`` or ``path.start.KEY``.
    """
    for table_name, table_ in (("bounds", bounds), ("start", start)):
        for key in table_:
            where = join(join(path, table_name), key)
            if key not in gains:
                raise StudyError(where, f"is not a gain of this {kind} controller; its gains are {', '.join(gains)}")
            if params.get(key) is not None:
                what = "bounds apply" if table_name == "bounds" else "a start applies"
                raise StudyError(where, f"{key} is given ({show(params[key])}); {what} only to a gain left out "
                                        f"for synthesis (remove the {table_name} entry or the gain's value)")
    for key, interval in bounds.items():
        where = join(join(path, "bounds"), key)
        pairs = interval if isinstance(interval[0], tuple) else (interval,)
        if key == "c" and isinstance(interval[0], tuple) and entries is not None and len(pairs) != entries:
            raise StudyError(where, f"has {len(pairs)} intervals, but the surface has {entries} free coefficients; "
                                    "give one interval for all, or one per coefficient")
        if key != "c" and isinstance(interval[0], tuple):
            raise StudyError(where, f"must be one interval [lower, upper], got a list of {len(pairs)}")
        for i, (lower, _) in enumerate(pairs):
            at = where if len(pairs) == 1 and not isinstance(interval[0], tuple) else f"{where}[{i}]"
            if key in POSITIVE_GAINS and lower <= 0:
                raise StudyError(at, f"lower bound must be > 0 ({key} must be positive), got {lower:g}")
            if lower < 0:
                raise StudyError(at, f"lower bound must be >= 0 (gains are >= 0), got {lower:g}")
    for key, value in start.items():
        where = join(join(path, "start"), key)
        values = value if isinstance(value, tuple) else None
        if values is not None and key != "c":
            raise StudyError(where, f"must be one number, got a list of {len(values)}")
        if values is not None and entries is not None and len(values) != entries:
            raise StudyError(where, f"has {len(values)} entries, but the surface has {entries} free coefficients")
        interval = bounds.get(key, _default_bounds(key))
        for i, v in enumerate(values if values is not None else (value,)):
            lo, hi = interval[i] if isinstance(interval[0], tuple) else interval
            if not lo <= v <= hi:
                at = where if values is None else f"{where}[{i}]"
                raise StudyError(at, f"must lie within the bounds [{lo:g}, {hi:g}], got {v:g}")

#: Keys every ``[[controller]]`` table may have.
CONTROLLER_COMMON: Mapping[str, Field] = MappingProxyType({
    "type": Field(choice("pid", "smc", "msmc", "pidsmc", "tf"), REQUIRED, doc="controller type"),
    "name": Field(text(), doc="label in reports; default from the type"),
    "lpf_tau": Field(_GT0, doc="time constant [s] of a low-pass filter on u"),
    "u_max": Field(_GT0, doc="actuator saturation |u| <= u_max"),
    "dob": Field(boolean(), doc="run with the DOB; default true when [dob] exists"),
    "bounds": Field(gain_bounds_table, doc="bounds of gains left out for synthesis, e.g. "
                                           "{ kp = [0, 50] }; default [0, FREE_GAIN_UPPER]"),
    "start": Field(gain_start_table, doc="initial guesses of gains left out, e.g. { kp = 2.0 }; "
                                         "default a classical rule on the nominal plant"),
})

#: The declared operating region of the sliding-mode reaching-condition
#: certificate (verify.sliding.reaching): given together, they make ``dobsmc verify``
#: check S·Ṡ <= −eta·|S| over the box, the region and |d| <= d_max.
_REACHING: dict[str, Field] = {
    "eta": Field(_GT0, doc="reaching rate eta of S·dS/dt <= -eta·|S| (reaching certificate)"),
    "output_bounds": Field(number_list(0, strict=True), doc="operating region |y^(i)| <= Y_i, "
                           "ascending derivative order y, dy/dt, ... (reaching certificate)"),
    "initial_surface": Field(_GE0, doc="|S(0)|, for the reaching-time bound |S(0)|/eta"),
}

_SURFACE: dict[str, Field] = {
    "c": Field(number_or_list(0, strict=True, min_length=0), gain=True,
               doc="surface S = e^(r-1) + c[0] e^(r-2) + ... + c[r-2] e: a number c "
                   "(relative degree 2: S = c·e + ė) or r − 1 positive numbers, descending "
                   "like the monic Hurwitz polynomial s^(r-1) + c[0] s^(r-2) + ..."),
    "k": Field(_GE0, gain=True, doc="switching gain"),
    "d_max": Field(_GE0, doc="disturbance bound used by the reaching-condition certificate"),
    **_REACHING,
}

#: Per-type keys of ``[[controller]]``, the one place to add a key.
CONTROLLER_TYPES: Mapping[str, ControllerType] = MappingProxyType({
    "pid": ControllerType("PID", MappingProxyType({
        "kp": Field(_GE0, gain=True, doc="proportional gain"),
        "ki": Field(_GE0, gain=True, doc="integral gain (parallel form)"),
        "kd": Field(_GE0, gain=True, doc="derivative gain (parallel form)"),
        "ti": Field(_GT0, gain=True, doc="integral time [s] (ideal form)"),
        "td": Field(_GE0, gain=True, doc="derivative time [s] (ideal form)"),
        "n": Field(_GT0, DERIVATIVE_FILTER, doc="derivative filter bandwidth [rad/s]"),
        "form": Field(choice("parallel", "ideal"), "parallel", doc="gain parametrization"),
        "anti_windup": Field(choice("clamping", "back_calculation", "none"), "clamping",
                             doc="integrator anti-windup under u_max"),
        "kt": Field(_GT0, doc="back-calculation gain"),
    }), _pid_check),
    "smc": ControllerType("SMC", MappingProxyType(dict(_SURFACE)), _surface_check),
    "msmc": ControllerType("M-SMC", MappingProxyType({
        **_SURFACE,
        "switching": Field(choice("sigmoid", "tanh"), "sigmoid",
                           doc="S/(|S|+epsilon) or tanh(S/phi)"),
        "epsilon": Field(_GT0, doc=f"sigmoid boundary, default {BOUNDARY_LAYER:g}"),
        "phi": Field(_GT0, doc=f"tanh boundary layer, default {BOUNDARY_LAYER:g}"),
    }), _msmc_check),
    "pidsmc": ControllerType("PID-SMC", MappingProxyType({
        "lambda1": Field(_GE0, gain=True, doc="surface weight on e"),
        "lambda2": Field(_GE0, gain=True, doc="surface weight on the integral of e"),
        "lambda3": Field(_GT0, gain=True, doc="surface weight on de/dt"),
        "k_sw": Field(_GE0, gain=True, doc="switching gain"),
        "phi": Field(_GT0, BOUNDARY_LAYER, doc="boundary layer of the switching term"),
        "d_max": Field(_GE0, doc="disturbance bound used by the reaching-condition certificate"),
        **_REACHING,
        "error_bound": Field(_GT0, doc="|e| <= E in the operating region (reaching certificate)"),
    }), _pidsmc_check),
    "tf": ControllerType("TF", MappingProxyType({
        "num": Field(number_list(), REQUIRED, doc="numerator, descending powers of s"),
        "den": Field(number_list(), REQUIRED, doc="denominator, descending powers of s"),
    }), _tf_check),
})


# --------------------------------------------------------------------------- disturbances


@dataclass(frozen=True, slots=True)
class DisturbanceType:
    """The schema of one disturbance type (see :class:`ControllerType`)."""

    fields: Mapping[str, Field]
    post_check: Callable[[dict, frozenset, str], dict] | None = None
    periodic: bool = False


def _periodic_check(params: dict, given: frozenset, path: str) -> dict:
    has_f, has_p = "frequency" in given, "period" in given
    if has_f == has_p:
        raise StudyError(
            join(path, "period" if has_p else "frequency"),
            "give exactly one of frequency [Hz] and period [s]"
            + (", not both" if has_f else ""),
        )
    given, derived = ("frequency", "period") if has_f else ("period", "frequency")
    value = 1.0 / params[given]
    if limits.magnitude_problem(value) is not None:
        raise StudyError(join(path, given), f"gives {derived} = {value:g}, which "
                                             f"{limits.magnitude_problem(value)}")
    return {**params, derived: value}


def _staircase_check(params: dict, given: frozenset, path: str) -> dict:
    if ("step_height" in given) == ("levels" in given):
        raise StudyError(
            join(path, "levels" if "levels" in given else "step_height"),
            "give exactly one of step_height (equal steps) and levels (a list)"
            + (", not both" if "levels" in given else ""),
        )
    drop = "levels" if "step_height" in given else "step_height"
    return {k: v for k, v in params.items() if k != drop}


#: Keys every ``[[disturbance]]`` table may have.
DISTURBANCE_COMMON: Mapping[str, Field] = MappingProxyType({
    "type": Field(choice("step", "sine", "square", "sawtooth", "staircase"), REQUIRED,
                  doc="disturbance profile"),
    "name": Field(text(), doc="label; default from the type"),
    "start": Field(_GE0, 0.0, doc="time [s] the disturbance starts"),
    "offset": Field(number(), 0.0, doc="constant added after start"),
})

_AMPLITUDE = Field(number(), REQUIRED, doc="amplitude")
_PERIODIC: Mapping[str, Field] = MappingProxyType({
    "amplitude": _AMPLITUDE,
    "frequency": Field(_GT0, doc="frequency [Hz]"),
    "period": Field(_GT0, doc="period [s]"),
})

#: Per-type keys of ``[[disturbance]]``.
DISTURBANCE_TYPES: Mapping[str, DisturbanceType] = MappingProxyType({
    "step": DisturbanceType(MappingProxyType({"amplitude": _AMPLITUDE})),
    "sine": DisturbanceType(_PERIODIC, _periodic_check, periodic=True),
    "square": DisturbanceType(_PERIODIC, _periodic_check, periodic=True),
    "sawtooth": DisturbanceType(_PERIODIC, _periodic_check, periodic=True),
    "staircase": DisturbanceType(MappingProxyType({
        "step_height": Field(number(), doc="height of each equal step"),
        "levels": Field(number_list(), doc="successive levels"),
        "step_time": Field(_GT0, REQUIRED, doc="duration of each step [s]"),
    }), _staircase_check),
})


# --------------------------------------------------------------------------- settings

#: ``[simulation]`` keys and defaults.
SIMULATION: Mapping[str, Field] = MappingProxyType({
    "horizon": Field(_GT0, 10.0, doc="simulated time [s]"),
    "reference": Field(number(), 1.0, doc="step reference"),
    "sample_time": Field(_GT0, 0.001, doc="output sample time [s], < horizon"),
    "noise_std": Field(_GE0, 0.0, doc="standard deviation of measurement noise"),
    "seed": Field(integer(0), 0, doc="seed of the noise and of the interior search's samples"),
    "memory_budget_gb": Field(_GT0, doc="memory the simulation may use [GB]; default a quarter of "
                                        "this machine's memory (design.limits.MEMORY_FRACTION)"),
    "search": Field(integer(0, 1000), 4, doc="plants per stage of the search of the box interior for plants "
                                            "worse than the vertices (design.simulation.interior): the "
                                            "Latin-hypercube samples, and the probes of each round at most; "
                                            "0: no search"),
    "search_rounds": Field(integer(0, 50), 1, doc="rounds of the search's pattern steps from the best start"),
    "search_directions": Field(integer(1, 64), 1, doc="probe directions per round (each probed both ways)"),
})

#: ``[verification]`` keys and defaults (the tolerances that can change a verdict).
VERIFICATION: Mapping[str, Field] = MappingProxyType({
    "margin": Field(_GE0, 0.0, doc="stability margin: roots must have Re <= -margin"),
    "samples": Field(integer(0), 2000, doc="random plants drawn for falsification"),
    "seed": Field(integer(0), 0, doc="seed of the falsification draws"),
    "lmi_margin": Field(_GT0, 1e-6, doc="P >= lmi_margin·I in Lyapunov certificates"),
})

#: Share of the falsification draws taken on Kharitonov edges
#: (:func:`verify.robust.falsify.falsify`'s ``edge_fraction``). Like ``samples``
#: it can change a verdict (a counterexample found or not); unlike the
#: ``[verification]`` keys it is the same for every study, so it is not a
#: study key and results.json and certificate files do not record it.
FALSIFICATION_EDGE_FRACTION = 0.25

#: Passes of the power-of-two balancing before a Lyapunov SDP
#: (:func:`verify.lyapunov.realization.balancing_scale`'s ``sweeps``): it decides
#: the similarity the solver sees, so it can decide whether a Lyapunov function
#: is found. The same for every study, like :data:`FALSIFICATION_EDGE_FRACTION`.
BALANCING_SWEEPS = 20


#: ``[synthesis.weights]``: the cost of one run (reference step plus one disturbance),
#: ``itae·∫t|e|dt + effort·∫u²dt + chattering·Σ|u[k+1] − u[k]|``.
SYNTHESIS_WEIGHTS: Mapping[str, Field] = MappingProxyType({
    "itae": Field(_GE0, 1.0, doc="weight of the ITAE ∫t·|e| dt of each run"),
    "effort": Field(_GE0, 0.0, doc="weight of the control effort ∫u² dt"),
    "chattering": Field(_GE0, 0.0, doc="weight of the total variation Σ|u[k+1] − u[k]| of u"),
})

#: The worst-case peak sensitivity a synthesized PID is held to when ``[synthesis.limits]`` leaves
#: ``ms_max`` out (a common robustness target: Ms <= 2 keeps a gain margin >= 2 and a phase margin
#: >= 29°). Sliding-mode laws have no fixed loop gain: the default does not apply to them, and a
#: given ``ms_max`` is refused when one is synthesized.
DEFAULT_MS_MAX = 2.0

#: ``[synthesis.limits]``: constraints on every scenario run (left out: no constraint; ``ms_max``:
#: :data:`DEFAULT_MS_MAX` for a PID).
SYNTHESIS_LIMITS: Mapping[str, Field] = MappingProxyType({
    "overshoot": Field(_GE0, doc="overshoot of y above |r| [% of |r|]"),
    "settling_time": Field(_GT0, doc="settling time into the 2 % band [s]"),
    "u_max": Field(_GT0, doc="peak |u| of the plant input"),
    "ms_max": Field(number(1, strict=True), doc="worst-case peak sensitivity sup|S(jω)| over the box (> 1); "
                                                f"default {DEFAULT_MS_MAX:g} for pid controllers (linear loops only)"),
    "mt_max": Field(_GT0, doc="worst-case peak complementary sensitivity sup|T(jω)| over the box (pid only)"),
})

#: ``[synthesis]`` keys and defaults (the options of :mod:`design.synthesis`).
SYNTHESIS: Mapping[str, Field] = MappingProxyType({
    "weights": Field(table(SYNTHESIS_WEIGHTS), {k: f.default for k, f in SYNTHESIS_WEIGHTS.items()},
                     doc="cost weights: itae, effort, chattering"),
    "limits": Field(table(SYNTHESIS_LIMITS), {k: None for k in SYNTHESIS_LIMITS},
                    doc="constraints: overshoot [%], settling_time [s], u_max, ms_max, mt_max"),
    "starts": Field(integer(1, 64), 3, doc="seeded starts besides the classical warm start"),
    "seed": Field(integer(0), 0, doc="seed of the starts"),
    "max_rounds": Field(integer(1, 50), 5, doc="counterexample-guided refinement rounds at most"),
    "max_iter": Field(integer(1, 100_000), 300, doc="IPOPT iterations per solve at most"),
    "sample_time": Field(_GT0, doc="sample time [s] of the optimization; default the study's; "
                                   "the horizon must be a whole number of them"),
    "decay_margin": Field(_GE0, 0.0, doc="every scenario closed loop's roots kept at Re <= -decay_margin"),
})
