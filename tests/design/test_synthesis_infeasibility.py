"""The proof that no gain within a PID's bounds stabilizes every vertex plant, attacked.

A proof is checked against the verifier's own closed loop (``verify.robust``:
its ``F1``, ``F2`` and ``δ = F1·D + F2·N``, an independent derivation) at
gains drawn from the proven box and at its corners: each must leave some
vertex plant with a root in the closed right half plane (numpy's roots). A
box that holds a gain the verifier certifies (the paper's PID) must never be
proven, and a stabilizing gain the search returns must be stable at every
vertex plant by the same independent test.
"""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from design.control.gains import FreeGain
from design.control.linear import PID, LowPass
from design.control.sliding import SMC
from design.control.values import DOB
from design.plant.interval_plant import IntervalPlant
from design.synthesis import SynthesisProblem
from design.synthesis.infeasibility import prove_unstabilizable
from design.synthesis.laws_of import decision_entries
from verify.robust.closed_loop import closed_loop
from verify.robust.linear_controller import linear_controller
from verify.robust.observer import disturbance_observer_of

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)


def _problem(box, *, with_dob=False, lpf=None):
    (kp, ki, kd) = box
    ctrl = PID(FreeGain(*kp), FreeGain(*ki), FreeGain(*kd), n=100)
    d = DOB.umeno_hori(THIRD.nominal(), 3, 0.02) if with_dob else None
    return SynthesisProblem(THIRD, ctrl, dob=d, lpf=lpf)


def _worst_real_part(problem, gains) -> float:
    """The largest real part of the closed-loop roots over the vertex plants, from verify's closed loop."""
    fixed = problem.controller.with_gains(dict(zip(("kp", "ki", "kd"), gains)))
    dob = disturbance_observer_of(problem.dob) if problem.dob is not None else None
    loop = closed_loop(THIRD, linear_controller(fixed, THIRD, lpf=problem.lpf), dob=dob)
    return max(float(np.max(np.roots(np.array(loop.delta(v.tf.num, v.tf.den).to_float(), dtype=float)).real))
               for v in THIRD.vertices())


def _samples(box, count, seed=0):
    rng = np.random.default_rng(seed)
    corners = [list(c) for c in itertools.product(*box)]
    drawn = [[rng.uniform(lo, hi) for lo, hi in box] for _ in range(count)]
    return corners + drawn


@pytest.mark.parametrize("box, with_dob, lpf", [
    (((100, 101), (100, 101), (0, 0.01)), False, None),
    (((9, 12), (0, 1), (0, 0.1)), False, None),            # past the nominal ultimate gain (8.75) of P control
    (((20, 50), (0, 50), (0, 0.05)), False, None),
    (((20, 50), (0, 50), (0, 0.05)), False, LowPass(0.01)),
])
def test_a_proof_holds_at_every_gain_of_the_box(box, with_dob, lpf):
    problem = _problem(box, with_dob=with_dob, lpf=lpf)
    proof = prove_unstabilizable(problem, decision_entries(problem.controller))
    assert proof.proven and proof.stabilizing is None and proof.boxes >= 1, proof
    for gains in _samples(box, 60):
        assert _worst_real_part(problem, gains) > 0, gains


def test_bounds_around_the_papers_pid_are_never_proven_and_the_gain_found_is_stabilizing():
    # the paper's PID (2, 1.5, 0.3) is certified over the whole box by the verifier
    box = ((0, 5), (0, 5), (0, 1))
    problem = _problem(box)
    assert _worst_real_part(problem, (2, 1.5, 0.3)) < 0
    proof = prove_unstabilizable(problem, decision_entries(problem.controller))
    assert not proof.proven and proof.stabilizing is not None
    gains = [float(proof.stabilizing[k]) for k in ("kp", "ki", "kd")]
    assert all(lo <= g <= hi for g, (lo, hi) in zip(gains, box))
    assert _worst_real_part(problem, gains) < 0


def test_an_exhausted_budget_is_undecided_and_says_so():
    # the box holds a stabilizing gain (1, 1, 0.05), so it cannot be refuted, and its centre (15.5, 2.5, 0.05) is
    # unstable: one box is not enough
    problem = _problem(((1, 30), (0, 5), (0, 0.1)))
    assert _worst_real_part(problem, (1, 1, 0.05)) < 0 < _worst_real_part(problem, (15.5, 2.5, 0.05))
    proof = prove_unstabilizable(problem, decision_entries(problem.controller), budget=1)
    assert not proof.proven and proof.stabilizing is None
    assert proof.reason == "1 boxes examined, 2 left undecided"


def test_a_sliding_law_and_a_gain_bounded_to_zero_are_not_decided_here():
    smc = SMC((FreeGain(1, 100), FreeGain(1, 1000)), FreeGain(0, 10))
    problem = SynthesisProblem(THIRD, smc)
    assert prove_unstabilizable(problem, decision_entries(smc)) is None
    # ki in [0, 0]: the loop that runs has no integrator (the verifier's P/PD loop), the search's δ a root at 0
    problem = _problem(((1, 2), (0, 0), (0, 1)))
    assert prove_unstabilizable(problem, decision_entries(problem.controller)) is None


@settings(max_examples=25, deadline=None)
@given(st.tuples(*[st.tuples(st.integers(0, 60), st.integers(0, 20)) for _ in range(3)]), st.booleans())
def test_whatever_the_box_a_proof_is_never_refuted_and_a_gain_found_is_stabilizing(corners, with_dob):
    box = tuple((Fraction(a, 2), Fraction(a + w, 2)) for a, w in corners)
    problem = _problem(box, with_dob=with_dob)
    proof = prove_unstabilizable(problem, decision_entries(problem.controller), budget=64)
    if proof is None:  # a gain bounded to [0, 0]: not decided by the search
        assert any(lo == hi == 0 for lo, hi in box)
        return
    floats = [(float(lo), float(hi)) for lo, hi in box]
    if proof.proven:
        for gains in _samples(floats, 12):
            assert _worst_real_part(problem, gains) > 0, (box, gains)
    if proof.stabilizing is not None:
        assert _worst_real_part(problem, [float(proof.stabilizing[k]) for k in ("kp", "ki", "kd")]) < 0


def test_a_stabilizing_gain_the_search_meets_makes_the_bounds_feasible_and_is_named():
    # no screened candidate and no solved start was stable (a screening that found none), yet the bounds hold
    # the paper's PID: feasible, with the gain the proof's search met in the line handed to the solver's reason
    from design.synthesis import minimax
    from design.synthesis.screening import Screening

    problem = _problem(((0, 5), (0, 5), (0, 1)))
    entries = decision_entries(problem.controller)
    none_stable = Screening("test", "closed form", 1, (float("inf"),), 0, seconds=0.0, stable=0, least_unstable=())
    unstable = np.array([5.0, 5.0, 0.0])
    assert _worst_real_part(problem, unstable) > 0
    feasible, line = minimax._feasibility(problem, entries, none_stable, [(True, unstable)])
    assert feasible is True
    assert line.startswith("the bounds hold a gain that stabilizes every vertex plant's continuous loop (kp=")
    named = [float(part.split("=")[1]) for part in line.split("(", 1)[1].split(",")[:3]]
    assert _worst_real_part(problem, named) < 0
