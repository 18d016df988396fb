"""Gain synthesis (design.synthesis): the optimized loop is the simulated loop, and the optimum is honest.

Independent truths used here:

- the batch simulator (:func:`design.simulation.simulate.simulate`) for trajectories and costs — the
  transcription must reproduce it to round-off, and the local-optimality check perturbs the
  synthesized gains and re-simulates;
- the verifier's exact closed-loop polynomial (``verify.robust.closed_loop``) for the Routh constraints'
  polynomial, and numpy's roots for stability;
- the issue's reference figures for the paper's third-order family (24/(s³+9s²+26s+24) ±20 %,
  ITAE of a unit step plus a 0.5 step disturbance at t = 2 s, PID N = 100, gains in [0, 50]):
  a CasADi minimax design evaluated by ``dobsmc simulate`` gave 0.3133 without DOB.
"""

from __future__ import annotations

import numpy as np
import pytest

from design.control.values import DOB, Strategy
from design.simulation.disturbances import Sine, Step
from design.errors import DesignError
from design.control.gains import FreeGain
from design.control.linear import PID, LowPass
from design.plant.interval_plant import IntervalPlant
from design.simulation.simulate import Run, simulate
from design.control.sliding import MSMC, SMC
from design.synthesis import CertifierVerdict, SynthesisOptions, SynthesisProblem, synthesize
from design.synthesis import minimax
from design.synthesis.laws_of import decision_entries
from design.synthesis.stability import Poly, characteristic, pid_polynomials, routh_column, shifted
from design.synthesis.transcription import build_loop, scenario_structure
from design.plant.transfer import TransferFunction
from verify.robust.closed_loop import closed_loop
from verify.robust.linear_controller import linear_controller
from verify.robust.observer import disturbance_observer_of

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
STEP = Step(0.5, 2.0)


def free_pid(upper=50):
    return PID(FreeGain(0, upper), FreeGain(0, upper), FreeGain(0, upper), n=100)


def dob():
    return DOB.umeno_hori(THIRD.nominal(), 3, 0.02)


# --------------------------------------------------------------------------- the traced loop is the simulated loop


@pytest.mark.parametrize("case", ["pid+dob+lpf", "pid", "msmc+dob", "smc-tanh-free"])
def test_traced_trajectory_equals_the_batch_simulator(case):
    h, T = 1e-3, 3.0
    profile = Sine(0.2, 1.0, start=1.0)  # a sinusoid exercises the exact sinusoid columns
    if case.startswith("pid"):
        ctrl = free_pid()
        gains = {"kp": 3.1, "ki": 2.7, "kd": 0.9}
    else:
        ctrl = MSMC((FreeGain(1, 100), FreeGain(1, 100)), FreeGain(0, 10), "tanh", 0.1)
        gains = {"c": (9.0, 21.0), "k": 0.7}
    lpf = LowPass(0.01) if "lpf" in case else None
    d = dob() if "dob" in case else None
    problem = SynthesisProblem(THIRD, ctrl, lpf=lpf, dob=d, disturbances=(("sine", profile),), horizon=T,
                               sample_time=h)
    entries = decision_entries(ctrl)
    loop = build_loop(problem, entries, profile, h, smoothing=1e-6)
    fixed = ctrl.with_gains(gains)
    theta = np.array([3.1, 2.7, 0.9]) if case.startswith("pid") else np.array([9.0, 21.0, 0.7])
    plant = THIRD.vertices()[5].tf
    st = scenario_structure(problem, plant, profile, h)
    traced = np.asarray(loop.trajectory(theta, st.G, st.b, st.u_v, loop.table))
    traj = simulate([Run(plant, Strategy(fixed, lpf, d), profile, 1.0, None, THIRD.nominal())], horizon=T,
                    sample_time=h)
    y, u_c = np.asarray(traj.y[0]), np.asarray(traj.u_c[0])
    assert np.max(np.abs(traced[0] - y)) <= 1e-10 * max(1.0, np.max(np.abs(y)))
    assert np.max(np.abs(traced[1] - u_c)) <= 1e-9 * max(1.0, np.max(np.abs(u_c)))


