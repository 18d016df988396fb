"""The builder: a study's specs → design values, built once.

:func:`build_study` turns a validated :class:`~reports.study.specs.Study` into
:class:`StudyValues` — the plant family, the DOB (:class:`design.control.values.DOB`
with its one exact Q-filter), every controller as a
:mod:`design.control.values` value with its name, low-pass filter and DOB
flag (:class:`BuiltController`), the disturbance profiles and the simulation
settings. derive, simulate and verify consume these values; none of them
reads a controller's table again. This is the one place that dispatches on
the study's controller ``type`` strings.

A gain left out of the study becomes a :class:`design.control.values.FreeGain`
within the controller's ``bounds`` (default ``[0, FREE_GAIN_UPPER]``,
:data:`reports.study.schema.FREE_GAIN_UPPER`) and with its ``start``, if
given: what synthesis fills in. Every error carries the full key path
(``controller[2].kp``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from design.control.values import (
    DOB, MSMC, PID, PIDSMC, SMC, Controller, FreeGain, LowPass, ReachingRegion, Strategy,
    TransferFunctionController,
)
from design.simulation.disturbances import check_on_grid
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.transfer import TransferFunction

from . import schema
from .disturbance_values import disturbance_from_spec
from .errors import StudyError
from .specs import ControllerSpec, SimulationSpec, Study

__all__ = ["BuiltController", "StudyValues", "build_controller", "build_controllers", "build_dob",
           "build_disturbances", "build_study"]


@dataclass(frozen=True, slots=True)
class BuiltController:
    """One controller of a study as a design value.

    Attributes
    ----------
    name : str
        Its unique name in the study.
    type : str
        The study's type key (``"pid"``, ``"smc"``, …), for labels and serializers.
    value : PID, SMC, MSMC, PIDSMC or TransferFunctionController
        The controller value; gains left out are free gains.
    lpf : LowPass or None
        Low-pass filter on the control signal.
    dob : bool
        Whether it runs with the study's DOB.
    path : str
        Its key path in the study (``"controller[2]"``), for messages.
    """

    name: str
    type: str
    value: Controller
    lpf: LowPass | None
    dob: bool
    path: str

    def strategy(self, dob: DOB | None) -> Strategy:
        """What the simulator runs: the value with its low-pass filter and, if flagged, ``dob``.

        Parameters
        ----------
        dob : DOB or None
            The study's DOB.

        Returns
        -------
        Strategy
        """
        if self.dob and dob is None:
            raise StudyError(f"{self.path}.dob", "is true but the study has no [dob] table")
        try:
            return Strategy(self.value, self.lpf, dob if self.dob else None, name=self.name)
        except DesignError as e:
            raise e.at(self.path) from e


@dataclass(frozen=True, slots=True)
class StudyValues:
    """A study as design values (see the module docstring).

    Attributes
    ----------
    plant : IntervalPlant
    dob : DOB or None
    controllers : tuple of BuiltController
    disturbances : tuple of (str, profile)
        Name and design profile of each ``[[disturbance]]``.
    simulation : SimulationSpec
    """

    plant: IntervalPlant
    dob: DOB | None
    controllers: tuple[BuiltController, ...]
    disturbances: tuple[tuple[str, Any], ...]
    simulation: SimulationSpec


def _free(positive: bool, bounds: tuple | None = None, start: float | None = None) -> FreeGain:
    """A free gain: the study's bounds, or ``[0, FREE_GAIN_UPPER]`` (``[FREE_GAIN_POSITIVE_LOWER, …]`` if > 0)."""
    if bounds is None:
        bounds = (schema.FREE_GAIN_POSITIVE_LOWER if positive else 0, schema.FREE_GAIN_UPPER)
    return FreeGain(bounds[0], bounds[1], start)


def _gain(spec: ControllerSpec, key: str, positive: bool = False) -> object:
    p = spec.params
    return _free(positive, spec.bounds.get(key), spec.start.get(key)) if p.get(key) is None else p[key]


def _region(p: Mapping[str, Any]) -> ReachingRegion | None:
    if p.get("eta") is None or p.get("output_bounds") is None:
        return None
    return ReachingRegion(p["eta"], p["output_bounds"], p.get("initial_surface"), p.get("error_bound"))


def _surface(spec: ControllerSpec, relative_degree: int) -> object:
    p = spec.params
    if p.get("c") is not None:
        return p["c"]
    bounds, start = spec.bounds.get("c"), spec.start.get("c")
    per_entry_bounds = bounds is not None and isinstance(bounds[0], tuple)
    per_entry_start = isinstance(start, tuple)
    return tuple(_free(True, bounds[i] if per_entry_bounds else bounds, start[i] if per_entry_start else start)
                 for i in range(max(relative_degree - 1, 0)))


