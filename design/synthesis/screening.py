"""Screened multistart: which starts the minimax synthesis solves from.

:func:`screen` scores many candidate gain vectors cheaply and returns them
ranked, so IPOPT is started from the best few, not from a handful of random
points near one rule of thumb:

- a seeded **space-filling design** over the declared bounds
  (:func:`space_filling`: a Latin hypercube, each entry mapped
  log-uniformly when its bounds span two decades or more — a lower bound of 0
  then counts from ``upper·1e-4`` — else uniformly), plus the **classical
  start** (:mod:`design.synthesis.warm_start`) and the **nominal-optimal
  start** (the best candidate on the nominal plant alone, refined there by
  the compass search of the polish for linear loops);
- each scored on every vertex plant and disturbance by the synthesis cost:
  for linear loops by the closed form of :mod:`design.synthesis.closed_form`,
  for the sliding laws by one batched :func:`design.simulation.simulate.simulate`
  call (all candidates × plants × disturbances), at the optimization's sample time;
- ranked feasible first (stable on every run, limits met, the gain
  constraints met), then by worst cost; :func:`pick_starts` takes the best
  ``starts``, skipping a candidate within :data:`MIN_SEPARATION` (in the mapped
  unit cube) of one taken, so the solved starts are distinct basins where possible, and
  always solving from the classical start;
- after the solves (linear loops), :func:`hop_start` runs the same compass
  search from the best optimum: a neighbouring basin it finds better is
  solved from too (``SynthesisOptions.hops`` times at most).

:func:`vertex_stability` decides the continuous closed loop of every vertex
plant exactly (the Routh array in rationals of the exact decimal gains and
the plant's exact coefficients) and gives the largest real part of the
roots, for the one-line verdict when no gain found stabilizes the family (the bounds as a whole:
:mod:`design.synthesis.infeasibility`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

import numpy as np

from design.control.linear import PID
from design.control.values import Strategy
from .closed_form import closed_form_loop, closed_form_reason
from .laws_of import exact_gains, gain_values
from .stability import Poly, characteristic, pid_polynomials, routh_column

__all__ = ["Screening", "space_filling", "screen", "pick_starts", "hop_start", "vertex_stability", "REACHED_TOL",
           "MIN_SEPARATION", "LOG_SPAN", "JOIN_TOL"]

#: A solved start *reached the best value* when its worst cost is within this relative tolerance of the best.
REACHED_TOL = 1e-3
#: Two candidates closer than this (max-norm in the mapped unit cube) are one basin for :func:`pick_starts`.
MIN_SEPARATION = 0.05
#: Bounds spanning at least this ratio are sampled log-uniformly.
LOG_SPAN = 100.0
#: A start *joins* an earlier start's optimum of the same round when an IPOPT iterate is within this of it,
#: relative to max(1, |value|), in every scaled gain and in the epigraph variable (the worst cost): it is
#: stopped there. Measured on the shipped PID + DOB: its second and third starts come within 1e-4 at
#: iterations 9 and 20 of 23 and 25, then only wander in the last digits.
JOIN_TOL = 1e-4


@dataclass(frozen=True)
class Screening:
    """What the screened multistart did (a field of :class:`~design.synthesis.minimax.Synthesis`).

    Attributes
    ----------
    design : str
        How the candidates were drawn.
    scorer : str
        ``"closed form"`` or ``"batch simulation"``.
    points : int
        Candidates scored (space-filling, classical, nominal-optimal).
    scores : tuple of float
        Worst cost of each candidate, ranked best first (``inf``: unstable or a limit violated).
    feasible : int
        Candidates meeting every constraint.
    origins : tuple of str
        Where each solved start came from (``"classical"``, ``"nominal-optimal"``, ``"lhs 12"``,
        ``"polished lhs 3"``, ``"hop 1"``).
    solved : tuple of float
        The worst cost IPOPT reached from each solved start (``inf``: not feasible), in start order.
    reached_best : int
        Solved starts within :attr:`tolerance` (relative) of the best solved worst cost.
    tolerance : float
    seconds : float
        Wall time of the screening.
    stable : int
        Candidates whose digital loop is stable on every run (linear loops; -1 when not known).
    least_unstable : tuple of tuple of float
        With no stable candidate: the (up to 5) candidates of least spectral radius.
    joined : tuple of (int, int, int)
        ``(start, earlier start, iteration)``, numbered from 1 in :attr:`origins`' order: a start whose
        IPOPT iterate came within :data:`JOIN_TOL` of an earlier start's optimum of the same round, and
        was stopped there (it would converge to it); its solved value is that optimum's.
    """

    design: str
    scorer: str
    points: int
    scores: tuple
    feasible: int
    origins: tuple = ()
    solved: tuple = ()
    reached_best: int = 0
    tolerance: float = REACHED_TOL
    seconds: float = 0.0
    stable: int = -1
    least_unstable: tuple = ()
    joined: tuple = ()

    def with_solved(self, solved) -> "Screening":
        """A copy with the solved starts' worst costs and :attr:`reached_best` counted."""
        solved = tuple(float(v) for v in solved)
        finite = [v for v in solved if math.isfinite(v)]
        best = min(finite) if finite else math.inf
        reached = sum(1 for v in finite if v <= best * (1 + self.tolerance) + 1e-300)
        return dataclasses.replace(self, solved=solved, reached_best=reached)

    def as_dict(self) -> dict:
        """Plain JSON-ready fields (``inf`` as None)."""
        def num(v):
            return float(v) if math.isfinite(v) else None
        return {"design": self.design, "scorer": self.scorer, "points": self.points, "feasible": self.feasible,
                "best_scores": [num(v) for v in self.scores[:10]], "origins": list(self.origins),
                "solved": [num(v) for v in self.solved], "reached_best": self.reached_best,
                "tolerance": self.tolerance, "seconds": self.seconds, "stable": self.stable,
                "joined": [list(j) for j in self.joined]}


