"""A search of the coefficient box's interior for the plants that maximize time-domain metrics.

The frequency-domain extremes of an interval family lie on its Kharitonov
segments, but a time-domain metric (ITAE, overshoot, peak of ``|u|``, total
variation of u) is a nonlinear function of the plant's coefficients: its
worst case over the box may lie at an interior point, above every vertex's.
:func:`search_interior` looks for it, for every run template (one controller
strategy × disturbance) and every searched metric at once:

1. **space-filling samples** — a seeded Latin hypercube of ``samples`` points
   of the normalized box ``[0, 1]^k`` (``k`` the coefficients whose interval
   is not a point); every template runs on the same sample plants (common
   random numbers);
2. **local maximization** — ``rounds`` rounds of a batched pattern search:
   probes ``x ± δ·d`` along ``directions`` seeded orthonormal directions
   (the coordinate axes when ``directions >= k``; the same for every case),
   projected onto the box, around each case's current point ``x`` — at most
   ``probes`` plants a round, around the points the most cases share; a case
   takes the best run of its template that raises its metric, otherwise its
   step ``δ`` (first 1/4 of the box) is halved. The first round starts at each
   case's worst vertex and is simulated in the samples' call; every later
   round starts from the best of everything so far — the worst vertex, the
   best sample, the best probe — one call each.

Every template runs on every sample and probe plant (common random numbers):
the cost of a ``simulate`` call is mostly per sample step and per distinct
plant, far less per run, and every run of a template counts for each of its
metrics.

It is a search, not a bound: the worst value found is a **lower bound on the
true worst case** over the box (it is the metric of a plant in the box), and
never below the vertex worst, which is where the search starts. A run whose
metric is not finite (a closed loop that diverged) is counted in
:attr:`InteriorSearch.non_finite` and never taken as a worst case; stability
over the box is the verifier's to decide. Everything is deterministic given
the seed.

Examples
--------
>>> from design.control import PID, Strategy
>>> from design.plant.interval_plant import IntervalPlant
>>> family = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [0.5, 1.5], [1, 1]])
>>> run = Run(family.nominal(), Strategy(PID(kp=1, ki=0.5, n=100)), labels=(("controller", "PI"),))
>>> found = search_interior(family, [run], horizon=2.0, sample_time=0.01, samples=4, rounds=2)
>>> [(c.metric, c.value >= c.vertex_value) for c in found.cases]
[('itae', True), ('overshoot', True), ('peak_u', True), ('tv_u', True)]
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.transfer import TransferFunction
from .batch import Run
from .metrics import row_blocks, trapezoid
from .simulate import simulate

__all__ = ["SEARCHED", "SEARCHABLE", "BoxPlant", "WorstFound", "InteriorSearch", "box_coordinates",
           "box_plant", "latin_hypercube", "searched_metrics", "search_interior"]

#: The metrics searched by default (names of :data:`design.simulation.metrics.METRICS`).
SEARCHED = ("itae", "overshoot", "peak_u", "tv_u")

#: The metrics :func:`searched_metrics` computes, with the formulas of
#: :func:`design.simulation.metrics.compute_metrics`.
SEARCHABLE = ("iae", "ise", "itae", "itse", "overshoot", "peak_u", "energy_u", "tv_u")

_INITIAL_STEP = 0.25  # the pattern's first step, in normalized box coordinates


@dataclass(frozen=True, slots=True)
class BoxPlant:
    """A member of the family: its coefficients and where it lies in the normalized box.

    Attributes
    ----------
    num, den : tuple of float
        Coefficients, descending powers of s.
    coordinates : tuple of float
        ``(c − lower)/(upper − lower)`` in ``[0, 1]`` of each coefficient whose
        interval is not a point, in :func:`box_coordinates` order.
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    coordinates: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class WorstFound:
    """The worst plant found for one run template and one metric.

    Attributes
    ----------
    labels : tuple of (key, value) pairs
        The template run's labels (controller, disturbance, ...).
    metric : str
    value : float
        The largest value found: a lower bound on the worst case over the box
        (NaN when no run of the template had a finite value).
    plant : BoxPlant
        Where it was found (the worst vertex itself when nothing beat it).
    vertex_value : float
        The worst value over the Kharitonov vertex plants.
    vertex_label : str
        That vertex's label (``"N:K1/D:K2"``); empty when no vertex had a finite value.
    improved : bool
        ``value > vertex_value``: an interior (or other) box plant is worse than every vertex.
    """

    labels: tuple
    metric: str
    value: float
    plant: BoxPlant
    vertex_value: float
    vertex_label: str
    improved: bool

    def describe(self) -> dict:
        """The template's labels as a dict."""
        return dict(self.labels)


