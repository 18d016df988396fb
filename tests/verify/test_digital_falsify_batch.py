"""The digital falsification's batch: one affine flow per controller, every member evaluated together.

The second method throughout is the loop built on its own for each member
(:func:`verify.digital.loop.hybrid_loop`, exact) and its spectral radius one
matrix at a time (:func:`verify.digital.loop.spectral_radius`), which is what
the falsifier did before it batched: the batch must give the same rationals
and the same floats, bit for bit, so that no verdict or reason can move.
"""

from fractions import Fraction

import numpy as np
import pytest

from design.control.values import DOB, MSMC, PID, PIDSMC, LowPass
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from verify.digital.enclosure import affine_flow
from verify.digital.falsify import digital_members, falsify_digital, member_flows
from verify.digital.loop import expm, expm_batch, hybrid_loop, spectral_radii, spectral_radius, digital_law
from verify.robust.observer import disturbance_observer_of

MOTOR = IntervalPlant.from_nominal([0.6], [0.00676, 0.1622, 0.36], 0.2)
THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
# a numerator of degree 1 (observable canonical realization) whose leading interval contains 0
ZERO_LEAD = IntervalPlant.from_bounds([[-1, 2], [3, 4]], [[1, 1], [5, 6], [7, 8]])

CASES = [
    (THIRD, PID(2, 1.5, 0.05, n=100), None, True),
    (THIRD, MSMC((5, 6), 2, "tanh", 0.05), LowPass(0.01), True),
    (THIRD, PIDSMC(5, 2, 1, 0.5, 0.05), None, False),
    (MOTOR, MSMC((5,), 2, "sigmoid", 0.05), None, True),  # unstable at 1 ms: a counterexample
    (MOTOR, PID(2, 1.5, 0.05, n=100), LowPass(0.01), False),
]
IDS = ["third-pid-dob", "third-msmc-lpf-dob", "third-pidsmc", "motor-msmc-dob", "motor-pid-lpf"]


def _law_and_dob(family, controller, lpf, with_dob):
    law = digital_law(controller, family, lpf=lpf)
    dob = disturbance_observer_of(DOB.umeno_hori(family.nominal(), 3 if family is THIRD else 2, 0.02)) \
        if with_dob else None
    return law, dob


@pytest.mark.parametrize("family, controller, lpf, with_dob", CASES, ids=IDS)
def test_member_flows_are_the_floats_of_each_members_exact_loop(family, controller, lpf, with_dob):
    law, dob = _law_and_dob(family, controller, lpf, with_dob)
    h = Fraction(1, 1000)
    members = digital_members(family, samples=40, seed=3)
    F, kept = member_flows(affine_flow(law, family, h, dob=dob), members)
    assert kept == list(range(len(members)))
    for row, (num, den, _) in enumerate(members):
        assert np.array_equal(F[row], hybrid_loop(law, num, den, h, dob=dob).float_matrices()[0])


def test_a_member_realized_otherwise_is_left_to_its_own_loop():
    # the leading numerator coefficient 0 makes a member of degree 0: phase variables, not the box's coordinates
    law = digital_law(PID(1, 0.5, 0, n=100), ZERO_LEAD)
    members = [(Poly([0, 3]), Poly([1, 5, 7]), "degree 0"), (Poly([1, 3]), Poly([1, 6, 8]), "degree 1")]
    F, kept = member_flows(affine_flow(law, ZERO_LEAD, "0.01"), members)
    assert kept == [1]
    assert np.array_equal(F[0], hybrid_loop(law, members[1][0], members[1][1], "0.01").float_matrices()[0])
    fals = falsify_digital(ZERO_LEAD, law, "0.01", samples=0, seed=0, members=members)
    expected = max(spectral_radius(hybrid_loop(law, n, d, "0.01"))[0] for n, d, _ in members)
    assert fals.max_modulus == expected


def test_expm_batch_is_expm_of_each_matrix_bit_for_bit():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(30, 7, 7)) * rng.uniform(0.01, 40, size=(30, 1, 1))  # 0 to about 10 squarings
    E = expm_batch(X)
    assert all(np.array_equal(E[i], expm(X[i])) for i in range(len(X)))
    assert expm_batch(np.zeros((0, 3, 3))).shape == (0, 3, 3)


def test_spectral_radii_are_nan_where_the_monodromy_overflows():
    F = np.array([[[-1.0, 0.0], [0.0, -2.0]], [[1e300, 0.0], [0.0, 1e300]]])
    rho, z = spectral_radii(F, np.eye(2), Fraction(1, 10))
    assert abs(rho[0] - np.exp(-0.1)) < 1e-15  # J = I, F = diag(-1, -2): eigenvalues e^{-h}, e^{-2h}
    assert np.isnan(rho[1]) and np.isnan(z[1])


@pytest.mark.parametrize("family, controller, lpf, with_dob", CASES, ids=IDS)
def test_falsification_equals_the_member_by_member_search(family, controller, lpf, with_dob):
    law, dob = _law_and_dob(family, controller, lpf, with_dob)
    h = Fraction(1, 1000)
    members = digital_members(family, samples=30, seed=5)
    fals = falsify_digital(family, law, h, dob=dob, samples=30, seed=5)
    one_by_one = [spectral_radius(hybrid_loop(law, n, d, h, dob=dob)) for n, d, _ in members]
    radii = [r for r, _ in one_by_one]
    worst = int(np.argmax(radii))
    assert fals.members == len(members)
    assert fals.max_modulus == radii[worst] and fals.worst_source == members[worst][2]
    if fals.counterexample is None:
        assert max(radii) < 1 + 1e-9
    else:
        i = [m[2] for m in members].index(fals.counterexample.source)
        assert (fals.counterexample.modulus, fals.counterexample.pole) == one_by_one[i]
        assert radii[i] >= 1 + 1e-9
