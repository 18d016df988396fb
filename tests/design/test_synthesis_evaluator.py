"""The gain-synthesis benchmark's evaluators (``benchmarks/synthesis.py``), pinned to independent figures.

The benchmark ranks designs by their worst-case ITAE over the 8 Kharitonov
vertex plants of ``24/(s³ + 9 s² + 26 s + 24)`` ±20 % (unit step reference,
0.5 input step at t = 2 s, PID with N = 100), evaluated by ``design.simulation.simulate``
at h = 1 ms; its peers optimize with faster evaluators of the same objective.
Expected values: the figures published in issue 10, measured outside the
toolkit (gains and worst cases, both of the digital loop at 1 ms and of the
continuous-time loop), and ``design.simulation.simulate`` itself for the peers'
closed-form evaluator.
"""

import importlib.util
import pathlib

import numpy as np
import pytest

BENCHMARK = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "synthesis.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("benchmark_synthesis_evaluator", BENCHMARK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def half_unit(figure: float) -> float:
    """Half a unit in the last published decimal of ``figure`` (0.3133 -> 5e-5, 0.502 -> 5e-4)."""
    decimals = len(repr(figure).split(".")[1])
    return 0.5 * 10.0 ** -decimals


# issue 10, "the same gains evaluated by dobsmc simulate (digital PID at h = 1 ms)"
DIGITAL = [
    ((7.4845, 26.7227, 4.9818), False, 0.3133),   # CasADi minimax
    ((9.066, 30.843, 4.499), False, 0.3445),      # Nelder-Mead minimax
    ((10.849, 47.627, 9.906), False, 0.502),      # nominal-only
    ((3.4441, 3.3148, 1.2664), True, 0.1484),     # CasADi minimax with DOB
]
# issue 10, "measured outside the toolkit on the continuous-time loop"
CONTINUOUS = [
    ((7.4845, 26.7227, 4.9818), False, 0.3005),
    ((10.849, 47.627, 9.906), False, 0.423),
    ((3.4441, 3.3148, 1.2664), True, 0.1474),
]


def test_the_scenario_plants_are_the_8_distinct_vertices(bench):
    plants = bench.scenario_plants()
    assert len(plants) == 8 == len({(p.num.coeffs, p.den.coeffs) for p in plants})
    assert all(bench.FAMILY.contains(p) for p in plants)


def test_published_gains_give_the_published_worst_case_as_simulate_reports_it(bench):
    worst = bench.vertex_itae([(g, dob) for g, dob, _ in DIGITAL]).max(axis=1)
    for (gains, dob, figure), got in zip(DIGITAL, worst):
        assert abs(got - figure) <= half_unit(figure), (gains, dob, got, figure)


@pytest.mark.parametrize("with_dob", [False, True], ids=["no DOB", "DOB"])
def test_closed_form_sampled_loop_equals_the_batch_simulator(bench, with_dob):
    """The peers' evaluator computes the simulator's objective, per plant, to round-off."""
    plants = bench.scenario_plants()
    gains = [(7.4845, 26.7227, 4.9818), (2.0, 1.5, 0.3), (3.4441, 3.3148, 1.2664)]  # stable on every vertex
    expected = bench.vertex_itae([(g, with_dob) for g in gains])
    ev = bench.SampledLoopITAE(plants, bench.dob_value() if with_dob else None)
    for g, row in zip(gains, expected):
        np.testing.assert_allclose(ev(g), row, rtol=1e-9, atol=1e-12)
    assert ev.evaluations == len(gains)


def test_closed_form_sampled_loop_marks_an_unstable_loop(bench):
    """PI (50, 50): every vertex's continuous closed loop D·s + N·(50 s + 50) has a root with Re > 0
    (numpy roots, checked here); the sampled loop at 1 ms is unstable too and gets the penalty."""
    gains = (50.0, 50.0, 0.0)
    for p in bench.scenario_plants():
        char = np.polyadd(np.polymul(p.den.to_float(), [1.0, 0.0]), np.polymul(p.num.to_float(), [50.0, 50.0]))
        assert np.roots(char).real.max() > 0
    ev = bench.SampledLoopITAE(bench.scenario_plants(), None)
    assert np.all(ev(gains) == bench.UNSTABLE)
    assert ev.outputs(gains) is None


def test_continuous_loop_gives_the_published_continuous_figures(bench):
    for gains, dob, figure in CONTINUOUS:
        ev = bench.ContinuousLoopITAE(bench.scenario_plants(), bench.dob_value() if dob else None)
        got = ev(gains).max()
        assert abs(got - figure) <= half_unit(figure), (gains, dob, got, figure)


def test_in_layer_gain_limit_by_hand(bench):
    # largest high-frequency gain of the box: 28.8 / 0.8 = 36; K·36·0.001/0.05 <= 1  <=>  K <= 25/18
    assert bench.in_layer_gain_limit(bench.scenario_plants()) == pytest.approx(25 / 18, rel=1e-12)


def test_sliding_evaluator_is_compute_metrics_itae(bench):
    """The M-SMC peers' objective (trapezoid on y alone) is the ITAE compute_metrics reports."""
    plants = bench.scenario_plants()[:2]
    x = (10.0, 25.0, 2.0)  # the shipped study's M-SMC
    ev = bench.SimulatedITAE(plants, False)
    np.testing.assert_allclose(ev(x), bench.msmc_metrics([(x, False)], plants)[0, :, 0], rtol=1e-12)
