"""The peers of ``benchmarks/simulation.py``: python-control and scipy LSODA on the same sampled-data loop.

A library of the simulation benchmark. Both peers simulate one run at a
time, as their users would, the same loop as dobsmc (command computed at
each sample and held, the disturbance's exogenous columns of
:func:`design.simulation.engine.exogenous_inputs`):

- **python-control** (``control``, not a dependency of dobsmc: ``pip install
  control``), its fastest faithful equivalent per law:

  - PID (linear): the discrete closed loop as one ``control.ss(A, B, C, D, dt=h)``
    — state ``([x; m], integral, derivative, previous error)``, inputs
    ``(r, d⁺, Δd, Σa·sin θ, Σa·cos θ)``, the same gain matrix ``G`` as dobsmc
    (:func:`design.simulation.engine.structure_matrix`) — through
    ``control.forced_response`` (scipy ``dlsim`` underneath);
  - sliding laws (nonlinear): a discrete-time ``control.nlsys`` whose update
    function is the law (plain Python floats, the formulas of
    :func:`design.control.laws.sliding_step`) and the product ``z_k G``,
    through ``control.input_output_response``;

- **scipy LSODA**: ``solve_ivp(method="LSODA", rtol=1e-6, atol=1e-9,
  jac=lambda t, x: A)`` on the *continuous-time* linear part
  (:func:`design.simulation.discretize.closed_loop_matrices`: plant, LPF, DOB)
  over each sample interval with the command held and the disturbance
  ``d(t) = d⁺_k + Δd_k·τ/h + Σa·sin(θ_k + ω τ)`` (what dobsmc's ZOH/FOH
  integrates exactly), the law (plain Python) evaluated at every sample: one
  ``solve_ivp`` call per sample, because the right-hand side jumps there.

Each is timed on the first ``samples`` samples of a run (the benchmark
extrapolates linearly in samples and runs); :func:`peer_run` returns the time
and the outputs of that prefix.
"""

from __future__ import annotations

import math
import time

import numpy as np

from design.simulation.discretize import closed_loop_matrices, sliding_rows
from design.simulation.disturbances import Step
from design.simulation.engine import exogenous_inputs

__all__ = ["peer_run", "PEERS"]

#: The peers, by the name the benchmark uses.
PEERS = ("python-control", "LSODA")


def _sliding_law(P, i):
    """The sliding law of run ``i`` of a :class:`simulation_parts.floor.FloorProblem`, in plain Python floats."""
    c = [float(v) for v in P.c[i]]
    lam, gain_e, gain_drift, k_signed, width, u_max = (float(v) for v in P.sliding[i])
    kind = int(P.kind[i])
    h = P.h
    r_max = len(c)

    def law(e_derivs, drift, integral):
        s = lam * integral
        for j in range(r_max):
            s = s + c[j] * e_derivs[j]
        num = lam * e_derivs[0]
        for j in range(r_max - 1):
            num = num + c[j] * e_derivs[j + 1]
        u_eq = num * gain_e - drift * gain_drift
        if kind == 0:
            sigma = math.copysign(1.0, s) if s != 0 else 0.0
        elif kind == 1:
            sigma = s / (abs(s) + width)
        elif kind == 2:
            sigma = math.tanh(s / width)
        else:
            sigma = min(max(s / width, -1.0), 1.0)
        u = u_eq + k_signed * sigma
        if not math.isinf(u_max):
            u = min(max(u, -u_max), u_max)
        return u, integral + h * e_derivs[0]

    return law