def _unit_maps(entries):
    """Per entry ``(lo, hi, log)``: the interval sampled and whether log-uniformly."""
    out = []
    for e in entries:
        lo, hi = float(e.free.lower), float(e.free.upper)
        base = lo if lo > 0 else hi * 1e-4
        log = hi > 0 and base > 0 and hi / base >= LOG_SPAN
        out.append((base if log else lo, hi, log))
    return out


def to_unit(entries, X: np.ndarray) -> np.ndarray:
    """Points in gain space to the unit cube of :func:`space_filling` (clipped)."""
    X = np.atleast_2d(X)
    U = np.empty_like(X, dtype=float)
    for i, (lo, hi, log) in enumerate(_unit_maps(entries)):
        if hi == lo:
            U[:, i] = 0.0
        elif log:
            U[:, i] = (np.log(np.maximum(X[:, i], lo)) - math.log(lo)) / (math.log(hi) - math.log(lo))
        else:
            U[:, i] = (X[:, i] - lo) / (hi - lo)
    return np.clip(U, 0.0, 1.0)


def from_unit(entries, U: np.ndarray) -> np.ndarray:
    """The inverse of :func:`to_unit`: unit-cube points to gains, inside the bounds."""
    U = np.atleast_2d(U)
    X = np.empty_like(U, dtype=float)
    for i, (lo, hi, log) in enumerate(_unit_maps(entries)):
        X[:, i] = np.exp(math.log(lo) + U[:, i] * (math.log(hi) - math.log(lo))) if log else lo + U[:, i] * (hi - lo)
        X[:, i] = np.clip(X[:, i], float(entries[i].free.lower), float(entries[i].free.upper))
    return X


def space_filling(entries, count: int, seed: int) -> np.ndarray:
    """``count`` seeded Latin-hypercube points over the entries' bounds (log-uniform where they span decades).

    Each axis of the unit cube is cut into ``count`` equal strata and every stratum holds exactly one
    point (a random permutation per axis, uniform within the stratum; ``numpy.random.default_rng(seed)``).

    Examples
    --------
    >>> from design.control.gains import FreeGain
    >>> from design.synthesis.laws_of import Entry
    >>> X = space_filling([Entry("kp", None, FreeGain(0, 50)), Entry("ki", None, FreeGain(1, 2))], 8, 0)
    >>> X.shape, bool(X[:, 0].min() >= 50e-4), bool(np.all((X[:, 1] >= 1) & (X[:, 1] <= 2)))
    ((8, 2), True, True)
    """
    if count <= 0:
        return np.zeros((0, len(entries)))
    rng = np.random.default_rng(seed)
    n = len(entries)
    strata = np.argsort(rng.random((n, count)), axis=1).T  # (count, n): one permutation of 0 … count−1 per axis
    return from_unit(entries, (strata + rng.random((count, n))) / count)