@dataclass(frozen=True, slots=True)
class InteriorSearch:
    """Result of :func:`search_interior`.

    Attributes
    ----------
    cases : tuple of WorstFound
        Per template (in the order given) and metric (in ``metrics`` order).
    metrics : tuple of str
    coordinates : tuple of str
        The names of the box coordinates (``"num[0]"``, ``"den[2]"``, descending powers).
    samples, rounds, directions, seed : int
        The settings used.
    probes : int or None
        The probe plants per round at most (None: no limit).
    simulations : int
        ``simulate`` calls made: the vertices when not given, the samples with the first round, one per
        further round.
    runs : int
        Runs simulated over all calls.
    non_finite : int
        Runs with a metric that was not finite (ignored as worst cases).
    wall_time : float
        Seconds spent.
    """

    cases: tuple[WorstFound, ...]
    metrics: tuple[str, ...]
    coordinates: tuple[str, ...]
    samples: int
    rounds: int
    directions: int
    seed: int
    probes: int | None
    simulations: int
    runs: int
    non_finite: int
    wall_time: float

    def case(self, metric: str, **labels) -> WorstFound:
        """The one case of ``metric`` whose template has the label values given as keywords
        (``controller="PID"``).

        Parameters
        ----------
        metric : str

        Raises
        ------
        DesignError
            Naming ``labels`` when no case or more than one matches.
        """
        found = [c for c in self.cases if c.metric == metric
                 and all(c.describe().get(k) == v for k, v in labels.items())]
        if len(found) != 1:
            raise DesignError("labels", f"{len(found)} cases of {metric!r} match {labels!r}; exactly one must")
        return found[0]


def box_coordinates(family: IntervalPlant) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]:
    """The coordinates of a family's coefficient box.

    Parameters
    ----------
    family : IntervalPlant

    Returns
    -------
    names : tuple of str
        ``"num[i]"``/``"den[i]"`` of every coefficient whose interval is not a point.
    lower, upper : ndarray
        All bounds as floats, numerator then denominator (descending powers).
    free : ndarray of int
        The indices into ``lower``/``upper`` of the named coordinates.

    Examples
    --------
    >>> names, lo, hi, free = box_coordinates(IntervalPlant.from_bounds([[2, 2]], [[1, 1], [3, 5]]))
    >>> names, free.tolist()
    (('den[1]',), [2])
    """
    lo = np.concatenate([family.num.lower_float(), family.den.lower_float()])
    hi = np.concatenate([family.num.upper_float(), family.den.upper_float()])
    n_num = len(family.num.lower)
    labels = [f"num[{i}]" for i in range(n_num)] + [f"den[{i}]" for i in range(len(family.den.lower))]
    free = np.nonzero(hi > lo)[0]
    return tuple(labels[i] for i in free), lo, hi, free


def box_plant(family: IntervalPlant, x: Sequence[float]) -> BoxPlant:
    """The member at normalized coordinates ``x`` in ``[0, 1]^k`` (:func:`box_coordinates` order).

    Parameters
    ----------
    family : IntervalPlant
    x : sequence of float
        One number in ``[0, 1]`` per free coordinate.

    Examples
    --------
    >>> box_plant(IntervalPlant.from_bounds([[2, 2]], [[1, 1], [3, 5]]), [0.25]).den
    (1.0, 3.5)
    """
    names, lo, hi, free = box_coordinates(family)
    x = np.asarray(x, dtype=float)
    if x.shape != (len(names),) or not np.all((x >= 0) & (x <= 1)):
        raise DesignError("x", f"must be {len(names)} numbers in [0, 1] ({', '.join(names)}), got {x.tolist()}")
    c = lo.copy()
    c[free] = lo[free] + x * (hi[free] - lo[free])
    c[free] = np.where(x == 1, hi[free], c[free])  # the upper bound exactly, not lo + (hi − lo)
    n_num = len(family.num.lower)
    return BoxPlant(tuple(float(v) for v in c[:n_num]), tuple(float(v) for v in c[n_num:]),
                    tuple(float(v) for v in x))