def _pid_law(P, i):
    """The PID law of run ``i`` (plain Python floats), as :func:`design.control.laws.pid_step`."""
    kp, ki, kd, nn, u_max, kt = (float(v) for v in P.pid[i])
    aw = int(P.anti_windup[i])
    h = P.h

    def law(e, state):
        integral, derivative, e_prev = state
        d_now = (derivative + kd * nn * (e - e_prev)) / (1.0 + nn * h)
        u_unsat = kp * e + integral + d_now
        if math.isinf(u_max):
            return u_unsat, (integral + h * ki * e, d_now, e)
        u = min(max(u_unsat, -u_max), u_max)
        if aw == 0:
            pushing = (u_unsat > u_max and e > 0) or (u_unsat < -u_max and e < 0)
            integral = integral + (0.0 if pushing else h * ki * e)
        elif aw == 1:
            integral = integral + h * (ki * e + kt * (u - u_unsat))
        else:
            integral = integral + h * ki * e
        return u, (integral, d_now, e)

    return law


def _exo(P, i, samples):
    """Run ``i``'s exogenous columns for samples ``0 … samples − 1``: ``(samples, n_exo)``."""
    prof, omegas = P.profiles[P.profile[i]]
    return exogenous_inputs(prof, P.K, P.h, omegas, np.arange(samples))


def _python_control(P, i, samples, record_u):
    import control

    N, nz, ne = (int(v) for v in P.dims[i])
    GT = P.G[i, :nz, :ne].T
    w = _exo(P, i, samples)
    n_exo = nz - N - 1
    t = np.arange(samples) * P.h
    uv = float(P.u_v[i])
    if P.law[i] == 0:
        kp, ki, kd, nn, u_max, _ = (float(v) for v in P.pid[i])
        if not math.isinf(u_max):
            raise ValueError("python-control's linear path needs a PID without actuator limit")
        h = P.h
        a = 1.0 / (1.0 + nn * h)
        b = kd * nn * a
        nx = ne + 3
        jI, jD, jE = ne, ne + 1, ne + 2
        # u_c = Lx X + Lr r, with e = r − X[N]
        Lx = np.zeros(nx)
        Lx[N] = -(kp + b)
        Lx[jI] = 1.0
        Lx[jD] = a
        Lx[jE] = -b
        Lr = kp + b
        A = np.zeros((nx, nx))
        B = np.zeros((nx, 1 + n_exo))
        A[:ne, :N] = GT[:, :N]
        A[:ne] += np.outer(GT[:, N], Lx)
        B[:ne, 0] = GT[:, N] * Lr
        B[:ne, 1:] = GT[:, N + 1:]
        A[jI, jI] = 1.0
        A[jI, N] = -h * ki
        B[jI, 0] = h * ki
        A[jD, jD] = a
        A[jD, N] = -b
        A[jD, jE] = -b
        B[jD, 0] = b
        A[jE, N] = -1.0
        B[jE, 0] = 1.0
        C = np.zeros((2 if record_u else 1, nx))
        D = np.zeros((C.shape[0], 1 + n_exo))
        C[0, N] = 1.0
        if record_u:
            C[1] = uv * Lx
            C[1, N + 2] += 1.0
            D[1, 0] = uv * Lr
        U = np.vstack([np.full(samples, P.ref[i]), w.T])
        t0 = time.perf_counter()
        sys_ = control.ss(A, B, C, D, dt=P.h)
        resp = control.forced_response(sys_, T=t, U=U)
        elapsed = time.perf_counter() - t0
        out = np.atleast_2d(resp.outputs)
        return elapsed, out[0], (out[1] if record_u else None)
    law = _sliding_law(P, i)
    ref = float(P.ref[i])
    r_max = P.c.shape[1]

    def update(tk, X, Uk, params):
        ext = X[:ne]
        e_derivs = [ref - ext[N]] + [ext[N + 3 + j] for j in range(1, r_max)]
        uc, integral = law(e_derivs, ext[N + 3], X[ne])
        z = np.concatenate([ext[:N], [uc], Uk])
        return np.concatenate([GT @ z, [integral]])

    def output(tk, X, Uk, params):
        ext = X[:ne]
        if not record_u:
            return ext[N:N + 1]
        e_derivs = [ref - ext[N]] + [ext[N + 3 + j] for j in range(1, r_max)]
        uc, _ = law(e_derivs, ext[N + 3], X[ne])
        return np.array([ext[N], uv * uc + ext[N + 2]])

    t0 = time.perf_counter()
    sys_ = control.nlsys(update, output, states=ne + 1, inputs=n_exo, outputs=2 if record_u else 1, dt=P.h)
    resp = control.input_output_response(sys_, t, w.T, np.zeros(ne + 1))
    elapsed = time.perf_counter() - t0
    out = np.atleast_2d(resp.outputs)
    return elapsed, out[0], (out[1] if record_u else None)


