"""Independent reference for the batch simulator: scipy ``solve_ivp`` on the sampled-data loop.

The blocks are realized with ``scipy.signal.tf2ss`` (different coordinates
from dobsmc's controllable canonical form) and wired explicitly in the
right-hand side; the laws are re-implemented here in scalar form from the
paper's equations; the control is held between samples and every sample
interval is a separate ``solve_ivp`` call (DOP853, rtol 1e-10), so
discontinuities at the samples are never stepped over.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal
from scipy.integrate import solve_ivp

from design.control import PID
from design.simulation.disturbances import evaluate


def _ss(num, den):
    A, B, C, D = signal.tf2ss(np.asarray(num, float), np.asarray(den, float))
    return A, B[:, 0], C[0], float(D[0, 0])


def _sw(kind, s, width):
    if kind == "sign":
        return math.copysign(1.0, s) if s != 0 else 0.0
    if kind == "sigmoid":
        return s / (abs(s) + width)
    if kind == "tanh":
        return math.tanh(s / width)
    return min(max(s / width, -1.0), 1.0)


def reference(plant, strategy, disturbance, *, horizon, h, reference_value=1.0, model=None, continuous=False):
    """Output y at the samples ``k h`` (and the command), by solve_ivp.

    ``continuous=True`` integrates the continuous-time loop instead (the law
    evaluated at every instant, PID integral and derivative filter as ODE
    states) in one solve_ivp call.
    """
    Ap, Bp, Cp, Dp = _ss(plant.num.to_float(), plant.den.to_float())
    n = len(Bp)
    ctrl = strategy.controller
    model = model if model is not None else plant
    # model quantities for the sliding laws, from the model's own tf2ss realization
    if not isinstance(ctrl, PID):
        Am, Bm, Cm, _ = _ss(model.num.to_float(), model.den.to_float())
        r = model.relative_degree
        Op = np.vstack([Cp @ np.linalg.matrix_power(Ap, i) for i in range(n)])
        Om = np.vstack([Cm @ np.linalg.matrix_power(Am, i) for i in range(n)])
        drift_row = Cm @ np.linalg.matrix_power(Am, r) @ np.linalg.solve(Om, Op)
        b = float(Cm @ np.linalg.matrix_power(Am, r - 1) @ Bm)
        pars = ctrl.sliding_params(r)
        coeffs, lam_i, K, width, kind = pars["c"], pars["ki"], pars["k"], pars["width"], pars["kind"]
    lpf = strategy.lpf.tau if strategy.lpf else None
    if strategy.dob:
        pn, q = strategy.dob.pn, strategy.dob.q
        F1 = _ss(np.polymul(q.num.to_float(), pn.den.to_float()), np.polymul(q.den.to_float(), pn.num.to_float()))
        F2 = _ss(q.num.to_float(), q.den.to_float())
        m1, m2 = len(F1[1]), len(F2[1])
    else:
        m1 = m2 = 0
    nf = 1 if lpf else 0
    N = n + nf + m1 + m2
    d_fun = (lambda t: 0.0) if disturbance is None else (lambda t: float(evaluate(disturbance, np.array([t]))[0]))

    def plant_input(x, uc):
        xp = x[:n]
        y = Cp @ xp
        ur = x[n] if lpf else uc
        if strategy.dob:
            x1, x2 = x[n + nf:n + nf + m1], x[n + nf + m1:]
            dhat_wo_u = F1[2] @ x1 + F1[3] * y  # Q/Pn y part
            u = ur - (dhat_wo_u - F2[2] @ x2)  # F2 strictly proper
            return u, y, dhat_wo_u - F2[2] @ x2
        return ur, y, 0.0

    def rhs(t, x, uc, dlim):
        u, y, _ = plant_input(x, uc)
        d = d_fun(min(max(t, dlim[0]), dlim[1]))
        dx = np.empty(N)
        dx[:n] = Ap @ x[:n] + Bp * (u + d)
        if lpf:
            dx[n] = (uc - x[n]) / lpf
        if strategy.dob:
            x1, x2 = x[n + nf:n + nf + m1], x[n + nf + m1:]
            dx[n + nf:n + nf + m1] = F1[0] @ x1 + F1[1] * y
            dx[n + nf + m1:] = F2[0] @ x2 + F2[1] * u
        return dx

    def sliding(x, e, integral):
        xp = x[:n]
        ed = [e] + [-(Cp @ np.linalg.matrix_power(Ap, i) @ xp) for i in range(1, r)]
        s = lam_i * integral + sum(coeffs[i] * ed[i] for i in range(r))
        num = lam_i * ed[0] - coeffs[r - 1] * (drift_row @ xp) + sum(coeffs[i] * ed[i + 1] for i in range(r - 1))
        u = num / (coeffs[r - 1] * b) + K * math.copysign(1.0, b) * _sw(kind, s, width)
        u_max = math.inf if ctrl.u_max is None else float(ctrl.u_max)
        return min(max(u, -u_max), u_max), s

    steps = int(round(horizon / h))
    if continuous:
        return _continuous(rhs, plant_input, sliding, ctrl, N, n, Cp, horizon, h, steps, reference_value, d_fun)
    x = np.zeros(N)
    ys, us = [], []
    integral, dfilt, e_prev = 0.0, 0.0, 0.0
    for k in range(steps + 1):
        t = k * h
        y = Cp @ x[:n]
        e = reference_value - y
        if isinstance(ctrl, PID):
            kp, ki, kd, nn, umax, kt = ctrl.law_params()
            dfilt = (dfilt + kd * nn * (e - e_prev)) / (1 + nn * h)
            u_un = kp * e + integral + dfilt
            uc = min(max(u_un, -umax), umax)
            if not ((u_un > umax and e > 0) or (u_un < -umax and e < 0)):
                integral += h * ki * e
            e_prev = e
        else:
            uc, _ = sliding(x, e, integral)
            integral += h * e
        ys.append(y)
        us.append(uc)
        if k < steps:
            sol = solve_ivp(rhs, (t, t + h), x, method="DOP853", rtol=1e-10, atol=1e-12,
                            args=(uc, (t, t + h * (1 - 1e-9))))
            x = sol.y[:, -1]
    return np.array(ys), np.array(us)


def _continuous(rhs, plant_input, sliding, ctrl, N, n, Cp, horizon, h, steps, ref, d_fun):
    """Continuous-time loop: extra states integral (and PID derivative filter)."""
    is_pid = isinstance(ctrl, PID)

    def f(t, z):
        x = z[:N]
        y = Cp @ x[:n]
        e = ref - y
        if is_pid:
            kp, ki, kd, nn, umax, kt = ctrl.law_params()
            integral, xd = z[N], z[N + 1]
            # Kd N s/(s+N) e = Kd N (e - N xd), xd' = e - N xd
            uc = kp * e + integral + kd * nn * (e - nn * xd)
            dz_extra = [ki * e, e - nn * xd]
        else:
            uc, _ = sliding(x, e, z[N])
            dz_extra = [e]
        return np.concatenate([rhs(t, x, uc, (-1.0, 1e9)), dz_extra])

    z0 = np.zeros(N + (2 if is_pid else 1))
    t_eval = np.arange(steps + 1) * h
    sol = solve_ivp(f, (0.0, horizon), z0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t_eval,
                    max_step=h)
    return (Cp @ sol.y[:n]), None