def _free_msmc():
    return MSMC((FreeGain(1, 100), FreeGain(1, 100)), FreeGain(0, 10), "tanh", 0.1)


def test_compiled_and_virtual_machine_agree():
    # the sliding laws are traced (a PID takes the closed form: no transcription)
    problem = SynthesisProblem(THIRD, _free_msmc(), dob=dob(), disturbances=(("step", STEP),), horizon=3.0)
    entries = decision_entries(problem.controller)
    theta = np.array([9.0, 21.0, 0.7])
    out = []
    for compile_ in (True, False):
        scen = minimax._Scenarios(problem, entries, SynthesisOptions(compile=compile_))
        assert not scen.closed_form
        value, jac, _, _ = scen.functions()
        out.append((np.asarray(value(theta)).ravel(), np.asarray(jac(theta)[1])))
    assert np.allclose(out[0][0], out[1][0], rtol=1e-12, atol=0)
    assert np.allclose(out[0][1], out[1][1], rtol=1e-10, atol=1e-14)


def test_forward_sensitivities_match_finite_differences():
    problem = SynthesisProblem(THIRD, _free_msmc(), disturbances=(("step", STEP),), horizon=3.0)
    entries = decision_entries(problem.controller)
    scen = minimax._Scenarios(problem, entries, SynthesisOptions(compile=False))
    value, jac, _, _ = scen.functions()
    theta = np.array([9.0, 21.0, 0.7])
    J = np.asarray(jac(theta)[1])
    for i in range(3):
        step = 1e-6 * theta[i]
        up, down = theta.copy(), theta.copy()
        up[i] += step
        down[i] -= step
        fd = (np.asarray(value(up)).ravel() - np.asarray(value(down)).ravel()) / (2 * step)
        assert np.allclose(J[:, i], fd, rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize("case", ["pid", "pid+dob+limits"])
def test_a_linear_loop_optimizes_its_closed_form_with_exact_gradients(case):
    # no transcription: the NLP's costs are design.simulate's, and its Jacobian a central difference's
    from design.synthesis.problem import Limits

    dob_ = dob() if "dob" in case else None
    limits = Limits(overshoot=20.0, u_max=30.0) if "limits" in case else Limits()
    problem = SynthesisProblem(THIRD, free_pid(), dob=dob_, disturbances=(("step", STEP),), horizon=4.0,
                               limits=limits)
    entries = decision_entries(problem.controller)
    scen = minimax._Scenarios(problem, entries, SynthesisOptions())
    assert scen.closed_form and scen.loops is None
    value, jac, n_costs, n_limits = scen.functions()
    theta = np.array([2.0, 1.5, 0.3])
    out, J = jac(theta)
    assert np.allclose(out, value(theta), rtol=1e-10, atol=0)  # the augmented system sums in another order
    assert n_limits == (2 * n_costs if "limits" in case else 0)
    c = problem.controller.with_gains({"kp": 2.0, "ki": 1.5, "kd": 0.3})
    simulated = [s.cost for s in minimax.scenario_costs(problem, c, scen.plants)]
    assert np.allclose(out[:n_costs], simulated, rtol=1e-9, atol=0)
    for i in range(3):
        step = 1e-5 * theta[i]
        up, down = theta.copy(), theta.copy()
        up[i] += step
        down[i] -= step
        fd = (value(up) - value(down)) / (2 * step)
        assert np.allclose(J[:, i], fd, rtol=1e-5, atol=1e-8 * np.max(np.abs(fd)))


# --------------------------------------------------------------------------- the stability constraints


@pytest.mark.parametrize("with_dob,with_lpf", [(False, False), (False, True), (True, False), (True, True)])
def test_characteristic_polynomial_is_the_verifiers(with_dob, with_lpf):
    rng = np.random.default_rng(3)
    kp, ki, kd = rng.uniform(0.5, 6, size=3)
    lpf = LowPass(0.01) if with_lpf else None
    d = dob() if with_dob else None
    problem = SynthesisProblem(THIRD, free_pid(), lpf=lpf, dob=d)
    plant = TransferFunction([23.0], [1.1, 8.5, 27.0, 21.0])
    nc, dc = pid_polynomials({"kp": kp, "ki": ki, "kd": kd}, problem.controller)
    ours = np.array(characteristic(problem, plant, nc, dc).c, dtype=float)
    fixed = problem.controller.with_gains({"kp": kp, "ki": ki, "kd": kd})
    loop = closed_loop(THIRD, linear_controller(fixed, THIRD, lpf=lpf), dob=disturbance_observer_of(d) if d else None)
    theirs = np.array(loop.delta(plant.num, plant.den).to_float(), dtype=float)
    assert ours.shape == theirs.shape
    assert np.allclose(ours, theirs, rtol=1e-9)


@pytest.mark.parametrize("fixed", [{"ki": 0}, {"kd": 0}, {"ki": 0, "kd": 0}])
def test_pid_with_a_gain_fixed_at_zero_has_the_verifiers_polynomial(fixed):
    gains = {"kp": FreeGain(0, 50), "ki": FreeGain(0, 50), "kd": FreeGain(0, 50), **fixed}
    ctrl = PID(gains["kp"], gains["ki"], gains["kd"], n=100)
    problem = SynthesisProblem(THIRD, ctrl)
    values = {"kp": 2.5, "ki": 1.5, "kd": 0.4}
    values.update({k: 0.0 for k in fixed})
    nc, dc = pid_polynomials(values, ctrl)
    plant = THIRD.vertices()[3].tf
    ours = np.array(characteristic(problem, plant, nc, dc).c, dtype=float)
    fill = {k: values[k] for k in ctrl.free_gains()}
    loop = closed_loop(THIRD, linear_controller(ctrl.with_gains(fill), THIRD))
    assert np.allclose(ours, np.array(loop.delta(plant.num, plant.den).to_float(), dtype=float), rtol=1e-12)


def test_a_pd_design_is_synthesized():
    ctrl = PID(FreeGain(0, 50), 0, FreeGain(0, 50), n=100)
    res = synthesize(SynthesisProblem(THIRD, ctrl, horizon=4.0), options=SynthesisOptions(starts=1))
    assert res.success, (res.status, res.reason)


def test_routh_column_decides_hurwitz_like_the_roots():
    # s³ + 2s² + 3s + 1: 2·3 > 1 (Hurwitz); s³ + s² + s + 2: 1·1 < 2 (two roots in Re > 0)
    assert all(v > 0 for v in routh_column(Poly([1.0, 2.0, 3.0, 1.0])))
    assert min(routh_column(Poly([1.0, 1.0, 1.0, 2.0]))) < 0
    rng = np.random.default_rng(0)
    for _ in range(200):
        c = np.concatenate([[1.0], rng.uniform(0.05, 5, size=5)])
        hurwitz = bool(np.all(np.roots(c).real < 0))
        assert all(v > 0 for v in routh_column(Poly(list(c)))) == hurwitz


def test_shift_moves_roots_right_by_alpha():
    p = Poly([1.0, 6.0, 11.0, 6.0])  # roots −1, −2, −3
    assert np.allclose(sorted(np.roots(shifted(p, 0.5).c).real), [-2.5, -1.5, -0.5])


# --------------------------------------------------------------------------- the synthesis of the PID case


@pytest.fixture(scope="module")
def pid_synthesis():
    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),))
    return synthesize(problem)


