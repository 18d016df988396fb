"""Which controller is best at each metric: chosen among those not refuted and not chattering.

A controller takes part in the ranking unless

- its loop at the study's sample time is **refuted**: a proven counterexample
  to the continuous-time loop or to the digital loop at ``h`` (status
  ``counterexample``, :class:`reports.run.verify.Status`); a loop that is
  only *not certified* (not proven, not refuted) is ranked, its verdict says
  the rest; or
- it **chatters**: its worst run's ``tv_rate_u`` is above
  :data:`design.simulation.metrics.CHATTER_RATE` (see there for the
  calibration).

Among the others, the best value of a :data:`RANKED` metric is the smallest
worst case (over the vertex plants, and over the disturbances for
:attr:`Ranking.best`; per disturbance for :attr:`Ranking.by_disturbance`).
A metric that does not exist for a controller (no DOB) does not rank it; a
time that was never reached (settling, recovery, rise: ``None``) is worse
than any value. A best needs two ranked controllers to compare (None
otherwise). Ties are all best; :attr:`Ranking.best` names the first in the
study's order. The excluded rows keep their numbers; :attr:`Ranking.excluded`
says why they are not ranked. ``results.json`` records the three
(``simulation.best``, ``best_by_disturbance``, ``not_ranked``); the text, HTML
and PDF tables mark the same cells.

Examples
--------
>>> worst = {"A": {"iae": 0.5, "tv_rate_u": 0.2}, "B": {"iae": 0.4, "tv_rate_u": 900.0},
...          "C": {"iae": 0.3, "tv_rate_u": 0.3}, "D": {"iae": 0.6, "tv_rate_u": 0.1}}
>>> r = rank(worst, {"A": "certified", "B": "not_certified", "C": "counterexample", "D": "continuous_only"},
...          metrics=("iae",))
>>> r.best, [name for name, _ in r.excluded]
((('iae', 'A'),), ['B', 'C'])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from design.simulation.metrics import CHATTER_RATE, SIGNED, chatters

__all__ = ["RANKED", "NONE_IS_WORST", "Ranking", "rank", "worst_over", "exclusion", "best_values", "is_best",
           "study_ranking"]

#: The metrics ranked (lower is better), in table order. Not ranked: ``tv_rate_u`` and ``hf_share_u`` (the
#: chattering diagnostics that decide who is ranked) and ``dob_lag_rms`` (the observer's own error, not the
#: loop's performance, and absent without a DOB).
RANKED = ("iae", "ise", "itae", "itse", "overshoot", "rise_time", "settling_time", "error_before_disturbance",
          "final_error", "peak_u", "energy_u", "tv_u", "peak_dev", "recovery_time")

#: Metrics for which None means "never within the window" (worse than any value), not "does not apply".
NONE_IS_WORST = frozenset({"settling_time", "recovery_time", "rise_time"})


@dataclass(frozen=True, slots=True)
class Ranking:
    """The best controller per metric, and the controllers left out of the ranking.

    Attributes
    ----------
    best : tuple of (str, str or None)
        Per :data:`RANKED` metric, the best controller over all disturbances
        (None: fewer than two ranked controllers have the metric, or none
        reached it).
    by_disturbance : tuple of (str, tuple of (str, str or None))
        The same per disturbance, in the order first met.
    excluded : tuple of (str, str)
        ``(controller, reason)``: refuted, chattering or both, in the study's order.
    """

    best: tuple[tuple[str, str | None], ...]
    by_disturbance: tuple[tuple[str, tuple[tuple[str, str | None], ...]], ...] = ()
    excluded: tuple[tuple[str, str], ...] = ()

    def to_json(self) -> dict:
        """``{"best": {metric: name or None}, "best_by_disturbance": {disturbance: {…}},
        "not_ranked": {name: reason}}``."""
        return {"best": dict(self.best), "best_by_disturbance": {d: dict(b) for d, b in self.by_disturbance},
                "not_ranked": dict(self.excluded)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "Ranking":
        """Read :meth:`to_json`'s data (a results file without it: nothing ranked, nothing excluded).

        Parameters
        ----------
        data : mapping
            ``results.json``'s ``simulation`` object.
        """
        return cls(tuple((k, v) for k, v in (data.get("best") or {}).items()),
                   tuple((d, tuple(b.items())) for d, b in (data.get("best_by_disturbance") or {}).items()),
                   tuple((k, v) for k, v in (data.get("not_ranked") or {}).items()))


def _comparable(metric: str, value: float | None) -> float | None:
    if value is None:
        return float("inf") if metric in NONE_IS_WORST else None
    return abs(value) if metric in SIGNED else value


def worst_over(records: Iterable[Mapping[str, float | None]], metrics: Iterable[str]) -> dict[str, float | None]:
    """The worst of several worst cases (one controller under several disturbances), metric by metric.

    Largest value (of ``|value|`` for the signed errors); a time that was never
    reached (None, :data:`NONE_IS_WORST`) wins; a metric that does not apply
    (None otherwise) is ignored.

    Parameters
    ----------
    records : iterable of mapping
        Metric name → worst-case value.
    metrics : iterable of str
    """
    records = list(records)
    out: dict[str, float | None] = {}
    for m in metrics:
        values = [_comparable(m, r.get(m)) for r in records]
        values = [v for v in values if v is not None]
        worst = max(values) if values else None
        out[m] = None if worst == float("inf") else worst
    return out


def exclusion(status: str | None, row: Mapping[str, Any] | None, tv_rate: float | None) -> str | None:
    """Why a controller is not ranked (None: it is ranked).

    Parameters
    ----------
    status : str or None
        Its :class:`reports.run.verify.Status` value (None: not verified).
    row : mapping or None
        Its ``verify --json`` row (which loop the counterexample is to).
    tv_rate : float or None
        Its worst ``tv_rate_u`` [1/s].
    """
    reasons = []
    if status == "counterexample":
        row = row or {}
        digital = row.get("digital") or {}
        continuous = row.get("continuous") or {}
        if continuous.get("verdict") == "counterexample" or (not digital and row.get("verdict") == "counterexample"):
            reasons.append("refuted: a plant of the box makes the continuous-time loop unstable")
        else:
            reasons.append(f"refuted: a plant of the box makes the {digital.get('scope', 'digital loop')} unstable")
    if chatters(tv_rate):
        reasons.append(f"chatters: TV(u)/(T·max|u|) = {tv_rate:.3g} /s, above {CHATTER_RATE:g} /s")
    return "; ".join(reasons) or None


def best_values(worst: Mapping[str, Mapping[str, float | None]], ranked: Iterable[str],
                metrics: Iterable[str] = RANKED) -> tuple[tuple[str, float | None], ...]:
    """The best (smallest comparable) value of each metric among the ranked controllers; None: fewer than two have
    it, or none reached it.

    Parameters
    ----------
    worst : mapping
        Controller → metric → worst-case value.
    ranked : iterable of str
        The controllers ranked.
    metrics : iterable of str
    """
    ranked = [c for c in ranked if c in worst]
    out = []
    for m in metrics:
        values = [_comparable(m, worst[c].get(m)) for c in ranked]
        values = [v for v in values if v is not None]
        finite = [v for v in values if v != float("inf")]
        out.append((m, min(finite) if len(values) >= 2 and finite else None))  # best of one: no comparison
    return tuple(out)


def is_best(metric: str, value: float | None, best: float | None) -> bool:
    """Whether a worst-case ``value`` equals the ``best`` of :func:`best_values` (a tie counts)."""
    v = _comparable(metric, value)
    return best is not None and v is not None and v == best


def _best_names(worst, ranked, metrics) -> tuple[tuple[str, str | None], ...]:
    out = []
    for m, best in best_values(worst, ranked, metrics):
        out.append((m, next((c for c in ranked if c in worst and is_best(m, worst[c].get(m), best)), None)))
    return tuple(out)


def rank(worst: Mapping[str, Mapping[str, float | None]], statuses: Mapping[str, str | None], *,
         rows: Mapping[str, Mapping[str, Any]] | None = None, metrics: Iterable[str] = RANKED,
         by_disturbance: Mapping[str, Mapping[str, Mapping[str, float | None]]] | None = None) -> Ranking:
    """The ranking of a study's controllers (see the module docstring).

    Parameters
    ----------
    worst : mapping
        Controller → metric → worst case over the vertex plants and the
        disturbances (:func:`worst_over`), with ``tv_rate_u``; in the study's order.
    statuses : mapping
        Controller → :class:`reports.run.verify.Status` value.
    rows : mapping, optional
        Controller → ``verify --json`` row (names the refuted loop).
    metrics : iterable of str
        The metrics ranked (default :data:`RANKED`).
    by_disturbance : mapping, optional
        Disturbance → controller → metric → worst case over the vertex plants.

    Returns
    -------
    Ranking
    """
    metrics = tuple(metrics)
    rows = rows or {}
    excluded = []
    for c in worst:
        why = exclusion(statuses.get(c), rows.get(c), worst[c].get("tv_rate_u"))
        if why is not None:
            excluded.append((c, why))
    out = {c for c, _ in excluded}
    ranked = [c for c in worst if c not in out]
    per = tuple((d, _best_names(w, [c for c in w if c not in out], metrics)) for d, w in (by_disturbance or {}).items())
    return Ranking(_best_names(worst, ranked, metrics), per, tuple(excluded))


def study_ranking(worst_case: Iterable[Any], controllers: Iterable[Any]) -> Ranking:
    """The ranking of a study from its worst cases and its verification rows.

    Parameters
    ----------
    worst_case : iterable of reports.result.simulation_result.WorstCase
        Per controller × disturbance.
    controllers : iterable of reports.result.study_result.ControllerResult
        The verification, in the study's order.
    """
    controllers = list(controllers)
    order = {c.name: i for i, c in enumerate(controllers)}
    per_controller: dict[str, list] = {}
    per_dist: dict[str, dict[str, dict]] = {}
    for w in worst_case:
        values = dict(w.worst)
        per_controller.setdefault(w.controller, []).append(values)
        per_dist.setdefault(w.disturbance, {})[w.controller] = values
    names = sorted(per_controller, key=lambda n: order.get(n, len(order)))
    keys = tuple(RANKED) + ("tv_rate_u",)
    worst = {n: worst_over(per_controller[n], keys) for n in names}
    per_dist = {d: {n: w[n] for n in sorted(w, key=lambda n: order.get(n, len(order)))} for d, w in per_dist.items()}
    return rank(worst, {c.name: c.status for c in controllers}, rows={c.name: c.row for c in controllers},
                by_disturbance=per_dist)
