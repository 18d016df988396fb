"""The control laws as a closed loop: one step traced in CasADi equals numpy, and is what the simulator runs.

A closed-loop step is written here once over the law namespace — measurements
from the state, the law (:mod:`design.control.laws`), the exact sampled map of the
analog part (:func:`design.control.laws.linear_step` on the engine's discretization)
— and evaluated three ways: numpy at random points, a ``casadi.Function``
traced from ``SX`` symbols at the same points, and iterated from rest
against :func:`design.simulation.simulate.simulate` and the independent solve_ivp
reference of :mod:`tests.design.sampled_reference`.
"""

from __future__ import annotations

import numpy as np
import pytest

from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.simulation.discretize import closed_loop_matrices, discretize, sliding_rows
from design.control.laws import NUMPY, casadi_namespace, linear_step, lowpass_step, pid_step, sliding_step
from design.plant.interval_plant import IntervalPlant
from design.control.qfilter import umeno_hori_q
from design.simulation.simulate import Run, simulate

from tests.design.sampled_reference import reference

H = 1e-3
#: the shipped third-order study's plant family (examples/paper-third-order.toml)
THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
PLANT = THIRD.vertices()[2].tf
NOMINAL = THIRD.nominal()

LAWS = {
    "PID clamping": PID(2.0, 2.0, 0.5, n=100.0, u_max=3.0),
    "PID back-calculation": PID(2.0, 2.0, 0.5, n=100.0, u_max=3.0, anti_windup="back_calculation"),
    "PID none": PID(2.0, 2.0, 0.5, n=100.0, u_max=3.0, anti_windup="none"),
    "SMC sign": SMC((20.0, 100.0), 0.5, u_max=50.0),
    "M-SMC sigmoid": MSMC((20.0, 100.0), 1.0, "sigmoid", 0.1, u_max=4.0),
    "M-SMC tanh": MSMC((20.0, 100.0), 1.0, "tanh", 0.1, u_max=50.0),
    "PID-SMC sat": PIDSMC(10.0, 20.0, 1.0, 1.0, 0.1, omega=10.0, u_max=50.0),
}


class Loop:
    """One closed loop (plant, law, LPF, DOB) as matrices of the engine's discretization."""

    def __init__(self, controller, lpf=True, dob=True):
        self.controller = controller
        self.strategy = Strategy(controller, LowPass(0.01) if lpf else None,
                                 DOB(NOMINAL, umeno_hori_q(3, 0.02, 3)) if dob else None)
        st = self.strategy
        lin = closed_loop_matrices(PLANT, st.lpf.tau if st.lpf else None, st.dob.pn if st.dob else None,
                                   st.dob.q if st.dob else None)
        self.phi, gv, _, _, _ = discretize(lin, H, [])
        self.gamma = gv[:, None]
        self.y_row = lin.rows[0]
        self.N = lin.A.shape[0]
        drift, e_rows, b = sliding_rows(PLANT, NOMINAL)
        n = len(drift)
        pad = lambda row: np.concatenate([row, np.zeros(self.N - n)])
        self.drift_row, self.e_rows = pad(drift), [pad(r) for r in e_rows]
        self.pid = isinstance(controller, PID)
        if self.pid:
            self.params = controller.law_params()
            self.n_state = 3
        else:
            self.params = {**controller.sliding_params(3), "b": b}
            self.n_state = 1

    def step(self, xp, x, state, ref=1.0):
        """``(x_{k+1}, state_{k+1}, u_c, y)`` from ``(x_k, state_k)``; ``x`` a vector of the augmented state."""
        dot = lambda row, v: xp.matmul(row[None, :], v) if xp is not NUMPY else row @ v
        y = dot(self.y_row, x)
        e = ref - y
        if self.pid:
            u, state_next = pid_step(xp, e, state, self.params, H, self.controller.anti_windup)
        else:
            ed = [e] + [dot(r, x) for r in self.e_rows]
            u, _, integral = sliding_step(xp, ed, dot(self.drift_row, x), state[0], self.params, H,
                                          self.controller.switching)
            state_next = (integral,)
        w = u if xp is not NUMPY else np.atleast_1d(u)
        return linear_step(xp, self.phi, self.gamma, x, w), tuple(state_next), u, y


