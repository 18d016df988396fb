"""Studies: a TOML file naming one interval plant family and what to do with it.

:func:`load_study` reads a file, :func:`parse_study` a parsed mapping; both
return a frozen :class:`Study` whose parts are validated at construction.
Every key is declared in :mod:`reports.schema`; anything else — an unknown
key, a string or boolean where a number belongs, NaN, an infinite value, an
interval with lower > upper, a leading interval containing 0, an improper
plant, an unbuildable DOB — raises :class:`~reports.errors.StudyError` whose
one-line message starts with the key path (``plant.den_bounds[0]: …``).

Coefficients are in descending powers of s. Numbers are kept as floats in
the specs; :func:`design.polynomial.exact` recovers the decimal the user
typed exactly (``0.1622`` → ``811/5000``), and the plant family is exact.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from types import MappingProxyType
from typing import Any, Callable, Mapping

from design import exact, limits
from design.simulate import memory_estimate

from . import schema
from .errors import StudyError, show
from .plant_spec import DobSpec, PlantSpec, parse_dob, parse_plant
from .schema import Context, Field, parse_table

__all__ = [
    "Study", "PlantSpec", "DobSpec", "ControllerSpec", "DisturbanceSpec",
    "SimulationSpec", "VerificationSpec", "load_study", "loads_study", "parse_study", "check_memory",
]

TOP_LEVEL = ("name", "plant", "dob", "controller", "disturbance", "simulation", "verification")


def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


def _exact_value(value: object) -> Fraction | tuple[Fraction, ...] | None:
    if isinstance(value, float) or (isinstance(value, int) and not isinstance(value, bool)):
        return exact(value)
    if isinstance(value, tuple) and all(isinstance(v, float) for v in value):
        return tuple(exact(v) for v in value)
    return None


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
        See :data:`reports.schema.CONTROLLER_TYPES` for the keys of each.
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
    """

    type: str
    name: str
    params: Mapping[str, Any]
    lpf_tau: float | None = None
    u_max: float | None = None
    dob: bool = False

    def __post_init__(self):
        schema.CONTROLLER_COMMON["type"].check(self.type, "controller.type")
        schema.text()(self.name, "controller.name")
        for key in ("lpf_tau", "u_max"):
            if getattr(self, key) is not None:
                schema.CONTROLLER_COMMON[key].check(getattr(self, key), f"controller.{key}")
        schema.boolean()(self.dob, "controller.dob")
        _revalidate(self.params, schema.CONTROLLER_TYPES[self.type].fields, f"controller({self.name})")
        object.__setattr__(self, "params", _frozen(self.params))

    def missing_gains(self) -> tuple[str, ...]:
        """The gains left out of the study, to be synthesized (empty if fully specified).

        Examples
        --------
        >>> ControllerSpec("pid", "PID", {"kp": 2.0, "ki": None, "kd": None}).missing_gains()
        ('ki', 'kd')
        """
        gains = schema.CONTROLLER_TYPES[self.type].gains
        return tuple(k for k in gains if k in self.params and self.params[k] is None)

    def exact_params(self) -> Mapping[str, Fraction | tuple[Fraction, ...]]:
        """The numeric parameters as exact Fractions, as typed (``0.05`` → ``1/20``)."""
        out = {}
        for key, value in self.params.items():
            as_exact = _exact_value(value)
            if as_exact is not None:
                out[key] = as_exact
        return MappingProxyType(out)