def _worst(problem, controller):
    return max(c.cost for c in minimax.scenario_costs(
        problem, controller, [(lab, tf, "vertex") for lab, tf in problem.vertex_plants()]))


def test_pid_minimax_beats_the_reference_design(pid_synthesis):
    res = pid_synthesis
    assert res.success, res.status
    # the CasADi reference design evaluated by the simulator: 0.3133
    assert res.simulated_worst <= 0.3133
    # the classical (Ziegler–Nichols) start, simulated independently, is worse
    problem = res.problem
    start = problem.controller.with_gains({k: v for k, v in res.warm_start.items()})
    assert res.simulated_worst < _worst(problem, start)


def test_every_scenario_loop_is_stable(pid_synthesis):
    res = pid_synthesis
    fixed = res.controller
    loop = closed_loop(THIRD, linear_controller(fixed, THIRD))
    for _, tf in res.problem.vertex_plants():
        roots = np.roots(np.array(loop.delta(tf.num, tf.den).to_float(), dtype=float))
        assert np.max(roots.real) < 0


def test_no_one_percent_perturbation_improves_the_worst_case(pid_synthesis):
    res = pid_synthesis
    problem = res.problem
    base = _worst(problem, res.controller)
    for name, value in res.gains.items():
        for factor in (0.99, 1.01):
            changed = problem.controller.with_gains({**res.gains, name: float(value) * factor})
            assert _worst(problem, changed) >= base - 1e-4 * base, (name, factor)


