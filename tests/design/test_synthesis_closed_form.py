"""The closed-form evaluator of linear synthesis problems (``design/synthesis/closed_form.py``).

Expected values come from a second method: the batch simulator
(:func:`design.simulation.simulate.simulate`, stepping the loop sample by
sample) and :func:`design.simulation.metrics.compute_metrics`, on the same
gains, plants and disturbances; the PID's matrix from the recursion of
:func:`design.control.laws.pid_step` written out by hand (its Notes).
"""

import numpy as np
import pytest

from design.control.gains import FreeGain
from design.control.linear import PID, LowPass
from design.control.values import DOB, Strategy
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.simulation.disturbances import Sine, Step
from design.simulation.metrics import compute_metrics
from design.simulation.simulate import Run, simulate
from design.synthesis.closed_form import closed_form_loop, closed_form_reason, pid_matrix
from design.synthesis.laws_of import decision_entries
from design.synthesis.problem import Limits, SynthesisProblem, Weights

FAMILY = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
FREE = PID(FreeGain(0, 50), FreeGain(0, 50), FreeGain(0, 50), n=100)
GAINS = np.array([[7.48, 26.7, 4.98], [3.44, 3.31, 1.27], [2.0, 1.0, 0.5]])
HORIZON, H = 3.0, 1e-3
WEIGHTS = Weights(1.0, 0.01, 0.001)


def _simulated(problem, gains):
    """Cost, overshoot and max |u_c| of every (gain vector, plant) pair by simulate + compute_metrics."""
    (_, profile), = problem.disturbances
    plants = [tf for _, tf in problem.vertex_plants()]
    runs = [Run(tf, Strategy(PID(*g, n=100), problem.lpf, problem.dob), profile, 1.0) for g in gains for tf in plants]
    tr = simulate(runs, horizon=HORIZON, sample_time=H, record=("y", "u", "u_c", "d", "d_hat"))
    table = compute_metrics(tr)
    order = list(tr.input_index)
    out = {}
    w = WEIGHTS
    for name, col in (("cost", w.itae * table.column("itae") + w.effort * table.column("energy_u")
                       + w.chattering * table.column("tv_u")), ("overshoot", table.column("overshoot")),
                      ("uc", np.abs(np.asarray(tr.u_c)).max(axis=1))):
        v = np.empty(len(runs))
        v[order] = col
        out[name] = v.reshape(len(gains), -1)
    return out


@pytest.mark.parametrize("with_dob", [False, True])
@pytest.mark.parametrize("with_lpf", [False, True])
@pytest.mark.parametrize("disturbance", [Step(0.5, start=1.0), Sine(0.3, 2.0, start=0.5, offset=0.1)])
def test_costs_and_limits_equal_the_simulator_to_1e_9(with_dob, with_lpf, disturbance):
    dob = DOB.umeno_hori(FAMILY.nominal(), 3, 0.02) if with_dob else None
    lpf = LowPass(0.01) if with_lpf else None
    problem = SynthesisProblem(FAMILY, FREE, lpf=lpf, dob=dob, disturbances=(("d", disturbance),), horizon=HORIZON,
                               sample_time=H, weights=WEIGHTS, limits=Limits(overshoot=10, u_max=30))
    got = closed_form_loop(problem).evaluate(GAINS)
    want = _simulated(problem, GAINS)
    assert got.stable.all()
    np.testing.assert_allclose(got.costs, want["cost"], rtol=1e-9)
    names = got.limit_names
    assert names == ("overshoot", "u_max")
    np.testing.assert_allclose(got.violations[:, :, 0], want["overshoot"] - 10, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got.violations[:, :, 1], want["uc"] - 30, rtol=1e-9, atol=1e-9)


def test_the_pid_matrix_is_the_recursion_of_pid_step():
    # pid_step's Notes: D_k = (D_{k-1} + Kd N (e_k - e_{k-1}))/(1 + N h), u = Kp e + I + D_k, I' = I + h Ki e
    kp, ki, kd, n, h = 2.0, 3.0, 0.5, 100.0, 1e-3
    a = 1 / (1 + n * h)
    want = np.array([[kp + a * kd * n, 1, a, -a * kd * n],
                     [h * ki, 1, 0, 0],
                     [a * kd * n, 0, a, -a * kd * n],
                     [1, 0, 0, 0]])
    got = pid_matrix(FREE, decision_entries(FREE), np.array([[kp, ki, kd]]), h)
    np.testing.assert_allclose(got[0], want, rtol=1e-15)


def test_an_unstable_pair_is_flagged_with_infinite_cost():
    # Ziegler–Nichols: the nominal 24/((s+2)(s+3)(s+4)) loses stability under P control at Kp = 9.5
    # (Routh: 9·26 = 24 + 24 Kp); Kp = 30 is unstable on every vertex plant, continuous and digital
    problem = SynthesisProblem(FAMILY, PID(FreeGain(0, 50), 0, 0, n=100), horizon=1.0, sample_time=H)
    got = closed_form_loop(problem).evaluate(np.array([[30.0], [1.0]]))
    assert not got.stable[0] and got.stable[1]
    assert np.all(np.isinf(got.costs[0])) and np.all(np.isfinite(got.costs[1]))
    assert np.all(got.radius[0] >= 1) and not got.feasible[0]


def test_a_saturating_or_sliding_loop_has_no_closed_form():
    limited = PID(FreeGain(0, 50), 1, 0, n=100, u_max=5)
    problem = SynthesisProblem(FAMILY, limited, horizon=1.0, sample_time=H)
    assert "u_max" in closed_form_reason(problem)
    with pytest.raises(DesignError, match="no closed form"):
        closed_form_loop(problem)
