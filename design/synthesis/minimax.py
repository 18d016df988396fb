"""Minimax gain synthesis over the scenario plants, refined by counterexamples and certified.

:func:`synthesize` solves

.. math::

    \\min_{θ, γ} γ \\quad \\text{s.t.} \\quad J_{p,d}(θ)/J_0 <= γ, \\quad
    \\text{limits}_{p,d}(θ) <= 0, \\quad \\text{Routh}_p(θ) > 0, \\quad
    |S_q(jω_k)| <= M_s', \\quad |T_q(jω_k)| <= M_t', \\quad θ_{lo} <= θ <= θ_{hi}

over every scenario plant ``p`` and disturbance ``d`` (the epigraph form of
``min max J``; ``J_0`` the worst cost at the classical start, so ``γ`` is
near 1), with the runs of a linear loop (a PID without actuator limit) in
the closed form of :meth:`design.synthesis.closed_form.ClosedFormLoop.terms`
(the simulator's exact costs, and exact gradients from the sensitivity
system; nothing is transcribed) and those of the sliding laws traced by
:mod:`design.synthesis.transcription`, the limits as smooth conservative maxima, the Routh conditions of
:mod:`design.synthesis.stability` (linear loops) and, for a PID with
``Limits.ms_max`` or ``Limits.mt_max``, the peak-sensitivity constraints of
:mod:`design.synthesis.sensitivity` at the generalized Kharitonov segment
plants ``q`` on a frequency grid ``ω_k``, at ``M' = M·(1 − PEAK_MARGIN)``. The scenarios start as the
distinct Kharitonov vertex plants. Round 1 solves from the best ``SynthesisOptions.starts``
candidates of a screened multistart (:mod:`design.synthesis.screening`: a
seeded space-filling design over the bounds, the classical start of
:mod:`design.synthesis.warm_start` and the nominal-optimal start, scored on
every vertex plant by :mod:`design.synthesis.closed_form` for linear loops or
one batched simulation); later rounds warm-start from the previous optimum, rounds the best
point to exact decimals inside the bounds and asks the certifier — a
callable passed in, so :mod:`design` never imports :mod:`verify`. A
counterexample plant joins the scenarios and the next round starts; the
loop ends when the design is certified, when the certifier refuses without
a plant, or at the round limit. A counterexample to a peak limit (a
verdict with a ``frequency``: the certifier's rigorous bound over the box
exceeds the limit) adds its plant to the peak constraints' plants and its
frequency to their grid instead.

Every figure shown to a user comes from the batch simulator at the problem's
sample time with the true law (``sign`` included): :attr:`Synthesis.simulated`.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import os
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from design import stop
from design.control.linear import PID
from design.control.values import Strategy
from design.errors import DesignError
from design.plant.transfer import TransferFunction
from design.simulation.discretize import tf_key
from design.simulation.metrics import compute_metrics
from design.simulation.simulate import Run, simulate
from design.solver_info import SolverInfo
from .compiled import compile_functions
from .ipopt import ipopt_options, solve
from .laws_of import decision_entries, exact_gains, gain_values, law_parameters
from .problem import CertifierVerdict, SynthesisOptions, SynthesisProblem
from .closed_form import closed_form_loop, closed_form_reason
from .bounds import narrowed_bounds
from .sensitivity import frequency_grid, loop_gain_function, segment_plants
from .stability import characteristic, pid_polynomials, routh_column, shifted
from .transcription import build_loop, limit_names, scenario_structure, stack
from .screening import JOIN_TOL, Screening, hop_start, pick_starts, screen, vertex_stability
from .infeasibility import prove_unstabilizable
from .warm_start import classical_start

__all__ = ["ScenarioCost", "Round", "Synthesis", "synthesize", "scenario_costs"]

Certifier = Callable[[Any], CertifierVerdict]
#: The relative margin of the grid's peak constraints below the limits: ``|S(jω_k)| <= (1 − PEAK_MARGIN)·ms_max``.
#: It covers the certifier's bound tolerance (a rigorous bound within 1e-3 of the attained peak) and
#: leaves room for the peak between grid points, so an active constraint is not refused by the re-check.
PEAK_MARGIN = 0.01
#: A limit is reported active when its constraint at the optimum is within this share of its scale
#: (``|r|`` for the overshoot and settling limits, ``u_max``; the constrained peak for ``ms_max``, ``mt_max``).
ACTIVE_TOL = 1e-3
#: Threads of the mapped horizon over the scenario plants.
_THREADS = max(1, min(4, os.cpu_count() or 1))
Progress = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class ScenarioCost:
    """The cost of one scenario run.

    Attributes
    ----------
    plant : TransferFunction
    label : str
        ``N:…/D:…`` for a vertex plant, ``counterexample k`` for a plant the certifier returned.
    disturbance : str
        The disturbance's name (``"reference"`` without one).
    source : {"vertex", "counterexample"}
    cost : float
    """

    plant: TransferFunction
    label: str
    disturbance: str
    source: str
    cost: float


@dataclass(frozen=True, slots=True)
class Round:
    """One solve and its certification.

    Attributes
    ----------
    index : int
        1, 2, …
    scenarios : int
        Scenario runs (plants × disturbances) optimized over.
    gains : mapping
        The exact gains of the round's best point.
    worst_cost : float
        The optimization's worst cost at those gains.
    status : str
        IPOPT's return status of the best start.
    iterations : int
        IPOPT iterations summed over the round's starts.
    certified : bool or None
        The certifier's verdict (None without a certifier).
    reason : str
    counterexample : TransferFunction or None
    solver : SolverInfo
        The best start's solve.
    frequency : float or None
        With a counterexample to a peak limit: the frequency [rad/s] that joined the grid.
    """

    index: int
    scenarios: int
    gains: Mapping[str, object]
    worst_cost: float
    status: str
    iterations: int
    certified: bool | None
    reason: str
    counterexample: TransferFunction | None
    solver: SolverInfo
    frequency: float | None = None


@dataclass(frozen=True)
class Synthesis:
    """The result of :func:`synthesize` (frozen).

    Attributes
    ----------
    problem : SynthesisProblem
    gains : mapping
        The free gains' exact values (a surface ``c`` as a tuple).
    controller
        ``problem.controller.with_gains(gains)``.
    success : bool
        The final round's solve converged (IPOPT ``Solve_Succeeded`` or acceptable).
    status : str
        IPOPT's return status of the final round.
    certified : bool or None
        None when no certifier was given.
    reason : str
        The certifier's reason, or why synthesis stopped.
    worst_cost : float
        The optimization's objective at ``gains``: the worst scenario cost at ``opt_sample_time``.
    scenario_costs : tuple of ScenarioCost
        Every scenario run at ``gains`` (the optimization's transcription).
    simulated : tuple of ScenarioCost
        The same runs by the batch simulator at ``sample_time`` with the true law
        (empty when ``options.simulate`` is False).
    warm_start : mapping of str to float
        The classical start.
    warm_start_cost : float
        Its worst cost (optimization transcription, vertex scenarios).
    rounds : tuple of Round
    solver : SolverInfo
        The final round's solve.
    timings : mapping of str to float
        Seconds: ``build`` (tracing and solver construction), ``solve``, ``certify``, ``simulate``.
    surrogate : str or None
        How ``sign`` was smoothed for the optimization (plain SMC).
    active_limits : tuple of str
        The limits active at ``gains`` (``"overshoot"``, ``"settling_time"``,
        ``"u_max"``, ``"ms_max"``, ``"mt_max"``): the constraint within
        :data:`ACTIVE_TOL` of its bound over the optimization's scenarios and grid.
    grid_peaks : mapping of str to float
        ``"ms"``, ``"mt"``: the largest ``|S(jω_k)|``, ``|T(jω_k)|`` over the
        peak constraints' plants and grid at ``gains`` (empty without peak
        limits); a lower bound of the worst case over the box.
    peak_plants : int
        The plants of the peak constraints (segment plants and counterexamples; 0 without).
    peak_frequencies : int
        The points of their frequency grid.
    screening : Screening or None
        Round 1's screened multistart (:mod:`design.synthesis.screening`): candidates scored, their
        scores, the solved starts and how many reached the best value.
    feasible : bool or None
        False when no screened candidate and no solved start is stable on every vertex plant (linear
        loops: the digital loop's spectral radius, then the continuous loop's exact Routh array);
        True when one is; None when undecided (sliding laws).
    infeasible_reason : str
        With ``feasible`` False: one line saying so, with the best point found.
    narrowed : tuple of NarrowedBound
        Declared gain bounds a rule of the synthesis narrows (the in-layer gain rule).
    """

    problem: SynthesisProblem
    gains: Mapping[str, object]
    controller: Any
    success: bool
    status: str
    certified: bool | None
    reason: str
    worst_cost: float
    scenario_costs: tuple
    simulated: tuple
    warm_start: Mapping[str, float]
    warm_start_cost: float
    rounds: tuple
    solver: SolverInfo
    timings: Mapping[str, float] = field(default_factory=dict)
    surrogate: str | None = None
    active_limits: tuple = ()
    grid_peaks: Mapping[str, float] = field(default_factory=dict)
    peak_plants: int = 0
    peak_frequencies: int = 0
    screening: Screening | None = None
    feasible: bool | None = None
    infeasible_reason: str = ""
    narrowed: tuple = ()

    @property
    def simulated_worst(self) -> float:
        """The worst scenario cost by the batch simulator."""
        return max(c.cost for c in self.simulated) if self.simulated else float("nan")


# --------------------------------------------------------------------------- the costs as one CasADi callback


class _Scenarios:
    """The traced runs (one per disturbance) and the scenario plants' matrices."""

    def __init__(self, problem: SynthesisProblem, entries, options: SynthesisOptions):
        self.problem = problem
        self.entries = entries
        self.disturbances = list(problem.disturbances) or [("reference", None)]
        h = problem.opt_sample_time
        #: Linear loops: the closed form of every run (no transcription); else the traced horizons.
        self.closed_form = closed_form_reason(problem) is None
        self.loops = None
        if not self.closed_form:
            loops = [build_loop(problem, entries, prof, h, smoothing=options.smoothing,
                                tag=f"_{d}") for d, (_, prof) in enumerate(self.disturbances)]
            functions = [f for lp in loops for f in (lp.value, lp.jacobian)]
            fs = compile_functions(functions, "dobsmc_synthesis", enabled=options.compile).functions
            self.loops = [dataclasses.replace(lp, value=fs[2 * d], jacobian=fs[2 * d + 1])
                          for d, lp in enumerate(loops)]
        self.limit_names = limit_names(problem)
        self.plants: list[tuple[str, TransferFunction, str]] = [
            (label, tf, "vertex") for label, tf in problem.vertex_plants()]
        self._structures: dict = {}
        peaks = bool(problem.limits.peaks)
        self.peak_plants: list[tuple[str, TransferFunction]] = list(segment_plants(problem.plant)) if peaks else []
        self.omegas: list[float] = [float(w) for w in frequency_grid(problem)] if peaks else []

    def has_peak(self, plant: TransferFunction, omega: float) -> bool:
        """Whether ``plant`` is a plant of the peak constraints and ``omega`` a point of their grid already."""
        key = tf_key(plant)
        return omega in self.omegas and any(tf_key(tf) == key for _, tf in self.peak_plants)

    def add_peak(self, plant: TransferFunction, omega: float) -> None:
        """``plant`` joins the peak constraints' plants and ``omega`` their grid."""
        key = tf_key(plant)
        if not any(tf_key(tf) == key for _, tf in self.peak_plants):
            k = sum(1 for label, _ in self.peak_plants if label.startswith("counterexample")) + 1
            self.peak_plants.append((f"counterexample {k}", plant))
        if omega not in self.omegas:
            self.omegas = sorted(self.omegas + [float(omega)])

    def has(self, plant: TransferFunction) -> bool:
        """Whether ``plant`` (the same coefficients) is a scenario already."""
        key = tf_key(plant)
        return any(tf_key(tf) == key for _, tf, _ in self.plants)

    def add(self, plant: TransferFunction) -> None:
        k = sum(1 for p in self.plants if p[2] == "counterexample") + 1
        self.plants.append((f"counterexample {k}", plant, "counterexample"))

    def structures(self, d: int):
        out = []
        h = self.problem.opt_sample_time
        for label, tf, _ in self.plants:
            key = (label, d)
            if key not in self._structures:
                self._structures[key] = scenario_structure(self.problem, tf, self.disturbances[d][1], h)
            out.append(self._structures[key])
        return out

    @property
    def runs(self) -> list[tuple[int, int]]:
        """(plant index, disturbance index) of every run, in the order of the cost vector."""
        return [(p, d) for d in range(len(self.disturbances)) for p in range(len(self.plants))]

    def functions(self):
        """``θ -> out`` and ``θ -> (out, ∂out/∂θ)``; ``out = (costs, limits)`` per run, runs then limits.

        CasADi functions of the traced horizons; for linear loops numpy
        functions of the closed form (:meth:`ClosedFormLoop.terms`) over the
        scenario plants, with :attr:`closed_form` True.
        """
        if self.closed_form:
            return self._closed_form_functions()
        import casadi as ca

        th = ca.MX.sym("theta", len(self.entries))
        n_p, n_th = len(self.plants), len(self.entries)
        values, derivatives = ([], []), ([], [])
        for d, loop in enumerate(self.loops):
            G, b, uv = stack(self.structures(d))
            A_value = loop.value.map(n_p, "thread", _THREADS)(th, G, b, uv, loop.table)
            A, dA = loop.jacobian.map(n_p, "thread", _THREADS)(th, G, b, uv, loop.table)
            for j in range(n_p):
                blk = dA[:, j * n_th:(j + 1) * n_th]
                values[0].append(A_value[0, j])
                derivatives[0].append((A[0, j], blk[0, :]))
                for li, (_, beta) in enumerate(loop.limits):
                    # the limit is log(Σ)/β of the accumulated sum Σ (module transcription)
                    values[1].append(ca.log(A_value[1 + li, j] + 1e-300) / beta)
                    s = A[1 + li, j] + 1e-300
                    derivatives[1].append((ca.log(s) / beta, blk[1 + li, :] / (beta * s)))
        pairs = derivatives[0] + derivatives[1]
        value_fn = ca.Function("scenario_costs", [th], [ca.vertcat(*values[0], *values[1])])
        jac_fn = ca.Function("scenario_costs_jac", [th], [ca.vertcat(*(v for v, _ in pairs)),
                                                           ca.vertcat(*(g for _, g in pairs))])
        return value_fn, jac_fn, len(values[0]), len(values[1])


    def _closed_form_functions(self):
        loop = closed_form_loop(self.problem, [(label, tf) for label, tf, _ in self.plants])
        n_runs, n_lim = len(self.runs), len(self.limit_names)
        # IPOPT asks for the values at a trial point, then, once it is accepted, for the Jacobian there, which
        # CasADi's nlp_jac_g pairs with the values again; the checks after a solve ask at its optimum once
        # more. The values are a deterministic function of θ's floats, so the last few are kept by θ's bytes.
        recent: dict[bytes, np.ndarray] = {}

        def value(theta) -> np.ndarray:
            x = np.asarray(theta, dtype=float).ravel()
            key = x.tobytes()
            if key not in recent:
                t = loop.terms(x)
                if len(recent) >= _RECENT_VALUES:
                    del recent[next(iter(recent))]
                recent[key] = np.concatenate([t.costs, t.limits.ravel()])
            return recent[key].copy()

        def jacobian(theta) -> tuple[np.ndarray, np.ndarray]:
            t = loop.terms(np.asarray(theta, dtype=float).ravel(), jacobian=True)
            return (np.concatenate([t.costs, t.limits.ravel()]),
                    np.vstack([t.dcosts, t.dlimits.reshape(n_runs * n_lim, len(self.entries))]))

        return value, jacobian, n_runs, n_runs * n_lim