def _simulated_scores(problem, entries, X: np.ndarray, plants) -> tuple[np.ndarray, np.ndarray]:
    """Worst cost and limit feasibility of every candidate by one batched simulation (sliding laws)."""
    from design.simulation.metrics import compute_metrics
    from design.simulation.simulate import Run, simulate

    dists = list(problem.disturbances) or [("reference", None)]
    runs = []
    for x in X:
        ctrl = problem.controller.with_gains(exact_gains(problem.controller, entries, x, digits=17))
        strategy = Strategy(ctrl, problem.lpf, problem.dob)
        for _, prof in dists:
            for _, tf in plants:
                runs.append(Run(tf, strategy, prof, problem.reference, None, problem.model))
    traj = simulate(runs, horizon=problem.horizon, sample_time=problem.opt_sample_time,
                    record=("y", "u", "u_c", "d", "d_hat"))
    table = compute_metrics(traj)
    order = list(traj.input_index)
    w = problem.weights
    cost = np.empty(len(runs))
    cost[order] = (w.itae * table.column("itae") + w.effort * table.column("energy_u")
                   + w.chattering * table.column("tv_u"))
    ok = np.isfinite(cost)
    lim = problem.limits
    if lim.overshoot is not None:
        over = np.empty(len(runs))
        over[order] = table.column("overshoot")
        ok &= ~(over > lim.overshoot)
    if lim.u_max is not None:
        uc = np.empty(len(runs))
        uc[order] = np.abs(np.asarray(traj.u_c)).max(axis=1)
        ok &= uc <= lim.u_max
    cost = np.where(np.isfinite(cost), cost, np.inf).reshape(len(X), -1)
    return cost, ok.reshape(len(X), -1)


def _scores(problem, entries, X: np.ndarray, plants):
    """``(per-run costs (B, runs), feasible on the runs (B,), scorer, worst spectral radius (B,) or None)``."""
    if closed_form_reason(problem) is None:
        out = closed_form_loop(problem, plants).evaluate(X)
        return out.costs, out.feasible, "closed form", out.radius.max(axis=1)
    cost, ok = _simulated_scores(problem, entries, X, plants)
    return cost, np.all(ok, axis=1), "batch simulation", None


def screen(problem, entries, classical: np.ndarray, *, count: int, seed: int,
           gain_feasible: Callable[[np.ndarray], bool] | None = None,
           polish: int = 0) -> tuple[np.ndarray, list[str], Screening]:
    """Score the candidates (see the module docstring) and rank them.

    Parameters
    ----------
    problem : SynthesisProblem
    entries : sequence of Entry
    classical : ndarray
        The classical start.
    count : int
        Space-filling points (>= 0).
    seed : int
    gain_feasible : callable, optional
        ``gain_feasible(θ) -> bool``: the constraints on the gains alone (Routh, layer, reaching, peaks).
    polish : int
        Linear loops: the best ``polish`` feasible candidates are each improved by a batched
        compass search on the closed form (:func:`_polished`) and join the candidates.

    Returns
    -------
    X : ndarray (M, n)
        The candidates, ranked best first.
    origins : list of str
    screening : Screening
        Without the solved starts yet.
    """
    t0 = time.perf_counter()
    plants = problem.vertex_plants()
    X = np.vstack([classical[None, :], space_filling(entries, count, seed)])
    origins = ["classical"] + [f"lhs {i + 1}" for i in range(count)]
    nominal = (("nominal", problem.plant.nominal()),)
    cost_nom, ok_nom, _, _ = _scores(problem, entries, X, nominal)
    score_nom = np.where(ok_nom, cost_nom.max(axis=1), np.inf)
    x_nom = X[int(np.argmin(score_nom))].copy()
    if closed_form_reason(problem) is None and np.isfinite(score_nom.min()):
        x_nom = _refine_nominal(problem, entries, x_nom, nominal)
    X = np.vstack([X, x_nom[None, :]])
    origins.append("nominal-optimal")
    costs, feasible, scorer, radius = _scores(problem, entries, X, plants)
    worst = costs.max(axis=1)
    if gain_feasible is not None:
        feasible = feasible & np.array([gain_feasible(x) for x in X])
    if scorer == "closed form" and polish > 0 and np.any(feasible):
        top = np.lexsort((worst, ~feasible))[:polish]
        top = top[feasible[top]]
        P, p_worst, p_radius = _polished(problem, entries, X[top], worst[top], plants, gain_feasible)
        X = np.vstack([X, P])
        origins += [f"polished {origins[i]}" for i in top]
        worst = np.concatenate([worst, p_worst])
        feasible = np.concatenate([feasible, np.isfinite(p_worst)])
        radius = np.concatenate([radius, p_radius])
    score = np.where(feasible, worst, np.inf)
    # feasible first, then by worst cost; among the unstable the least unstable (spectral radius) first
    order = np.lexsort((np.zeros(len(X)) if radius is None else radius, worst, ~feasible))
    kind = ", ".join(f"{e.label} {'log' if log else 'lin'}" for e, (_, _, log) in zip(entries, _unit_maps(entries)))
    design = f"Latin hypercube, {count} points, seed {seed} ({kind}) + classical + nominal-optimal"
    stable, least = -1, ()
    if radius is not None:
        from .closed_form import UNSTABLE_RADIUS

        stable = int(np.sum(radius < UNSTABLE_RADIUS))
        if stable == 0:
            least = tuple(tuple(float(v) for v in X[i]) for i in np.argsort(radius)[:5])
    result = Screening(design, scorer, len(X), tuple(float(score[i]) for i in order), int(feasible.sum()),
                       seconds=time.perf_counter() - t0, stable=stable, least_unstable=least)
    return X[order], [origins[i] for i in order], result