@pytest.mark.parametrize("name", list(LAWS))
def test_closed_loop_step_traced_in_casadi_equals_numpy(name):
    ca = pytest.importorskip("casadi")
    loop = Loop(LAWS[name])
    xs = ca.SX.sym("x", loop.N)
    ss = ca.SX.sym("z", loop.n_state)
    x_next, st_next, u, y = loop.step(casadi_namespace(), xs, tuple(ss[i] for i in range(loop.n_state)))
    f = ca.Function("closed_loop_step", [xs, ss], [x_next, ca.vertcat(*st_next), u, y])
    assert f.has_free() is False
    rng = np.random.default_rng(11)
    for _ in range(20):
        x = rng.normal(scale=0.5, size=loop.N)
        state = tuple(rng.normal(scale=0.5, size=loop.n_state))
        xn, sn, un, yn = loop.step(NUMPY, x, state)
        out = f(x, np.array(state))
        np.testing.assert_allclose(np.array(out[0]).ravel(), xn, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.array(out[1]).ravel(), np.ravel(sn), rtol=1e-12, atol=1e-12)
        assert float(out[2]) == pytest.approx(float(un), rel=1e-12, abs=1e-12)
        assert float(out[3]) == pytest.approx(float(yn), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("name", [n for n in LAWS if n != "SMC sign"])
def test_the_law_iterated_from_rest_is_what_the_simulator_runs(name):
    # sign() is left out: once on the surface it chatters, and round-off may flip a sign
    loop = Loop(LAWS[name])
    K = 300
    tr = simulate([Run(PLANT, loop.strategy, None, 1.0, nominal=NOMINAL)], horizon=K * H, sample_time=H)
    x = np.zeros(loop.N)
    state = (0.0,) * loop.n_state
    ys, us = [], []
    for _ in range(K + 1):
        x, state, u, y = loop.step(NUMPY, x, state)
        ys.append(float(y))
        us.append(float(u))
    np.testing.assert_allclose(tr.y[0], ys, rtol=0, atol=1e-11)
    np.testing.assert_allclose(tr.u_c[0], us, rtol=0, atol=1e-10)


def test_lowpass_step_is_the_filter_the_simulator_integrates():
    loop = Loop(LAWS["M-SMC tanh"], lpf=True, dob=False)
    tr = simulate([Run(PLANT, loop.strategy, None, 1.0, nominal=NOMINAL)], horizon=0.2, sample_time=H)
    x, filtered = 0.0, []
    for u_c in tr.u_c[0]:
        y, x = lowpass_step(NUMPY, x, u_c, 0.01, H)
        filtered.append(y)
    # without a DOB the plant input at a sample is the filter's output there
    np.testing.assert_allclose(tr.u[0], filtered, rtol=0, atol=1e-12)


def test_lowpass_step_traced_in_casadi_equals_numpy():
    ca = pytest.importorskip("casadi")
    z = ca.SX.sym("z", 3)
    f = ca.Function("lpf", [z], list(lowpass_step(casadi_namespace(), z[0], z[1], z[2], H)))
    rng = np.random.default_rng(12)
    for x, u, tau in zip(rng.normal(size=8), rng.normal(size=8), rng.uniform(1e-3, 1.0, size=8)):
        out = f([x, u, tau])
        assert float(out[1]) == pytest.approx(float(lowpass_step(NUMPY, x, u, tau, H)[1]), rel=1e-14)


def test_one_mixed_sliding_block_agrees_with_the_independent_reference():
    # every switching function in one batch (the engine evaluates them as one block) on the shipped
    # third-order family; truth: solve_ivp on the sampled-data loop, laws re-implemented in scalar form
    names = ["SMC sign", "M-SMC sigmoid", "M-SMC tanh", "PID-SMC sat", "PID clamping"]
    loops = [Loop(LAWS[n]) for n in names]
    runs = [Run(PLANT, lp.strategy, None, 1.0, nominal=NOMINAL) for lp in loops]
    tr = simulate(runs, horizon=0.3, sample_time=H, engine="numpy")  # the numpy engine's one mixed block
    assert ("sliding(mixed)", 4) in tr.groups
    for i, lp in enumerate(loops):
        y_ref, u_ref = reference(PLANT, lp.strategy, None, horizon=0.3, h=H, model=NOMINAL)
        np.testing.assert_allclose(tr.y[tr.row(i)], y_ref, rtol=0, atol=1e-6)
        np.testing.assert_allclose(tr.u_c[tr.row(i)], u_ref, rtol=0, atol=1e-5)
