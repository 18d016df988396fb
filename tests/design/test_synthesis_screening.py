"""The screened multistart (``design/synthesis/screening.py``) and the narrowed-bound rule (``bounds.py``).

Expected values are independent of the code under test: the strata of a
Latin hypercube (each of the ``n`` strata of an axis holds exactly one of ``n`` points),
the closed-loop roots of every vertex plant by numpy from ``den + Kp·num``
(P control of ``24/(s³ + 9 s² + 26 s + 24)`` ±20 %; Routh by hand: the
nominal loop is stable iff ``Kp < 8.75``), the batch simulator's cost of the
top-ranked candidate, and the in-layer gain limit computed by hand
(``width/(|b|max·h) = 0.05/(36·1e-3) = 25/18``, the benchmark's
``in_layer_gain_limit``).
"""

import math

import numpy as np
import pytest

from design.control.gains import FreeGain
from design.control.linear import PID
from design.control.sliding import MSMC
from design.control.values import Strategy
from design.plant.interval_plant import IntervalPlant
from design.simulation.disturbances import Step
from design.simulation.metrics import compute_metrics
from design.simulation.simulate import Run, simulate
from design.synthesis.bounds import narrowed_bounds
from design.synthesis.laws_of import Entry, decision_entries
from design.synthesis.problem import SynthesisOptions, SynthesisProblem
from design.synthesis.screening import Screening, pick_starts, screen, space_filling, vertex_stability

FAMILY = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)


def test_space_filling_is_seeded_balanced_and_log_where_bounds_span_decades():
    entries = [Entry("kp", None, FreeGain(0, 50)), Entry("ki", None, FreeGain(1, 3))]
    X = space_filling(entries, 64, seed=3)
    np.testing.assert_array_equal(X, space_filling(entries, 64, seed=3))
    assert not np.array_equal(X, space_filling(entries, 64, seed=4))
    assert np.all((X[:, 0] >= 50e-4) & (X[:, 0] <= 50)) and np.all((X[:, 1] >= 1) & (X[:, 1] <= 3))
    # a Latin hypercube: each of the 64 strata of each unit axis holds exactly one point
    log_u = (np.log(X[:, 0]) - math.log(50e-4)) / (math.log(50) - math.log(50e-4))
    assert sorted(np.floor(log_u * 64).astype(int)) == list(range(64))  # kp spans four decades: log-uniform
    assert sorted(np.floor((X[:, 1] - 1) / 2 * 64).astype(int)) == list(range(64))  # ki a factor 3: uniform


def test_reached_best_counts_the_starts_within_the_relative_tolerance():
    s = Screening("d", "closed form", 10, (1.0,), 1, tolerance=1e-3).with_solved([2.0, 1.0005, math.inf, 1.002])
    assert s.reached_best == 1  # 1.002 > 1.0005·1.001
    s = s.with_solved([1.0, 1.0009, 1.0011])
    assert s.reached_best == 2


def _vertex_roots(kp):
    return max(float(np.max(np.roots(np.polyadd(v.tf.den.to_float(), kp * v.tf.num.to_float())).real))
               for v in FAMILY.vertices())


@pytest.mark.parametrize("kp", [1.0, 30.0])
def test_vertex_stability_is_the_exact_routh_verdict_with_the_worst_root(kp):
    problem = SynthesisProblem(FAMILY, PID(FreeGain(0, 50), 0, 0, n=100), horizon=1.0, sample_time=1e-3)
    stable, worst, gains = vertex_stability(problem, decision_entries(problem.controller), np.array([kp]))
    want = _vertex_roots(kp)
    assert stable is (want < 0)
    assert worst == pytest.approx(want, rel=1e-9)
    assert float(gains["kp"]) == kp


def test_screen_ranks_feasible_first_by_the_simulated_worst_cost():
    pid = PID(FreeGain(0, 50), FreeGain(0, 50), FreeGain(0, 50), n=100)
    problem = SynthesisProblem(FAMILY, pid, disturbances=(("step", Step(0.5, start=1.0)),), horizon=2.0,
                               sample_time=1e-3)
    entries = decision_entries(pid)
    X, origins, s = screen(problem, entries, np.array([2.0, 1.0, 0.5]), count=16, seed=0)
    assert s.points == len(X) == len(origins) == 18 and {"classical", "nominal-optimal"} <= set(origins)
    finite = [v for v in s.scores if math.isfinite(v)]
    assert finite == sorted(finite) and s.scores[:len(finite)] == tuple(finite) and s.feasible == len(finite)
    # the top candidate's worst cost, by the batch simulator (a second method)
    runs = [Run(tf, Strategy(PID(*X[0], n=100)), Step(0.5, start=1.0), 1.0) for _, tf in problem.vertex_plants()]
    tr = simulate(runs, horizon=2.0, sample_time=1e-3, record=("y", "u", "d_hat"))
    assert s.scores[0] == pytest.approx(float(compute_metrics(tr).column("itae").max()), rel=1e-9)
    starts, picked = pick_starts(entries, X, origins, 3)
    assert len(starts) == 3 and picked[0] == origins[0]