def _polished(problem, entries, X0: np.ndarray, worst0: np.ndarray, plants, gain_feasible,
              *, step: float = 0.125, min_step: float = 1e-3, iterations: int = 16):
    """A compass search from each row of ``X0`` on the worst closed-form cost, all trial points in one batch.

    In the unit cube of :func:`space_filling` each point tries ``±step`` along every axis (clipped into
    the bounds, so a bound is reached); it moves to its best improving trial, else halves its step.
    Returns the final points, their worst costs (``inf`` infeasible) and worst spectral radii.
    """
    loop = closed_form_loop(problem, plants)
    U = to_unit(entries, X0)
    best = worst0.astype(float).copy()
    steps = np.full(len(U), step)
    n = U.shape[1]
    dirs = np.vstack([np.eye(n), -np.eye(n)])
    for _ in range(iterations):
        live = np.nonzero(steps >= min_step)[0]
        if live.size == 0:
            break
        trials = np.clip(U[live, None, :] + steps[live, None, None] * dirs[None], 0.0, 1.0)  # (L, 2n, n)
        T = from_unit(entries, trials.reshape(-1, n))
        # the constraints on the gains alone first: a trial they refuse is not run (each pair's costs are
        # computed on their own, so the others' are the same floats)
        w = np.full(len(T), np.inf)
        ok = np.ones(len(T), dtype=bool) if gain_feasible is None else np.array([gain_feasible(x) for x in T])
        if np.any(ok):
            out = loop.evaluate(T[ok])
            w[ok] = np.where(out.feasible, out.worst, np.inf)
        w = w.reshape(live.size, 2 * n)
        j = np.argmin(w, axis=1)
        for a, i in enumerate(live):
            if w[a, j[a]] < best[i] * (1 - 1e-9):
                U[i], best[i] = trials[a, j[a]], w[a, j[a]]
            else:
                steps[i] /= 2
    X = from_unit(entries, U)
    out = loop.evaluate(X)
    return X, best, out.radius.max(axis=1)


def hop_start(problem, entries, x: np.ndarray, gain_feasible=None, *, step: float = 0.05,
              gain: float = 1e-4) -> np.ndarray | None:
    """A compass search (:func:`_polished`) from a solved optimum ``x``; the point it reaches when that
    is better by more than ``gain`` (relative) on the closed-form worst cost, else None (linear loops)."""
    plants = problem.vertex_plants()
    out = closed_form_loop(problem, plants).evaluate(x[None, :])
    if not out.feasible[0]:
        return None
    X, worst, _ = _polished(problem, entries, x[None, :], out.worst, plants, gain_feasible, step=step)
    return X[0] if worst[0] < out.worst[0] * (1 - gain) else None


