"""Controllers, Q-filter and the control laws (numpy and CasADi evaluate the same law)."""

import math

import numpy as np
import pytest

from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.errors import DesignError
from design.control.laws import NUMPY, casadi_namespace, pid_step, sliding_step
from design.control.qfilter import umeno_hori_q
from design.simulation.discretize import sliding_rows
from design.plant.transfer import TransferFunction, controllable_canonical

PAPER = TransferFunction([88.76], [1, 24, 53.25])  # paper §IX


def test_pid_ideal_form_converts_to_parallel():
    pid = PID.ideal(2.0, ti=0.5, td=0.1, n=50.0)
    assert (pid.kp, pid.ki, pid.kd, pid.n) == (2.0, 4.0, pytest.approx(0.2), 50.0)


@pytest.mark.parametrize("make, field", [
    (lambda: PID(-1.0, n=100.0), "kp"),
    (lambda: PID(1.0, n=0.0), "n"),
    (lambda: PID(1.0, anti_windup="magic", n=100.0), "anti_windup"),
    (lambda: SMC((10.0,), -1.0), "k"),
    (lambda: SMC((-1.0,), 1.0), "c[0]"),
    (lambda: MSMC((10.0,), 1.0, "sign", 0.1), "switching"),
    (lambda: MSMC((10.0,), 1.0, "tanh", 0.0), "phi"),
    (lambda: PIDSMC(1.0, 1.0, 0.0, 1.0, 0.01), "lambda3"),
    (lambda: LowPass(0.0), "lpf_tau"),
])
def test_invalid_values_name_the_field(make, field):
    with pytest.raises(DesignError) as info:
        make()
    assert info.value.field == field


def test_surface_length_must_match_relative_degree():
    with pytest.raises(DesignError, match="relative degree 3"):
        SMC((10.0,), 1.0).sliding_params(3)


def test_q_filter_binomial_form():
    # Umeno–Hori with binomial coefficients: N = 3, r = 1 → (3τ²s² + 3τs + 1)/(τs + 1)³
    q = umeno_hori_q(3, 0.1, 1)
    np.testing.assert_allclose(q.num.to_float(), [0.03, 0.3, 1.0])
    np.testing.assert_allclose(q.den.to_float(), [0.001, 0.03, 0.3, 1.0])
    assert float(q.dc_gain()) == 1.0


def test_dob_needs_q_relative_degree_at_least_pn():
    with pytest.raises(DesignError) as info:
        DOB(PAPER, umeno_hori_q(3, 0.02, 1))
    msg = str(info.value)
    assert "Q =" in msg and "Pn =" in msg and "relative degree 1" in msg and "relative degree 2" in msg


def test_dob_needs_minimum_phase_pn():
    with pytest.raises(DesignError, match="minimum phase"):
        DOB(TransferFunction([-1, 1], [1, 3, 2]), umeno_hori_q(3, 0.02, 2))


def test_strategy_names():
    s = Strategy(PID(1.0, n=100.0), LowPass(0.01), DOB(PAPER, umeno_hori_q(2, 0.02, 2)))
    assert s.name == "PID +LPF +DOB" and isinstance(s.controller, PID)


def test_equivalent_control_reproduces_the_paper():
    # paper §IX: u_eq = (1/88.76)[53.25 w + ẇ (24 − C)] for S = C e + ė, constant reference
    C = 7.5
    drift_row, e_rows, b = sliding_rows(PAPER, PAPER)
    rng = np.random.default_rng(1)
    ss = controllable_canonical(PAPER)
    for x in rng.normal(size=(5, 2)):
        w = ss.C[0] @ x
        wdot = ss.C[0] @ ss.A @ x
        expected = (53.25 * w + wdot * (24 - C)) / 88.76
        e = 1.0 - w
        params = {"c": SMC((C,), 0.0).sliding_params(2)["c"], "ki": 0.0, "k": 0.0, "b": b, "width": 1.0,
                  "u_max": math.inf}
        u, s, _ = sliding_step(NUMPY, [np.array(e), np.array(e_rows[0] @ x)], np.array(drift_row @ x),
                               np.array(0.0), params, 1e-3, "sign")
        assert float(u) == pytest.approx(expected, rel=1e-12)
        assert float(s) == pytest.approx(C * e - wdot, rel=1e-12)


def test_equivalent_control_zeroes_surface_derivative_for_relative_degree_three():
    # second way: Ṡ = Σ c_i e^(i+1) with e^(3) = −(C A³ x + C A² B u) from the plant itself
    P = TransferFunction([24], [1, 9, 26, 24])
    ss = controllable_canonical(P)
    A, B, Cm = ss.A, ss.B[:, 0], ss.C[0]
    drift_row, e_rows, b = sliding_rows(P, P)
    ctrl = PIDSMC(10.0, 20.0, 1.0, 0.0, 0.1, omega=5.0)
    p = ctrl.sliding_params(3)
    x = np.array([0.3, -0.2, 0.5])
    integral = 0.7
    e = 1.0 - Cm @ x
    ed = [np.array(e)] + [np.array(r @ x) for r in e_rows]
    u, s, _ = sliding_step(NUMPY, ed, np.array(drift_row @ x), np.array(integral),
                           {**p, "b": b}, 1e-3, "sat")
    e_derivs = [e, -(Cm @ A @ x), -(Cm @ A @ A @ x), -(Cm @ np.linalg.matrix_power(A, 3) @ x + Cm @ A @ A @ B * float(u))]
    sdot = p["ki"] * e + sum(p["c"][i] * e_derivs[i + 1] for i in range(3))
    assert abs(sdot) < 1e-10