def latin_hypercube(n: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points of ``[0, 1]^k``, one in each of ``n`` equal strata of every coordinate.

    Parameters
    ----------
    n, k : int
        Points and dimensions (>= 0).
    rng : numpy.random.Generator
        The caller's seeded generator.

    Examples
    --------
    >>> pts = latin_hypercube(4, 2, np.random.default_rng(0))
    >>> sorted(np.floor(pts[:, 0] * 4).astype(int).tolist())
    [0, 1, 2, 3]
    """
    strata = np.argsort(rng.random((k, n)), axis=1).T  # (n, k): a permutation of 0..n−1 per coordinate
    return (strata + rng.random((n, k))) / max(n, 1)


def _onset(run: Run, horizon: float) -> float:
    """The first disturbance onset in ``(0, horizon)`` (as :func:`design.simulation.metrics.compute_metrics`
    finds it), ``inf`` without one."""
    if run.disturbance is None:
        return math.inf
    ts = [round(t, 12) for _, t in run.disturbance.breakpoints(horizon) if 0 < t < horizon]
    return min(ts) if ts else math.inf


def searched_metrics(traj, metrics: Sequence[str] = SEARCHED) -> np.ndarray:
    """The searchable metrics of every run of a batch, vectorized, ``(runs, len(metrics))``.

    The formulas are :func:`design.simulation.metrics.compute_metrics`' (the
    overshoot over the window before the first disturbance onset, NaN for a
    zero reference), without the metrics that need the whole table.

    Parameters
    ----------
    traj : design.simulation.simulate.Trajectories
        With ``y`` and ``u`` recorded.
    metrics : sequence of str
        Names from :data:`SEARCHABLE`.
    """
    for name in metrics:
        if name not in SEARCHABLE:
            raise DesignError("metrics", f"unknown or unsearchable metric {name!r}; allowed: {', '.join(SEARCHABLE)}")
    if traj.y is None or traj.u is None:
        raise DesignError("traj", "the search needs the signals 'y' and 'u'; simulate with record including them")
    t = np.asarray(traj.time)
    y, u = np.asarray(traj.y), np.asarray(traj.u)
    ref = traj.reference
    out = np.full((len(traj.runs), len(metrics)), np.nan)
    if not traj.runs:
        return out
    if any(name == "overshoot" for name in metrics):
        onsets = np.array([_onset(r, traj.horizon) for r in traj.runs])
        end = np.maximum(np.searchsorted(t, onsets, side="left"), 2)
    # a block of runs at a time, as compute_metrics: the same operations per run (so the same floats) on
    # temporaries that stay in the cache
    with np.errstate(invalid="ignore", over="ignore"):
        for rows in row_blocks(len(traj.runs), t.size):
            e, ub, yb, rb = ref[rows, None] - y[rows], u[rows], y[rows], ref[rows]
            for j, name in enumerate(metrics):
                if name == "iae":
                    out[rows, j] = trapezoid(np.abs(e), t)
                elif name == "ise":
                    out[rows, j] = trapezoid(e * e, t)
                elif name == "itae":
                    out[rows, j] = trapezoid(t * np.abs(e), t)
                elif name == "itse":
                    out[rows, j] = trapezoid(t * e * e, t)
                elif name == "peak_u":
                    out[rows, j] = np.abs(ub).max(axis=1)
                elif name == "energy_u":
                    out[rows, j] = trapezoid(ub * ub, t)
                elif name == "tv_u":
                    out[rows, j] = np.abs(np.diff(ub, axis=1)).sum(axis=1)
                else:  # overshoot, before the first onset (at least two samples, as compute_metrics)
                    window = np.arange(t.size)[None, :] < end[rows, None]
                    sgn = np.where(rb >= 0, 1.0, -1.0)[:, None]
                    peak = np.where(window, sgn * yb, -np.inf).max(axis=1)
                    scale = np.abs(rb)
                    safe = np.where(scale > 0, scale, 1.0)
                    out[rows, j] = np.where(scale > 0, 100.0 * np.maximum(0.0, peak - scale) / safe, np.nan)
    return out


def _directions(k: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` orthonormal directions of ``R^k`` (the axes when ``count >= k``), rows."""
    if count >= k:
        return np.eye(k)
    q, _ = np.linalg.qr(rng.standard_normal((k, count)))
    return q.T


