"""The study-file schema: value validators and one table per section and type.

Every key a study may contain is declared here, once, with its validator and
default. Adding a per-type key for a controller or disturbance is one line in
:data:`CONTROLLER_TYPES` or :data:`DISTURBANCE_TYPES`; parsing, unknown-key
errors (which list the allowed keys) and the summary follow from the table.

A validator is a callable ``check(value, path) -> normalized`` that raises
:class:`~reports.errors.StudyError` naming ``path``, the value received and
what is allowed. Numbers are returned as finite ``float`` (the exact decimal
the user typed is recovered with :func:`design.polynomial.exact`, which reads
a float through its shortest representation); lists as tuples.

Every number is checked against the limits of :mod:`design.limits` (declared
there once, with the reasons) *before* it is converted: 0 or a magnitude
within [1e-12, 1e12]; integers at most 2**53 unless a key declares less. A
400-digit integer or ``1e400`` is refused naming its key, never an
``OverflowError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Mapping

from design import DesignError, TransferFunction
from design import limits

from .errors import StudyError, show

__all__ = [
    "REQUIRED", "OPTIONAL", "Field", "Context", "ControllerType", "DisturbanceType",
    "number", "integer", "boolean", "text", "choice", "number_list", "number_or_list",
    "parse_table", "CONTROLLER_COMMON", "CONTROLLER_TYPES", "DISTURBANCE_COMMON",
    "DISTURBANCE_TYPES", "SIMULATION", "VERIFICATION",
    "DERIVATIVE_FILTER", "BOUNDARY_LAYER", "FREE_GAIN_UPPER", "FREE_GAIN_POSITIVE_LOWER",
]

Check = Callable[[Any, str], Any]


class _Marker:
    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return self.name


#: Default of a key that must be given.
REQUIRED = _Marker("REQUIRED")
#: Default of a key that may be left out; it is then stored as ``None``.
OPTIONAL = _Marker("OPTIONAL")


@dataclass(frozen=True, slots=True)
class Field:
    """One key of a table.

    Parameters
    ----------
    check : callable
        ``check(value, path) -> normalized value``; raises StudyError.
    default : object
        :data:`REQUIRED`, :data:`OPTIONAL` (stored as ``None``) or a value.
    gain : bool
        True for a controller gain that is synthesized when left out.
    doc : str
        One line for documentation and summaries.
    """

    check: Check
    default: object = OPTIONAL
    gain: bool = False
    doc: str = ""


@dataclass(frozen=True, slots=True)
class Context:
    """What a per-type check may need from the rest of the study.

    Parameters
    ----------
    relative_degree : int
        The plant's relative degree ``deg D − deg N``.
    has_dob : bool
        True if the study has a ``[dob]`` table.
    """

    relative_degree: int
    has_dob: bool


# --------------------------------------------------------------------------- validators


def _fail(path: str, allowed: str, value: object) -> StudyError:
    return StudyError(path, f"must be {allowed}, got {show(value)}")


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _bound_text(lower: float | None, strict: bool) -> str:
    if lower is None:
        return "a finite number"
    return f"a finite number {'>' if strict else '>='} {lower:g}"


def number(lower: float | None = None, strict: bool = False) -> Check:
    """Validator of a finite real number, optionally bounded below.

    Parameters
    ----------
    lower : float, optional
        Lower bound.
    strict : bool
        True for ``> lower``, False for ``>= lower``.

    Returns
    -------
    callable
        ``check(value, path) -> float``.

    Examples
    --------
    >>> number(0, strict=True)(2, "q_tau")
    2.0
    """
    allowed = _bound_text(lower, strict)

    def check(value: object, path: str) -> float:
        if not _is_number(value) or (isinstance(value, float) and not math.isfinite(value)):
            raise _fail(path, allowed, value)
        problem = limits.magnitude_problem(value)
        if problem is not None:
            raise StudyError(path, f"must be {allowed}, got {show(value)}, which {problem}")
        if lower is not None and (value <= lower if strict else value < lower):
            raise _fail(path, allowed, value)
        return float(value)

    return check


def integer(lower: int | None = None, upper: int | None = None) -> Check:
    """Validator of an integer (TOML integer, not float), ``lower <= value <= upper``.

    Parameters
    ----------
    lower : int, optional
        Smallest value allowed.
    upper : int, optional
        Largest value allowed; default :data:`design.limits.MAX_INTEGER`
        (``2**53``, exact as a float).

    Returns
    -------
    callable
        ``check(value, path) -> int``.

    Examples
    --------
    >>> integer(1, 12)(3, "dob.q_order")
    3
    """
    top = limits.MAX_INTEGER if upper is None else upper
    if lower is None:
        allowed = f"an integer with magnitude <= {top}"
    else:
        allowed = f"an integer >= {lower}" + (f" and <= {top}" if upper is not None else f" (at most {top})")

    def check(value: object, path: str) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise _fail(path, allowed, value)
        if (lower is not None and value < lower) or abs(value) > top or (upper is not None and value > upper):
            raise _fail(path, allowed, value)
        return int(value)

    return check


def boolean() -> Check:
    """Validator of a TOML boolean."""

    def check(value: object, path: str) -> bool:
        if not isinstance(value, bool):
            raise _fail(path, "true or false", value)
        return value

    return check


def text() -> Check:
    """Validator of a non-empty string."""

    def check(value: object, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise _fail(path, "a non-empty string", value)
        return value

    return check


def choice(*options: str) -> Check:
    """Validator of one of ``options`` (strings)."""
    allowed = "one of " + ", ".join(f'"{o}"' for o in options)

    def check(value: object, path: str) -> str:
        if not isinstance(value, str) or value not in options:
            raise _fail(path, allowed, value)
        return value

    return check


def number_list(lower: float | None = None, strict: bool = False, min_length: int = 1) -> Check:
    """Validator of a list of finite numbers; entries' errors name their index.

    Parameters
    ----------
    lower, strict
        Bound on every entry, as for :func:`number`.
    min_length : int
        Fewest entries allowed.

    Returns
    -------
    callable
        ``check(value, path) -> tuple[float, ...]``.
    """
    entry = number(lower, strict)
    entries = _bound_text(lower, strict).replace("a finite number", "finite numbers")
    allowed = f"a list of {'at least ' + str(min_length) + ' ' if min_length > 1 else ''}{entries}"
    if min_length == 0:
        allowed = f"a (possibly empty) list of {entries}"

    def check(value: object, path: str) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) < min_length:
            raise _fail(path, allowed, value)
        return tuple(entry(v, f"{path}[{i}]") for i, v in enumerate(value))

    return check


def number_or_list(lower: float | None = None, strict: bool = False, min_length: int = 1) -> Check:
    """Validator of a number or a list of at least ``min_length`` numbers (float or tuple)."""
    one = number(lower, strict)
    many = number_list(lower, strict, min_length)

    def check(value: object, path: str) -> float | tuple[float, ...]:
        return many(value, path) if isinstance(value, (list, tuple)) else one(value, path)

    return check


def parse_table(table: object, fields: Mapping[str, Field], path: str) -> dict[str, Any]:
    """Validate a TOML table against ``fields``.

    Parameters
    ----------
    table : object
        The parsed table (must be a dict).
    fields : mapping of str to Field
        Allowed keys.
    path : str
        Key path of the table, for messages (``"controller[0]"``).

    Returns
    -------
    dict
        Every key of ``fields`` that was given or has a default
        (:data:`OPTIONAL` keys left out are ``None``).

    Raises
    ------
    StudyError
        For a non-table, an unknown key (listing the allowed ones), a missing
        required key or an invalid value.
    """
    if not isinstance(table, dict):
        raise _fail(path, "a table", table)
    for key in table:
        if key not in fields:
            raise StudyError(_join(path, key), f"unknown key; allowed keys: {', '.join(fields)}")
    out: dict[str, Any] = {}
    for key, spec in fields.items():
        if key in table:
            out[key] = spec.check(table[key], _join(path, key))
        elif spec.default is REQUIRED:
            raise StudyError(_join(path, key), f"is required ({spec.doc})" if spec.doc else "is required")
        else:
            out[key] = None if spec.default is OPTIONAL else spec.default
    return out


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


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
            raise StudyError(_join(path, key), f"is not allowed {reason}")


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
            _join(path, "type"),
            f"sliding-mode control needs a plant of relative degree >= 1, the plant has {r}",
        )
    if c is None:
        # relative degree 1: S = e, there is no surface coefficient to synthesize
        return {**params, "c": ()} if r == 1 else params
    where = _join(path, "c")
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
            _join(path, "type"),
            f"the PID surface S = lambda1·e + lambda2·∫e + lambda3·ė needs a plant of relative degree >= 2 "
            f"(u must not appear in S itself); the plant has relative degree {ctx.relative_degree}",
        )
    return params


def _tf_check(params: dict, given: frozenset, path: str, ctx: Context) -> dict:
    num, den = params["num"], params["den"]
    try:
        tf = TransferFunction(num, den)
    except DesignError as e:
        raise StudyError(_join(path, e.field or "den"), e.detail) from e
    if not tf.is_proper:
        raise StudyError(
            _join(path, "num"),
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
            _join(path, "period" if has_p else "frequency"),
            "give exactly one of frequency [Hz] and period [s]"
            + (", not both" if has_f else ""),
        )
    given, derived = ("frequency", "period") if has_f else ("period", "frequency")
    value = 1.0 / params[given]
    if limits.magnitude_problem(value) is not None:
        raise StudyError(_join(path, given), f"gives {derived} = {value:g}, which "
                                             f"{limits.magnitude_problem(value)}")
    return {**params, derived: value}


def _staircase_check(params: dict, given: frozenset, path: str) -> dict:
    if ("step_height" in given) == ("levels" in given):
        raise StudyError(
            _join(path, "levels" if "levels" in given else "step_height"),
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
