"""Metrics against hand-computable signals."""

import math

import numpy as np
import pytest

from design.control import DOB, PID, Strategy
from design.simulation.disturbances import Step
from design.simulation.metrics import (CHATTER_RATE, chatters, compute_metrics, lumped_disturbance, rise_time,
                                      settling_time, worst_case)
from design.control.qfilter import umeno_hori_q
from design.simulation.simulate import Run, Trajectories
from design.plant.transfer import TransferFunction

P = TransferFunction([1], [1, 1])


def _traj(t, y, u=None, d=None, d_hat=None, runs=None):
    y = np.atleast_2d(y)
    R = y.shape[0]
    z = np.zeros_like(y)
    runs = runs or tuple(Run(P, Strategy(PID(1.0, n=100.0)), labels={"controller": "PID", "plant": str(i)}) for i in range(R))
    return Trajectories(tuple(runs), t, y, z if u is None else np.atleast_2d(u), z, z if d is None else np.atleast_2d(d),
                        z if d_hat is None else np.atleast_2d(d_hat), z, z, float(t[1] - t[0]), float(t[-1]), 0.0, 0.0,
                        (), tuple(range(R)))


def test_integral_criteria_of_an_exponential_error():
    # e = exp(−t) on [0, T]: IAE = 1 − e^−T, ISE = (1 − e^−2T)/2, ITAE = 1 − (T + 1)e^−T,
    # ITSE = 1/4 − e^−2T (2T + 1)/4
    T, h = 8.0, 1e-4
    t = np.arange(int(T / h) + 1) * h
    m = compute_metrics(_traj(t, 1 - np.exp(-t)))
    assert m.column("iae")[0] == pytest.approx(1 - math.exp(-T), rel=1e-7)
    assert m.column("ise")[0] == pytest.approx((1 - math.exp(-2 * T)) / 2, rel=1e-7)
    assert m.column("itae")[0] == pytest.approx(1 - (T + 1) * math.exp(-T), rel=1e-7)
    assert m.column("itse")[0] == pytest.approx(0.25 - math.exp(-2 * T) * (2 * T + 1) / 4, rel=1e-7)
    # first-order step: rise 10–90 % = ln 9, settling 2 % = ln 50, no overshoot
    assert m.column("rise_time")[0] == pytest.approx(math.log(9), abs=1e-6)
    assert m.column("settling_time")[0] == pytest.approx(math.log(50), abs=1e-6)
    assert m.column("overshoot")[0] == 0.0
    assert abs(m.column("error_before_disturbance")[0]) < 1e-3


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_overshoot_of_a_second_order_step(zeta):
    # percent overshoot 100·exp(−πζ/√(1−ζ²)) (Ogata, Modern Control Engineering, §5-3)
    wn, h = 2.0, 1e-4
    t = np.arange(int(15 / h) + 1) * h
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    m = compute_metrics(_traj(t, y))
    assert m.column("overshoot")[0] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-5)


def test_control_effort_metrics():
    # u = sin(2π t) + 0.5 sin(2π·100 t) on whole periods: ∫u² = T/2 + T/8, the high-frequency
    # share of power is 0.25/1.25 = 0.2; total variation of sin(2πt) over T periods is 4T
    T, h = 2.0, 1e-4
    t = np.arange(int(T / h) + 1) * h
    u = np.sin(2 * np.pi * t) + 0.5 * np.sin(2 * np.pi * 100 * t)
    m = compute_metrics(_traj(t, np.ones_like(t), u=u), cutoff=50.0)
    assert m.column("energy_u")[0] == pytest.approx(T / 2 + T / 8, rel=1e-6)
    assert m.column("hf_share_u")[0] == pytest.approx(0.2, abs=2e-3)
    assert 1.4 < m.column("peak_u")[0] <= 1.5  # the two peaks nearly coincide
    m2 = compute_metrics(_traj(t, np.ones_like(t), u=np.sin(2 * np.pi * t)))
    assert m2.column("tv_u")[0] == pytest.approx(4 * T, rel=1e-6)