def _parse_controllers(tables: object, context: Context) -> tuple[ControllerSpec, ...]:
    if tables is None:
        raise StudyError("controller", "at least one [[controller]] table is required")
    if not isinstance(tables, list) or not tables:
        raise StudyError("controller", f"must be a non-empty array of tables [[controller]], got {show(tables)}")
    parsed = []
    for i, table in enumerate(tables):
        path = f"controller[{i}]"
        if not isinstance(table, dict):
            raise StudyError(path, f"must be a table, got {show(table)}")
        if "type" not in table:
            raise StudyError(f"{path}.type", f"is required; one of {', '.join(schema.CONTROLLER_TYPES)}")
        kind = schema.CONTROLLER_COMMON["type"].check(table["type"], f"{path}.type")
        spec = schema.CONTROLLER_TYPES[kind]
        fields = {**schema.CONTROLLER_COMMON, **spec.fields}
        values = parse_table(table, fields, path)
        params = {k: values[k] for k in spec.fields}
        if spec.post_check is not None:
            params = spec.post_check(params, frozenset(table), path, context)
        dob = values["dob"] if values["dob"] is not None else context.has_dob
        if dob and not context.has_dob:
            raise StudyError(f"{path}.dob", "is true but the study has no [dob] table")
        parsed.append((path, kind, values, params, dob))
    names = _names(
        [(p, k, v["name"]) for p, k, v, _, _ in parsed],
        lambda kind: schema.CONTROLLER_TYPES[kind].default_name,
    )
    return tuple(
        _at(path, "controller", name, lambda: ControllerSpec(kind, name, params, values["lpf_tau"],
                                                            values["u_max"], dob))
        for (path, kind, values, params, dob), name in zip(parsed, names)
    )


def _at(path: str, label: str, name: str, build: Callable[[], Any]) -> Any:
    """Build a spec; re-path its own checks (``controller(PID).kp``, ``controller.u_max``) to ``path``."""
    try:
        return build()
    except StudyError as e:
        for prefix in (f"{label}({name})", label):
            if e.field == prefix or e.field.startswith(prefix + "."):
                raise StudyError(path + e.field[len(prefix):], e.detail) from e
        raise


def _names(items: list[tuple[str, str, str | None]], base_of: Callable[[str], str]) -> list[str]:
    """Explicit names must be unique; missing ones are ``base``, ``base 2``, … avoiding those taken."""
    taken: dict[str, str] = {}
    for path, _, name in items:
        if name is not None:
            if name in taken:
                raise StudyError(f"{path}.name", f"{show(name)} is already the name of {taken[name]}")
            taken[name] = path
    out, counts = [], {}
    for path, kind, name in items:
        if name is None:
            base = base_of(kind)
            while True:
                counts[base] = counts.get(base, 0) + 1
                name = base if counts[base] == 1 else f"{base} {counts[base]}"
                if name not in taken:
                    break
            taken[name] = path
        out.append(name)
    return out


# --------------------------------------------------------------------------- disturbances


