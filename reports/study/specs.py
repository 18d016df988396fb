"""The specs of a study: frozen, validated values of what a study file says.

:class:`Study` holds one :class:`~reports.study.plant_spec.PlantSpec`, an
optional :class:`~reports.study.plant_spec.DobSpec`, the
:class:`ControllerSpec` and :class:`DisturbanceSpec` tables and the
:class:`SimulationSpec` and :class:`VerificationSpec` settings. Each is
validated at construction against :mod:`reports.study.schema` (so a spec
built by hand is checked like one read from a file); the loader
(:mod:`reports.study.loader`) builds them from TOML.

Numbers are kept as floats in the specs; :func:`design.plant.polynomial.exact`
recovers the decimal the user typed exactly (``0.1622`` → ``811/5000``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from types import MappingProxyType
from typing import Any, Mapping

from design import exact, limits

from . import schema
from .errors import StudyError, show
from .fields import OPTIONAL, Field, boolean, text
from .plant_spec import DobSpec, PlantSpec

__all__ = ["Study", "ControllerSpec", "DisturbanceSpec", "SimulationSpec", "VerificationSpec", "SynthesisSpec"]

def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


def _exact_value(value: object) -> Fraction | tuple[Fraction, ...] | None:
    if isinstance(value, float) or (isinstance(value, int) and not isinstance(value, bool)):
        return exact(value)
    if isinstance(value, tuple) and all(isinstance(v, float) for v in value):
        return tuple(exact(v) for v in value)
    return None


def _thawed(mapping: object) -> object:
    """A plain dict of a mapping (a spec's frozen tables re-validate like parsed TOML)."""
    return dict(mapping) if isinstance(mapping, Mapping) else mapping


def _revalidate(values: Mapping[str, Any], fields: Mapping[str, Field], path: str) -> None:
    for key, value in values.items():
        if key not in fields:
            raise StudyError(f"{path}.{key}", f"unknown key; allowed keys: {', '.join(fields)}")
        if value is not None:
            fields[key].check(value, f"{path}.{key}")



# --------------------------------------------------------------------------- controllers


@dataclass(frozen=True, slots=True)
class ControllerSpec:
    """One controller of the comparison.

    Parameters
    ----------
    type : {"pid", "smc", "msmc", "pidsmc", "tf"}
        See :data:`reports.study.schema.CONTROLLER_TYPES` for the keys of each.
    name : str
        Label, unique within the study.
    params : mapping
        Per-type values, read-only; numbers as floats, lists as tuples, gains
        left out (to be synthesized) as ``None``.
    lpf_tau : float, optional
        Time constant [s] of a low-pass filter on the control signal.
    u_max : float, optional
        Actuator saturation.
    dob : bool
        Whether this controller runs with the study's DOB.
    bounds : mapping, optional
        Synthesis bounds of gains left out: ``(lower, upper)`` per gain (for a
        surface ``c`` one pair for every entry, or a tuple of pairs, one per
        entry); a gain without bounds gets the schema's default
        (:data:`reports.study.schema.FREE_GAIN_UPPER`).
    start : mapping, optional
        Initial guesses of gains left out (a number, or a tuple for ``c``).
    """

    type: str
    name: str
    params: Mapping[str, Any]
    lpf_tau: float | None = None
    u_max: float | None = None
    dob: bool = False
    bounds: Mapping[str, tuple] = field(default_factory=dict)
    start: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        schema.CONTROLLER_COMMON["type"].check(self.type, "controller.type")
        text()(self.name, "controller.name")
        for key in ("lpf_tau", "u_max"):
            if getattr(self, key) is not None:
                schema.CONTROLLER_COMMON[key].check(getattr(self, key), f"controller.{key}")
        boolean()(self.dob, "controller.dob")
        where = f"controller({self.name})"
        _revalidate(self.params, schema.CONTROLLER_TYPES[self.type].fields, where)
        object.__setattr__(self, "params", _frozen(self.params))
        bounds = schema.gain_bounds_table(_thawed(self.bounds), f"{where}.bounds")
        start = schema.gain_start_table(_thawed(self.start), f"{where}.start")
        schema.check_gain_tables(self.params, bounds, start, self.gains, where, self.type)
        object.__setattr__(self, "bounds", _frozen(bounds))
        object.__setattr__(self, "start", _frozen(start))

    @property
    def gains(self) -> tuple[str, ...]:
        """The gains this controller has (its type's, in its form), in schema order."""
        return tuple(k for k in schema.CONTROLLER_TYPES[self.type].gains
                     if k in self.params and self.params[k] != ())

    def exact_params(self) -> Mapping[str, Fraction | tuple[Fraction, ...]]:
        """The numeric parameters as exact Fractions, as typed (``0.05`` → ``1/20``)."""
        out = {}
        for key, value in self.params.items():
            as_exact = _exact_value(value)
            if as_exact is not None:
                out[key] = as_exact
        return MappingProxyType(out)

# --------------------------------------------------------------------------- disturbances


@dataclass(frozen=True, slots=True)
class DisturbanceSpec:
    """One input disturbance profile ``d(t)``, zero before ``start``.

    Parameters
    ----------
    type : {"step", "sine", "square", "sawtooth", "staircase"}
        See :data:`reports.study.schema.DISTURBANCE_TYPES`.
    name : str
        Label, unique within the study.
    params : mapping
        Per-type values, read-only: ``amplitude``; for periodic ones both
        ``frequency`` [Hz] and ``period`` [s] (one given, one derived); for
        staircase ``step_time`` [s] and ``step_height`` or ``levels``.
    start : float
        Start time [s], >= 0.
    offset : float
        Constant added from ``start`` on.
    """

    type: str
    name: str
    params: Mapping[str, Any]
    start: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        schema.DISTURBANCE_COMMON["type"].check(self.type, "disturbance.type")
        text()(self.name, "disturbance.name")
        schema.DISTURBANCE_COMMON["start"].check(self.start, "disturbance.start")
        schema.DISTURBANCE_COMMON["offset"].check(self.offset, "disturbance.offset")
        _revalidate(self.params, schema.DISTURBANCE_TYPES[self.type].fields, f"disturbance({self.name})")
        object.__setattr__(self, "params", _frozen(self.params))


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True, slots=True)
class SimulationSpec:
    """``[simulation]``: horizon [s] > 0 (a multiple of the sample time), step
    reference, output sample time [s] (0 < sample_time < horizon),
    measurement-noise standard deviation >= 0, its seed (integer >= 0) and
    the memory budget [GB] of the simulation (default ``None``: a quarter of
    the machine's memory, :func:`design.limits.default_memory_budget`), and
    the search of the box interior (:mod:`design.simulation.interior`):
    ``search`` sample plants (0: no search), ``search_rounds`` rounds of
    pattern steps along ``search_directions`` directions each."""

    horizon: float = schema.SIMULATION["horizon"].default
    reference: float = schema.SIMULATION["reference"].default
    sample_time: float = schema.SIMULATION["sample_time"].default
    noise_std: float = schema.SIMULATION["noise_std"].default
    seed: int = schema.SIMULATION["seed"].default
    memory_budget_gb: float | None = None
    search: int = schema.SIMULATION["search"].default
    search_rounds: int = schema.SIMULATION["search_rounds"].default
    search_directions: int = schema.SIMULATION["search_directions"].default

    def __post_init__(self):
        for key, f in schema.SIMULATION.items():
            if getattr(self, key) is None and f.default is OPTIONAL:
                continue
            object.__setattr__(self, key, f.check(getattr(self, key), f"simulation.{key}"))
        if self.sample_time >= self.horizon:
            raise StudyError(
                "simulation.sample_time",
                f"must be < horizon = {self.horizon:g}, got {self.sample_time:g}",
            )
        k = round(self.horizon / self.sample_time)
        if abs(k * self.sample_time - self.horizon) > 1e-9 * self.horizon:
            raise StudyError(
                "simulation.horizon",
                f"must be a whole number of sample times (sample_time = {self.sample_time!r} s), "
                f"got {self.horizon!r} s = {self.horizon / self.sample_time:.6g} samples",
            )

    @property
    def samples(self) -> int:
        """Sample instants of one run, ``horizon / sample_time + 1``."""
        return round(self.horizon / self.sample_time) + 1

    @property
    def memory_budget(self) -> int:
        """The memory budget in bytes (the study's ``memory_budget_gb`` or the default)."""
        if self.memory_budget_gb is not None:
            return int(self.memory_budget_gb * 1e9)
        return limits.default_memory_budget()