def test_peak_deviation_and_recovery_after_an_onset():
    # y = 1 until t = 2, then e = 0.3·exp(−(t−2)): peak deviation 0.3, recovery to 2 % at ln(15)
    h = 1e-4
    t = np.arange(int(8 / h) + 1) * h
    e = np.where(t >= 2.0, 0.3 * np.exp(-(t - 2.0)), 0.0)
    run = Run(P, Strategy(PID(1.0, n=100.0)), Step(1.0, start=2.0), labels={"controller": "PID"})
    m = compute_metrics(_traj(t, 1 - e, runs=(run,)))
    assert m.onsets[0] == (2.0,)
    assert m.column("peak_dev")[0] == pytest.approx(0.3, abs=1e-9)
    assert m.column("recovery_time")[0] == pytest.approx(math.log(0.3 / 0.02), abs=1e-6)


def test_the_dob_lag_is_measured_against_the_lumped_disturbance():
    # on the nominal plant d_l = d; the recorded d̂ = d + 0.1 then lags d_l by 0.1 everywhere
    h = 1e-3
    t = np.arange(1001) * h
    dob = DOB(P, umeno_hori_q(2, 0.05, 1))
    run = Run(P, Strategy(PID(1.0, n=100.0), dob=dob), labels={"controller": "PID"})
    d = np.ones_like(t)
    m = compute_metrics(_traj(t, np.ones_like(t), d=d, d_hat=d + 0.1, runs=(run,)))
    assert m.column("dob_lag_rms")[0] == pytest.approx(0.1)
    assert math.isnan(compute_metrics(_traj(t, np.ones_like(t))).column("dob_lag_rms")[0])


def test_the_lumped_disturbance_of_a_vertex_plant_against_lsim():
    # d_l = Pn⁻¹P(u + d) − u with P = 3/(s + 2), Pn = 2/(s + 1): Pn⁻¹P = 1.5 (s + 1)/(s + 2); scipy's lsim of
    # that biproper system on the held input is an independent computation (it solves its own state space)
    from scipy import signal

    h = 1e-3
    t = np.arange(3001) * h
    u = np.where(t < 1.0, 1.0, -0.5) + 0.2 * np.sin(3 * t)
    d = np.where(t >= 2.0, 0.4, 0.0)
    v = u + d
    fine = np.arange(0, 3.0 + h / 20, h / 20)  # ZOH input resolved 20 times finer than h
    held = v[np.minimum((fine / h + 1e-9).astype(int), t.size - 1)]
    _, out, _ = signal.lsim(([1.5, 1.5], [1.0, 2.0]), held, fine, interp=False)
    expected = out[::20] - u
    plant, pn = TransferFunction([3], [1, 2]), TransferFunction([2], [1, 1])
    assert lumped_disturbance(plant, pn, u, d, h) == pytest.approx(expected, abs=1e-6)
    assert lumped_disturbance(pn, pn, u, d, h) == pytest.approx(d, abs=1e-15)  # P = Pn: d_l = d exactly


def test_the_tv_rate_and_the_chattering_threshold():
    # u = sin(2π t) over T = 2 s: TV = 4 per period, 8 in all, peak 1 → 8/(2·1) = 4 sweeps per second
    h = 1e-4
    t = np.arange(int(2 / h) + 1) * h
    m = compute_metrics(_traj(t, np.ones_like(t), u=np.sin(2 * np.pi * t)))
    assert m.column("tv_rate_u")[0] == pytest.approx(4.0, rel=1e-6)
    assert not chatters(4.0) and chatters(CHATTER_RATE * 1.01) and not chatters(float("nan"))
    # a sign switching every sample between ±1: TV = 2 per sample, 2/h per second at peak 1
    sw = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    assert compute_metrics(_traj(t, np.ones_like(t), u=sw)).column("tv_rate_u")[0] == pytest.approx(2 / h, rel=1e-3)


def test_the_error_windows_before_the_disturbance_and_at_the_end():
    # e = 0.3 on [0, 2), 0.1 on [2, 10]: the error before the disturbance (last 5 % of [0, 2)) is 0.3,
    # the final error (last 5 % of the horizon) 0.1
    h = 1e-3
    t = np.arange(10001) * h
    e = np.where(t < 2.0, 0.3, 0.1)
    run = Run(P, Strategy(PID(1.0, n=100.0)), Step(1.0, start=2.0), labels={"controller": "PID"})
    m = compute_metrics(_traj(t, 1 - e, runs=(run,)))
    assert m.column("error_before_disturbance")[0] == pytest.approx(0.3)
    assert m.column("final_error")[0] == pytest.approx(0.1)


