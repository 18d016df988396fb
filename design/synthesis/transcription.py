"""The sampled-data closed loop of every scenario, traced into CasADi functions of the gains.

One sample of one run is the simulator's: the measurements ``m = (y, d̂, u,
drift, e1 …)`` of the extended state, the control law of :mod:`design.control.laws`
evaluated over :func:`design.control.laws.casadi_namespace` (the same functions the
batch simulator calls on numpy arrays), and the exact sampled map
``[x; m]_{k+1} = z_k G`` with the matrix of
:func:`design.simulation.engine.structure_matrix` and the exogenous columns of
:func:`design.simulation.engine.exogenous_inputs` — nothing is re-derived here. The
sample is traced once into an SX function; ``unroll`` samples form one block
and ``mapaccum`` chains the blocks over the horizon (``K + 1`` samples); the
costs are accumulated in the state. ``map`` evaluates the horizon over the
scenario plants, whose matrices ``G`` are an input.

Per run the accumulated quantities are

- the weighted cost: the trapezoid ``∫t|e| dt`` (``|e| ≈ sqrt(e² + w²)``),
  ``∫u² dt`` and ``Σ|u_{k+1} − u_k|`` (smoothed the same way) —
  :func:`design.simulation.metrics.compute_metrics`'s ``itae``, ``energy_u`` and ``tv_u`` —
  each term traced only when its weight is > 0;
- for each limit, ``Σ_k mask_k exp(β v_k)`` of its violation ``v_k`` (overshoot
  over the set-point window, ``|e| − 2 %|r|`` after the settling time, ``|u_c| −
  u_max``), so ``log(Σ)/β >= max_k v_k`` is a smooth, conservative bound of the
  largest violation.

The derivatives are forward sensitivities ``S_{k+1} = ∂F/∂X S_k + ∂F/∂θ``
propagated with the state (``∂F`` by CasADi's AD of the traced sample), one
pass for the values and the whole Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from design.control.laws import casadi_namespace, pid_step, sliding_coefficients, sliding_step, switching
from design.control.linear import PID
from design.plant.transfer import TransferFunction
from design.simulation.discretize import closed_loop_matrices, discretize, sliding_rows
from design.simulation.engine import exogenous_inputs, structure_matrix
from .laws_of import gain_values, is_sliding, law_parameters

__all__ = ["Structure", "scenario_structure", "LoopFunction", "build_loop", "omegas_of", "limit_names", "LIMITS",
           "SHARPNESS"]

#: The limits, in accumulator order.
LIMITS = ("overshoot", "settling_time", "u_max")
#: ``β·scale`` of the smooth maximum ``log Σ exp(β v)/β`` of a limit's violation (``scale``: ``|r|`` or ``u_max``).
SHARPNESS = 200.0
_EXP_CAP = 600.0  # exp(600) is finite in double precision


def limit_names(problem) -> tuple[str, ...]:
    """The time-domain limits ``problem`` sets, in :data:`LIMITS` order (the order of every limit row)."""
    return tuple(name for name in LIMITS if getattr(problem.limits, name) is not None)


def omegas_of(profile) -> list[float]:
    """The sinusoid frequencies of a profile, sorted (the slot order of its exogenous columns)."""
    return [] if profile is None else sorted({s.omega for s in profile.sinusoids()})


@dataclass(frozen=True, slots=True)
class Structure:
    """One scenario plant's sampled-data matrices for one disturbance profile.

    Attributes
    ----------
    G : ndarray (n_z, n_e)
        :func:`design.simulation.engine.structure_matrix` (no noise columns).
    u_v : float
        Feedthrough of the command to the plant input (1 without a low-pass filter).
    b : float
        The model's high-frequency gain (sliding laws; 1 otherwise).
    """

    G: np.ndarray
    u_v: float
    b: float


def scenario_structure(problem, plant: TransferFunction, profile, h: float) -> Structure:
    """The matrices of ``plant`` in the loop of ``problem`` at sample time ``h`` (see :class:`Structure`)."""
    lpf = problem.lpf.tau if problem.lpf else None
    dob = problem.dob
    lin = closed_loop_matrices(plant, lpf, dob.pn if dob else None, dob.q if dob else None)
    omegas = omegas_of(profile)
    disc = discretize(lin, h, omegas)
    sliding = is_sliding(problem.controller)
    rows = sliding_rows(plant, problem.model) if sliding else None
    r = problem.model.relative_degree if sliding else 1
    G = structure_matrix(lin, disc, rows, lin.A.shape[0], r, omegas, False)
    return Structure(G, float(lin.u_v), float(rows[2]) if rows is not None else 1.0)


def stack(structures: Sequence[Structure]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The scenario plants' ``G``, ``b``, ``u_v`` concatenated horizontally, for a mapped horizon."""
    return (np.hstack([s.G for s in structures]), np.array([[s.b for s in structures]]),
            np.array([[s.u_v for s in structures]]))