#: Values of the closed form kept by θ (see ``_Scenarios._closed_form_functions``).
_RECENT_VALUES = 8

#: A run whose cost exceeds this multiple of the classical start's worst cost is treated as
#: diverged: the callback returns NaN there, so IPOPT cuts its step back instead of accepting a
#: point whose sensitivities overflow.
DIVERGED = 1e6


def _callback(value_fn, jac_fn, n_in: int, n_out: int, n_costs: int, cap: list):
    """``value_fn`` as a CasADi callback whose Jacobian is ``jac_fn`` (the forward sensitivities).

    ``cap[0]`` is the largest cost accepted (see :data:`DIVERGED`). CasADi turns an exception raised in a
    callback into a failed evaluation, which IPOPT steps back from: right for a numerical failure, wrong for
    a stop (``KeyboardInterrupt``, ``SystemExit``, a termination signal's exception — any ``BaseException``
    that is not an ``Exception``). A stop is requested in :mod:`design.stop` instead, this and every later
    evaluation give NaN (no exception: CasADi would print its traceback), so that IPOPT ends, and
    :func:`design.synthesis.ipopt.solve` raises the stop when the solver returns.
    """
    import casadi as ca

    def guarded(call, *args):
        """``call(*args)``, or None once a stop is pending."""
        if stop.pending():
            return None
        try:
            return call(*args)
        except Exception:
            raise
        except BaseException as error:
            stop.request(error)
            return None

    class _Dense(ca.Callback):
        """One dense input ``θ`` (n_in) and one dense output of ``shape``, evaluated in Python."""

        def __init__(self, name, shape):
            ca.Callback.__init__(self)
            self.shape = shape
            self.construct(name, {"enable_fd": False})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(n_in, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(*self.shape)

    class Costs(_Dense):
        def eval(self, arg):
            value = guarded(value_fn, arg[0])
            if value is None:
                return [ca.DM(np.full(n_out, np.nan))]
            out = np.asarray(value, dtype=float).ravel()
            if not np.all(np.isfinite(out)) or np.max(out[:n_costs]) > cap[0]:
                out = np.full(out.shape, np.nan)
            return [ca.DM(out)]

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            x = ca.MX.sym("x", n_in)
            nominal = ca.MX.sym("out", n_out)
            if isinstance(jac_fn, ca.Function):
                return ca.Function(name, [x, nominal], [jac_fn(x)[1]], inames, onames, opts)
            holder.append(Jacobian(f"{name}_numeric", (n_out, n_in)))
            return ca.Function(name, [x, nominal], [holder[-1](x)], inames, onames, opts)

    class Jacobian(_Dense):
        """``∂out/∂θ`` of a numpy ``jac_fn`` (the closed form's exact sensitivities)."""

        def eval(self, arg):
            value = guarded(jac_fn, np.asarray(arg[0], dtype=float).ravel())
            if value is None:
                return [ca.DM(np.full((n_out, n_in), np.nan))]
            out, jac = value
            if not np.all(np.isfinite(out)) or np.max(out[:n_costs]) > cap[0] or not np.all(np.isfinite(jac)):
                jac = np.full((n_out, n_in), np.nan)
            return [ca.DM(jac)]

    holder: list = []  # the Jacobian callbacks must outlive the functions that call them
    costs = Costs("costs", (n_out, 1))
    costs.holder = holder
    return costs


def _iteration_callback(nlp: "_NLP", n_x: int, n_g: int, n_p: int):
    """IPOPT's ``iteration_callback``: stop at an iterate within :data:`JOIN_TOL` of one of ``nlp.known``.

    ``nlp.known`` holds ``(x, start)`` of the round's optima a start may join (the NLP's variables: the
    scaled gains, then the epigraph variable γ); ``nlp.joining`` says whether this solve may. On a join
    it sets ``nlp.joined = (start, iteration)`` and returns 1, which ends IPOPT (``User_Requested_Stop``).
    A pending stop (:mod:`design.stop`) ends it too, at the next iteration rather than at the next
    evaluation.
    """
    import casadi as ca

    class Iterations(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.iteration = 0
            self.construct("joins", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            size = {"x": n_x, "lam_x": n_x, "g": n_g, "lam_g": n_g}.get(name, n_p)
            return ca.Sparsity.dense(size)

        def eval(self, arg):
            if stop.pending():
                return [1]
            iteration, self.iteration = self.iteration, self.iteration + 1
            if not nlp.joining or not nlp.known:
                return [0]
            x = np.asarray(arg[0], dtype=float).ravel()
            for known, start in nlp.known:
                if np.all(np.abs(x - known) <= JOIN_TOL * np.maximum(1.0, np.abs(known))):
                    nlp.joined = (start, iteration)
                    return [1]
            return [0]

    return Iterations()


def _routh(problem: SynthesisProblem, entries, plants, alpha: float):
    """The Routh entries of every scenario plant's ``δ(s − α)`` as one SX function of ``θ`` (PID), else None."""
    import casadi as ca

    if not isinstance(problem.controller, PID):
        return None
    th = ca.SX.sym("theta", len(entries))
    values = gain_values(problem.controller, entries, [th[i] for i in range(len(entries))])
    nc, dc = pid_polynomials(values, problem.controller)
    terms = []
    for _, tf, _ in plants:
        p = shifted(characteristic(problem, tf, nc, dc), alpha)
        lead = p.c[0]
        terms.extend(t / lead for t in routh_column(p)[1:])
    return ca.Function("routh", [th], [ca.vertcat(*terms)])


def _layer(problem: SynthesisProblem, entries, plants, h: float):
    """The sampled gain ``c_{r−1}·|b|max·K·h/width`` of a boundary-layer law inside its layer, as an SX function.

    Inside the layer the switching term is the gain ``K/width`` on S, and
    ``Ṡ ≈ −c_{r−1} b K/width·S``; sampled at ``h``, ``S`` decays without
    changing sign when this gain is at most 1, decays oscillating below 2,
    and the loop chatters from 2 on; it is constrained to
    ``SynthesisOptions.layer_gain`` (default 1). ``|b|max`` is the largest
    high-frequency gain of the scenario plants. None for a PID or the plain
    SMC (no layer).
    """
    import casadi as ca

    if isinstance(problem.controller, PID) or getattr(problem.controller, "switching", None) == "sign":
        return None
    th = ca.SX.sym("theta", len(entries))
    r = problem.model.relative_degree
    params = law_parameters(problem.controller, gain_values(problem.controller, entries,
                                                            [th[i] for i in range(len(entries))]), r)
    b_max = max(abs(float(tf.num.to_float()[0]) / float(tf.den.to_float()[0])) for _, tf, _ in plants)
    gain = params["c"][r - 1] * b_max * params["k"] * h / params["width"]
    return ca.Function("layer", [th], [gain])


def _gain_constraints(problem: SynthesisProblem, entries):
    """The problem's :class:`GainConstraint` expressions as one SX function of ``θ``, or None."""
    import casadi as ca

    if not problem.constraints:
        return None
    th = ca.SX.sym("theta", len(entries))
    values = gain_values(problem.controller, entries, [th[i] for i in range(len(entries))])
    r = problem.model.relative_degree if not isinstance(problem.controller, PID) else 1
    params = law_parameters(problem.controller, values, r)
    exprs = []
    for c in problem.constraints:
        exprs.extend(c.function(values, params, ca.fabs))
    return ca.Function("gain_constraints", [th], [ca.vertcat(*exprs)])


def _peaks(problem: SynthesisProblem, entries, scen: _Scenarios):
    """The peak constraints (``>= 0``) at every peak plant and grid point, and the loop gain, as SX functions.

    ``1 − |S|²/M_s'²`` (``|S| <= M_s'``) and ``1 − |T|²/M_t'²`` (``|T| <= M_t'``),
    ``M' = (1 − PEAK_MARGIN)·M``, with ``|S|² = 1/|1 + L|²`` and ``|T|² = |L|²/|1 + L|²``:
    each in ``(−∞, 1]`` and near 1 where the peak is far below its limit, so the
    rows are scaled alike at every frequency; the second function is
    :func:`design.synthesis.sensitivity.loop_gain_function`'s. None without peak limits.
    """
    import casadi as ca

    lim = problem.limits
    if not lim.peaks:
        return None
    th = ca.SX.sym("theta", len(entries))
    gain = loop_gain_function(problem, entries, [tf for _, tf in scen.peak_plants], scen.omegas)
    re, im = gain(th)
    one_plus = (1 + re) ** 2 + im ** 2
    terms = []
    if lim.ms_max is not None:
        terms.append(1 - 1 / (((1 - PEAK_MARGIN) * lim.ms_max) ** 2 * one_plus))
    if lim.mt_max is not None:
        terms.append(1 - (re ** 2 + im ** 2) / (((1 - PEAK_MARGIN) * lim.mt_max) ** 2 * one_plus))
    return ca.Function("peaks", [th], [ca.vertcat(*terms)]), gain


class _NLP:
    """The epigraph NLP of one round, built once per scenario set."""

    def __init__(self, scen: _Scenarios, scale: np.ndarray, options: SynthesisOptions):
        import casadi as ca

        self.scen = scen
        self.scale = scale
        entries = scen.entries
        n_th = len(entries)
        self.value_fn, jac_fn, self.n_costs, self.n_limits = scen.functions()
        self.cap = [np.inf]
        self.cb = _callback(self.value_fn, jac_fn, n_th, self.n_costs + self.n_limits, self.n_costs, self.cap)
        self.routh = _routh(scen.problem, entries, scen.plants, options.decay_margin)
        self.norm = 1.0
        xi = ca.MX.sym("xi", n_th)
        gamma = ca.MX.sym("gamma")
        theta = xi * ca.DM(scale)
        out = self.cb(theta)
        self.norm_sym = ca.MX.sym("norm")
        g = [out[:self.n_costs] / self.norm_sym - gamma]
        lbg = [-np.inf] * self.n_costs
        ubg = [0.0] * self.n_costs
        if self.n_limits:
            g.append(out[self.n_costs:])
            lbg += [-np.inf] * self.n_limits
            ubg += [0.0] * self.n_limits
        self.routh_scale = None
        if self.routh is not None:
            n_r = self.routh.size1_out(0)
            self.routh_scale = ca.MX.sym("routh_scale", n_r)
            g.append(self.routh(theta) / self.routh_scale)
            lbg += [1e-9] * n_r
            ubg += [np.inf] * n_r
        self.layer = _layer(scen.problem, entries, scen.plants, scen.problem.opt_sample_time)
        self.layer_gain = options.layer_gain
        if self.layer is not None:
            g.append(self.layer(theta))
            lbg.append(-np.inf)
            ubg.append(options.layer_gain)
        self.extra = _gain_constraints(scen.problem, entries)
        if self.extra is not None:
            g.append(self.extra(theta))
            lbg += [-np.inf] * self.extra.size1_out(0)
            ubg += [0.0] * self.extra.size1_out(0)
        peaks = _peaks(scen.problem, entries, scen)
        self.peaks, self.loop_gain = peaks if peaks is not None else (None, None)
        if self.peaks is not None:
            g.append(self.peaks(theta))
            lbg += [0.0] * self.peaks.size1_out(0)
            ubg += [np.inf] * self.peaks.size1_out(0)
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        p = [self.norm_sym] + ([self.routh_scale] if self.routh_scale is not None else [])
        nlp = {"x": ca.vertcat(xi, gamma), "f": gamma, "g": ca.vertcat(*g), "p": ca.vertcat(*p)}
        self.known: list = []  # (x, start) of this round's optima a later start may join
        self.joining, self.joined = False, None
        self.iterations = _iteration_callback(self, n_th + 1, len(lbg), int(nlp["p"].numel()))
        opts = {**ipopt_options(options.max_iter, options.tol), "iteration_callback": self.iterations}
        with stop.deferred():  # the construction calls the Python callbacks (design.stop)
            self.solver = ca.nlpsol("synthesis", "ipopt", nlp, opts)
        self.lbx = np.concatenate([[float(e.free.lower) for e in entries] / scale, [-np.inf]])
        self.ubx = np.concatenate([[float(e.free.upper) for e in entries] / scale, [np.inf]])

    def costs(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        out = np.asarray(self.value_fn(theta), dtype=float).ravel()
        return out[:self.n_costs], out[self.n_costs:]

    def solve(self, theta0: np.ndarray, norm: float, routh_scale: np.ndarray | None, *, join: bool = False):
        """IPOPT from ``theta0``; with ``join``, stopped where it meets one of :attr:`known` (:attr:`joined`)."""
        self.cap[0] = DIVERGED * norm
        c0, _ = self.costs(theta0)
        gamma0 = float(np.max(c0)) / norm if np.all(np.isfinite(c0)) else 1e3
        x0 = np.concatenate([theta0 / self.scale, [gamma0]])
        p = [norm] + (list(routh_scale) if routh_scale is not None else [])
        self.joining, self.joined, self.iterations.iteration = join, None, 0
        try:
            return solve(self.solver, x0, self.lbx, self.ubx, self.lbg, self.ubg, p)
        finally:
            self.joining = False


def _feasible(nlp: _NLP, theta: np.ndarray, tol: float = 1e-6, *, strict: bool = False,
              values: tuple[np.ndarray, np.ndarray] | None = None) -> bool:
    """Whether ``theta`` meets the constraints: limits and the layer within ``tol``; the gain
    constraints within ``tol``, or exactly (``<= 0``) when ``strict`` (a certifier decides them exactly).
    ``values``: ``nlp.costs(theta)`` when the caller has it already."""
    costs, limits = nlp.costs(theta) if values is None else values
    if not np.all(np.isfinite(costs)):
        return False
    if limits.size and np.max(limits) > tol:
        return False
    if nlp.routh is not None and np.min(np.asarray(nlp.routh(theta), dtype=float)) <= 0:
        return False
    if nlp.layer is not None and float(nlp.layer(theta)) > nlp.layer_gain * (1 + tol):
        return False
    if nlp.extra is not None and np.max(np.asarray(nlp.extra(theta), dtype=float)) > (0.0 if strict else tol):
        return False
    if nlp.peaks is not None and np.min(np.asarray(nlp.peaks(theta), dtype=float)) < -tol:
        return False
    return True


def _grid_peaks(nlp: "_NLP", theta: np.ndarray) -> dict[str, float]:
    """The largest ``|S|`` and ``|T|`` over the peak constraints' plants and grid at ``theta``."""
    if nlp.loop_gain is None:
        return {}
    re, im = (np.asarray(v, dtype=float).ravel() for v in nlp.loop_gain(theta))
    one_plus = np.hypot(1 + re, im)
    return {"ms": float(np.max(1 / one_plus)), "mt": float(np.max(np.hypot(re, im) / one_plus))}


def _active(nlp: "_NLP", problem: SynthesisProblem, theta: np.ndarray) -> tuple[str, ...]:
    """The limits whose constraints at ``theta`` are within :data:`ACTIVE_TOL` of their bounds."""
    _, limits = nlp.costs(theta)
    names = list(nlp.scen.limit_names)
    out = []
    if names and limits.size:
        worst = limits.reshape(-1, len(names)).max(axis=0)  # per run, one value per limit
        for name, v in zip(names, worst):
            scale = problem.limits.u_max if name == "u_max" else abs(problem.reference)
            if v >= -ACTIVE_TOL * scale:
                out.append(name)
    peaks = _grid_peaks(nlp, theta)
    for name, key in (("ms_max", "ms"), ("mt_max", "mt")):
        bound = getattr(problem.limits, name)
        if bound is not None and peaks[key] >= (1 - PEAK_MARGIN) * bound * (1 - ACTIVE_TOL):
            out.append(name)
    return tuple(out)


def _gain_ok(nlp: "_NLP", theta: np.ndarray, tol: float = 1e-6) -> bool:
    """The constraints on the gains alone at ``theta``: Routh, layer, the problem's, peaks (no run traced)."""
    if nlp.routh is not None and np.min(np.asarray(nlp.routh(theta), dtype=float)) <= 0:
        return False
    if nlp.layer is not None and float(nlp.layer(theta)) > nlp.layer_gain * (1 + tol):
        return False
    if nlp.extra is not None and np.max(np.asarray(nlp.extra(theta), dtype=float)) > tol:
        return False
    if nlp.peaks is not None and np.min(np.asarray(nlp.peaks(theta), dtype=float)) < -tol:
        return False
    return True


def _rounded(nlp: "_NLP", problem: SynthesisProblem, entries, x: np.ndarray, *, feasible: bool) -> dict:
    """The optimum as exact decimals that keep every constraint the optimum met.

    Six significant digits: of the roundings up or down of each entry (the
    nearest is one of them), the feasible one of least worst cost — rounding
    to nearest alone can cost more than the solver's last digits (3e-6 of the
    worst case on ``benchmarks/synthesis.py``'s PID), and can leave an active
    gain constraint violated (the reaching condition, the boundary layer's);
    when none is feasible, 9, 12 and 17 digits to nearest. With more than six
    entries, or an optimum that is not feasible, the nearest rounding.
    """
    def judged(gains) -> float | None:
        """The worst cost at ``gains`` when they keep every constraint, else None (one evaluation)."""
        theta = _theta_of(entries, gains)
        values = nlp.costs(theta)
        return float(np.max(values[0])) if _feasible(nlp, theta, strict=True, values=values) else None

    nearest = exact_gains(problem.controller, entries, x)
    if not feasible or (len(entries) > 6 and judged(nearest) is not None):
        return nearest
    if len(entries) <= 6:
        best, seen = None, set()
        for signs in itertools.product((-1, 1), repeat=len(entries)):
            nudged = np.array([np.nextafter(v, np.inf if sg > 0 else -np.inf) if v != 0 else v for v, sg in
                               zip(x, signs)])
            step = np.array([_ulp6(v) * sg for v, sg in zip(x, signs)])
            gains = exact_gains(problem.controller, entries, nudged + step / 2)
            key = tuple(sorted(gains.items()))
            if key in seen:  # a gain at 0, or already at 6 digits, rounds the same both ways
                continue
            seen.add(key)
            worst = judged(gains)
            if worst is not None and (best is None or worst < best[0]):
                best = (worst, gains)
        if best is not None:
            return best[1]
    for digits in (9, 12, 17):
        gains = exact_gains(problem.controller, entries, x, digits=digits)
        if judged(gains) is not None:
            return gains
    return gains


def _ulp6(v: float) -> float:
    """The unit in the 6th significant digit of ``v``."""
    return 0.0 if v == 0 else 10.0 ** (math.floor(math.log10(abs(v))) - 5)


def _entry_dict(entries, x) -> dict[str, float]:
    return {e.label: float(v) for e, v in zip(entries, x)}


def _theta_of(entries, gains: Mapping[str, object]) -> np.ndarray:
    out = []
    for e in entries:
        v = gains[e.name]
        out.append(float(v[e.index]) if e.index is not None else float(v))
    return np.array(out)


def scenario_costs(problem: SynthesisProblem, controller, plants, *, sample_time: float | None = None
                   ) -> tuple[ScenarioCost, ...]:
    """The weighted cost of every (plant, disturbance) run by the batch simulator, true law.

    Parameters
    ----------
    problem : SynthesisProblem
    controller
        Every gain fixed.
    plants : sequence of (label, TransferFunction, source)
    sample_time : float, optional
        Default ``problem.sample_time``.

    Returns
    -------
    tuple of ScenarioCost
        In the order plants × disturbances (disturbance-major, as the optimization's cost vector).
    """
    strategy = Strategy(controller, problem.lpf, problem.dob)
    dists = list(problem.disturbances) or [("reference", None)]
    runs, keys = [], []
    for dname, prof in dists:
        for label, tf, source in plants:
            runs.append(Run(tf, strategy, prof, problem.reference, None, problem.model))
            keys.append((tf, label, dname, source))
    traj = simulate(runs, horizon=problem.horizon, sample_time=sample_time or problem.sample_time,
                    record=("y", "u", "d", "d_hat"))
    table = compute_metrics(traj)
    w = problem.weights
    cost = (w.itae * table.column("itae") + w.effort * table.column("energy_u")
            + w.chattering * table.column("tv_u"))
    out = []
    for i, (tf, label, dname, source) in enumerate(keys):
        c = float(cost[traj.row(i)])
        out.append(ScenarioCost(tf, label, dname, source, c if math.isfinite(c) else float("inf")))
    return tuple(out)


def synthesize(problem: SynthesisProblem, *, certifier: Certifier | None = None,
               options: SynthesisOptions | None = None, progress: Progress | None = None,
               run_all: Callable[[Sequence[Callable[[], Any]]], Sequence[Any]] | None = None) -> Synthesis:
    """Synthesize the free gains of ``problem`` (see the module docstring).

    Parameters
    ----------
    problem : SynthesisProblem
    certifier : callable, optional
        ``certifier(controller) -> CertifierVerdict`` for the controller with
        every gain filled in; without one, one round is solved and ``certified`` is None.
    options : SynthesisOptions, optional
    progress : callable, optional
        Called with one line per start and per round.
    run_all : callable, optional
        ``run_all(calls) -> results``: how a round's independent solves (one per start) are run, each
        result in its call's order (``reports.run.synth`` shares them with a forked worker process). Each
        call then depends on nothing the others do, and what is done with the results is the same
        however ``run_all`` runs them. Without it the starts are solved one after another here, and a
        start whose IPOPT iterate comes within :data:`~design.synthesis.screening.JOIN_TOL` of an
        earlier start's optimum is stopped there and takes that optimum (``Screening.joined``): the same
        optima, fewer iterations.

    Returns
    -------
    Synthesis
        Also when IPOPT fails: ``success`` False, its status, the best point found.

    Raises
    ------
    DesignError
        A bad problem or options; a certifier answer that is not a CertifierVerdict.
    """
    if not isinstance(problem, SynthesisProblem):
        raise DesignError("problem", f"must be a SynthesisProblem, got {type(problem).__name__}")
    options = SynthesisOptions() if options is None else options
    if not isinstance(options, SynthesisOptions):
        raise DesignError("options", f"must be a SynthesisOptions, got {type(options).__name__}")
    say = progress or (lambda message: None)
    timings = {"build": 0.0, "screen": 0.0, "solve": 0.0, "certify": 0.0, "simulate": 0.0}
    screening, round1 = None, []
    t = time.perf_counter()
    entries = decision_entries(problem.controller)
    scen = _Scenarios(problem, entries, options)
    x_ws = classical_start(problem.controller, problem.plant.nominal(), entries)
    lo = np.array([float(e.free.lower) for e in entries])
    hi = np.array([float(e.free.upper) for e in entries])
    scale = np.maximum(np.abs(x_ws), np.maximum(1e-3, 1e-6 * (hi - lo)))
    nlp = _NLP(scen, scale, options)
    ws_costs, _ = nlp.costs(x_ws)
    ws_worst = float(np.max(ws_costs)) if np.all(np.isfinite(ws_costs)) else float("inf")
    norm = ws_worst if math.isfinite(ws_worst) and ws_worst > 0 else 1.0
    timings["build"] += time.perf_counter() - t
    surrogate = ("sign(S) optimized as tanh(S/φ_s), φ_s = 2·|c_{r−1} b|·K·h (the layer the digital sign law "
                 "can hold); the reported figures use sign(S)"
                 if getattr(problem.controller, "switching", None) == "sign" else None)

    rounds: list[Round] = []
    best_x = x_ws
    best_gains = None
    verdict: CertifierVerdict | None = None
    final_status, final_info, success = "not solved", None, False
    for index in range(1, options.max_rounds + 1):
        t = time.perf_counter()
        if index > 1:
            nlp = _NLP(scen, scale, options)
        routh_scale = None
        if nlp.routh is not None:
            r0 = np.abs(np.asarray(nlp.routh(best_x), dtype=float).ravel())
            routh_scale = np.where(r0 > 1e-12, r0, 1.0)
        timings["build"] += time.perf_counter() - t
        if index == 1:
            t = time.perf_counter()
            count = options.screen if scen.closed_form else options.screen_sliding
            ranked, origins, screening = screen(problem, entries, x_ws, count=count, seed=options.seed,
                                                gain_feasible=lambda x: _gain_ok(nlp, x), polish=options.polish)
            starts, start_origins = pick_starts(entries, ranked, origins, options.starts)
            screening = dataclasses.replace(screening, origins=tuple(start_origins))
            timings["screen"] = time.perf_counter() - t
            say(f"screened {screening.points} candidates ({screening.scorer}): {screening.feasible} feasible, "
                f"best worst cost {screening.scores[0]:.6g}; solving from {', '.join(start_origins)}")
        else:
            starts = [best_x]
        t = time.perf_counter()
        candidates = []  # (infeasible, worst cost, order, θ, solution) per solve
        iterations = 0
        joined = []  # (start, earlier start, iteration), numbered from 1

        def solved_from(x0, sol=None):
            """The candidate of a solve from ``x0`` (``sol`` when solved elsewhere, without joins)."""
            nonlocal iterations
            if sol is None:
                sol = nlp.solve(x0, norm, routh_scale, join=True)
                if nlp.joined is not None:  # it met an earlier optimum: that optimum is its candidate
                    start, at = nlp.joined
                    iterations += sol.info.iterations or 0
                    joined.append((len(candidates) + 1, start, at))
                    infeasible, worst, _, theta, target = candidates[start - 1]
                    candidates.append((infeasible, worst, len(candidates), theta, target))
                    return candidates[-1], sol
            iterations += sol.info.iterations or 0
            theta = sol.x[:-1] * scale
            feasible = sol.status.converged and _feasible(nlp, theta)
            worst = float(np.max(nlp.costs(theta)[0]))
            candidates.append((not feasible, worst if math.isfinite(worst) else math.inf, len(candidates), theta, sol))
            if feasible:
                nlp.known.append((np.asarray(sol.x, dtype=float).copy(), len(candidates)))
            return candidates[-1], sol

        def said(si, candidate, sol):
            met = f", stopped on meeting start {joined[-1][1]}'s optimum" if candidate[4] is not sol else ""
            say(f"round {index}, start {si + 1}/{len(starts)}: {candidate[4].info.status}, worst cost "
                f"{candidate[1]:.6g}, {sol.info.iterations} iterations{met}")

        if run_all is not None and len(starts) > 1:  # solved elsewhere, each without the others: no joins
            solutions = run_all([functools.partial(nlp.solve, x0, norm, routh_scale) for x0 in starts])
            for si, (x0, solution) in enumerate(zip(starts, solutions)):
                said(si, *solved_from(x0, solution))
        else:
            for si, x0 in enumerate(starts):
                said(si, *solved_from(x0))
        if scen.closed_form:  # every round: its constraints may move the best basin
            for hop in range(options.hops):
                best_c = min((c for c in candidates if not c[0]), key=lambda c: c[1], default=None)
                x_hop = None if best_c is None else hop_start(problem, entries, best_c[3],
                                                               lambda x: _gain_ok(nlp, x))
                if x_hop is None:
                    break
                (infeasible, worst, _, _, sol), _ = solved_from(x_hop)
                if index == 1:
                    screening = dataclasses.replace(screening, origins=screening.origins + (f"hop {hop + 1}",))
                say(f"round {index}, hop {hop + 1}: {sol.info.status}, worst cost {worst:.6g}")
                if infeasible or not worst < best_c[1]:
                    break
        if index == 1:
            screening = dataclasses.replace(screening.with_solved([c[1] if not c[0] else math.inf
                                                                   for c in candidates]), joined=tuple(joined))
            round1 = [(c[0], c[3]) for c in candidates]
        candidates.sort(key=lambda c: (c[0], c[1], c[2]))
        infeasible, worst, _, theta, sol = candidates[0]
        timings["solve"] += time.perf_counter() - t
        best_x = np.clip(theta, lo, hi)
        best_gains = _rounded(nlp, problem, entries, best_x, feasible=not infeasible)
        exact_x = _theta_of(entries, best_gains)
        worst = float(np.max(nlp.costs(exact_x)[0]))
        final_status, final_info = sol.info.status, sol.info
        success = sol.status.converged and not infeasible
        counterexample = None
        if certifier is not None and success:
            t = time.perf_counter()
            verdict = certifier(problem.controller.with_gains(best_gains))
            timings["certify"] += time.perf_counter() - t
            if not isinstance(verdict, CertifierVerdict):
                raise DesignError("certifier", f"must return a CertifierVerdict, got {type(verdict).__name__}")
            counterexample = verdict.counterexample
        elif certifier is not None:
            verdict = CertifierVerdict(False, f"not certified: the solver did not find a feasible optimum "
                                              f"(IPOPT: {sol.info.status}, {iterations} iterations)")
        rounds.append(Round(index, len(scen.runs), dict(best_gains), worst, sol.info.status, iterations,
                            None if verdict is None else verdict.certified,
                            "" if verdict is None else verdict.reason, counterexample, sol.info,
                            None if verdict is None else verdict.frequency))
        say(f"round {index}: worst cost {worst:.6g} over {len(scen.runs)} runs; "
            + ("no certifier" if verdict is None else ("certified" if verdict.certified else verdict.reason)))
        if verdict is None or verdict.certified or counterexample is None or not success:
            break
        if index == options.max_rounds:
            verdict = CertifierVerdict(False, f"{verdict.reason} (round limit {options.max_rounds} reached with "
                                              "a counterexample left)")
            break
        if verdict.frequency is not None:
            if scen.has_peak(counterexample, verdict.frequency):
                verdict = CertifierVerdict(False, f"{verdict.reason} (the counterexample persists: its plant and "
                                                  "frequency are constrained already)")
                break
            scen.add_peak(counterexample, verdict.frequency)
            continue
        if scen.has(counterexample):
            verdict = CertifierVerdict(False, f"{verdict.reason} (the counterexample persists: it is already a "
                                              "scenario, and the design optimal over the scenarios fails there)")
            break
        scen.add(counterexample)
    t = time.perf_counter()
    controller = problem.controller.with_gains(best_gains)
    final_x = _theta_of(entries, best_gains)
    final_costs, _ = nlp.costs(final_x)
    opt_costs = tuple(ScenarioCost(scen.plants[p][1], scen.plants[p][0], scen.disturbances[d][0],
                                   scen.plants[p][2], float(final_costs[i])) for i, (p, d) in enumerate(scen.runs))
    simulated = scenario_costs(problem, controller, scen.plants) if options.simulate else ()
    timings["simulate"] = time.perf_counter() - t
    if verdict is None:
        reason = "no certifier given" if success else f"the solver did not converge (IPOPT: {final_status})"
    else:
        reason = verdict.reason
    feasible, infeasible_reason = _feasibility(problem, entries, screening, round1)
    if feasible is False:
        reason = infeasible_reason
    elif infeasible_reason:  # feasible, by a stabilizing gain the proof's search met and no solved start reached
        reason = f"{reason}; {infeasible_reason}"
        infeasible_reason = ""
    return Synthesis(
        problem=problem, gains=dict(best_gains), controller=controller, success=success, status=final_status,
        certified=None if verdict is None else verdict.certified, reason=reason,
        worst_cost=float(np.max(final_costs)), scenario_costs=opt_costs, simulated=simulated,
        warm_start=_entry_dict(entries, x_ws), warm_start_cost=ws_worst, rounds=tuple(rounds),
        solver=final_info, timings=timings, surrogate=surrogate, active_limits=_active(nlp, problem, final_x),
        grid_peaks=_grid_peaks(nlp, final_x), peak_plants=len(scen.peak_plants), peak_frequencies=len(scen.omegas),
        screening=screening, feasible=feasible, infeasible_reason=infeasible_reason,
        narrowed=narrowed_bounds(problem, entries, options))


def _feasibility(problem: SynthesisProblem, entries, screening: Screening | None, round1) -> tuple[bool | None, str]:
    """Whether some screened candidate or solved start is stable on every vertex plant (see :class:`Synthesis`).

    Linear loops only (else ``(None, "")``): a candidate whose digital loop is stable on every run, or a
    feasible solved start, decides True; otherwise the solved starts' optima and the candidates of least
    spectral radius are decided exactly (:func:`design.synthesis.screening.vertex_stability`) and, when none
    is Hurwitz on every vertex plant, the bounds as a whole
    (:func:`design.synthesis.infeasibility.prove_unstabilizable`): True when that search meets a stabilizing
    gain (the line then names it, for the solver's reason); else False, and the line says whether no gain
    within the bounds is *proven* to stabilize the family or only none was found, and names the least
    unstable point found.
    """
    if screening is None or closed_form_reason(problem) is not None:
        return None, ""
    if screening.stable > 0 or any(not infeasible for infeasible, _ in round1):
        return True, ""
    points = [x for _, x in round1] + list(screening.least_unstable)
    best = None
    for x in points:
        stable, worst, gains = vertex_stability(problem, entries, np.asarray(x, dtype=float))
        if stable is True:
            return True, ""
        if best is None or worst < best[0]:
            best = (worst, gains)
    found = (f"best found: worst closed-loop root real part {best[0]:+.3g} at "
             + ", ".join(f"{k}={float(v):.6g}" for k, v in best[1].items()))
    proof = prove_unstabilizable(problem, entries)
    if proof is not None and proof.stabilizing is not None:
        gains = ", ".join(f"{k}={float(v):.6g}" for k, v in proof.stabilizing.items())
        return True, (f"the bounds hold a gain that stabilizes every vertex plant's continuous loop ({gains}, "
                      f"proven in ball arithmetic), which no solved start reached")
    if proof is not None and proof.proven:
        boxes = "1 box" if proof.boxes == 1 else f"{proof.boxes} boxes"
        return False, (f"no gain within the declared bounds stabilizes every vertex plant (proven: the bounds are "
                       f"covered by {boxes} in each of which a vertex plant's continuous loop fails its Routh test, "
                       f"in ball arithmetic; {found})")
    why = "" if proof is None else f"; not proven for the whole bounds: {proof.reason}"
    return False, (f"no gain found within the declared bounds that stabilizes every vertex plant ({len(points)} "
                   f"candidates decided exactly{why}; {found})")
