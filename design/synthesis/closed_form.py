"""The linear sampled-data loop in closed form: the costs of a batch of gain vectors at once.

Without an actuator limit the digital PID is linear: :func:`design.control.laws.pid_step`
maps ``(e_k, I_k, D_{k−1}, e_{k−1})`` to ``(u_c,k, I_{k+1}, D_k, e_k)`` by a
matrix, which :func:`pid_matrix` reads off the law itself (evaluated on the
unit vectors, batched over the gains; nothing is re-derived). With the
simulator's own sampled map of the analog part, ``[x; m]_{k+1} = z_k G``
(:func:`design.simulation.engine.structure_matrix` through
:func:`design.synthesis.transcription.scenario_structure`, ``m = (y, d̂, u, …)``),
the closed loop of one (gain vector, plant) pair is

.. math::

    ξ_{k+1} = Φ ξ_k + Γ w_k, \\qquad ξ = ([x; m], I, D_{k−1}, e_{k−1}),
    \\quad w_k = (r, \\text{the exogenous columns of } z_k)

(:func:`design.simulation.engine.exogenous_inputs`). The inputs are a sum of
*events*: piecewise-affine columns (the reference, the disturbance's
piecewise-linear part) split at their breakpoints into steps and ramps, and
each sinusoid a geometric sequence ``Re(q λ^j)``, ``λ = e^{iωh}``. Each event
has an exact particular response (constant plus ramp, or ``Re(p λ^j)``) and
a transient ``Φ^j v``, so every output ``y, u_c, u`` is a closed-form term
minus ``C Φ^{k−k_e} v_e``; those rows come from ``C Φ^{Bj}`` and ``Φ^m v``
(``B = ⌈√(K+1)⌉``), about ``2√K`` batched products per (gain, plant) pair
instead of ``K`` steps. The cost is the synthesis cost
(:func:`design.synthesis.minimax.scenario_costs`: ``itae·ITAE + effort·∫u² +
chattering·TV(u)``, :func:`design.simulation.metrics.compute_metrics`'s
definitions, the exact ``|·|``), and every limit of the problem is evaluated
on the samples. A pair whose ``Φ`` has spectral radius ``>= 1`` is *unstable*:
cost ``inf``, not computed. Agreement with :func:`design.simulation.simulate`
is to round-off (``tests/design/test_synthesis_closed_form.py``).

Examples
--------
>>> from design.control.linear import PID
>>> from design.control.gains import FreeGain
>>> from design.plant.interval_plant import IntervalPlant
>>> from design.synthesis.problem import SynthesisProblem
>>> plant = IntervalPlant.from_nominal([1], [1, 2, 1], 0.1)
>>> pid = PID(FreeGain(0, 10), 1, 0, n=100)
>>> problem = SynthesisProblem(plant, pid, horizon=2.0, sample_time=0.01)
>>> loop = closed_form_loop(problem)
>>> out = loop.evaluate(np.array([[1.0], [2.0]]))
>>> out.costs.shape, bool(out.worst[1] < out.worst[0])
((2, 8), True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from design.control.laws import NUMPY, pid_step
from design.control.linear import PID
from design.errors import DesignError
from design.simulation.engine import exogenous_inputs
from design.simulation.metrics import trapezoid
from .laws_of import decision_entries, gain_values, law_parameters
from .transcription import SHARPNESS, limit_names, omegas_of, scenario_structure

__all__ = ["closed_form_reason", "pid_matrix", "ClosedFormLoop", "GainCosts", "closed_form_loop", "UNSTABLE_RADIUS"]

#: A pair is unstable when the spectral radius of its ``Φ`` is at least this.
UNSTABLE_RADIUS = 1.0 - 1e-12
#: Bytes of the trajectories a batch of costs holds at once: the pairs are evaluated in chunks within it, small
#: enough for the outputs to stay in the cache (4 MB: 134 gains x 8 plants 1.5x faster than at 48 MB, the
#: same floats; 12 gains alike).
_CHUNK_BYTES = 4 * 2 ** 20
#: The same for the costs with their derivatives (the sensitivities' augmented outputs): at 4-8 MB, one or two
#: plants a chunk, the calls cost more than the cache saves; 48 MB holds the 8 vertex plants at once.
_TERMS_CHUNK_BYTES = 48 * 2 ** 20


def closed_form_reason(problem) -> str | None:
    """Why ``problem``'s loop has no closed form here, or None when it has one.

    The loop is linear for a PID without actuator limit (``u_max``); the sliding laws
    and the saturated PID are not.
    """
    c = problem.controller
    if not isinstance(c, PID):
        return f"the {type(c).__name__} law is not linear"
    if c.u_max is not None:
        return "the PID's actuator limit u_max makes the loop nonlinear"
    return None


def pid_matrix(controller: PID, entries, thetas: np.ndarray, h: float) -> np.ndarray:
    """The matrix of one sample of :func:`~design.control.laws.pid_step`, per gain vector.

    Parameters
    ----------
    controller : PID
        Without ``u_max``.
    entries : sequence of Entry
        :func:`design.synthesis.laws_of.decision_entries`.
    thetas : ndarray (B, len(entries))
    h : float
        Sample time [s].

    Returns
    -------
    ndarray (B, 4, 4)
        ``(u_c, I_{k+1}, D_k, e_k) = L (e_k, I_k, D_{k−1}, e_{k−1})``, read off ``pid_step``
        on the unit vectors (checked linear: the zero input gives zero).
    """
    B = thetas.shape[0]
    values = gain_values(controller, entries, [thetas[:, i:i + 1] for i in range(len(entries))])
    with np.errstate(divide="ignore", invalid="ignore"):  # kt = Ki/Kp at Kp = 0: read only with an actuator limit
        params = law_parameters(controller, values, 1)
    if params[4] is not None:
        raise DesignError("controller.u_max", "a PID with an actuator limit is not linear; no closed form")
    basis = np.eye(5)[1:]  # probe 0: the zero input; probes 1–4: the unit vectors (e, I, D, e_prev)
    u, nxt = pid_step(NUMPY, basis[0], (basis[1], basis[2], basis[3]), params, h, controller.anti_windup)
    rows = [np.broadcast_to(np.asarray(v, dtype=float), (B, 5)) for v in (u, *nxt)]
    out = np.stack(rows, axis=1)  # (B, 4, 5)
    if np.any(out[:, :, 0] != 0):
        raise DesignError("controller", "pid_step is not linear here (a nonzero response to zero input)")
    return np.ascontiguousarray(out[:, :, 1:])


@dataclass(frozen=True)
class GainCosts:
    """The costs of a batch of gain vectors over the runs (plants × disturbances).

    Attributes
    ----------
    thetas : ndarray (B, n)
        The gain vectors (decision entries' order).
    runs : tuple of (str, str)
        ``(plant label, disturbance name)`` of each run, disturbance-major (the synthesis order).
    costs : ndarray (B, runs)
        The weighted cost; ``inf`` where unstable.
    radius : ndarray (B, runs)
        Spectral radius of the closed-loop ``Φ`` (``< 1``: the digital loop is stable).
    limit_names : tuple of str
        The problem's time-domain limits (``"overshoot"``, ``"settling_time"``, ``"u_max"``).
    violations : ndarray (B, runs, len(limit_names))
        Each limit's largest violation on the samples (``> 0`` violated; in %, of ``|e|``, of ``|u_c|``);
        ``inf`` where unstable.
    """

    thetas: np.ndarray
    runs: tuple
    costs: np.ndarray
    radius: np.ndarray
    limit_names: tuple
    violations: np.ndarray

    @property
    def worst(self) -> np.ndarray:
        """The worst cost over the runs, per gain vector."""
        return self.costs.max(axis=1)

    @property
    def stable(self) -> np.ndarray:
        """Whether every run's digital loop is stable, per gain vector."""
        return np.all(self.radius < UNSTABLE_RADIUS, axis=1)

    @property
    def feasible(self) -> np.ndarray:
        """Stable on every run and no limit violated, per gain vector."""
        ok = self.stable
        if self.violations.shape[2]:
            ok = ok & np.all(self.violations <= 0, axis=(1, 2))
        return ok


def _events(W: np.ndarray, tol: float):
    """Split the piecewise-affine columns ``W`` (K+1, m) into ``(k_e, step, ramp)`` events.

    ``W_k = Σ_e [step_e + ramp_e·(k − k_e)]·1[k >= k_e]``; raises when ``W`` is not piecewise affine.
    """
    K1 = W.shape[0]
    c2 = np.zeros_like(W)
    c2[2:] = W[2:] - 2 * W[1:-1] + W[:-2]
    starts = sorted({0, 1} | set(np.nonzero(np.any(np.abs(c2) > tol, axis=1))[0].tolist()))
    starts = [k for k in starts if k < K1]
    events, alpha, beta, k_prev = [], np.zeros(W.shape[1]), np.zeros(W.shape[1]), 0
    rebuilt = np.zeros_like(W)
    for i, k in enumerate(starts):
        end = starts[i + 1] if i + 1 < len(starts) else K1
        a = W[k]
        b = W[k + 1] - W[k] if end - k >= 2 else beta
        step = a - (alpha + beta * (k - k_prev))
        ramp = b - beta
        if np.any(np.abs(step) > tol) or np.any(np.abs(ramp) > tol):
            events.append((k, step, ramp))
        j = np.arange(K1 - k)[:, None]
        rebuilt[k:] += step + ramp * j
        alpha, beta, k_prev = a, b, k
    if np.max(np.abs(rebuilt - W), initial=0.0) > 1e3 * tol:
        raise DesignError("disturbance", "its piecewise-linear part is not piecewise affine on the sample grid")
    return events


@dataclass(frozen=True)
class _Profile:
    """One disturbance's inputs: the table ``w`` and its events."""

    name: str
    W: np.ndarray  # (K+1, 1 + n_exo): r, then the exogenous columns
    affine: tuple  # (k_e, step, ramp) over all columns (zero on the sinusoid columns)
    geometric: tuple  # (k_s, q complex over all columns, λ)
    window: np.ndarray  # samples of the set-point window
    settle: np.ndarray | None  # samples of the settling window


@dataclass(frozen=True)
class ClosedFormLoop:
    """The matrices of a linear synthesis problem's runs (see :func:`closed_form_loop`).

    Attributes
    ----------
    problem : SynthesisProblem
    entries : tuple of Entry
    plants : tuple of (str, TransferFunction)
    sample_time : float
    """

    problem: object
    entries: tuple
    plants: tuple
    sample_time: float
    _structures: tuple  # per profile: (G (P, n_z, n_e), u_v (P,))
    _profiles: tuple

    @property
    def runs(self) -> tuple:
        """``(plant label, disturbance name)`` per run, disturbance-major."""
        return tuple((label, p.name) for p in self._profiles for label, _ in self.plants)

    def evaluate(self, thetas) -> GainCosts:
        """The costs, stability and limit violations of every gain vector of ``thetas`` (B, n) on every run."""
        th = np.atleast_2d(np.asarray(thetas, dtype=float))
        if th.ndim != 2 or th.shape[1] != len(self.entries):
            raise DesignError("thetas", f"must have shape (B, {len(self.entries)}), got {np.shape(thetas)}")
        L = pid_matrix(self.problem.controller, self.entries, th, self.sample_time)
        P = len(self.plants)
        names = limit_names(self.problem)
        costs, radius, viol = [], [], []
        for (G, u_v), prof in zip(self._structures, self._profiles):
            c, rho, v = _profile_costs(self.problem, L, G, u_v, prof, self.sample_time, names)
            costs.append(c), radius.append(rho), viol.append(v)
        B = th.shape[0]
        return GainCosts(th, self.runs, np.concatenate(costs, axis=1).reshape(B, -1),
                         np.concatenate(radius, axis=1).reshape(B, -1), names,
                         np.concatenate(viol, axis=1).reshape(B, len(self._profiles) * P, len(names)))


    def terms(self, theta, *, jacobian: bool = False) -> "LoopTerms":
        """The synthesis NLP's terms at one gain vector: costs and smooth limits per run, and their gradients.

        The limits are :mod:`design.synthesis.transcription`'s smooth maxima
        ``log(Σ_k exp(β v_k))/β`` of each limit's violation ``v_k`` over its
        samples (a smooth, conservative bound of the largest; ``β`` =
        ``SHARPNESS`` over ``|r|`` or ``u_max``); the costs are the exact
        ones of :meth:`evaluate`. The gradients (``jacobian=True``) are exact
        up to round-off: the sensitivities ``σ_i = ∂ξ/∂θ_i`` obey
        ``σ_{i,k+1} = Φ σ_{i,k} + (∂Φ/∂θ_i) ξ_k + (∂Γ/∂θ_i) w_k``, a linear
        system driven by the same inputs, so the closed form of the
        augmented system ``(ξ, σ_1 … σ_n)`` gives every output's derivative
        at every sample (``∂Φ/∂θ_i`` from ``∂L/∂θ_i``, a central difference of
        :func:`pid_matrix` with a relative step of 1e-4: exact up to
        round-off where ``L`` is affine in the entries, as it is in the
        parallel gains ``kp, ki, kd``; second-order accurate otherwise, e.g.
        for a free ``ti`` of the ideal form). The derivative of ``|x|`` at 0
        is taken as 0.

        Parameters
        ----------
        theta : array_like (n,)
        jacobian : bool

        Returns
        -------
        LoopTerms
        """
        th = np.asarray(theta, dtype=float).reshape(1, -1)
        if th.shape[1] != len(self.entries):
            raise DesignError("theta", f"must have {len(self.entries)} entries, got {th.shape[1]}")
        c = self.problem.controller
        L = pid_matrix(c, self.entries, th, self.sample_time)
        dL = None
        if jacobian:
            n = th.shape[1]
            step = _DIFF_STEP * np.maximum(1.0, np.abs(th[0]))
            probes = np.repeat(th, 2 * n, axis=0)
            probes[np.arange(n), np.arange(n)] += step
            probes[n + np.arange(n), np.arange(n)] -= step
            Lp = pid_matrix(c, self.entries, probes, self.sample_time)
            dL = (Lp[:n] - Lp[n:]) / (2 * step)[:, None, None]
        names = limit_names(self.problem)
        parts = [_profile_terms(self.problem, L, dL, G, u_v, prof, self.sample_time, names)
                 for (G, u_v), prof in zip(self._structures, self._profiles)]
        joined = [np.concatenate([part[i] for part in parts]) if parts[0][i] is not None else None
                  for i in range(5)]
        return LoopTerms(self.runs, names, *joined)


@dataclass(frozen=True)
class LoopTerms:
    """The synthesis NLP's terms at one gain vector (:meth:`ClosedFormLoop.terms`).

    Attributes
    ----------
    runs : tuple of (str, str)
    limit_names : tuple of str
    costs : ndarray (runs,)
        ``inf`` where unstable.
    limits : ndarray (runs, len(limit_names))
        Smooth maxima of the violations (``<= 0``: met); ``inf`` where unstable.
    radius : ndarray (runs,)
    dcosts : ndarray (runs, n) or None
    dlimits : ndarray (runs, len(limit_names), n) or None
        ``nan`` where unstable.
    """

    runs: tuple
    limit_names: tuple
    costs: np.ndarray
    limits: np.ndarray
    radius: np.ndarray
    dcosts: np.ndarray | None
    dlimits: np.ndarray | None


#: States up to which the powers of ``Φ`` are formed by doubling (measured: 8x faster at 10 states, 1 pair;
#: 2-4x slower at 52, 8 pairs, where the products, not the Python loop, dominate).
_DOUBLING_STATES = 16
#: Relative step of the central difference of the PID matrix (affine in the gains: exact up to round-off).
_DIFF_STEP = 1e-4




def closed_form_loop(problem, plants=None, *, sample_time: float | None = None) -> ClosedFormLoop:
    """The closed-form evaluator of a linear synthesis problem.

    Parameters
    ----------
    problem : SynthesisProblem
        A PID without actuator limit (:func:`closed_form_reason` is None).
    plants : sequence of (label, TransferFunction), optional
        Default ``problem.vertex_plants()``.
    sample_time : float, optional
        Default ``problem.opt_sample_time`` (the optimization's).

    Returns
    -------
    ClosedFormLoop

    Raises
    ------
    DesignError
        The loop is not linear.
    """
    reason = closed_form_reason(problem)
    if reason is not None:
        raise DesignError("controller", f"no closed form: {reason}")
    h = float(problem.opt_sample_time if sample_time is None else sample_time)
    plants = tuple(problem.vertex_plants() if plants is None else ((lab, tf) for lab, tf in plants))
    K = int(round(problem.horizon / h))
    structures, profiles = [], []
    tgrid = np.arange(K + 1) * h
    for name, prof in (list(problem.disturbances) or [("reference", None)]):
        structs = [scenario_structure(problem, tf, prof, h) for _, tf in plants]
        structures.append((np.array([s.G for s in structs]), np.array([s.u_v for s in structs])))
        omegas = omegas_of(prof)
        exo = exogenous_inputs(prof, K, h, omegas)
        W = np.column_stack([np.full(K + 1, problem.reference), exo])
        n_pl = 3  # r, d⁺, Δd
        scale = max(1.0, float(np.max(np.abs(W))))
        affine = _events(W[:, :n_pl], 1e-12 * scale)
        affine = tuple((k, np.concatenate([s, np.zeros(W.shape[1] - n_pl)]),
                        np.concatenate([q, np.zeros(W.shape[1] - n_pl)])) for k, s, q in affine)
        geometric = []
        rebuilt = np.zeros((K + 1, W.shape[1]))
        for sn in (prof.sinusoids() if prof is not None else ()):
            j = omegas.index(sn.omega)
            on = np.nonzero(tgrid >= sn.start - 1e-12 * max(1.0, sn.start))[0]
            if on.size == 0:
                continue
            ks = int(on[0])
            direction = np.zeros(W.shape[1], dtype=complex)
            direction[1 + 3 + 2 * j] = 1.0  # cos column: Re(z)
            direction[1 + 2 + 2 * j] = -1j  # sin column: Re(−i z)
            theta0 = sn.omega * (ks * h - sn.start) + sn.phase
            q = sn.amplitude * np.exp(1j * theta0) * direction
            lam = np.exp(1j * sn.omega * h)
            geometric.append((ks, q, lam))
            rebuilt[ks:] += np.real(q[None, :] * lam ** np.arange(K + 1 - ks)[:, None])
        if np.max(np.abs(rebuilt[:, n_pl:] - W[:, n_pl:]), initial=0.0) > 1e-9 * scale:
            raise DesignError("disturbance", f"{name}: its sinusoids do not match the simulator's inputs")
        t_end = problem.window_end(prof)
        window = np.nonzero(tgrid < t_end - 1e-12 * max(1.0, t_end))[0]
        window = window if window.size >= 2 else np.arange(min(2, K + 1))
        settle = None
        if problem.limits.settling_time is not None:
            settle = window[tgrid[window] >= problem.limits.settling_time]
        profiles.append(_Profile(name, W, affine, tuple(geometric), window, settle))
    return ClosedFormLoop(problem, decision_entries(problem.controller), plants, h, tuple(structures),
                          tuple(profiles))


def _closed_loop(L: np.ndarray, G: np.ndarray, u_v: np.ndarray, *, plant: bool = True):
    """``Φ (B,P,n,n)``, ``Γ (B,P,n,n_w)``, ``C (B,P,3,n)``, ``D (B,P,3,n_w)`` for outputs ``(y, u_c, u)``.

    The four are affine in ``L``; with ``plant=False`` only their part linear in ``L``
    (the plant's own terms left out, and ``L`` taken as it is): the derivative
    along ``L`` when ``L`` is a derivative of the PID matrix.
    """
    B, P = L.shape[0], G.shape[0]
    n_z, n_e = G.shape[1:]
    N = n_e - 4  # state, then m = (y, d̂, u, drift)
    n = n_e + 3
    n_w = 1 + n_z - N - 1
    L = L.copy()
    if plant:
        # With Ki = 0 the integral never leaves 0 (I_0 = 0 and nothing drives it): its mode at 1 is not
        # reached, so I_{k+1} = 0 gives the same trajectories and keeps it out of the spectral radius.
        L[:, 1, 1] = np.where(np.all(L[:, 1, [0, 2, 3]] == 0, axis=1), 0.0, L[:, 1, 1])
    Q = np.zeros((4, n))  # (e, I, D_{k−1}, e_{k−1}) from ξ (plus r in e)
    Q[0, N] = -1.0
    Q[1, n_e], Q[2, n_e + 1], Q[3, n_e + 2] = 1.0, 1.0, 1.0
    LQ = L @ Q  # (B, 4, n)
    Lr = L[:, :, 0]  # (B, 4): the r column
    Gx, gu, Ge = G[:, :N, :], G[:, N, :], G[:, N + 1:, :]
    Phi = np.zeros((B, P, n, n))
    if plant:
        Phi[:, :, :n_e, :N] = np.swapaxes(Gx, 1, 2)[None]
    Phi[:, :, :n_e, :] += gu[None, :, :, None] * LQ[:, None, 0:1, :]
    Phi[:, :, n_e:, :] = LQ[:, None, 1:, :]
    Gam = np.zeros((B, P, n, n_w))
    Gam[:, :, :n_e, 0] = gu[None] * Lr[:, None, 0:1]
    Gam[:, :, n_e:, 0] = Lr[:, None, 1:]
    if plant:
        Gam[:, :, :n_e, 1:] = np.swapaxes(Ge, 1, 2)[None]
    C = np.zeros((B, P, 3, n))
    D = np.zeros((B, P, 3, n_w))
    if plant:
        C[:, :, 0, N] = 1.0
    C[:, :, 1, :] = LQ[:, None, 0, :]
    D[:, :, 1, 0] = Lr[:, None, 0]
    C[:, :, 2, :] = u_v[None, :, None] * C[:, :, 1, :]
    if plant:
        C[:, :, 2, N + 2] += 1.0
    D[:, :, 2, 0] = u_v[None, :] * D[:, :, 1, 0]
    return Phi, Gam, C, D


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A⁻¹ b`` per pair: ``A`` (M, n, n), ``b`` (M, n)."""
    return np.linalg.solve(A, b[..., None])[..., 0]


def _outputs(Phi, Gam, C, D, prof: _Profile, blocks: tuple[int, int] | None = None) -> np.ndarray:
    """The outputs of ``C``'s rows per pair, (M, n_out, K+1), of stable pairs (``Φ`` (M, n, n)).

    ``blocks = (rows, states)``: ``C Φ^j`` is block-sparse in blocks of that
    size (the augmented system of the sensitivities: output block ``b``
    reads state blocks 0 and ``b`` only), and only its nonzero blocks are
    multiplied (the zero ones contribute exact zeros), those of one output
    block in one product (their sum in its inner dimension).
    """
    M, n = Phi.shape[0], Phi.shape[1]
    n_out = C.shape[1]
    K1 = prof.W.shape[0]
    eye = np.eye(n)
    out = D @ prof.W.T  # feedthrough of w, (M, n_out, K+1)
    k = np.arange(K1)
    vecs, offsets = [], []
    ImP = eye - Phi
    for ke, step, ramp in prof.affine:
        v = _solve(ImP, Gam @ step)  # (M, n)
        b = _solve(ImP, Gam @ ramp)
        a = -_solve(ImP, b)
        va = v + a
        out[:, :, ke:] += (C @ va[..., None])
        if np.any(ramp != 0):
            out[:, :, ke:] += (C @ b[..., None]) * (k[ke:] - ke)
        vecs.append(va)
        offsets.append(ke)
    for ks, q, lam in prof.geometric:
        p = _solve(lam * eye - Phi, Gam @ q)  # (M, n), complex
        out[:, :, ks:] += np.real((C @ p[..., None]) * lam ** (k[ks:] - ks))
        vecs.append(np.real(p))
        offsets.append(ks)
    if not vecs:
        return out
    V = np.stack(vecs, axis=1)  # (M, E, n)
    E = V.shape[1]
    Bk = int(math.ceil(math.sqrt(K1)))
    J = -(-K1 // Bk)
    if n <= _DOUBLING_STATES:
        # Φ^m v_e for m < B and C Φ^(B j) for j < J by doubling (the first 2c from the first c and Φ^c):
        # about 2·log2(B) batched products instead of 2·B, for a small state whose cost is the loop itself
        W = np.swapaxes(V, 1, 2)[..., None]  # (M, n, E, 1)
        power = Phi
        while W.shape[-1] < Bk:
            c = W.shape[-1]
            W = np.concatenate([W, (power @ W.reshape(M, n, E * c)).reshape(M, n, E, c)], axis=3)
            power = power @ power
        Wm = np.ascontiguousarray(np.moveaxis(W[..., :Bk], 2, 0))  # (E, M, n, B): one block per event
        R = C[:, :, None, :]  # (M, n_out, 1, n)
        power = np.linalg.matrix_power(Phi, Bk)
        while R.shape[2] < J:
            c = R.shape[2]
            R = np.concatenate([R, (R.reshape(M, n_out * c, n) @ power).reshape(M, n_out, c, n)], axis=2)
            power = power @ power
        R = np.ascontiguousarray(R[:, :, :J])
    else:  # one power at a time (a larger state, such as the sensitivities' augmented system)
        Wm = np.empty((E, M, n, Bk))  # Φ^m v_e, one contiguous block per event
        cur = np.swapaxes(V, 1, 2)  # (M, n, E)
        Wm[..., 0] = np.moveaxis(cur, 2, 0)
        for m in range(1, Bk):
            cur = Phi @ cur
            Wm[..., m] = np.moveaxis(cur, 2, 0)
        PhiB = np.linalg.matrix_power(Phi, Bk)
        R = np.empty((M, n_out, J, n))  # C Φ^(B j)
        R[:, :, 0] = C
        for jj in range(1, J):
            R[:, :, jj] = R[:, :, jj - 1] @ PhiB
    if blocks is None:
        R = R.reshape(M, n_out * J, n)
        for e, ke in enumerate(offsets):  # C Φ^(B j + m) v_e at sample B j + m after the event
            out[:, :, ke:] -= (R @ Wm[e]).reshape(M, n_out, J * Bk)[:, :, :K1 - ke]
        return out
    r, b = blocks
    for i in range(n_out // r):  # output block i: its nonzero state blocks side by side, one product per event
        rows = R[:, i * r:(i + 1) * r]  # (M, r, J, n)
        cols = [j for j in range(n // b) if np.any(rows[..., j * b:(j + 1) * b])]
        if not cols:
            continue
        Ri = np.concatenate([rows[..., j * b:(j + 1) * b] for j in cols], axis=-1).reshape(M, r * J, len(cols) * b)
        for e, ke in enumerate(offsets):
            We = np.concatenate([Wm[e][:, j * b:(j + 1) * b] for j in cols], axis=1)  # (M, len(cols)·b, B)
            out[:, i * r:(i + 1) * r, ke:] -= (Ri @ We).reshape(M, r, J * Bk)[:, :, :K1 - ke]
    return out


def _profile_costs(problem, L, G, u_v, prof: _Profile, h: float, names):
    B, P = L.shape[0], G.shape[0]
    Phi, Gam, C, D = _closed_loop(L, G, u_v)
    Phi, Gam, C, D = (a.reshape(B * P, *a.shape[2:]) for a in (Phi, Gam, C, D))
    radius = np.max(np.abs(np.linalg.eigvals(Phi)), axis=1)
    costs = np.full(B * P, np.inf)
    viol = np.full((B * P, len(names)), np.inf)
    stable = np.nonzero(radius < UNSTABLE_RADIUS)[0]
    K1 = prof.W.shape[0]
    t = np.arange(K1) * h
    r = problem.reference
    w = problem.weights
    lim = problem.limits
    rows = [0] + ([1] if lim.u_max is not None else []) + ([2] if w.effort or w.chattering else [])
    C, D = C[:, rows], D[:, rows]
    at = {row: i for i, row in enumerate(rows)}
    chunk = max(1, int(_CHUNK_BYTES // (8 * K1 * len(rows) * (2 + len(prof.affine) + len(prof.geometric)))))
    for a in range(0, stable.size, chunk):
        idx = stable[a:a + chunk]
        out = _outputs(Phi[idx], Gam[idx], C[idx], D[idx], prof)
        y = out[:, 0]
        uc = out[:, at[1]] if 1 in at else None
        u = out[:, at[2]] if 2 in at else None
        e = r - y
        c, _ = _weighted_cost(w, t, e, u)
        costs[idx] = np.where(np.isfinite(c), c, np.inf)
        for li, name in enumerate(names):
            if name == "overshoot":
                sgn = 1.0 if r > 0 else -1.0
                over = 100.0 * np.maximum(0.0, (sgn * y[:, prof.window]).max(axis=1) - abs(r)) / abs(r)
                viol[idx, li] = over - lim.overshoot
            elif name == "settling_time":
                s = prof.settle
                viol[idx, li] = (np.abs(e[:, s]).max(axis=1) - 0.02 * abs(r)) if s.size else -np.inf
            else:
                viol[idx, li] = np.abs(uc).max(axis=1) - lim.u_max
    return costs.reshape(B, P), radius.reshape(B, P), viol.reshape(B, P, len(names))


def _weighted_cost(w, t: np.ndarray, e: np.ndarray, u: np.ndarray | None, de: np.ndarray | None = None,
                   du: np.ndarray | None = None):
    """The synthesis cost ``itae·ITAE + effort·∫u² + chattering·TV(u)`` per row, and its derivative along ``(de, du)``.

    :func:`design.synthesis.minimax.scenario_costs`' definitions (``compute_metrics``'
    trapezoid, the exact ``|·|``, whose derivative at 0 is taken as 0). ``e``, ``u``
    ``(M, K+1)``; ``de``, ``du`` ``(M, p, K+1)`` or None (then the derivative is None).
    """
    c = w.itae * trapezoid(t * np.abs(e), t)
    dc = None if de is None else w.itae * trapezoid(t * np.sign(e)[:, None] * de, t)
    if w.effort:
        c = c + w.effort * trapezoid(u * u, t)
        if dc is not None:
            dc = dc + w.effort * trapezoid(2 * u[:, None] * du, t)
    if w.chattering:
        step = np.diff(u, axis=1)
        c = c + w.chattering * np.abs(step).sum(axis=1)
        if dc is not None:
            dc = dc + w.chattering * (np.sign(step)[:, None] * np.diff(du, axis=2)).sum(axis=2)
    return c, dc


def _augmented(Phi, Gam, C, D, dPhi, dGam, dC, dD):
    """The closed loop of ``(ξ, σ_1 … σ_p)`` and its outputs ``(o, ∂o/∂θ_1 … ∂o/∂θ_p)`` (see ``terms``).

    ``Phi (M,n,n)``, ``Gam (M,n,n_w)``, ``C (M,r,n)``, ``D (M,r,n_w)``; the
    derivatives carry a leading axis ``p`` after ``M``.
    """
    M, n = Phi.shape[:2]
    p = dPhi.shape[1]
    r = C.shape[1]
    na = n * (1 + p)
    Pa = np.zeros((M, na, na))
    Ca = np.zeros((M, r * (1 + p), na))
    for b in range(1 + p):
        Pa[:, b * n:(b + 1) * n, b * n:(b + 1) * n] = Phi
        Ca[:, b * r:(b + 1) * r, b * n:(b + 1) * n] = C
        if b:
            Pa[:, b * n:(b + 1) * n, :n] = dPhi[:, b - 1]
            Ca[:, b * r:(b + 1) * r, :n] = dC[:, b - 1]
    Ga = np.concatenate([Gam[:, None], dGam], axis=1).reshape(M, na, -1)
    Da = np.concatenate([D[:, None], dD], axis=1).reshape(M, r * (1 + p), -1)
    return Pa, Ga, Ca, Da


def _smooth_max(v: np.ndarray, dv: np.ndarray | None, beta: float):
    """``log Σ_k exp(β v_k) / β`` over the last axis, and its derivative along ``dv`` (…, p, K)."""
    if v.shape[-1] == 0:
        return np.full(v.shape[:-1], math.log(1e-300) / beta), (None if dv is None else np.zeros(dv.shape[:-1]))
    top = v.max(axis=-1, keepdims=True)
    ex = np.exp(beta * (v - top))
    total = ex.sum(axis=-1, keepdims=True)
    value = (top + np.log(total) / beta)[..., 0]
    if dv is None:
        return value, None
    weights = (ex / total)[:, None, :]
    return value, (weights * dv).sum(axis=-1)


def _profile_terms(problem, L, dL, G, u_v, prof: _Profile, h: float, names):
    """:meth:`ClosedFormLoop.terms` for one disturbance: ``(costs, limits, radius, dcosts, dlimits)`` per plant."""
    P = G.shape[0]
    Phi, Gam, C, D = (a[0] for a in _closed_loop(L, G, u_v))
    radius = np.max(np.abs(np.linalg.eigvals(Phi)), axis=1)
    p = 0 if dL is None else dL.shape[0]
    costs = np.full(P, np.inf)
    limits = np.full((P, len(names)), np.inf)
    dcosts = None if dL is None else np.full((P, p), np.nan)
    dlimits = None if dL is None else np.full((P, len(names), p), np.nan)
    stable = np.nonzero(radius < UNSTABLE_RADIUS)[0]
    if stable.size == 0:
        return costs, limits, radius, dcosts, dlimits
    r = problem.reference
    w = problem.weights
    lim = problem.limits
    rows = [0] + ([1] if lim.u_max is not None else []) + ([2] if w.effort or w.chattering else [])
    at = {row: i for i, row in enumerate(rows)}
    nr = len(rows)
    Phi, Gam, C, D = Phi[stable], Gam[stable], C[stable][:, rows], D[stable][:, rows]
    if dL is not None:
        dPhi, dGam, dC, dD = (np.swapaxes(a, 0, 1)[stable] for a in _closed_loop(dL, G, u_v, plant=False))
    K1 = prof.W.shape[0]
    t = np.arange(K1) * h
    # a chunk of plants at a time, as _profile_costs: the same operations per plant, memory bounded
    events = len(prof.affine) + len(prof.geometric)
    chunk = max(1, int(_TERMS_CHUNK_BYTES // (8 * K1 * nr * (1 + p) * (2 + events))))
    for a in range(0, stable.size, chunk):
        part = slice(a, a + chunk)
        idx = stable[part]
        M = idx.size
        if dL is None:
            out = _outputs(Phi[part], Gam[part], C[part], D[part], prof)[:, :, None]  # (M, rows, 1, K+1)
        else:
            out = _outputs(*_augmented(Phi[part], Gam[part], C[part], D[part], dPhi[part], dGam[part],
                                       dC[part][:, :, rows], dD[part][:, :, rows]), prof, blocks=(nr, Phi.shape[1]))
            out = np.swapaxes(out.reshape(M, 1 + p, nr, -1), 1, 2)  # (M, rows, 1 + p, K+1)
        y, dy = out[:, 0, 0], out[:, 0, 1:]
        e, de = r - y, -dy
        se = np.sign(e)
        u, du = (out[:, at[2], 0], out[:, at[2], 1:]) if 2 in at else (None, None)
        c, dc = _weighted_cost(w, t, e, u, de, du)
        costs[idx] = np.where(np.isfinite(c), c, np.inf)
        for li, name in enumerate(names):
            if name == "overshoot":
                sgn = 1.0 if r > 0 else -1.0
                k = prof.window
                v, dv = sgn * y[:, k] - abs(r) * (1 + lim.overshoot / 100), sgn * dy[:, :, k]
                beta = SHARPNESS / abs(r)
            elif name == "settling_time":
                k = prof.settle
                v, dv = np.abs(e[:, k]) - 0.02 * abs(r), se[:, None, k] * de[:, :, k]
                beta = SHARPNESS / abs(r)
            else:
                uc, duc = out[:, at[1], 0], out[:, at[1], 1:]
                v, dv = np.abs(uc) - lim.u_max, np.sign(uc)[:, None] * duc
                beta = SHARPNESS / lim.u_max
            value, grad = _smooth_max(v, None if dL is None else dv, beta)
            limits[idx, li] = value
            if dL is not None:
                dlimits[idx, li] = grad
        if dL is not None:
            dcosts[idx] = dc
    return costs, limits, radius, dcosts, dlimits