def test_pick_starts_skips_a_candidate_in_the_basin_of_one_taken():
    entries = [Entry("kp", None, FreeGain(1, 2))]
    X = np.array([[1.0], [1.01], [1.5], [1.9]])
    starts, origins = pick_starts(entries, X, ["a", "b", "c", "d"], 2)
    assert origins == ["a", "c"]  # 1.01 is 0.01 of the box from 1.0, below the separation 0.05


def test_the_in_layer_rule_narrows_k_and_says_so():
    law = MSMC((10, 25), FreeGain(0, 20), "sigmoid", 0.05)
    problem = SynthesisProblem(FAMILY, law, horizon=1.0, sample_time=1e-3)
    (nb,) = narrowed_bounds(problem, decision_entries(law), SynthesisOptions())
    assert nb.field == "k" and nb.declared == (0.0, 20.0)
    assert nb.effective[1] == pytest.approx(25 / 18, rel=1e-12)  # |b|max = 28.8/0.8 = 36
    assert "k: declared bound [0, 20] narrowed to [0, 1.38889]" in nb.line()
    wide = MSMC((10, 25), FreeGain(0, 1), "sigmoid", 0.05)  # the rule's cap is above the declared bound
    assert narrowed_bounds(SynthesisProblem(FAMILY, wide, horizon=1.0, sample_time=1e-3),
                           decision_entries(wide), SynthesisOptions()) == ()


def test_the_nominal_optimal_start_reaches_the_nominal_optimum():
    # the refined nominal start (a compass search of 64 steps), against a Nelder-Mead of 2,000 from the same point
    from scipy.optimize import minimize

    from design.synthesis.closed_form import closed_form_loop
    from design.synthesis.screening import _refine_nominal

    pid = PID(FreeGain(0, 50), FreeGain(0, 50), FreeGain(0, 50), n=100)
    problem = SynthesisProblem(FAMILY, pid, disturbances=(("step", Step(0.5, start=1.0)),), horizon=3.0,
                               sample_time=1e-3)
    entries = decision_entries(pid)
    nominal = (("nominal", FAMILY.nominal()),)
    loop = closed_form_loop(problem, nominal)

    def cost(x):
        out = loop.evaluate(np.clip(x, 0, 50)[None, :])
        return float(out.costs.max()) if out.feasible[0] else 1e300

    x0 = np.array([2.0, 1.0, 0.5])
    refined = _refine_nominal(problem, entries, x0, nominal)
    nm = minimize(cost, x0, method="Nelder-Mead", bounds=[(0, 50)] * 3, options={"maxfev": 2000, "fatol": 1e-9})
    assert cost(refined) < cost(x0)
    assert cost(refined) <= nm.fun * (1 + 2e-3)


def test_a_start_that_meets_an_earlier_optimum_joins_it_and_the_optimum_found_is_the_same():
    # the same problem solved twice: starts in sequence that may join an earlier start's optimum (the default),
    # and starts run by a run_all (each without the others: no joins, every solve to its end)
    from design.control.values import DOB
    from design.control.qfilter import umeno_hori_q
    from design.synthesis import SynthesisOptions, synthesize
    from design.synthesis.problem import Limits

    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    nominal = plant.nominal()
    pid = PID(FreeGain(0, 50), FreeGain(0, 50), FreeGain(0, 50), n=100)
    problem = SynthesisProblem(plant, pid, dob=DOB(nominal, umeno_hori_q(3, 0.02, 3)),
                               disturbances=(("step", Step(0.5, start=2.0)),), horizon=4.0,
                               limits=Limits(overshoot=20.0, u_max=30.0))
    options = SynthesisOptions(starts=4)
    joined = synthesize(problem, options=options)
    alone = synthesize(problem, options=options, run_all=lambda calls: [call() for call in calls])
    assert alone.screening.joined == ()
    assert joined.screening.joined, "on this problem the later starts meet the first one's optimum"
    solved = joined.screening.solved
    for start, target, iteration in joined.screening.joined:
        assert target < start and solved[start - 1] == solved[target - 1]
        assert 0 <= iteration
    # the best optimum is the one every start reaches when solved to its end, to IPOPT's tolerance
    best, best_alone = min(solved), min(alone.screening.solved)
    assert abs(best - best_alone) <= 1e-6 * best_alone
    assert abs(joined.worst_cost - alone.worst_cost) <= 1e-5 * alone.worst_cost
    assert joined.rounds[0].iterations < alone.rounds[0].iterations