def test_reported_costs_are_the_simulators(pid_synthesis):
    res = pid_synthesis
    sims = minimax.scenario_costs(res.problem, res.controller,
                                  [(lab, tf, "vertex") for lab, tf in res.problem.vertex_plants()])
    assert [c.cost for c in res.simulated] == [c.cost for c in sims]
    # the optimization's transcription at the same sample time agrees up to the |e| smoothing
    for opt, sim in zip(res.scenario_costs, res.simulated):
        assert abs(opt.cost - sim.cost) <= 1e-3 * sim.cost


# --------------------------------------------------------------------------- failures and counterexamples


def test_no_stabilizing_gain_within_the_bounds_is_a_reported_failure():
    # Ziegler–Nichols' ultimate gain of the nominal plant is 8.75: Kp >= 30 with almost no
    # derivative action destabilizes it; the solver must say so, not return a design
    ctrl = PID(FreeGain(30, 50), FreeGain(20, 50), FreeGain(0, "0.01"), n=100)
    problem = SynthesisProblem(THIRD, ctrl, disturbances=(("step", STEP),), horizon=4.0)
    calls = []
    res = synthesize(problem, certifier=lambda c: calls.append(c) or CertifierVerdict(True, "stub"),
                     options=SynthesisOptions(starts=1, max_iter=100))
    assert not res.success
    assert res.certified is False and res.feasible is False
    assert res.reason.startswith("no gain within the declared bounds stabilizes every vertex plant")
    assert res.status != "Solve_Succeeded"
    assert calls == []  # a failed solve is never certified


def test_a_counterexample_joins_the_scenarios_and_changes_the_design():
    # a weaker gain than any vertex's (19.2 ... 28.8): the slowest loop, the worst run of the first design
    hard = TransferFunction([8.0], [1.0, 9.0, 26.0, 24.0])
    answers = [CertifierVerdict(False, "stub: fails at a plant", hard), CertifierVerdict(True, "stub: certified")]
    seen = []

    def certifier(controller):
        seen.append(controller)
        return answers[len(seen) - 1]

    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=6.0)
    res = synthesize(problem, certifier=certifier, options=SynthesisOptions(starts=1))
    assert [r.scenarios for r in res.rounds] == [8, 9]
    assert res.rounds[0].counterexample is hard
    assert res.certified is True
    labels = {c.label for c in res.scenario_costs}
    assert "counterexample 1" in labels
    assert res.rounds[1].gains != res.rounds[0].gains
    # the second design is better on the counterexample plant than the first
    first = problem.controller.with_gains(res.rounds[0].gains)
    on_hard = lambda c: minimax.scenario_costs(problem, c, [("x", hard, "counterexample")])[0].cost
    assert on_hard(first) > res.rounds[0].worst_cost  # the counterexample was the worst run
    assert on_hard(res.controller) < on_hard(first)


def test_a_certifier_must_answer_with_a_verdict():
    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0)
    with pytest.raises(DesignError, match="certifier"):
        synthesize(problem, certifier=lambda c: True, options=SynthesisOptions(starts=1))