@dataclass(frozen=True)
class LoopFunction:
    """The horizon of one run under one disturbance profile, as CasADi functions of ``θ``.

    Each function takes ``(θ, G, b, u_v, table)`` for one plant
    (:class:`Structure`; ``map`` them over plants).

    Attributes
    ----------
    value : casadi.Function
        The accumulated quantities ``a``: the run's weighted cost
        ``itae·∫t|e| + effort·∫u² + chattering·Σ|Δu|``, then one sum per limit
        (see the module docstring).
    jacobian : casadi.Function
        ``(a, ∂a/∂θ)``.
    trajectory : casadi.Function
        ``(y_k, u_c,k)``, ``2 × (K + 1)``.
    table : ndarray
        The per-sample inputs of the profile: exogenous columns, ``t_k``, trapezoid
        weight, ``k > 0``, one mask per limit.
    limits : tuple of (name, β)
        The limits accumulated, with the sharpness of their smooth maximum.
    """

    value: Any
    jacobian: Any
    trajectory: Any
    table: np.ndarray
    limits: tuple


def build_loop(problem, entries, profile, h: float, *, smoothing: float, unroll: int = 5,
               tag: str = "") -> LoopFunction:
    """Trace one run of ``problem`` under ``profile`` at sample time ``h`` into CasADi functions.

    Parameters
    ----------
    problem : SynthesisProblem
    entries : sequence of design.synthesis.laws_of.Entry
        The decision variables ``θ`` (unscaled gains).
    profile : disturbance profile or None
    h : float
        Sample time of the transcription [s].
    smoothing : float
        Width ``w`` of the smooth absolute values, relative to ``|r|`` (ITAE) or
        to the largest command limit (TV).
    unroll : int
        Samples per block (speed only).
    tag : str
        Suffix of the functions' names (distinct names for one compiled library).

    Returns
    -------
    LoopFunction
    """
    import casadi as ca

    xp = casadi_namespace()
    controller = problem.controller
    sliding = is_sliding(controller)
    r = problem.model.relative_degree if sliding else 1
    sample = scenario_structure(problem, problem.plant.nominal(), profile, h)
    n_z, n_e = sample.G.shape
    N = n_e - 4 - (r - 1)
    n_exo = n_z - N - 1
    K = int(round(problem.horizon / h))
    ref = problem.reference
    lim = problem.limits
    scales = {"overshoot": abs(ref), "settling_time": abs(ref), "u_max": lim.u_max or 1.0}
    limits = tuple((name, SHARPNESS / scales[name]) for name in limit_names(problem))
    n_acc = 1 + len(limits)
    n_th = len(entries)

    theta = ca.SX.sym("theta", n_th)
    G = ca.SX.sym("G", n_z, n_e)
    b = ca.SX.sym("b")
    u_v = ca.SX.sym("u_v")
    n_law = 3 if isinstance(controller, PID) else 1
    keep_u = bool(problem.weights.chattering)
    n_x = n_e + n_law + n_acc + (1 if keep_u else 0)
    X = ca.SX.sym("X", n_x)  # [x; m] | law state | accumulators | u_prev (for the chattering cost)
    n_in = n_exo + 3 + len(limits)
    inp = ca.SX.sym("inp", n_in)  # exogenous | t_k | trapezoid weight | (k > 0) | a mask per limit
    ext, law_state = X[:n_e], X[n_e:n_e + n_law]
    acc = X[n_e + n_law:n_e + n_law + n_acc]
    u_prev = X[n_x - 1] if keep_u else 0.0
    exo, t_k, w_k, later = inp[:n_exo], inp[n_exo], inp[n_exo + 1], inp[n_exo + 2]
    x, m = ext[:N], ext[N:]
    y = m[0]
    e = ref - y
    values = gain_values(controller, entries, [theta[i] for i in range(n_th)])
    params = law_parameters(controller, values, r)
    if isinstance(controller, PID):
        u_c, nxt = pid_step(xp, e, (law_state[0], law_state[1], law_state[2]), params, h, controller.anti_windup)
        law_next = ca.vertcat(*nxt)
    else:
        kind = params.pop("kind")
        coef = sliding_coefficients(xp, {**params, "b": b}, r)
        if kind == "sign":
            # the surrogate tanh(S/φ_s) of sign(S), φ_s = 2·|c_{r−1} b|·K·h: the digital sign law cannot
            # hold S closer to 0 than about |c_{r−1} b|·K·h, and inside this layer the sampled loop's
            # gain is 1/2, so its trajectories (and their sensitivities) stay smooth
            phi_s = 2 * ca.fabs(coef.c[r - 1] * b) * params["k"] * h + 1e-12  # > 0 at K = 0
            kind = lambda xp_, s, width: switching(xp_, "tanh", s, phi_s)
        e_derivs = [e] + [m[4 + j] for j in range(r - 1)]
        u_c, _, law_next = sliding_step(xp, e_derivs, m[3], law_state[0], coef, h, kind)
    u = u_v * u_c + m[2]  # the plant input, as the simulator records it
    w_e = smoothing * abs(ref)
    w_u = smoothing * (lim.u_max or 1.0)
    wt = problem.weights
    cost = wt.itae * w_k * t_k * ca.sqrt(e * e + w_e * w_e)
    if wt.effort:
        cost = cost + wt.effort * w_k * u * u
    if wt.chattering:
        cost = cost + wt.chattering * later * ca.sqrt((u - u_prev) ** 2 + w_u * w_u)
    acc_next = [acc[0] + cost]
    sgn = 1.0 if ref > 0 else -1.0
    for j, (name, beta) in enumerate(limits):
        if name == "overshoot":
            v = sgn * y - abs(ref) * (1 + lim.overshoot / 100)
        elif name == "settling_time":
            v = ca.sqrt(e * e + w_e * w_e) - 0.02 * abs(ref)
        else:
            v = ca.sqrt(u_c * u_c + w_u * w_u) - lim.u_max
        acc_next.append(acc[1 + j] + inp[n_exo + 3 + j] * ca.exp(ca.fmin(beta * v, _EXP_CAP)))
    z = ca.vertcat(x, u_c, exo)
    X_next = ca.vertcat(ca.mtimes(G.T, z), law_next, *acc_next, *([u] if keep_u else []))
    out = ca.vertcat(y, u_c)
    S = ca.SX.sym("S", n_x, n_th)
    S_next = ca.mtimes(ca.jacobian(X_next, X), S) + ca.jacobian(X_next, theta)
    fixed = [theta, G, b, u_v]
    step = ca.Function("sample", [X, inp, *fixed], [X_next, out])
    sens = ca.Function("sample_sens", [X, S, inp, *fixed], [X_next, S_next])

    blocks = -(-(K + 1) // unroll)
    Xb, Sb, inb = ca.SX.sym("X", n_x), ca.SX.sym("S", n_x, n_th), ca.SX.sym("inp", n_in, unroll)
    Xc, Sc, outs = Xb, Sb, []
    for j in range(unroll):
        Xc, o = step(Xc, inb[:, j], *fixed)
        outs.append(o)
    block = ca.Function("block", [Xb, inb, *fixed], [Xc, ca.horzcat(*outs)])
    Xc = Xb
    for j in range(unroll):
        Xc, Sc = sens(Xc, Sc, inb[:, j], *fixed)
    block_sens = ca.Function("block_sens", [ca.vertcat(Xb, ca.vec(Sb)), inb, *fixed], [ca.vertcat(Xc, ca.vec(Sc))])

    th, Gm, bm, uvm = ca.MX.sym("theta", n_th), ca.MX.sym("G", n_z, n_e), ca.MX.sym("b"), ca.MX.sym("u_v")
    table_sym = ca.MX.sym("table", n_in, blocks * unroll)
    args = [th, Gm, bm, uvm, table_sym]
    a0 = n_e + n_law
    Xs, Ys = block.mapaccum("samples", blocks)(ca.MX.zeros(n_x), table_sym, th, Gm, bm, uvm)
    final = Xs[:, -1]
    value = ca.Function(f"value{tag}", args, [final[a0:a0 + n_acc]])
    trajectory = ca.Function(f"trajectory{tag}", args, [Ys[:, :K + 1]])
    XS = block_sens.mapaccum("samples_sens", blocks)(ca.MX.zeros(n_x * (1 + n_th)), table_sym, th, Gm, bm, uvm)
    fs = XS[:, -1]
    dS = ca.reshape(fs[n_x:], n_x, n_th)
    jacobian = ca.Function(f"jacobian{tag}", args, [fs[a0:a0 + n_acc], dS[a0:a0 + n_acc, :]])

    tgrid = np.arange(K + 1) * h
    weights = np.full(K + 1, h)
    weights[0] = weights[-1] = h / 2
    table = np.zeros((n_in, blocks * unroll))  # padding samples after t_K weigh nothing
    table[:n_exo, :K + 1] = exogenous_inputs(profile, K, h, omegas_of(profile)).T
    table[n_exo, :K + 1] = tgrid
    table[n_exo + 1, :K + 1] = weights
    table[n_exo + 2, 1:K + 1] = 1.0
    t_end = problem.window_end(profile)
    in_window = tgrid < t_end - 1e-12 * max(1.0, t_end)
    for j, (name, _) in enumerate(limits):
        if name == "overshoot":
            mask = in_window
        elif name == "settling_time":
            mask = in_window & (tgrid >= lim.settling_time)
        else:
            mask = np.ones(K + 1, dtype=bool)
        table[n_exo + 3 + j, :K + 1] = mask
    return LoopFunction(value, jacobian, trajectory, table, limits)
