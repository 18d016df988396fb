"""The study loader: TOML text or a parsed mapping → a validated :class:`~reports.study.specs.Study`.

:func:`load_study` reads a file, :func:`loads_study` TOML text and
:func:`parse_study` a parsed mapping. Every key is declared in
:mod:`reports.study.schema`; anything else — an unknown key, a string or
boolean where a number belongs, NaN, an infinite value, an interval with
lower > upper, a leading interval containing 0, an improper plant, an
unbuildable DOB — raises :class:`~reports.study.errors.StudyError` whose
one-line message starts with the key path (``plant.den_bounds[0]: …``).
Names left out get the type's default name, numbered when repeated.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, Callable, Mapping

from design import limits
from design.simulation.simulate import SIGNALS, memory_estimate, recorded_signals
from design.simulation.trajectories import METRIC_TEMPORARIES

from . import schema
from .errors import StudyError, show
from .fields import Context, Field, parse_table, text
from .plant_spec import parse_dob, parse_plant
from .specs import ControllerSpec, DisturbanceSpec, SimulationSpec, Study, SynthesisSpec, VerificationSpec

__all__ = ["load_study", "loads_study", "parse_study", "check_memory"]

TOP_LEVEL = ("name", "plant", "dob", "controller", "disturbance", "simulation", "verification", "synthesis")


def _typed_tables(tables: list, label: str, common: Mapping[str, Field],
                  types: Mapping[str, object]) -> list[tuple[str, str, dict]]:
    """``(path, type, table)`` of each table of an array ``[[label]]``: a table with a valid ``type`` key."""
    out = []
    for i, table in enumerate(tables):
        path = f"{label}[{i}]"
        if not isinstance(table, dict):
            raise StudyError(path, f"must be a table, got {show(table)}")
        if "type" not in table:
            raise StudyError(f"{path}.type", f"is required; one of {', '.join(types)}")
        out.append((path, common["type"].check(table["type"], f"{path}.type"), table))
    return out

def _parse_controllers(tables: object, context: Context) -> tuple[ControllerSpec, ...]:
    if tables is None:
        raise StudyError("controller", "at least one [[controller]] table is required")
    if not isinstance(tables, list) or not tables:
        raise StudyError("controller", f"must be a non-empty array of tables [[controller]], got {show(tables)}")
    parsed = []
    for path, kind, table in _typed_tables(tables, "controller", schema.CONTROLLER_COMMON, schema.CONTROLLER_TYPES):
        spec = schema.CONTROLLER_TYPES[kind]
        fields = {**schema.CONTROLLER_COMMON, **spec.fields}
        values = parse_table(table, fields, path)
        params = {k: values[k] for k in spec.fields}
        if spec.post_check is not None:
            params = spec.post_check(params, frozenset(table), path, context)
        dob = values["dob"] if values["dob"] is not None else context.has_dob
        if dob and not context.has_dob:
            raise StudyError(f"{path}.dob", "is true but the study has no [dob] table")
        gains = tuple(k for k in spec.gains if k in params and params[k] != ())
        schema.check_gain_tables(params, values["bounds"] or {}, values["start"] or {}, gains, path, kind,
                                 entries=max(context.relative_degree - 1, 0))
        parsed.append((path, kind, values, params, dob))
    names = _names(
        [(p, k, v["name"]) for p, k, v, _, _ in parsed],
        lambda kind: schema.CONTROLLER_TYPES[kind].default_name,
    )
    return tuple(
        _at(path, "controller", name, lambda: ControllerSpec(kind, name, params, values["lpf_tau"],
                                                            values["u_max"], dob, values["bounds"] or {},
                                                            values["start"] or {}))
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


def _parse_disturbances(tables: object) -> tuple[DisturbanceSpec, ...]:
    if tables is None:
        return ()
    if not isinstance(tables, list):
        raise StudyError("disturbance", f"must be an array of tables [[disturbance]], got {show(tables)}")
    parsed = []
    for path, kind, table in _typed_tables(tables, "disturbance", schema.DISTURBANCE_COMMON, schema.DISTURBANCE_TYPES):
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
    >>> s.controllers[0].name, s.controllers[0].params["kp"]
    ('PID', 2.0)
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
    name = text()(mapping["name"], "name")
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
    synthesis = SynthesisSpec(**parse_table(mapping.get("synthesis", {}), schema.SYNTHESIS, "synthesis"))
    study = Study(name, plant, dob, controllers, disturbances, simulation, verification, source, synthesis)
    check_memory(study, given=mapping.get("simulation", {}))
    return study


def check_memory(study: Study, given: Mapping[str, Any] | None = None) -> None:
    """Refuse a study whose simulation would not fit its memory budget, before anything is allocated.

    The estimate (:func:`design.simulation.simulate.memory_estimate`) counts, per run
    (controllers × vertex plants × disturbances, as ``dobsmc simulate`` runs
    them), every array of one value per sample the simulation and its
    metrics hold at their peak: the signals the study records
    (:func:`design.simulation.simulate.recorded_signals`: every signal, the noise only
    when ``simulation.noise_std > 0``) and the metrics' temporaries.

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
    # every vertex plant and the nominal plant (reports.run.simulate.study_runs)
    runs = len(study.controllers) * (len(study.plant.family.vertices()) + 1) * max(1, len(study.disturbances))
    arrays = len(recorded_signals(SIGNALS, noise=sim.noise_std > 0)) + METRIC_TEMPORARIES
    estimate = memory_estimate(runs, sim.samples, profiles=max(1, len(study.disturbances)), arrays_per_run=arrays)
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


def load_study(study: str | Path) -> Study:
    """Read and validate a study: a shipped study by name, or a study file (TOML, UTF-8).

    Parameters
    ----------
    study : str or Path
        The name of a shipped study (``"paper-smc-motor"``, as every
        ``dobsmc`` command takes it; :func:`reports.study.shipped.shipped_studies`
        lists them) or the path of a ``.toml`` file. A string with a path
        separator or ending in ``.toml`` is always a path.

    Returns
    -------
    Study
        Its :attr:`~reports.study.specs.Study.source` is the shipped name or
        the path relative to the current folder
        (:func:`reports.study.shipped.study_source`), never an absolute
        install path.

    Raises
    ------
    StudyError
        If the name is not a shipped study's, the file cannot be read (one
        line naming the path and the shipped names), or it is not valid TOML
        or not a valid study.

    Examples
    --------
    >>> load_study("paper-smc-motor").source
    'paper-smc-motor'
    >>> load_study("no/such/study.toml")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    reports.study.errors.StudyError: study: cannot read no/such/study.toml: No such file or directory; ...
    """
    from .shipped import locate_study, shipped_studies

    location = locate_study(study)
    path = location.path
    try:
        data = path.read_bytes()
    except OSError as e:
        names = ", ".join(s.name for s in shipped_studies())
        raise StudyError("study", f"cannot read {location.source}: {e.strerror or type(e).__name__}; a study is "
                                  f"the path of a .toml file or a shipped study's name: {names}") from e
    try:
        return loads_study(data, source=location.source)
    except UnicodeDecodeError as e:
        raise StudyError("", f"{location.source}: not UTF-8 text ({e.reason} at byte {e.start})") from e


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
