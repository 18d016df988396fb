"""The simulation part of a :class:`~reports.result.study_result.StudyResult`: metrics per run and worst cases.

Read from :meth:`reports.run.simulate.StudySimulation.payload` (the data of
``metrics.json``) and written back in the same flat records, with the
controllers that were not simulated (:class:`SkippedController`, listed in
``results.json``'s ``simulation`` block and at its top level).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from .json_values import freeze, metric_value, thaw
from .ranking import Ranking, study_ranking

__all__ = ["RunMetrics", "WorstCase", "SimulationResult", "SkippedController"]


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
class RunMetrics:
    """The metrics of one simulation run.

    Attributes
    ----------
    controller, type, disturbance, plant : str
        The run's controller name and type, disturbance name and plant label (a vertex plant's,
        or ``"nominal"`` for the centre of the coefficient box).
    lpf, dob : bool
        Whether the controller runs with its low-pass filter / inside the DOB loop.
    metrics : tuple of (str, float or None)
        :data:`design.simulation.metrics.METRICS` in order; None where a metric does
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
        """Read a record of :meth:`reports.run.simulate.StudySimulation.payload`'s ``runs``.

        Parameters
        ----------
        data : mapping
        """
        return cls(*(data[k] for k in cls._LABELS),
                   tuple((k, metric_value(v)) for k, v in data.items() if k not in cls._LABELS))


@dataclass(frozen=True, slots=True)
class WorstCase:
    """The worst case (and spread) of each metric over the vertex plants, per controller × disturbance.

    Attributes
    ----------
    controller, disturbance : str
    members : int
        The runs (vertex plants) of the group.
    worst, spread : tuple of (str, float or None)
        Per metric, the worst value (max, of ``|e|`` for the signed errors
        :data:`design.simulation.metrics.SIGNED`) and max − min; None where it
        does not exist.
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
        """Read a record of :meth:`reports.run.simulate.StudySimulation.payload`'s ``worst_case``.

        Parameters
        ----------
        data : mapping
        """
        keys = [k for k in data if k not in ("controller", "disturbance", "members")]
        spread = [k for k in keys if k.endswith("_spread")]
        return cls(data["controller"], data["disturbance"], int(data["members"]),
                   tuple((k, metric_value(data[k])) for k in keys if k not in spread),
                   tuple((k[: -len("_spread")], metric_value(data[k])) for k in spread))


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
    ranking : reports.result.ranking.Ranking
        The best controller per metric among those not refuted and not
        chattering, and why the others are not ranked (:meth:`ranked`; empty
        until the verification is known).
    search : mapping or None
        The search of the box interior (:func:`reports.run.simulate.search_payload`, frozen JSON data): per
        controller × disturbance × metric the worst vertex and the worst plant found, a lower bound on the
        true worst case; None when the study's ``simulation.search`` is 0. The worst cases above stay the
        vertices'.
    """

    runs: tuple[RunMetrics, ...]
    worst_case: tuple[WorstCase, ...]
    settings: Mapping[str, Any]
    wall_time: float
    step_time: float
    ranking: Ranking = Ranking(())
    search: Mapping[str, Any] | None = None

    def improved(self) -> tuple[Mapping[str, Any], ...]:
        """The search's cases above the vertex worst case (none without a search)."""
        return () if self.search is None else tuple(c for c in self.search["cases"] if c["improved"])

    def ranked(self, controllers) -> "SimulationResult":
        """This result with its :attr:`ranking` from the controllers' verification.

        Parameters
        ----------
        controllers : iterable of reports.result.study_result.ControllerResult
        """
        from dataclasses import replace

        return replace(self, ranking=study_ranking(self.worst_case, controllers))

    def to_json(self, skipped: tuple[SkippedController, ...] = ()) -> dict:
        """The JSON data, as :meth:`reports.run.simulate.StudySimulation.payload` and ``skipped``.

        Parameters
        ----------
        skipped : tuple of SkippedController
            The controllers not simulated (listed here too, as before the format tag).
        """
        out = {"runs": [r.to_json() for r in self.runs], "worst_case": [w.to_json() for w in self.worst_case],
               "settings": thaw(self.settings),
               "timing": {"wall_time": self.wall_time, "step_time": self.step_time, "runs": len(self.runs)},
               **self.ranking.to_json(), "skipped": [s.to_json() for s in skipped]}
        if self.search is not None:
            out["search"] = thaw(self.search)
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "SimulationResult":
        """Read :meth:`to_json`'s (or ``StudySimulation.payload``'s) data.

        Parameters
        ----------
        data : mapping
        """
        return cls(tuple(RunMetrics.from_json(r) for r in data["runs"]),
                   tuple(WorstCase.from_json(w) for w in data["worst_case"]), freeze(data["settings"]),
                   float(data["timing"]["wall_time"]), float(data["timing"]["step_time"]), Ranking.from_json(data),
                   None if data.get("search") is None else freeze(data["search"]))
