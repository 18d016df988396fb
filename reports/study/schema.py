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

from .errors import StudyError
from .fields import (
    OPTIONAL, REQUIRED, Context, Field, boolean, choice, integer, join, number, number_list, number_or_list, text,
)

__all__ = [
    "REQUIRED", "OPTIONAL", "Field", "Context", "ControllerType", "DisturbanceType",
    "CONTROLLER_COMMON", "CONTROLLER_TYPES", "DISTURBANCE_COMMON",
    "DISTURBANCE_TYPES", "SIMULATION", "VERIFICATION",
    "DERIVATIVE_FILTER", "BOUNDARY_LAYER", "FREE_GAIN_UPPER", "FREE_GAIN_POSITIVE_LOWER",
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

#: Keys every ``[[controller]]`` table may have.
CONTROLLER_COMMON: Mapping[str, Field] = MappingProxyType({
    "type": Field(choice("pid", "smc", "msmc", "pidsmc", "tf"), REQUIRED, doc="controller type"),
    "name": Field(text(), doc="label in reports; default from the type"),
    "lpf_tau": Field(_GT0, doc="time constant [s] of a low-pass filter on u"),
    "u_max": Field(_GT0, doc="actuator saturation |u| <= u_max"),
    "dob": Field(boolean(), doc="run with the DOB; default true when [dob] exists"),
})

#: The declared operating region of the sliding-mode reaching-condition
#: certificate (verify.reaching): given together, they make ``dobsmc verify``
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
    "seed": Field(integer(0), 0, doc="noise seed"),
    "memory_budget_gb": Field(_GT0, doc="memory the simulation may use [GB]; default a quarter of "
                                        "this machine's memory (design.limits.MEMORY_FRACTION)"),
})

#: ``[verification]`` keys and defaults (the tolerances that can change a verdict).
VERIFICATION: Mapping[str, Field] = MappingProxyType({
    "margin": Field(_GE0, 0.0, doc="stability margin: roots must have Re <= -margin"),
    "samples": Field(integer(0), 2000, doc="random plants drawn for falsification"),
    "seed": Field(integer(0), 0, doc="seed of the falsification draws"),
    "lmi_margin": Field(_GT0, 1e-6, doc="P >= lmi_margin·I in Lyapunov certificates"),
})