@dataclass(frozen=True, slots=True)
class VerificationSpec:
    """``[verification]``: the tolerances that can change a verdict.

    Parameters
    ----------
    margin : float
        Stability margin >= 0: every closed-loop root must have Re <= -margin.
    samples : int
        Random plants drawn from the box for falsification (>= 0).
    seed : int
        Seed of those draws (>= 0).
    lmi_margin : float
        ``P >= lmi_margin·I`` in Lyapunov certificates (> 0).
    """

    margin: float = schema.VERIFICATION["margin"].default
    samples: int = schema.VERIFICATION["samples"].default
    seed: int = schema.VERIFICATION["seed"].default
    lmi_margin: float = schema.VERIFICATION["lmi_margin"].default

    def __post_init__(self):
        for key, f in schema.VERIFICATION.items():
            object.__setattr__(self, key, f.check(getattr(self, key), f"verification.{key}"))


@dataclass(frozen=True, slots=True)
class SynthesisSpec:
    """``[synthesis]``: the options of gain synthesis (:mod:`design.synthesis`).

    Parameters
    ----------
    weights : mapping
        ``itae``, ``effort``, ``chattering`` (each >= 0, not all 0): the cost
        of one run is ``itae·∫t|e|dt + effort·∫u²dt + chattering·Σ|Δu|``;
        the objective is its worst case over the scenario runs.
    limits : mapping
        ``overshoot`` [% of |r|], ``settling_time`` [s], ``u_max``: constraints
        on every scenario run; ``ms_max``, ``mt_max``: worst-case peaks of
        ``|S|`` and ``|T|`` over the box (PID only; ``ms_max`` left out is
        :data:`reports.study.schema.DEFAULT_MS_MAX` for a PID); None for none.
    starts : int
        Starts of the optimization (>= 1).
    seed : int
        Seed of the starts.
    max_rounds : int
        Counterexample-guided refinement rounds at most (>= 1).
    max_iter : int
        IPOPT iterations per solve at most.
    sample_time : float or None
        The optimization's sample time [s]; None: the study's.
    decay_margin : float
        Closed-loop roots of every scenario kept at ``Re <= -decay_margin``.
    """

    weights: Mapping[str, float] = field(default_factory=lambda: dict(schema.SYNTHESIS["weights"].default))
    limits: Mapping[str, float | None] = field(default_factory=lambda: dict(schema.SYNTHESIS["limits"].default))
    starts: int = schema.SYNTHESIS["starts"].default
    seed: int = schema.SYNTHESIS["seed"].default
    max_rounds: int = schema.SYNTHESIS["max_rounds"].default
    max_iter: int = schema.SYNTHESIS["max_iter"].default
    sample_time: float | None = None
    decay_margin: float = schema.SYNTHESIS["decay_margin"].default

    def __post_init__(self):
        for key, f in schema.SYNTHESIS.items():
            value = getattr(self, key)
            if value is None and f.default is OPTIONAL:
                continue
            if isinstance(value, Mapping):  # a sub-table: re-validated as written, left-out keys as None
                value = {k: v for k, v in value.items() if v is not None}
            value = f.check(value, f"synthesis.{key}")
            object.__setattr__(self, key, _frozen(value) if isinstance(value, dict) else value)
        if not any(w > 0 for w in self.weights.values()):
            raise StudyError("synthesis.weights", "at least one of itae, effort, chattering must be > 0")


