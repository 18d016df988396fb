"""The digital loop: verify's exact sampled-data loop against the batch simulator, its counterexamples
confirmed by simulation, and its whole-box certificate never above the scanned stability limit.

Tests may import design's simulator; verify may not (tests/verify/test_imports.py).
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from design.control.values import DOB, MSMC, PID, PIDSMC, LowPass, Strategy
from design.plant.interval_plant import IntervalPlant
from design.simulation.simulate import Run, simulate
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify import certify, linear_controller
from verify.digital.certify import certify_digital
from verify.digital.falsify import digital_members, falsify_digital
from verify.digital.loop import digital_law, expm, hybrid_loop, spectral_radius
from verify.robust.observer import disturbance_observer_of
from verify.digital.clock_dependent import box_flows, check_clock_lyapunov, clock_lyapunov

#: The verifier settings the study schema fixes for every study (not [verification] keys).
FIXED = {"edge_fraction": FALSIFICATION_EDGE_FRACTION, "balancing_sweeps": BALANCING_SWEEPS}

MOTOR = IntervalPlant.from_nominal([0.6], [0.00676, 0.1622, 0.36], 0.2)
THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)


def _digital_response(loop, K, r):
    """y_0 … y_K of the hybrid loop from rest under the step r (the simulator's schedule)."""
    F, J = loop.float_matrices()
    E = expm(F * float(loop.h))
    jr, out = np.array(loop.j_r, float) * r, np.array(loop.output, float)
    chi, ys = jr.copy(), [0.0]
    for _ in range(K):
        x = E @ chi
        ys.append(out @ x)
        chi = J @ x + jr
    return np.array(ys)


def test_expm_matches_the_rotation_exactly_known():
    t = 0.7
    E = expm(np.array([[0.0, t], [-t, 0.0]]))
    assert np.allclose(E, [[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]], atol=1e-14)


@pytest.mark.parametrize("family", [MOTOR, THIRD], ids=["dc-motor", "third-order"])
@pytest.mark.parametrize("controller", [PID(2, 1.5, 0.05, n=100), PIDSMC(5, 2, 1, 2, 0.05),
                                        MSMC((5,), 2, "tanh", 0.05)], ids=["pid", "pidsmc", "msmc-tanh"])
@pytest.mark.parametrize("lpf, with_dob", [(None, False), (LowPass(0.01), True)], ids=["plain", "lpf+dob"])
def test_digital_loop_reproduces_the_batch_simulator_at_random_plants(family, controller, lpf, with_dob):
    # the simulator integrates the analog parts exactly and runs the discrete laws; inside the boundary
    # layer (tiny reference) its trajectory is that of verify's linear hybrid loop, sample for sample
    if isinstance(controller, MSMC) and family is THIRD:
        controller = MSMC((5, 6), 2, "tanh", 0.05)
    if isinstance(controller, PIDSMC) and family is THIRD:
        controller = PIDSMC(5, 2, 1, 0.5, 0.05)
    rng = np.random.default_rng(7)
    nums, dens = family.sample(rng, 2)
    dob_value = DOB.umeno_hori(family.nominal(), 3, 0.02) if with_dob else None
    dob = None if dob_value is None else disturbance_observer_of(dob_value)
    law = digital_law(controller, family, lpf=lpf)
    h, K, r = 1e-4, 400, 1e-6  # a sample time at which every loop here is stable (in the layer)
    for num, den in zip(nums, dens):
        member = family.member([float(x) for x in num], [float(x) for x in den])
        run = Run(member, Strategy(controller, lpf, dob_value), None, r, None, family.nominal())
        y_sim = simulate([run], horizon=K * h, sample_time=h).y[0]
        y_mine = _digital_response(hybrid_loop(law, member.num, member.den, "0.0001", dob=dob), K, r)
        scale = np.abs(y_sim).max()
        tol = 1e-9 if not isinstance(controller, MSMC) else 1e-6  # tanh: O(S²) off the linearization
        assert scale > 0 and np.abs(y_sim - y_mine).max() <= tol * max(scale, 1e-300)


def test_dc_motor_sliding_loops_certified_continuous_yet_unstable_at_1_ms():
    # The case: inside the layer the switching term is K/φ; with b = b0/a2 the fast mode of the
    # sampled loop is about z = 1 − (K/φ)·b·h, |z| > 1 once (K/φ)·b·h > 2.
    dob = disturbance_observer_of(DOB.umeno_hori(MOTOR.nominal(), 2, 0.01))
    for value in (MSMC((5,), 2, "sigmoid", 0.05), PIDSMC(5, 2, 1, 2, 0.05)):
        cont = certify(MOTOR, linear_controller(value, MOTOR), dob=dob, margin=0, samples=100, seed=0, **FIXED)
        assert cont.certified
        fals = falsify_digital(MOTOR, digital_law(value, MOTOR), "0.001", dob=dob, samples=20, seed=0)
        cx = fals.counterexample
        assert cx is not None and cx.source.startswith("vertex")
        b = float(cx.num[-1] / cx.den[0])
        predicted = abs(1 - 40 * b * 1e-3)  # K/φ = 2/0.05
        assert abs(cx.modulus - predicted) < 0.05 * predicted
        assert "h = 1 ms is unstable" in cx.message


def test_the_digital_counterexample_chatters_in_simulation_and_is_smooth_at_a_tenth_of_h():
    # a second method: the batch simulator, nonlinear switching and all
    dob_value = DOB.umeno_hori(MOTOR.nominal(), 2, 0.01)
    value = PIDSMC(5, 2, 1, 2, 0.05)
    cx = falsify_digital(MOTOR, digital_law(value, MOTOR), "0.001", dob=disturbance_observer_of(dob_value),
                         samples=0, seed=0).counterexample
    member = MOTOR.member(cx.num, cx.den)
    tv = {}
    for h in (1e-3, 1e-4):
        run = Run(member, Strategy(value, None, dob_value), None, 1.0, None, MOTOR.nominal())
        u = simulate([run], horizon=1.0, sample_time=h).u[0]
        tv[h] = float(np.abs(np.diff(u)).sum())
    assert tv[1e-3] > 100 * tv[1e-4]
    # and at h = 0.1 ms every tested plant's digital loop is stable
    fine = falsify_digital(MOTOR, digital_law(value, MOTOR), "0.0001", dob=disturbance_observer_of(dob_value),
                           samples=20, seed=0)
    assert fine.counterexample is None and fine.max_modulus < 1


def test_a_loop_stable_in_continuous_time_is_refuted_only_above_its_sampling_limit():
    # first-order plant 1/(s + 1), proportional gain k: continuous loop s + 1 + k, always stable; the
    # sampled loop's pole is z = e^{-h} − k (1 − e^{-h}) (textbook ZOH), unstable once it is < −1
    from design.plant.polynomial import Poly
    from verify.digital.loop import DigitalLaw
    from fractions import Fraction

    k = Fraction(50)
    law = DigitalLaw("pid", (k, Fraction(0), Fraction(0), Fraction(100)))
    h_limit = np.log((float(k) + 1) / (float(k) - 1))  # e^{-h}(1 + k) − k = −1
    for h, unstable in ((0.9 * h_limit, False), (1.1 * h_limit, True)):
        h = float(f"{h:.6f}")
        rho, z = spectral_radius(hybrid_loop(law, Poly([1]), Poly([1, 1]), f"{h:.6f}"))
        expected = abs(np.exp(-h) - float(k) * (1 - np.exp(-h)))
        assert rho == pytest.approx(expected, rel=1e-9)
        assert (rho >= 1) is unstable


def test_the_whole_box_certificate_rechecks_exactly_and_a_tampered_node_fails():
    law = digital_law(PID(2, 1.5, 0.05, n=100), MOTOR)
    result = clock_lyapunov(law, MOTOR, "0.001", pieces=(1,), balancing_sweeps=BALANCING_SWEEPS)
    assert result.certified
    flows, jump = box_flows(law, MOTOR, "0.001")
    assert check_clock_lyapunov(flows, jump, "0.001", result.nodes) is None
    bad = [list(map(list, P)) for P in result.nodes]
    bad[0][0][0] = -bad[0][0][0]  # P_0 no longer positive definite
    assert check_clock_lyapunov(flows, jump, "0.001", [tuple(map(tuple, P)) for P in bad]) is not None
    # the same nodes do not prove the loop at a sample time where it is unstable
    assert check_clock_lyapunov(*box_flows(law, MOTOR, "2"), "2", result.nodes) is not None


def test_box_corners_share_one_realization_when_the_leading_numerator_interval_contains_zero():
    # The whole-box argument needs F affine in the normalized coefficients over one set of coordinates.
    # A corner with b_1 = 0 has a constant numerator; realized on its own it takes phase variables, the
    # other corners observable canonical form. Second method: F is affine, so the mean of the corner
    # flows is the flow of the box centre, built directly (its numerator 1/2 s + 3/2 has degree 1).
    from fractions import Fraction
    from design.plant.polynomial import Poly
    law = digital_law(PID(2, 1, 0.05, n=100), THIRD)
    plant = IntervalPlant.from_bounds([[0, 1], [1, 2]], [[1, 1], [3, 4], [2, 3]])
    flows, _ = box_flows(law, plant, "0.01")
    mean = [[sum((F[i][j] for F in flows), Fraction(0)) / len(flows) for j in range(len(flows[0]))]
            for i in range(len(flows[0]))]
    centre = hybrid_loop(law, Poly(["1/2", "3/2"]), Poly([1, "7/2", "5/2"]), "0.01")
    assert tuple(map(tuple, mean)) == centre.F


@settings(max_examples=6, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(b=st.floats(1, 20), a1=st.floats(1, 10), a0=st.floats(0.5, 10), tol=st.floats(0.05, 0.3),
       kp=st.floats(0.5, 5), ki=st.floats(0, 3), logh=st.floats(-3, -1))
def test_the_certificate_never_holds_above_the_scanned_stability_limit(b, a1, a0, tol, kp, ki, logh):
    family = IntervalPlant.from_nominal([round(b, 3)], [1, round(a1, 3), round(a0, 3)], round(tol, 3))
    law = digital_law(PID(round(kp, 3), round(ki, 3), 0, n=100), family)
    h = f"{10 ** logh:.3g}"
    cert = certify_digital(family, law, h, samples=30, seed=1, pieces=(1,), balancing_sweeps=BALANCING_SWEEPS)
    if cert.certified:
        members = digital_members(family, samples=200, seed=2)
        worst = max(spectral_radius(hybrid_loop(law, n, d, h))[0] for n, d, _ in members)
        assert worst < 1
    else:
        assert cert.verdict.value in ("counterexample", "not_certified") and cert.reason