def test_worst_case_and_spread_over_members():
    h = 1e-3
    t = np.arange(2001) * h
    ys = np.array([1 - np.exp(-t / tau) for tau in (0.1, 0.2, 0.3)])
    m = compute_metrics(_traj(t, ys))
    agg = worst_case(m, by=("controller",))
    assert agg.count.tolist() == [3]
    iae = m.column("iae")
    j = agg.names.index("iae")
    assert agg.worst[0, j] == pytest.approx(iae.max())
    assert agg.spread[0, j] == pytest.approx(iae.max() - iae.min())
    # IAE of exp(−t/τ) is τ(1 − e^(−2/τ)) ≈ τ
    assert agg.worst[0, j] == pytest.approx(0.3 * (1 - math.exp(-2 / 0.3)), rel=1e-5)


def test_helpers():
    t = np.linspace(0, 1, 11)
    assert math.isnan(rise_time(t, 0.5 * t, 1.0))
    assert math.isnan(settling_time(t, np.ones(11), 0.1))


def _dob_batch():
    """A PID inside a DOB on the nominal third-order plant and on a vertex-like member, a 0.5 step at 1 s."""
    from design.simulation.simulate import simulate

    pn = TransferFunction([24], [1, 9, 26, 24])
    member = TransferFunction([28.8], [1.2, 7.2, 31.2, 19.2])
    q = umeno_hori_q(3, "1/50", 3)
    strategy = Strategy(PID(2.0, 1.5, 0.3, n=100.0), dob=DOB(pn, q))
    runs = [Run(p, strategy, Step(0.5, start=1.0), labels={"controller": "PID", "plant": name})
            for p, name in ((pn, "nominal"), (member, "member"))]
    return simulate(runs, horizon=3.0, sample_time=1e-3), q


def _lsim(tf, signal_values, t):
    from scipy import signal

    num = [float(c) for c in tf.num.coeffs]
    den = [float(c) for c in tf.den.coeffs]
    return signal.lsim((num, den), signal_values, t, interp=False)[1]  # held input: steps on the grid exact


def test_the_dob_lag_on_the_nominal_plant_is_q_against_d():
    # with P = Pn the lumped disturbance is d itself and d̂ = Q·d (block diagram, no noise): the metric is
    # rms(Q·d − d), here from scipy's own simulation of Q on the step, independent of the batch simulator
    traj, q = _dob_batch()
    i = traj.row(0)
    t = np.asarray(traj.time)
    qd = _lsim(q, np.where(t >= 1.0, 0.5, 0.0), t)
    assert np.asarray(traj.d_hat[i]) == pytest.approx(qd, abs=1e-9)
    m = compute_metrics(traj)
    expected = math.sqrt(np.mean((qd - np.where(t >= 1.0, 0.5, 0.0)) ** 2))
    assert m.column("dob_lag_rms")[i] == pytest.approx(expected, rel=1e-6)


def test_the_simulated_estimate_is_q_applied_to_the_lumped_disturbance():
    # on a member P ≠ Pn: d̂ (the simulator's, from y) against Q·d_l (scipy's lsim of Q on d_l, which is
    # computed from u, d and P alone); they agree up to the sampling of u, so the metric measures Q's lag
    traj, q = _dob_batch()
    i = traj.row(1)
    run = traj.runs[i]
    t = np.asarray(traj.time)
    d_l = lumped_disturbance(run.plant, run.strategy.dob.pn, traj.u[i], traj.d[i], traj.sample_time)
    estimate = _lsim(q, d_l, t)
    scale = float(np.abs(d_l).max())
    assert np.abs(np.asarray(traj.d_hat[i]) - estimate).max() < 0.02 * scale
    # and d̂ − d is not the observer's error: on this member it stays far from 0 where d̂ − d_l is small
    late = t > 2.5
    assert np.abs(traj.d_hat[i][late] - traj.d[i][late]).mean() > 10 * np.abs(traj.d_hat[i][late] - d_l[late]).mean()


def test_the_metrics_trapezoid_is_scipys_bit_for_bit():
    # the metrics integrate without importing scipy.integrate; scipy's rule is the second method
    from scipy.integrate import trapezoid as scipy_trapezoid
    from design.simulation.metrics import trapezoid

    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 10.0, 2001)
    y = rng.normal(size=(7, t.size))
    for f in (np.abs(y), y * y, t * np.abs(y)):
        assert np.array_equal(trapezoid(f, t), scipy_trapezoid(f, t))
    assert float(trapezoid(np.array([1.0, 3.0]), np.array([0.0, 2.0]))) == 4.0  # (1 + 3)/2 · 2