# --------------------------------------------------------------------------- study


@dataclass(frozen=True, slots=True)
class Study:
    """A whole study: one plant family, an optional DOB, the controllers
    compared, the disturbances applied and the simulation and verification
    settings.

    Parameters
    ----------
    name : str
    plant : PlantSpec
    dob : DobSpec or None
    controllers : tuple of ControllerSpec
    disturbances : tuple of DisturbanceSpec
        May be empty.
    simulation : SimulationSpec
    verification : VerificationSpec
    source : str
        Where the study came from (a path or ``"<string>"``).
    synthesis : SynthesisSpec
        The ``[synthesis]`` options (used for controllers with gains left out).
    """

    name: str
    plant: PlantSpec
    dob: DobSpec | None
    controllers: tuple[ControllerSpec, ...]
    disturbances: tuple[DisturbanceSpec, ...]
    simulation: SimulationSpec
    verification: VerificationSpec
    source: str = "<string>"
    synthesis: SynthesisSpec = field(default_factory=lambda: SynthesisSpec())

    def __post_init__(self):
        text()(self.name, "name")
        checks = (
            ("plant", self.plant, PlantSpec), ("simulation", self.simulation, SimulationSpec),
            ("verification", self.verification, VerificationSpec), ("synthesis", self.synthesis, SynthesisSpec),
        )
        for key, value, kind in checks:
            if not isinstance(value, kind):
                raise StudyError(key, f"must be a {kind.__name__}, got {type(value).__name__}")
        if self.dob is not None and not isinstance(self.dob, DobSpec):
            raise StudyError("dob", f"must be a DobSpec or None, got {type(self.dob).__name__}")
        object.__setattr__(self, "controllers", tuple(self.controllers))
        object.__setattr__(self, "disturbances", tuple(self.disturbances))
        if not self.controllers or not all(isinstance(c, ControllerSpec) for c in self.controllers):
            raise StudyError("controller", "must be a non-empty tuple of ControllerSpec")
        if not all(isinstance(d, DisturbanceSpec) for d in self.disturbances):
            raise StudyError("disturbance", "must be a tuple of DisturbanceSpec")
        for label, items in (("controller", self.controllers), ("disturbance", self.disturbances)):
            names = [x.name for x in items]
            for i, n in enumerate(names):
                if n in names[:i]:
                    raise StudyError(f"{label}[{i}].name", f"{show(n)} is not unique")
        for i, c in enumerate(self.controllers):
            if c.dob and self.dob is None:
                raise StudyError(f"controller[{i}].dob", "is true but the study has no [dob] table")
        h, horizon = self.synthesis.sample_time, self.simulation.horizon
        if h is not None:
            k = round(horizon / h)
            if h >= horizon or abs(k * h - horizon) > 1e-9 * horizon:
                raise StudyError("synthesis.sample_time", f"must divide the horizon {horizon!r} s into a whole "
                                                          f"number (>= 2) of samples, got {h!r} s")
