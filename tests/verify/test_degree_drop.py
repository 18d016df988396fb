"""A numerator whose leading interval contains 0: the plant's zero moves through
infinity inside the box, the plant stays proper, and robust stability is decided
exactly by the generalized Kharitonov theorem (Chapellat–Bhattacharyya; Bhattacharyya,
Chapellat & Keel 1995, Thm. 7.1), whose only degree hypothesis is that
δ = F1·D + F2·N keeps its degree over the box — not that N does.

Independent truths: δ recomputed here with numpy from the PID formula, and
numpy roots on a dense sample of the box (members with leading coefficient
exactly 0 included); a counterexample is confirmed by numpy roots and by a
scipy simulation whose output grows without bound.
"""

from fractions import Fraction

import numpy as np
import pytest
from scipy import signal

from design import IntervalPlant, IntervalPoly
from design.errors import IntervalError
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify import certify, closed_loop, disturbance_observer, falsify, interval_hurwitz, pid
from verify.errors import VerifyError

#: The verifier settings the study schema fixes for every study (not [verification] keys).
FIXED = {"edge_fraction": FALSIFICATION_EDGE_FRACTION, "balancing_sweeps": BALANCING_SWEEPS}

DEN = [[1, 1], [7, 11], [20, 30], [19, 29]]
THIRD = [[1, 1], [9, 9], [26, 26], [24, 24]]


def pid_delta(kp, ki, kd, n, num, den):
    """δ = Dc·D + Nc·N of C = Kp + Ki/s + Kd·n·s/(s + n), with numpy (not verify's F1, F2)."""
    nc = np.polyadd(np.polyadd(kp * np.array([1.0, n, 0.0]), ki * np.array([1.0, n])), [kd * n, 0.0, 0.0])
    dc = np.array([1.0, n, 0.0])
    return np.polyadd(np.polymul(dc, den), np.polymul(nc, num))