def test_pid_surface_generalization_is_hurwitz():
    # S_3 = (d/dt + ω) S_2: sliding polynomial = (s + ω)(λ3 s² + λ1 s + λ2)
    p = PIDSMC(4.0, 3.0, 1.0, 1.0, 0.01, omega=2.0).sliding_params(3)
    poly = np.array(list(reversed(p["c"])) + [p["ki"]])  # c2 s³ + c1 s² + c0 s + ki
    np.testing.assert_allclose(poly, np.polymul([1, 2.0], [1.0, 4.0, 3.0]))


def _inputs(rng, n):
    return [rng.normal(size=n) for _ in range(6)]


@pytest.mark.parametrize("kind", ["sign", "sigmoid", "tanh", "sat"])
def test_sliding_law_numpy_and_casadi_agree(kind):
    ca = pytest.importorskip("casadi")
    xp = casadi_namespace()
    rng = np.random.default_rng(2)
    e0, e1, e2, drift, integ, _ = _inputs(rng, 8)
    params = {"c": (3.0, 2.0, 1.0), "ki": 0.5, "k": 1.5, "b": 24.0, "width": 0.2, "u_max": 2.0}
    u_np, s_np, i_np = sliding_step(NUMPY, [e0, e1, e2], drift, integ, params, 1e-3, kind)
    sym = ca.SX.sym("z", 5)
    u_s, s_s, i_s = sliding_step(xp, [sym[0], sym[1], sym[2]], sym[3], sym[4], params, 1e-3, kind)
    f = ca.Function("f", [sym], [u_s, s_s, i_s])
    for j in range(8):
        out = f(np.array([e0[j], e1[j], e2[j], drift[j], integ[j]]))
        assert float(out[0]) == pytest.approx(u_np[j], abs=1e-12)
        assert float(out[1]) == pytest.approx(s_np[j], abs=1e-12)
        assert float(out[2]) == pytest.approx(i_np[j], abs=1e-12)
    # and on DM directly
    u_dm, _, _ = sliding_step(xp, [ca.DM(e0), ca.DM(e1), ca.DM(e2)], ca.DM(drift), ca.DM(integ), params, 1e-3, kind)
    np.testing.assert_allclose(np.array(u_dm).ravel(), u_np, atol=1e-12)


@pytest.mark.parametrize("anti_windup", ["clamping", "back_calculation", "none"])
def test_pid_law_numpy_and_casadi_agree(anti_windup):
    ca = pytest.importorskip("casadi")
    xp = casadi_namespace()
    rng = np.random.default_rng(3)
    e, integ, dfilt, eprev, _, _ = _inputs(rng, 10)
    params = (2.0, 5.0, 0.1, 100.0, 1.0, 3.0)
    u_np, st_np = pid_step(NUMPY, e, (integ, dfilt, eprev), params, 1e-3, anti_windup)
    sym = ca.SX.sym("z", 4)
    u_s, st_s = pid_step(xp, sym[0], (sym[1], sym[2], sym[3]), params, 1e-3, anti_windup)
    f = ca.Function("f", [sym], [u_s, *st_s])
    for j in range(10):
        out = f(np.array([e[j], integ[j], dfilt[j], eprev[j]]))
        assert float(out[0]) == pytest.approx(u_np[j], abs=1e-12)
        for a, b in zip(out[1:], st_np):
            assert float(a) == pytest.approx(b[j], abs=1e-12)


def test_clamping_freezes_integral_under_saturation():
    # u_unsat = 10 > u_max = 1 with e > 0: the integral must not grow
    u, (integ, _, _) = pid_step(NUMPY, np.array([10.0]), (np.array([0.0]), np.array([0.0]), np.array([10.0])),
                                (1.0, 1.0, 0.0, 100.0, 1.0, 1.0), 1e-3, "clamping")
    assert u[0] == 1.0 and integ[0] == 0.0


def test_numeric_equivalent_control_agrees_with_design_symbolic():
    # second way: the sympy derivation of design.symbolic (issue 3) for the third-order plant,
    # PID surface generalized with (d/dt + ω), evaluated at random output derivatives
    sp = pytest.importorskip("sympy")
    sliding = pytest.importorskip("design.symbolic.sliding")
    P = TransferFunction([24], [1, 9, 26, 24])
    Pn = TransferFunction([20], [1, 8, 30, 20])  # u_eq from a model that is not the plant
    ctrl = PIDSMC(4.0, 3.0, 1.0, 0.0, 0.1, omega=2.0)
    p = ctrl.sliding_params(3)
    surface = sliding.pid_surface(3, 4, 3, 1, omega=2)
    assert tuple(float(v) for v in surface.c) == pytest.approx(p["c"])
    assert float(surface.k_integral) == pytest.approx(p["ki"])
    d = sliding.derive_sliding(3, 3, surface, Pn)
    var = d.variables
    drift_row, e_rows, b = sliding_rows(P, Pn)
    ss = controllable_canonical(P)
    O = np.vstack([ss.C[0] @ np.linalg.matrix_power(ss.A, i) for i in range(3)])
    rng = np.random.default_rng(5)
    for ys in rng.normal(size=(4, 3)):
        x = np.linalg.solve(O, ys)  # the plant state with these output derivatives
        integral, ref = 0.4, 1.0
        ed = [np.array(ref - ys[0])] + [np.array(r @ x) for r in e_rows]
        u, s, _ = sliding_step(NUMPY, ed, np.array(drift_row @ x), np.array(integral), {**p, "b": b}, 1e-3, "sat")
        subs = {var["v"][i]: ys[i] for i in range(3)}
        subs.update({var["r"][0]: ref, var["int_e"]: integral})
        assert float(u) == pytest.approx(float(d.u_eq_constant.subs(subs)), rel=1e-9)
        assert float(s) == pytest.approx(float(d.constant_reference(d.S).subs(subs)), rel=1e-9)