def _value(spec: ControllerSpec, relative_degree: int) -> Controller:
    p, u_max = spec.params, spec.u_max
    if spec.type == "pid":
        extra = {"n": p["n"], "u_max": u_max, "anti_windup": p["anti_windup"], "kt": p.get("kt")}
        if p["form"] == "ideal":
            return PID.ideal(_gain(spec, "kp"), _gain(spec, "ti", True), _gain(spec, "td"), **extra)
        return PID(_gain(spec, "kp"), _gain(spec, "ki"), _gain(spec, "kd"), **extra)
    if spec.type in ("smc", "msmc", "pidsmc"):
        sliding = {"u_max": u_max, "d_max": p.get("d_max"), "region": _region(p)}
        if spec.type == "smc":
            return SMC(_surface(spec, relative_degree), _gain(spec, "k"), **sliding)
        if spec.type == "msmc":
            width = p["epsilon"] if p["switching"] == "sigmoid" else p["phi"]
            return MSMC(_surface(spec, relative_degree), _gain(spec, "k"), p["switching"], width, **sliding)
        return PIDSMC(_gain(spec, "lambda1"), _gain(spec, "lambda2"), _gain(spec, "lambda3", True),
                      _gain(spec, "k_sw"), p["phi"], **sliding)
    if spec.type == "tf":
        return TransferFunctionController(TransferFunction(p["num"], p["den"]), u_max=u_max)
    raise StudyError("type", f"unknown controller type {spec.type!r}; allowed: {', '.join(schema.CONTROLLER_TYPES)}")


def build_controller(spec: ControllerSpec, path: str, *, relative_degree: int) -> BuiltController:
    """The design value of one ``[[controller]]`` spec.

    Parameters
    ----------
    spec : ControllerSpec
    path : str
        Its key path (``"controller[2]"``); every error is located there.
    relative_degree : int
        The plant's, for the number of surface coefficients left free.

    Returns
    -------
    BuiltController

    Raises
    ------
    DobsmcError
        A value the design refuses, with the full key path (``controller[2].kp``).
    """
    try:
        value = _value(spec, relative_degree)
        lpf = LowPass(spec.lpf_tau) if spec.lpf_tau is not None else None
    except (DesignError, StudyError) as e:
        raise e.at(path) from e
    return BuiltController(spec.name, spec.type, value, lpf, bool(spec.dob), path)


def build_controllers(study: Study) -> tuple[BuiltController, ...]:
    """Every controller of a study as a design value (:func:`build_controller`).

    Parameters
    ----------
    study : Study

    Returns
    -------
    tuple of BuiltController
    """
    r = study.plant.relative_degree
    return tuple(build_controller(spec, f"controller[{i}]", relative_degree=r)
                 for i, spec in enumerate(study.controllers))


def build_dob(study: Study) -> DOB | None:
    """The study's DOB as a design value (None without ``[dob]``): Pn and the one exact Q-filter.

    Parameters
    ----------
    study : Study

    Returns
    -------
    DOB or None
    """
    spec = study.dob
    if spec is None:
        return None
    try:
        if spec.q is not None:
            return DOB(spec.pn, spec.q, "explicit")
        return DOB.umeno_hori(spec.pn, spec.q_order, spec.q_tau, spec.q_relative_degree, spec.q_coefficients)
    except DesignError as e:
        raise StudyError(spec._key(e.field) if e.field.startswith("dob.") else f"dob.{e.field}", e.detail) from e


def _edge_spacing(spec) -> tuple[str, float] | None:
    """The key and time [s] between successive edges of a study disturbance (None: edges only at start)."""
    p = spec.params
    if spec.type == "square":
        return "period", p["period"] / 2
    if spec.type == "sawtooth":
        return "period", p["period"]
    if spec.type == "staircase":
        return "step_time", p["step_time"]
    return None


def build_disturbances(study: Study) -> tuple[tuple[str, Any], ...]:
    """Each ``[[disturbance]]`` as a design profile, checked against the simulation's sample grid.

    Parameters
    ----------
    study : Study

    Returns
    -------
    tuple of (str, profile)
        Name and profile, in the study's order.
    """
    sim = study.simulation
    out = []
    for i, d in enumerate(study.disturbances):
        path = f"disturbance[{i}]"
        spacing = _edge_spacing(d)
        if spacing is not None and spacing[1] < sim.sample_time * (1 - 1e-9):
            raise StudyError(
                f"{path}.{spacing[0]}",
                f"puts an edge every {spacing[1]:g} s, closer than the sample time {sim.sample_time:g} s; "
                "edges must land on simulation steps",
            )
        try:
            profile = disturbance_from_spec(d, path)
            check_on_grid(profile, sim.sample_time, sim.horizon, field=path)
        except DesignError as e:
            raise StudyError(e.field, e.detail) from e
        out.append((d.name, profile))
    return tuple(out)


def build_study(study: Study) -> StudyValues:
    """A whole study as design values, built once (see the module docstring).

    Parameters
    ----------
    study : Study
        A validated study.

    Returns
    -------
    StudyValues

    Raises
    ------
    DobsmcError
        Naming the key path of the value the design refuses.

    Examples
    --------
    >>> from reports.study import loads_study
    >>> values = build_study(loads_study('''
    ... name = "demo"
    ... [plant]
    ... num = [24.0]
    ... den = [1.0, 9.0, 26.0, 24.0]
    ... tolerance = 0.2
    ... [[controller]]
    ... type = "pid"
    ... kp = 2.0
    ... '''))
    >>> values.controllers[0].value.free_gains()
    ('ki', 'kd')
    """
    return StudyValues(study.plant.family, build_dob(study), build_controllers(study),
                       build_disturbances(study), study.simulation)
