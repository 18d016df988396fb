"""The result of a whole study, as a value: :class:`StudyResult` and its JSON form ``results.json``.

:func:`reports.study_cmd.run_study` computes a :class:`StudyResult` (nothing
printed, nothing written); :func:`reports.study_cmd.write_study` writes its
files; the command line prints it; the report renderers read it. Its JSON
form (:meth:`StudyResult.to_json`) is ``results.json``, tagged
``"format": "dobsmc-results/1"`` (:data:`RESULTS_FORMAT`) and described by
the JSON Schema shipped in the package (:func:`results_schema`,
``reports/schemas/results-1.schema.json``).

In ``results.json`` exact rationals are strings (``"96/5"``), measured
metrics are floats, a metric that does not exist (never settled, no DOB) is
``null``, booleans are JSON booleans.

:meth:`StudyResult.from_json` reads the JSON form back:
``StudyResult.from_json(r.to_json()) == r``. The in-memory values behind a
fresh result — the :class:`~reports.study.Study`, verify's
``ControllerVerification`` per controller (with the certificates) and the
:class:`~reports.simulate_cmd.StudySimulation` (with the trajectories) — are
in :attr:`StudyResult.computed`, which is not serialized (``certificate.json``
and ``trajectories.npz`` hold them), not compared, and None after
:meth:`~StudyResult.from_json`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import resources
from types import MappingProxyType
from typing import Any, Mapping

from design.plant import IntervalPlant

from .errors import StudyError

__all__ = ["RESULTS_FORMAT", "RESULTS_SCHEMA", "REPORTS_NOTE", "StudyResult", "StudyInfo", "PlantFamily",
           "VertexPlantResult", "ControllerResult", "SimulationResult", "RunMetrics", "WorstCase",
           "SkippedController", "Timings", "Computed", "results_schema", "freeze", "thaw"]

#: The format tag of ``results.json``.
RESULTS_FORMAT = "dobsmc-results/1"

#: The JSON Schema of :data:`RESULTS_FORMAT`, a resource of the ``reports`` package.
RESULTS_SCHEMA = "schemas/results-1.schema.json"

#: What ``results.json`` says of the HTML and PDF reports until they are rendered.
REPORTS_NOTE = "HTML and PDF rendering are not built yet"


def freeze(value: Any) -> Any:
    """A JSON value made immutable: objects become read-only mappings, arrays tuples.

    Parameters
    ----------
    value : object
        JSON data (dict, list, str, int, float, bool, None).

    Returns
    -------
    object
    """
    if isinstance(value, Mapping):
        return MappingProxyType({str(k): freeze(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """The JSON data of a :func:`freeze`-d value (mappings become dicts, tuples lists).

    Parameters
    ----------
    value : object

    Returns
    -------
    object
    """
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value


def _exact(coeffs) -> list[str]:
    return [str(Fraction(c)) for c in coeffs]


def _fractions(items) -> tuple[Fraction, ...]:
    return tuple(Fraction(x) for x in items)


def _metric(value: Any) -> float | None:
    """A measured metric: a finite float, or None (NaN, infinity and None)."""
    if value is None:
        return None
    value = float(value)
    return value if value - value == 0 else None


@dataclass(frozen=True, slots=True)
class StudyInfo:
    """Which study was run: its name, where it came from, and its summary.

    Attributes
    ----------
    name : str
    source : str
        The study file's path as given, or ``"<string>"``.
    summary : mapping
        :func:`reports.summary.study_summary` (frozen JSON data): every
        setting of the study, enough to identify and re-create it.
    """

    name: str
    source: str
    summary: Mapping[str, Any]

    def to_json(self) -> dict:
        """The JSON data (the summary, which holds ``name`` and ``source``)."""
        return thaw(self.summary)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "StudyInfo":
        """Read :meth:`to_json`'s data.

        Parameters
        ----------
        data : mapping
        """
        return cls(data["name"], data["source"], freeze(data))


@dataclass(frozen=True, slots=True)
class VertexPlantResult:
    """One Kharitonov vertex plant, exact (coefficients in descending powers of s).

    Attributes
    ----------
    label : str
        ``"N:K1=K3/D:K2"``.
    num, den : tuple of Fraction
    """

    label: str
    num: tuple[Fraction, ...]
    den: tuple[Fraction, ...]


@dataclass(frozen=True, slots=True)
class PlantFamily:
    """The interval plant family, exact: bounds, Kharitonov polynomials and vertex plants.

    Coefficients are in descending powers of s; JSON holds them as exact
    strings.

    Attributes
    ----------
    num_bounds, den_bounds : tuple of (Fraction, Fraction)
        ``[lower, upper]`` per coefficient.
    kharitonov_num, kharitonov_den : tuple of (str, tuple of Fraction)
        ``("K1", coefficients)`` … ``("K4", …)``.
    vertices : tuple of VertexPlantResult
        The distinct vertex plants.
    """

    num_bounds: tuple[tuple[Fraction, Fraction], ...]
    den_bounds: tuple[tuple[Fraction, Fraction], ...]
    kharitonov_num: tuple[tuple[str, tuple[Fraction, ...]], ...]
    kharitonov_den: tuple[tuple[str, tuple[Fraction, ...]], ...]
    vertices: tuple[VertexPlantResult, ...]

    @classmethod
    def of(cls, plant: IntervalPlant) -> "PlantFamily":
        """The family of an interval plant.

        Parameters
        ----------
        plant : design.plant.IntervalPlant
        """
        bounds = lambda poly: tuple((Fraction(a), Fraction(b)) for a, b in zip(poly.lower, poly.upper))
        kh = lambda poly: tuple((name, _fractions(p.coeffs)) for name, p in poly.kharitonov().items())
        return cls(bounds(plant.num), bounds(plant.den), kh(plant.num), kh(plant.den),
                   tuple(VertexPlantResult(v.label, _fractions(v.tf.num.coeffs), _fractions(v.tf.den.coeffs))
                         for v in plant.vertices()))

    def to_json(self) -> dict:
        """The JSON data (exact strings)."""
        return {
            "num_bounds": [_exact(b) for b in self.num_bounds],
            "den_bounds": [_exact(b) for b in self.den_bounds],
            "kharitonov": {"num": {k: _exact(c) for k, c in self.kharitonov_num},
                           "den": {k: _exact(c) for k, c in self.kharitonov_den}},
            "vertices": [{"label": v.label, "num": _exact(v.num), "den": _exact(v.den)} for v in self.vertices],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "PlantFamily":
        """Read :meth:`to_json`'s data.

        Parameters
        ----------
        data : mapping
        """
        pairs = lambda rows: tuple((Fraction(a), Fraction(b)) for a, b in rows)
        kh = lambda table: tuple((k, _fractions(c)) for k, c in table.items())
        return cls(pairs(data["num_bounds"]), pairs(data["den_bounds"]), kh(data["kharitonov"]["num"]),
                   kh(data["kharitonov"]["den"]),
                   tuple(VertexPlantResult(v["label"], _fractions(v["num"]), _fractions(v["den"]))
                         for v in data["vertices"]))


@dataclass(frozen=True, slots=True)
class ControllerResult:
    """The verification of one controller, as ``dobsmc verify --json`` reports it.

    Attributes
    ----------
    row : mapping
        The controller's object of ``verify --json``
        (:func:`reports.verify_cmd.verify_json`; frozen JSON data). The
        properties read it.
    """

    row: Mapping[str, Any]

    name = property(lambda self: self.row["name"], doc="The controller's name.")
    type = property(lambda self: self.row["type"], doc="Its type (pid, smc, msmc, pidsmc, tf).")
    certified = property(lambda self: self.row["certified"], doc="True iff the verdict is certified.")
    verdict = property(lambda self: self.row["verdict"], doc="certified, counterexample or not_certified.")
    method = property(lambda self: self.row["method"], doc="The method that decided it (None: not verified).")
    scope = property(lambda self: self.row["scope"], doc="What a certified verdict covers.")
    reason = property(lambda self: self.row["reason"], doc="Why: the verdict's reason.")
    counterexample = property(lambda self: self.row["counterexample"],
                              doc="A plant of the box with an unstable closed loop, or None.")
    lyapunov = property(lambda self: self.row.get("lyapunov"), doc="The Lyapunov search's verdict, or None.")
    reaching = property(lambda self: self.row.get("reaching"), doc="The reaching condition's numbers, or None.")


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """The metrics of one simulation run.

    Attributes
    ----------
    controller, type, disturbance, plant : str
        The run's controller name and type, disturbance name and vertex plant label.
    lpf, dob : bool
        Whether the controller runs with its low-pass filter / inside the DOB loop.
    metrics : tuple of (str, float or None)
        :data:`design.metrics.METRICS` in order; None where a metric does
        not exist (never settled, no DOB).
    """

    controller: str
    type: str
    lpf: bool
    dob: bool
    disturbance: str
    plant: str
    metrics: tuple[tuple[str, float | None], ...]

    _LABELS = ("controller", "type", "lpf", "dob", "disturbance", "plant")

    def metric(self, name: str) -> float | None:
        """One metric by name (``"iae"``).

        Parameters
        ----------
        name : str
        """
        return dict(self.metrics)[name]

    def to_json(self) -> dict:
        """The flat JSON record (labels, then metrics)."""
        return {**{k: getattr(self, k) for k in self._LABELS}, **dict(self.metrics)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "RunMetrics":
        """Read a record of :meth:`reports.simulate_cmd.StudySimulation.payload`'s ``runs``.

        Parameters
        ----------
        data : mapping
        """
        return cls(*(data[k] for k in cls._LABELS),
                   tuple((k, _metric(v)) for k, v in data.items() if k not in cls._LABELS))


@dataclass(frozen=True, slots=True)
class WorstCase:
    """The worst case (and spread) of each metric over the vertex plants, per controller × disturbance.

    Attributes
    ----------
    controller, disturbance : str
    members : int
        The runs (vertex plants) of the group.
    worst, spread : tuple of (str, float or None)
        Per metric, the worst value (max, of ``|e_ss|`` for the steady-state
        error) and max − min; None where it does not exist.
    """

    controller: str
    disturbance: str
    members: int
    worst: tuple[tuple[str, float | None], ...]
    spread: tuple[tuple[str, float | None], ...]

    def to_json(self) -> dict:
        """The flat JSON record (``iae``, …, then ``iae_spread``, …)."""
        return {"controller": self.controller, "disturbance": self.disturbance, "members": self.members,
                **dict(self.worst), **{f"{k}_spread": v for k, v in self.spread}}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "WorstCase":
        """Read a record of :meth:`reports.simulate_cmd.StudySimulation.payload`'s ``worst_case``.

        Parameters
        ----------
        data : mapping
        """
        keys = [k for k in data if k not in ("controller", "disturbance", "members")]
        spread = [k for k in keys if k.endswith("_spread")]
        return cls(data["controller"], data["disturbance"], int(data["members"]),
                   tuple((k, _metric(data[k])) for k in keys if k not in spread),
                   tuple((k[: -len("_spread")], _metric(data[k])) for k in spread))


@dataclass(frozen=True, slots=True)
class SimulationResult:
    """The simulation's metrics: per run, worst cases, settings and timing.

    Attributes
    ----------
    runs : tuple of RunMetrics
    worst_case : tuple of WorstCase
    settings : mapping
        The metrics' settings (``band``, ``cutoff``, ``tail``) and the grid
        (``sample_time``, ``horizon``) [s]; frozen JSON data.
    wall_time, step_time : float
        Seconds: the whole batch, its stepping loop.
    """

    runs: tuple[RunMetrics, ...]
    worst_case: tuple[WorstCase, ...]
    settings: Mapping[str, Any]
    wall_time: float
    step_time: float

    def to_json(self, skipped: tuple["SkippedController", ...] = ()) -> dict:
        """The JSON data, as :meth:`reports.simulate_cmd.StudySimulation.payload` and ``skipped``.

        Parameters
        ----------
        skipped : tuple of SkippedController
            The controllers not simulated (listed here too, as before the format tag).
        """
        return {"runs": [r.to_json() for r in self.runs], "worst_case": [w.to_json() for w in self.worst_case],
                "settings": thaw(self.settings),
                "timing": {"wall_time": self.wall_time, "step_time": self.step_time, "runs": len(self.runs)},
                "skipped": [s.to_json() for s in skipped]}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "SimulationResult":
        """Read :meth:`to_json`'s (or ``StudySimulation.payload``'s) data.

        Parameters
        ----------
        data : mapping
        """
        return cls(tuple(RunMetrics.from_json(r) for r in data["runs"]),
                   tuple(WorstCase.from_json(w) for w in data["worst_case"]), freeze(data["settings"]),
                   float(data["timing"]["wall_time"]), float(data["timing"]["step_time"]))


@dataclass(frozen=True, slots=True)
class SkippedController:
    """A controller that was not simulated, and why.

    Attributes
    ----------
    name, type, reason : str
    """

    name: str
    type: str
    reason: str

    def to_json(self) -> dict:
        """``{"name", "type", "reason"}``."""
        return {"name": self.name, "type": self.type, "reason": self.reason}


@dataclass(frozen=True, slots=True)
class Timings:
    """Wall-clock seconds per stage of the study.

    Attributes
    ----------
    verify : float
    simulate : float or None
        None when nothing was simulated.
    total : float
    """

    verify: float
    simulate: float | None
    total: float


@dataclass(frozen=True, slots=True)
class Computed:
    """The in-memory values behind a fresh :class:`StudyResult` (not serialized).

    Attributes
    ----------
    study : reports.study.Study
    verification : tuple of reports.verify_cmd.ControllerVerification
        With the certificates (``certificate.json``).
    simulation : reports.simulate_cmd.StudySimulation or None
        With the trajectories (``trajectories.npz``).
    """

    study: Any
    verification: tuple
    simulation: Any


@dataclass(frozen=True, slots=True)
class StudyResult:
    """The result of a whole study (see the module docstring).

    Attributes
    ----------
    study : StudyInfo
    family : PlantFamily
    controllers : tuple of ControllerResult
        The verification of every controller, in the study's order.
    notes : tuple of str
        Notes on the verification (the DC motor's conservative box).
    simulation : SimulationResult or None
        None when no controller could be simulated.
    skipped : tuple of SkippedController
        The controllers not simulated.
    timings : Timings
    out : str or None
        The folder the files were written into (None: not written yet).
    files : tuple of str
        The paths written (``results.json`` last).
    computed : Computed or None
        The values behind a fresh result; not serialized, not compared.
    """

    study: StudyInfo
    family: PlantFamily
    controllers: tuple[ControllerResult, ...]
    notes: tuple[str, ...]
    simulation: SimulationResult | None
    skipped: tuple[SkippedController, ...]
    timings: Timings
    out: str | None = None
    files: tuple[str, ...] = ()
    computed: Computed | None = field(default=None, compare=False, repr=False)

    @property
    def certified(self) -> bool:
        """True iff every controller is certified."""
        return all(c.certified for c in self.controllers)

    def to_json(self) -> dict:
        """The ``results.json`` data (JSON-ready: no NaN, exact values as strings).

        Returns
        -------
        dict
        """
        t = self.timings
        return {
            "format": RESULTS_FORMAT,
            "study": self.study.to_json(),
            "family": self.family.to_json(),
            "verification": {"controllers": [thaw(c.row) for c in self.controllers], "notes": list(self.notes)},
            "simulation": None if self.simulation is None else self.simulation.to_json(self.skipped),
            "skipped": [s.to_json() for s in self.skipped],
            "timings": {"verify": t.verify, "simulate": t.simulate, "total": t.total},
            "reports": {"html": None, "pdf": None, "note": REPORTS_NOTE},
            "out": self.out,
            "files": list(self.files),
        }

    def to_text(self) -> str:
        """``results.json``'s text: :meth:`to_json` as indented JSON with a final newline.

        Raises
        ------
        ValueError
            If a value is not finite (never for a result built by
            :func:`reports.study_cmd.run_study`).
        """
        return json.dumps(self.to_json(), indent=1, allow_nan=False) + "\n"

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "StudyResult":
        """Read ``results.json``'s data (:meth:`to_json`); ``computed`` is None.

        Parameters
        ----------
        data : mapping
            Parsed JSON; validate it against :func:`results_schema` first
            when it comes from outside.

        Raises
        ------
        StudyError
            Naming ``format`` when the format tag is not :data:`RESULTS_FORMAT`.
        """
        if data.get("format") != RESULTS_FORMAT:
            raise StudyError("format", f"{data.get('format')!r} is not a results file's tag; expected {RESULTS_FORMAT!r}")
        sim, t, ver = data["simulation"], data["timings"], data["verification"]
        return cls(StudyInfo.from_json(data["study"]), PlantFamily.from_json(data["family"]),
                   tuple(ControllerResult(freeze(r)) for r in ver["controllers"]), tuple(ver["notes"]),
                   None if sim is None else SimulationResult.from_json(sim),
                   tuple(SkippedController(s["name"], s["type"], s["reason"]) for s in data["skipped"]),
                   Timings(t["verify"], t["simulate"], t["total"]), data["out"], tuple(data["files"]))


def results_schema() -> dict:
    """The JSON Schema (draft 2020-12) of ``results.json``, as shipped in the package.

    Returns
    -------
    dict
    """
    return json.loads(resources.files("reports").joinpath(RESULTS_SCHEMA).read_text(encoding="utf-8"))