@pytest.mark.parametrize("kwargs,field", [
    ({"controller": PID(1, 1, 1, n=100)}, "controller"),
    ({"horizon": 1.0005}, "horizon"),
    ({"reference": 0.0}, "reference"),
    ({"opt_sample_time": -1.0}, "opt_sample_time"),
])
def test_bad_problems_name_their_field(kwargs, field):
    args = {"plant": THIRD, "controller": free_pid(), **kwargs}
    with pytest.raises(DesignError) as e:
        SynthesisProblem(**args)
    assert e.value.field == field


# --------------------------------------------------------------------------- sliding modes


def test_boundary_layer_law_keeps_its_sampled_loop_inside_the_layer_stable():
    eps = 0.1
    ctrl = MSMC((FreeGain(1, 100), FreeGain(1, 500)), FreeGain(0, 50), "sigmoid", eps)
    problem = SynthesisProblem(THIRD, ctrl, disturbances=(("step", STEP),), horizon=6.0)
    res = synthesize(problem, options=SynthesisOptions(starts=2))
    assert res.success, res.status
    # inside the layer u_sw ≈ k/ε·S and dS/dt ≈ −b·u_sw: the sampled gain b_max·k·h/ε stays <= 1
    b_max = 24 * 1.2 / 0.8
    assert b_max * float(res.gains["k"]) * 1e-3 / eps <= 1 + 1e-6
    assert res.simulated_worst < res.warm_start_cost


def test_sign_law_is_optimized_through_a_surrogate_and_reported_with_the_true_law():
    ctrl = SMC((FreeGain(1, 100), FreeGain(1, 500)), FreeGain(0, 20))
    problem = SynthesisProblem(THIRD, ctrl, disturbances=(("step", STEP),), horizon=6.0)
    res = synthesize(problem, options=SynthesisOptions(starts=1))
    assert res.surrogate and "sign" in res.surrogate
    true_law = minimax.scenario_costs(problem, res.controller,
                                      [(lab, tf, "vertex") for lab, tf in problem.vertex_plants()])
    assert [c.cost for c in res.simulated] == [c.cost for c in true_law]


def test_reaching_condition_constraint_is_met_by_the_design_and_matters():
    """K >= the verifier's exact K_needed at every box vertex, as a synthesis constraint.

    A chattering weight pulls K down; without the constraint the design violates the reaching
    condition (the boundary case proving the test can fail), with it the verifier certifies it.
    """
    from fractions import Fraction

    from design.synthesis import GainConstraint, Weights
    from verify.sliding.reaching import box_vertex_needs, reaching_condition
    from verify.sliding.values import OperatingRegion, SlidingSurface
    from verify.verdict import Verdict

    Y, d_max, eta = (Fraction(3, 2), Fraction(5), Fraction(20)), Fraction(1, 2), Fraction(1)
    centre = THIRD.nominal()

    def reaching(values, params, abs_):
        needs = box_vertex_needs(THIRD, params["c"], params["ki"], Y, 0, d_max, eta, centre.num.coeffs,
                                 centre.den.coeffs, abs_=abs_, number=float)
        return [need - params["k"] for need, *_ in needs]

    ctrl = SMC((FreeGain(1, 50), FreeGain(1, 200)), FreeGain(0, 20))
    base = dict(disturbances=(("step", STEP),), horizon=4.0, weights=Weights(itae=1.0, chattering=0.05))

    def exact_need(controller):
        c0, c1 = controller.c
        return reaching_condition(THIRD, SlidingSurface((Fraction(1), c0, c1)), switching_gain=controller.k,
                                  d_max=d_max, eta=eta, region=OperatingRegion(Y))

    free = synthesize(SynthesisProblem(THIRD, ctrl, **base), options=SynthesisOptions(starts=1))
    assert exact_need(free.controller).verdict is not Verdict.CERTIFIED
    held = synthesize(SynthesisProblem(THIRD, ctrl, constraints=(GainConstraint("reaching", reaching),), **base),
                      options=SynthesisOptions(starts=1))
    assert held.success, held.status
    cert = exact_need(held.controller)
    assert cert.verdict is Verdict.CERTIFIED, cert.reason
    assert held.controller.k >= cert.k_needed