@dataclass(frozen=True, slots=True)
class DisturbanceSpec:
    """One input disturbance profile ``d(t)``, zero before ``start``.

    Parameters
    ----------
    type : {"step", "sine", "square", "sawtooth", "staircase"}
        See :data:`reports.schema.DISTURBANCE_TYPES`.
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
        schema.text()(self.name, "disturbance.name")
        schema.DISTURBANCE_COMMON["start"].check(self.start, "disturbance.start")
        schema.DISTURBANCE_COMMON["offset"].check(self.offset, "disturbance.offset")
        _revalidate(self.params, schema.DISTURBANCE_TYPES[self.type].fields, f"disturbance({self.name})")
        object.__setattr__(self, "params", _frozen(self.params))


def _parse_disturbances(tables: object) -> tuple[DisturbanceSpec, ...]:
    if tables is None:
        return ()
    if not isinstance(tables, list):
        raise StudyError("disturbance", f"must be an array of tables [[disturbance]], got {show(tables)}")
    parsed = []
    for i, table in enumerate(tables):
        path = f"disturbance[{i}]"
        if not isinstance(table, dict):
            raise StudyError(path, f"must be a table, got {show(table)}")
        if "type" not in table:
            raise StudyError(f"{path}.type", f"is required; one of {', '.join(schema.DISTURBANCE_TYPES)}")
        kind = schema.DISTURBANCE_COMMON["type"].check(table["type"], f"{path}.type")
        spec = schema.DISTURBANCE_TYPES[kind]
        values = parse_table(table, {**schema.DISTURBANCE_COMMON, **spec.fields}, path)
        params = {k: values[k] for k in spec.fields}
        if spec.post_check is not None:
            params = spec.post_check(params, frozenset(table), path)
        parsed.append((path, kind, values, params))
    names = _names([(path, kind, values["name"]) for path, kind, values, _ in parsed], lambda kind: kind)
    return tuple(
        _at(path, "disturbance", name, lambda: DisturbanceSpec(kind, name, params, values["start"], values["offset"]))
        for (path, kind, values, params), name in zip(parsed, names)
    )


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True, slots=True)
class SimulationSpec:
    """``[simulation]``: horizon [s] > 0 (a multiple of the sample time), step
    reference, output sample time [s] (0 < sample_time < horizon),
    measurement-noise standard deviation >= 0, its seed (integer >= 0) and
    the memory budget [GB] of the simulation (default ``None``: a quarter of
    the machine's memory, :func:`design.limits.default_memory_budget`)."""

    horizon: float = schema.SIMULATION["horizon"].default
    reference: float = schema.SIMULATION["reference"].default
    sample_time: float = schema.SIMULATION["sample_time"].default
    noise_std: float = schema.SIMULATION["noise_std"].default
    seed: int = schema.SIMULATION["seed"].default
    memory_budget_gb: float | None = None

    def __post_init__(self):
        for key, f in schema.SIMULATION.items():
            if getattr(self, key) is None and f.default is schema.OPTIONAL:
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
    """

    name: str
    plant: PlantSpec
    dob: DobSpec | None
    controllers: tuple[ControllerSpec, ...]
    disturbances: tuple[DisturbanceSpec, ...]
    simulation: SimulationSpec
    verification: VerificationSpec
    source: str = "<string>"

    def __post_init__(self):
        schema.text()(self.name, "name")
        checks = (
            ("plant", self.plant, PlantSpec), ("simulation", self.simulation, SimulationSpec),
            ("verification", self.verification, VerificationSpec),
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


def parse_study(mapping: Mapping[str, Any], source: str = "<string>") -> Study:
    """Build a :class:`Study` from a parsed TOML mapping.

    Parameters
    ----------
    mapping : mapping
        As returned by :func:`tomllib.loads`.
    source : str
        Where it came from, kept in :attr:`Study.source`.

    Returns
    -------
    Study

    Raises
    ------
    StudyError
        Naming the key path, the value received and what is allowed.

    Examples
    --------
    >>> import tomllib
    >>> s = parse_study(tomllib.loads('''
    ... name = "demo"
    ... [plant]
    ... num = [24.0]
    ... den = [1.0, 9.0, 26.0, 24.0]
    ... tolerance = 0.2
    ... [[controller]]
    ... type = "pid"
    ... kp = 2.0
    ... '''))
    >>> s.controllers[0].name, s.controllers[0].missing_gains()
    ('PID', ('ki', 'kd'))
    >>> len(s.plant.family.vertices())
    8
    """
    if not isinstance(mapping, Mapping):
        raise StudyError("", f"a study must be a table, got {show(mapping)}")
    for key in mapping:
        if key not in TOP_LEVEL:
            raise StudyError(key, f"unknown key; allowed keys: {', '.join(TOP_LEVEL)}")
    if "name" not in mapping:
        raise StudyError("name", "is required (a non-empty string naming the study)")
    name = schema.text()(mapping["name"], "name")
    if "plant" not in mapping:
        raise StudyError("plant", "is required ([plant] table)")
    plant = parse_plant(mapping["plant"])
    dob = parse_dob(mapping["dob"], plant) if "dob" in mapping else None
    context = Context(relative_degree=plant.relative_degree, has_dob=dob is not None)
    controllers = _parse_controllers(mapping.get("controller"), context)
    disturbances = _parse_disturbances(mapping.get("disturbance"))
    simulation = SimulationSpec(**parse_table(mapping.get("simulation", {}), schema.SIMULATION, "simulation"))
    verification = VerificationSpec(
        **parse_table(mapping.get("verification", {}), schema.VERIFICATION, "verification")
    )
    study = Study(name, plant, dob, controllers, disturbances, simulation, verification, source)
    check_memory(study, given=mapping.get("simulation", {}))
    return study


def check_memory(study: Study, given: Mapping[str, Any] | None = None) -> None:
    """Refuse a study whose simulation would not fit its memory budget, before anything is allocated.

    The estimate (:func:`design.simulate.memory_estimate`) counts, per run
    (controllers × vertex plants × disturbances, as ``dobsmc simulate`` runs
    them), every array of one value per sample the simulation and its
    metrics hold at their peak.

    Parameters
    ----------
    study : Study
        A validated study.
    given : mapping, optional
        The ``[simulation]`` table as written, to name the key the user set
        (``simulation.sample_time`` when it is below the default, else
        ``simulation.horizon``).

    Raises
    ------
    StudyError
        Naming the key, the estimate and the budget.
    """
    sim = study.simulation
    runs = len(study.controllers) * len(study.plant.family.vertices()) * max(1, len(study.disturbances))
    estimate = memory_estimate(runs, sim.samples, profiles=max(1, len(study.disturbances)))
    budget = sim.memory_budget
    if estimate.bytes <= budget:
        return
    given = given if isinstance(given, Mapping) else {}
    default_h = schema.SIMULATION["sample_time"].default
    key = "sample_time" if "sample_time" in given and sim.sample_time < default_h else "horizon"
    source = ("simulation.memory_budget_gb" if sim.memory_budget_gb is not None else
              f"simulation.memory_budget_gb, default {limits.MEMORY_FRACTION:.0%} of this machine's memory")
    raise StudyError(
        f"simulation.{key}",
        f"{sim.horizon:g} s at sample_time {sim.sample_time:g} s is {estimate.describe()}; "
        f"the budget is {limits.format_bytes(budget)} ({source})",
    )


def load_study(path: str | Path) -> Study:
    """Read and validate a study file (TOML, UTF-8).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Study

    Raises
    ------
    OSError
        If the file cannot be read.
    StudyError
        If it is not valid TOML or not a valid study.
    """
    path = Path(path)
    try:
        return loads_study(path.read_bytes(), source=str(path))
    except UnicodeDecodeError as e:
        raise StudyError("", f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from e


def loads_study(data: str | bytes, source: str = "<string>") -> Study:
    """Parse and validate a study from TOML text, within the input limits.

    The text's size (:data:`design.limits.MAX_TEXT_BYTES`), nesting depth
    (:data:`design.limits.MAX_NESTING`) and number literals
    (:data:`design.limits.MAX_DIGITS`) are checked *before* it is parsed.

    Parameters
    ----------
    data : str or bytes
        The TOML text (bytes are decoded as UTF-8).
    source : str
        Where it came from, for messages and :attr:`Study.source`.

    Returns
    -------
    Study

    Raises
    ------
    UnicodeDecodeError
        If ``data`` is bytes that are not UTF-8.
    StudyError
        If it is too large, too deep, not valid TOML or not a valid study.
    """
    try:
        limits.check_text(data, source)
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        limits.check_nesting(text, source, syntax="toml")
    except limits.LimitError as e:
        raise StudyError(e.field, e.detail) from e
    try:
        mapping = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError("", f"{source}: invalid TOML: {e}") from e
    except (ValueError, RecursionError) as e:  # int() digit limit, deep nesting the pre-scan missed
        raise StudyError("", f"{source}: TOML beyond the input limits: {type(e).__name__}") from e
    return parse_study(mapping, source=source)