def search_interior(family: IntervalPlant, templates: Sequence[Run], *, horizon: float, sample_time: float = 1e-3,
                    metrics: Sequence[str] = SEARCHED, samples: int = 8, rounds: int = 3,
                    directions: int | None = None, probes: int | None = None, seed: int = 0,
                    vertex_values: np.ndarray | None = None, memory_budget: int | None = None) -> InteriorSearch:
    """Search the coefficient box for the plants that maximize each metric (see the module docstring).

    Parameters
    ----------
    family : IntervalPlant
        The box searched; its Kharitonov vertex plants are the reference.
    templates : sequence of Run
        One per controller strategy × disturbance: everything but the plant
        (which is replaced by each candidate) — strategy, disturbance,
        reference, noise, the sliding laws' model, labels.
    horizon, sample_time : float
        As :func:`design.simulation.simulate.simulate` [s].
    metrics : sequence of str
        The metrics maximized, from :data:`SEARCHABLE` (default :data:`SEARCHED`).
    samples : int
        Latin-hypercube sample plants (>= 0), shared by every template.
    rounds : int
        Rounds of the pattern search (>= 0).
    directions : int, optional
        Probe directions per round (each probed both ways, >= 1); default the
        box's dimension ``k`` (the coordinate axes: a compass search).
    probes : int, optional
        Probe plants per round at most (>= 1), taken around the starts that
        the most cases share; default no limit (every case's probes).
    seed : int
        Seed of the samples and directions (>= 0).
    vertex_values : ndarray (templates, vertices, metrics), optional
        The metrics of every template on every vertex plant of
        ``family.vertices()``, when the caller has simulated them; simulated
        here otherwise.
    memory_budget : int, optional
        Bytes each ``simulate`` call may take (its default otherwise).

    Returns
    -------
    InteriorSearch

    Raises
    ------
    DesignError
        A bad setting (naming it), a template that is not a Run, ``vertex_values`` of the wrong shape, or
        what :func:`design.simulation.simulate.simulate` refuses.
    """
    t_start = _time.perf_counter()
    if not isinstance(family, IntervalPlant):
        raise DesignError("family", f"must be a design.plant.interval_plant.IntervalPlant, got {type(family).__name__}")
    templates = tuple(templates)
    for i, r in enumerate(templates):
        if not isinstance(r, Run):
            raise DesignError(f"templates[{i}]", f"must be a design.simulation.simulate.Run, got {type(r).__name__}")
    metrics = tuple(metrics)
    if not metrics or len(set(metrics)) != len(metrics) or any(m not in SEARCHABLE for m in metrics):
        raise DesignError("metrics", f"must be distinct names from {', '.join(SEARCHABLE)}, got {list(metrics)}")
    for name, value in (("samples", samples), ("rounds", rounds), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise DesignError(name, f"must be an integer >= 0, got {value!r}")
    names, lo, hi, free = box_coordinates(family)
    k = len(names)
    if directions is None:
        directions = max(k, 1)
    if isinstance(directions, bool) or not isinstance(directions, (int, np.integer)) or directions < 1:
        raise DesignError("directions", f"must be an integer >= 1, got {directions!r}")
    if probes is not None and (isinstance(probes, bool) or not isinstance(probes, (int, np.integer)) or probes < 1):
        raise DesignError("probes", f"must be an integer >= 1 or None, got {probes!r}")
    vertices = family.vertices()
    T, M, V = len(templates), len(metrics), len(vertices)
    rng = np.random.default_rng(seed)
    counters = {"simulations": 0, "runs": 0, "non_finite": 0}

    def evaluate(pairs: list[tuple[int, TransferFunction]]) -> np.ndarray:
        """The metrics of template ``t`` on each plant, one ``simulate`` call: ``(len(pairs), M)``."""
        if not pairs:
            return np.zeros((0, M))
        runs = [replace(templates[t], plant=p) for t, p in pairs]
        traj = simulate(runs, horizon=horizon, sample_time=sample_time, record=("y", "u"),
                        memory_budget=memory_budget)
        vals = searched_metrics(traj, metrics)[np.argsort(traj.input_index)]  # back to the order given
        counters["simulations"] += 1
        counters["runs"] += len(runs)
        bad = ~np.isfinite(vals)
        counters["non_finite"] += int(np.any(bad & ~_nan_by_definition(runs, metrics), axis=1).sum())
        return vals

    # ---- the vertices: the reference and the first start
    if vertex_values is None:
        vv = evaluate([(t, v.tf) for t in range(T) for v in vertices]).reshape(T, V, M)
    else:
        vv = np.asarray(vertex_values, dtype=float)
        if vv.shape != (T, V, M):
            raise DesignError("vertex_values", f"must have the shape (templates, vertices, metrics) = {(T, V, M)}, "
                                               f"got {vv.shape}")
    vx = np.array([_vertex_coordinates(family, v.tf, lo, hi, free) for v in vertices]).reshape(V, k)
    finite_v = np.where(np.isfinite(vv), vv, -np.inf)
    best_v = finite_v.argmax(axis=1)  # (T, M)
    vertex_value = np.take_along_axis(finite_v, best_v[:, None, :], axis=1)[:, 0, :]
    x = vx[best_v]  # (T, M, k): each case's current point
    f = vertex_value.copy()
    vertex_f = vertex_value.copy()

    def absorb(points: np.ndarray, owner: np.ndarray, vals: np.ndarray) -> np.ndarray:
        """Take, per case, the best of the evaluated runs of its template; True where a case improved."""
        improved = np.zeros((T, M), dtype=bool)
        vals = np.where(np.isfinite(vals), vals, -np.inf)
        for t in range(T):
            rows = np.nonzero(owner == t)[0]
            if rows.size == 0:
                continue
            j = rows[vals[rows].argmax(axis=0)]  # (M,)
            best = vals[j, np.arange(M)]
            up = best > f[t]
            f[t, up] = best[up]
            x[t, up] = points[j[up]]
            improved[t] = up
        return improved

    cache: dict = {}

    def plant_at(point: np.ndarray) -> TransferFunction:
        key = point.tobytes()
        if key not in cache:
            bp = box_plant(family, point)
            cache[key] = TransferFunction(list(bp.num), list(bp.den))
        return cache[key]

    def probe_points(dirs: np.ndarray) -> list[np.ndarray]:
        """The round's probe plants ``x ± δ·d``, projected onto the box, around the distinct starts ``(x, δ)``
        of the cases, the starts shared by the most cases first, at most ``probes`` plants."""
        starts: dict = {}
        for t in range(T):
            for m in range(M):
                key = (x[t, m].tobytes(), float(step[t, m]))
                starts.setdefault(key, [x[t, m], step[t, m], 0])[2] += 1
        ranked = sorted(starts.values(), key=lambda s: -s[2])  # stable: ties in case order
        seen: set = set()
        out = []
        for x0, delta, _ in ranked:
            for d in dirs:
                for sign in (1.0, -1.0):
                    p = np.clip(x0 + sign * delta * d, 0.0, 1.0)
                    if np.array_equal(p, x0) or p.tobytes() in seen:
                        continue  # projected back onto its start, or probed already
                    if probes is not None and len(out) >= probes:
                        return out
                    seen.add(p.tobytes())
                    out.append(p)
        return out

    # ---- one call: the space-filling samples and the first round's probes around the worst vertices, then a
    # call per further round; every template runs on every plant (common random numbers: the cost of a call
    # grows with its distinct plants, far less with the runs on each)
    step = np.full((T, M), _INITIAL_STEP)
    points = list(latin_hypercube(int(samples), k, rng)) if k else []
    for r in range(max(int(rounds), 1) if k else 0):
        if r < rounds:
            points += probe_points(_directions(k, int(directions), rng))
        if not points:
            break
        vals = evaluate([(t, plant_at(p)) for p in points for t in range(T)])
        up = absorb(np.repeat(np.array(points), T, axis=0), np.tile(np.arange(T), len(points)), vals)
        step = np.where(up, step, step / 2)
        points = []

    cases = []
    for t in range(T):
        for m in range(M):
            value = float(f[t, m]) if np.isfinite(f[t, m]) else math.nan
            v_value = float(vertex_f[t, m]) if np.isfinite(vertex_f[t, m]) else math.nan
            label = vertices[best_v[t, m]].label if np.isfinite(vertex_f[t, m]) else ""
            cases.append(WorstFound(templates[t].labels, metrics[m], value, box_plant(family, x[t, m]),
                                    v_value, label, bool(value > v_value)))
    return InteriorSearch(tuple(cases), metrics, names, int(samples), int(rounds), int(directions), int(seed),
                          None if probes is None else int(probes), counters["simulations"], counters["runs"],
                          counters["non_finite"], _time.perf_counter() - t_start)


def _nan_by_definition(runs: Sequence[Run], metrics: Sequence[str]) -> np.ndarray:
    """Where a metric is NaN by definition (the overshoot of a zero reference), not because a run diverged."""
    out = np.zeros((len(runs), len(metrics)), dtype=bool)
    if "overshoot" in metrics:
        out[:, list(metrics).index("overshoot")] = [r.reference == 0 for r in runs]
    return out


def _vertex_coordinates(family: IntervalPlant, tf: TransferFunction, lo, hi, free) -> np.ndarray:
    """A vertex plant's normalized coordinates (each 0 or 1)."""
    c = np.array([float(v) for v in family.num.padded(tf.num) + family.den.padded(tf.den)])
    return np.where(c[free] == hi[free], 1.0, 0.0)