def _against_one_stubborn_counterexample(max_rounds: int):
    """A free PID synthesized against a stub certifier that always returns the same plant."""
    hard = TransferFunction([30.0], [1.0, 9.0, 26.0, 24.0])
    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0)
    return synthesize(problem, certifier=lambda c: CertifierVerdict(False, "stub: fails", hard),
                      options=SynthesisOptions(starts=1, max_rounds=max_rounds))


def test_the_round_limit_with_a_counterexample_left_is_not_certified():
    res = _against_one_stubborn_counterexample(max_rounds=1)
    assert res.certified is False and "round limit 1" in res.reason
    assert len(res.rounds) == 1 and len(res.scenario_costs) == 8  # the plant left over did not join


def test_a_counterexample_that_does_not_change_the_design_ends_the_rounds():
    res = _against_one_stubborn_counterexample(max_rounds=6)
    assert res.certified is False and "persists" in res.reason
    assert [r.scenarios for r in res.rounds] == [8, 9]  # the plant joined once; returned again, it ends the rounds


def test_the_starts_solves_are_independent_calls_whatever_runs_them():
    # run_all may run a round's solves anywhere and in any order (reports shares them with a forked worker):
    # run last to first here, the result is the one of first to last
    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0)
    seen = []

    def backwards(calls):
        seen.append(len(calls))
        return [call() for call in reversed(calls)][::-1]

    def forwards(calls):
        return [call() for call in calls]

    # with run_all, no start knows of another (no joins: the sequential default's starts may stop on
    # meeting an earlier optimum, so its result can differ from these in the solver's last digits)
    options = SynthesisOptions(starts=3)
    default = synthesize(problem, options=options, run_all=forwards)
    other = synthesize(problem, options=options, run_all=backwards)
    assert seen and seen[0] == 3
    assert other.gains == default.gains and other.worst_cost == default.worst_cost
    assert other.screening.solved == default.screening.solved
    assert [r.iterations for r in other.rounds] == [r.iterations for r in default.rounds]


# --------------------------------------------------------------------------- a stop inside IPOPT's solve


class _Stop(BaseException):
    """A termination signal's exception (a BaseException, as the command line's)."""


def test_a_stop_raised_inside_an_evaluation_of_the_solve_ends_the_synthesis():
    # CasADi turns an exception raised in a Python callback into a failed evaluation: the stop must not be lost
    from design import stop

    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0)
    import design.synthesis.closed_form as closed_form

    calls = {"n": 0}
    terms = closed_form.ClosedFormLoop.terms

    def stopping(self, theta, **kw):
        calls["n"] += 1
        if calls["n"] == 12:  # inside IPOPT: the screening calls evaluate, not terms
            raise _Stop()
        return terms(self, theta, **kw)

    closed_form.ClosedFormLoop.terms = stopping
    try:
        with pytest.raises(_Stop):
            synthesize(problem, options=SynthesisOptions(starts=1))
    finally:
        closed_form.ClosedFormLoop.terms = terms
        stop.clear()
    assert calls["n"] >= 12


def test_a_stop_that_casadis_own_signal_check_swallows_is_raised_when_the_solve_returns():
    # a signal during IPOPT's native code runs the handler from CasADi's check, which ends the solve with
    # NonIpopt_Exception_Thrown and drops the exception: the handler's request is raised after the call
    import signal

    import casadi as ca

    from design import stop
    from design.synthesis.ipopt import ipopt_options, solve

    n = 400
    x = ca.SX.sym("x", n)
    f = sum((1 - x[i]) ** 2 + 100 * (x[i + 1] - x[i] ** 2) ** 2 for i in range(n - 1))
    solver = ca.nlpsol("long", "ipopt", {"x": x, "f": f}, ipopt_options(100000, 1e-14))

    def handler(signum, frame):
        error = _Stop()
        stop.request(error)
        raise error

    previous = signal.signal(signal.SIGALRM, handler)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        with pytest.raises(_Stop):
            solve(solver, [-1.2] * n, [-np.inf] * n, [np.inf] * n, [], [])
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        stop.clear()