def dense_members(num_bounds, den_bounds, n, seed):
    """Random members plus every corner, with the numerator's leading coefficient also set to exactly 0."""
    rng = np.random.default_rng(seed)
    nl, nu = np.array(num_bounds, float).T
    dl, du = np.array(den_bounds, float).T
    nums = nl + (nu - nl) * rng.random((n, nl.size))
    dens = dl + (du - dl) * rng.random((n, dl.size))
    nums[: n // 10, 0] = 0.0  # the members whose relative degree is one higher
    corners = np.array(np.meshgrid(*[[a, b] for a, b in num_bounds + den_bounds])).reshape(len(num_bounds) + len(den_bounds), -1).T
    nums = np.vstack([nums, corners[:, : nl.size]])
    dens = np.vstack([dens, corners[:, nl.size:]])
    return nums, dens


def test_numerator_leading_interval_may_contain_zero_denominator_may_not():
    P = IntervalPlant.from_bounds([[-0.2, 0.5], [1, 2]], DEN)
    assert not P.relative_degree_invariant
    assert P.relative_degree_range == (2, 3)
    assert P.relative_degree == 2  # the nominal (box centre) 0.15 s + 1.5
    assert P.contains(P.member([1], [1, 9, 25, 24]))  # a member of relative degree 3
    with pytest.raises(IntervalError, match=r"plant.den_bounds\[0\]: interval \[-1, 2\] contains 0"):
        IntervalPlant.from_bounds([[1, 2]], [[-1, 2], [1, 2]])
    with pytest.raises(IntervalError, match=r"plant.num_bounds\[0\]: interval \[0, 0\] contains 0"):
        IntervalPlant.from_bounds([[0, 0], [1, 2]], DEN)
    with pytest.raises(IntervalError, match=r"bounds\[0\]: interval \[-1, 2\] contains 0"):
        IntervalPoly([-1, 1], [2, 2])  # the default use keeps the rule
    # Kharitonov's theorem for a polynomial family needs a constant degree: refused
    with pytest.raises(IntervalError, match=r"plant.num\[0\]: interval \[-0.2, 0.5\] contains 0"):
        interval_hurwitz(P.num, field="plant.num")


def test_relative_degree_of_a_centred_numerator_is_the_nominal_models():
    P = IntervalPlant.from_bounds([[-0.5, 0.5], [1, 2]], DEN)
    assert P.nominal().num.degree == 0
    assert P.relative_degree == 3 and P.relative_degree_range == (2, 3)


@pytest.mark.parametrize("gains", [(2, 1, 0.5, 20), (20, 30, 5, 20), (5, 2, 1, 50)])
def test_generalized_kharitonov_certifies_and_dense_sampling_agrees(gains):
    num_bounds = [[-0.2, 0.5], [1, 2]]
    P = IntervalPlant.from_bounds(num_bounds, DEN)
    kp, ki, kd, n = gains
    cert = certify(P, pid(kp, ki, kd, n=n), samples=200, seed=1, margin=0, **FIXED)
    assert cert.verdict.is_certified
    assert "[-0.2, 0.5] contains 0" in cert.reason and "degree invariance of δ" in cert.reason
    assert "generalized Kharitonov theorem applies" in cert.reason
    nums, dens = dense_members(num_bounds, DEN, 4000, seed=7)
    worst = max(np.roots(pid_delta(kp, ki, kd, n, a, b)).real.max() for a, b in zip(nums, dens))
    assert worst < 0


def test_degree_drop_family_with_an_unstable_member_gets_a_confirmed_counterexample():
    # (n1 s + 1)/(s^3 + 9 s^2 + 26 s + 24): n1 < 0 puts a zero in the right half-plane
    C = (50, 50, 10, 20)
    stable_part = IntervalPlant.from_bounds([[0, 0.5], [1, 1]], THIRD)
    assert certify(stable_part, pid(*C[:3], n=C[3]), samples=200, seed=0, margin=0, **FIXED).verdict.is_certified
    P = IntervalPlant.from_bounds([[-0.5, 0.5], [1, 1]], THIRD)
    cert = certify(P, pid(*C[:3], n=C[3]), samples=200, seed=0, margin=0, **FIXED)
    assert cert.verdict.value == "counterexample"
    num = [float(c) for c in cert.counterexample.num]
    den = [float(c) for c in cert.counterexample.den]
    assert P.contains(P.member(cert.counterexample.num, cert.counterexample.den))
    assert num[0] < 0
    # numpy roots of an independently computed δ
    roots = np.roots(pid_delta(*C, np.array(num), np.array(den)))
    assert roots.real.max() > 0
    assert roots.real.max() == pytest.approx(complex(cert.counterexample.root).real, rel=1e-6)
    # a simulation of the unity-feedback loop diverges
    kp, ki, kd, n = C
    nc = np.polyadd(np.polyadd(kp * np.array([1.0, n, 0.0]), ki * np.array([1.0, n])), [kd * n, 0.0, 0.0])
    loop = signal.lti(np.polymul(nc, num), pid_delta(*C, np.array(num), np.array(den)))
    _, y = signal.step(loop, T=np.linspace(0, 20, 2001))
    assert np.max(np.abs(y)) > 1e3


def test_dob_on_a_degree_drop_family_counterexample_confirmed_by_roots():
    P = IntervalPlant.from_bounds([[-0.2, 0.5], [1, 2]], DEN)
    dob = disturbance_observer(P, q_order=3, q_tau=Fraction(1, 20))
    C = pid(2, 1, 0.5, n=20)
    cert = certify(P, C, dob=dob, samples=200, seed=0, margin=0, **FIXED)
    assert cert.verdict.value == "counterexample"
    num = np.array([float(c) for c in cert.counterexample.num])
    den = np.array([float(c) for c in cert.counterexample.den])
    f = lambda p: p.to_float()
    Nn, Dn, NQ, DQ = f(dob.pn_num), f(dob.pn_den), f(dob.q_num), f(dob.q_den)
    Nc, Dc = f(C.num), f(C.den)
    # δ = D·Nn·Dc·(DQ − NQ) + N·(Dn·NQ·Dc + Nc·Nn·DQ), paper Fig. 2 (DESIGN.md)
    mul = lambda *ps: np.polymul(ps[0], mul(*ps[1:])) if len(ps) > 1 else ps[0]
    delta = np.polyadd(mul(den, Nn, Dc, np.polysub(DQ, NQ)),
                       mul(num, np.polyadd(mul(Dn, NQ, Dc), mul(Nc, Nn, DQ))))
    assert np.roots(delta).real.max() > 0


def test_ill_posed_loop_is_refused_naming_the_numerator_coefficient():
    # biproper members: 1 + P·C vanishes at s = ∞ for some plant of the box
    P = IntervalPlant.from_bounds([[-0.5, 0.5], [1, 1], [1, 1], [1, 1]], THIRD)
    with pytest.raises(VerifyError, match=r"^plant.num_bounds\[0\]: the numerator's leading coefficient "
                       r"interval \[-0.5, 0.5\] contains 0 .*ill-posed"):
        closed_loop(P, pid(2, 1, 0.5, n=20))
    # a low gain keeps δ's leading coefficient 1 + 0.5·n3 in [0.75, 1.25]: decided
    loop = closed_loop(P, pid("0.5", n=100))
    assert loop.leading_bounds == (Fraction(3, 4), Fraction(5, 4))
    assert "ranges over [0.75, 1.25], which excludes 0" in loop.degree_invariance()
    nums, dens = dense_members([[-0.5, 0.5], [1, 1], [1, 1], [1, 1]], THIRD, 2000, seed=3)
    truth = max(np.roots(np.polyadd(d, 0.5 * a)).real.max() for a, d in zip(nums, dens)) < 0
    assert certify(P, pid("0.5", n=100), samples=100, seed=0, margin=0, **FIXED).verdict.is_certified == truth


def test_vertex_plants_and_falsification_with_a_zero_leading_vertex():
    P = IntervalPlant.from_bounds([[0, 0.5], [1, 1]], THIRD)
    rel = sorted({v.tf.relative_degree for v in P.vertices()})
    assert rel == [2, 3]  # Kharitonov numerators with leading 0 are lower-degree vertices
    loop = closed_loop(P, pid(50, 50, 10, n=20))
    result = falsify(loop, samples=300, seed=0, margin=0, edge_fraction=FALSIFICATION_EDGE_FRACTION)
    assert result.counterexample is None and result.samples == 300 + 16  # all 4 × 4 Kharitonov pairs
    unstable = closed_loop(IntervalPlant.from_bounds([[-0.5, 0], [1, 1]], THIRD), pid(50, 50, 10, n=20))
    found = falsify(unstable, samples=300, seed=0, margin=0, edge_fraction=FALSIFICATION_EDGE_FRACTION).counterexample
    assert found is not None and complex(found.root).real >= 0


def test_margin_uses_the_edge_theorem_with_the_same_degree_statement():
    P = IntervalPlant.from_bounds([[-0.2, 0.5], [1, 2]], DEN)
    cert = certify(P, pid(2, 1, 0.5, n=20), samples=50, seed=0, margin="0.01", **FIXED)
    assert cert.verdict.is_certified and "edge theorem" in cert.reason and "contains 0" in cert.reason