def _refine_nominal(problem, entries, x0: np.ndarray, nominal) -> np.ndarray:
    """The compass search of :func:`_polished` on the nominal plant's closed-form cost from ``x0``.

    64 steps down to 1e-4 of the unit cube: one plant, six trial points a step (the polish stops at 1e-3,
    about 1 % of a gain on a log axis; IPOPT refines its points, but this one is a candidate as it ends).
    """
    out = closed_form_loop(problem, nominal).evaluate(x0[None, :])
    X, _, _ = _polished(problem, entries, x0[None, :], np.where(out.feasible, out.worst, np.inf), nominal, None,
                        iterations=64, min_step=1e-4)
    return X[0]


def pick_starts(entries, X: np.ndarray, origins, starts: int,
                keep: tuple = ("classical",)) -> tuple[list[np.ndarray], list[str]]:
    """The ranked candidates to solve from: the first ``starts``, at least :data:`MIN_SEPARATION` apart
    where possible, and always the candidates whose origin is in ``keep`` (the classical start: the
    search then never loses the basin the rule of thumb starts in), replacing the last picks."""
    U = to_unit(entries, X)
    forced = [i for i, o in enumerate(origins) if o in keep][:starts]
    chosen: list[int] = []
    room = starts - sum(1 for i in forced)
    for i in range(len(X)):
        if len(chosen) >= room:
            break
        if i not in forced and all(np.max(np.abs(U[i] - U[j])) >= MIN_SEPARATION for j in chosen + forced):
            chosen.append(i)
    for i in range(len(X)):  # fewer distinct basins than starts: fill up in rank order
        if len(chosen) >= room:
            break
        if i not in chosen and i not in forced:
            chosen.append(i)
    chosen = sorted(chosen + forced)
    return [X[i] for i in chosen], [origins[i] for i in chosen]


def vertex_stability(problem, entries, x: np.ndarray) -> tuple[bool | None, float, dict]:
    """Whether the continuous closed loop of every vertex plant is Hurwitz at the gains ``x`` (PID).

    The gains are rounded to exact 17-digit decimals and the characteristic
    polynomial ``δ`` (:func:`design.synthesis.stability.characteristic`'s
    block diagram) is formed in rationals; its Routh column decides. Returns
    ``(stable, worst, gains)``: ``stable`` True/False, None when a Routh entry
    is 0 (the array is singular: undecided here); ``worst`` the largest real
    part of the roots over the vertex plants (numpy roots of the float ``δ``);
    ``gains`` the exact gains used.
    """
    controller = problem.controller
    gains = exact_gains(controller, entries, x, digits=17)
    values = gain_values(controller, entries, [gains[e.name] if e.index is None else gains[e.name][e.index]
                                               for e in entries])
    values = {k: (tuple(Fraction(v) for v in val) if isinstance(val, tuple) else Fraction(val))
              for k, val in values.items()}
    if not isinstance(controller, PID):
        return None, math.nan, gains
    nc, dc = pid_polynomials(values, controller, exact=True)
    verdict: bool | None = True
    worst = -math.inf
    for _, tf in problem.vertex_plants():
        delta = characteristic(problem, tf, nc, dc, exact=True)
        coeffs = _trim([Fraction(c) for c in delta.c])
        worst = max(worst, float(np.max(np.roots([float(c) for c in coeffs]).real)) if len(coeffs) > 1 else -math.inf)
        decided = _hurwitz(coeffs)
        if decided is False:
            verdict = False
        elif decided is None and verdict is True:
            verdict = None
    return verdict, worst, gains


def _trim(c):
    while len(c) > 1 and c[0] == 0:
        c = c[1:]
    return c


def _hurwitz(coeffs) -> bool | None:
    """Routh–Hurwitz in rationals: True, False, or None when a first-column entry is 0 before the end."""
    if len(coeffs) == 1:
        return coeffs[0] != 0
    lead = coeffs[0]
    p = Poly([c / lead for c in coeffs])
    if p.c[-1] == 0:  # a root at s = 0
        return False
    if len(p.c) == 2:
        return p.c[1] > 0
    try:
        column = routh_column(p)
    except ZeroDivisionError:
        return None if all(c > 0 for c in p.c) else False
    if any(v < 0 for v in column):
        return False
    return True if all(v > 0 for v in column) else None