def _lsoda(P, run, i, samples, record_u):
    from scipy.integrate import solve_ivp

    st = run.strategy
    lin = closed_loop_matrices(run.plant, st.lpf.tau if st.lpf else None, st.dob.pn if st.dob else None,
                               st.dob.q if st.dob else None)
    A, Bv, Bd = lin.A, lin.Bv, lin.Bw[:, 0]
    cy, cu = lin.rows[0], lin.rows[2]
    uv = lin.u_v
    prof = run.disturbance if run.disturbance is not None else Step(0.0)
    omegas = tuple(sorted({s.omega for s in prof.sinusoids()}))
    w = exogenous_inputs(prof, P.K, P.h, omegas, np.arange(samples))
    h = P.h
    ref = float(P.ref[i])
    sliding = P.law[i] == 1
    if sliding:
        law = _sliding_law(P, i)
        drift_row, e_rows, _ = sliding_rows(run.plant, run.model)
        n = len(drift_row)
        r_max = P.c.shape[1]
        e_rows = list(e_rows) + [np.zeros(n)] * (r_max - 1 - len(e_rows))
        state = 0.0
    else:
        law = _pid_law(P, i)
        state = (0.0, 0.0, 0.0)
    y = np.empty(samples)
    u = np.empty(samples) if record_u else None
    x = np.zeros(A.shape[0])
    jac = lambda t, xx: A  # constant: the linear part (an array here trips scipy's LSODA wrapper)
    t0 = time.perf_counter()
    for k in range(samples):
        yk = float(cy @ x)
        e = ref - yk
        if sliding:
            xp = x[:n]
            uc, state = law([e] + [float(er @ xp) for er in e_rows[:r_max - 1]], float(drift_row @ xp), state)
        else:
            uc, state = law(e, state)
        y[k] = yk
        if record_u:
            u[k] = uv * uc + float(cu @ x)
        if k == samples - 1:
            break
        tk = k * h
        dp, dd = w[k, 0], w[k, 1]
        sines = [(w[k, 2 + 2 * j], w[k, 3 + 2 * j], om) for j, om in enumerate(omegas)]
        base = Bv * uc

        def f(t, xx, tk=tk, dp=dp, dd=dd, sines=sines, base=base):
            tau = t - tk
            d = dp + dd * tau / h
            for s_, c_, om in sines:
                d += s_ * math.cos(om * tau) + c_ * math.sin(om * tau)
            return A @ xx + base + Bd * d

        sol = solve_ivp(f, (tk, tk + h), x, method="LSODA", rtol=1e-6, atol=1e-9, jac=jac)
        x = sol.y[:, -1]
    elapsed = time.perf_counter() - t0
    return elapsed, y, u


def peer_run(peer: str, P, runs, i: int, samples: int, record_u: bool = False):
    """Time one peer on the first ``samples`` samples of run ``i``.

    Parameters
    ----------
    peer : {"python-control", "LSODA"}
    P : simulation_parts.floor.FloorProblem
        The packed batch (its matrices and law constants are dobsmc's).
    runs : sequence of design.simulation.batch.Run
        The batch.
    i : int
        The run.
    samples : int
        Samples simulated (1 … K + 1).
    record_u : bool
        Also return the plant input.

    Returns
    -------
    seconds, y, u
        ``u`` None unless ``record_u``.
    """
    if peer == "python-control":
        return _python_control(P, i, samples, record_u)
    if peer == "LSODA":
        return _lsoda(P, runs[i], i, samples, record_u)
    raise ValueError(f"peer: must be one of {PEERS}, got {peer!r}")
