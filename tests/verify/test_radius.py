"""The stability radius of the box scaling and the zero-exclusion distance (verify.robust.radius).

Independent answers: closed forms of the Hurwitz conditions of first- and
third-order loops (s + a + k·b > 0; a2·a1 > a0 with the crossing at
ω = √a1), bisection on the box scaling with the exact generalized Kharitonov
certificate (verify.robust.segments, a different theorem), numpy roots of the
reported destabilizing plant, and the zonotope's gauge and distance as convex
programs (scipy linprog; cvxpy with Clarabel).
"""

import math
from fractions import Fraction

import cvxpy as cp
import numpy as np
import pytest
from scipy.optimize import linprog

from design.errors import DobsmcError
from design.plant.interval_plant import IntervalPlant
from verify import closed_loop, disturbance_observer, pid, transfer_function
from verify.errors import VerifyError
from verify.robust.radius import (
    relative_tolerance, scaled_plant, stability_radius, value_set_distance, zero_exclusion,
)
from verify.robust.segments import decide_segments
from verify.verdict import Verdict

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)        # the paper's plant, ±20 %
PID = pid(3, 2, "0.5", n=100)


def paper_loop(with_dob: bool):
    dob = disturbance_observer(THIRD, q_order=3, q_tau="0.02") if with_dob else None   # Q = 1/(0.02 s + 1)^3
    return closed_loop(THIRD, PID, dob=dob)


def closed_loop_roots(loop, num, den):
    F1, F2 = loop.F1.to_float(), loop.F2.to_float()
    return np.roots(np.polyadd(np.polymul(F1, den), np.polymul(F2, num)))


# --- closed forms ---------------------------------------------------------------------


def test_first_order_real_root_radius():
    # P = b/(s + a), C = k: δ = s + a + k·b, Hurwitz iff a + k·b > 0; the ρ-box reaches it at
    # a0 + k·b0 − ρ·(ra + k·rb) = 0, so ρ* = (a0 + k·b0)/(ra + k·rb) = (2 + 6)/(0.5 + 2) = 3.2, root s = 0
    a0, ra, b0, rb, k = 2, Fraction(1, 2), 3, 1, 2
    P = IntervalPlant.from_bounds([[b0 - rb, b0 + rb]], [[1, 1], [a0 - ra, a0 + ra]])
    R = stability_radius(closed_loop(P, transfer_function([k], [1])), certify=True)
    assert R.value == pytest.approx(3.2, rel=1e-12)
    assert R.frequency == 0.0
    assert R.certified_lower and 3.2 * (1 - 2e-3) <= R.lower < 3.2 < R.upper <= 3.2 * (1 + 2e-3)
    # the touching member: a = a0 − ρ*·ra = 0.4, b = b0 − ρ*·rb = −0.2, δ = s
    assert R.num == pytest.approx((-0.2,)) and R.den == pytest.approx((1.0, 0.4))


@pytest.mark.parametrize("uncertain", ["a2", "gain"])
def test_third_order_crossing_radius(uncertain):
    # δ = s^3 + a2 s^2 + a1 s + a0, Hurwitz iff all > 0 and a2·a1 > a0 (Routh), crossing at ω = √a1.
    if uncertain == "a2":
        # P = 1/(s^3 + a2 s^2 + 3 s + 1), a2 ∈ [2 ± 1], C = 3: a0 = 4, a2 > 4/3 → ρ* = (2 − 4/3)/1 = 2/3
        P = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [1, 3], [3, 3], [1, 1]])
        C, rho, den = transfer_function([3], [1]), 2 / 3, (1, 4 / 3, 3, 1)
    else:
        # P = b/(s^3 + 2 s^2 + 3 s), b ∈ [4 ± 1], C = 1: 0 < b < 6 → ρ* = min((6 − 4)/1, 4/1) = 2
        P = IntervalPlant.from_bounds([[3, 5]], [[1, 1], [2, 2], [3, 3], [0, 0]])
        C, rho, den = transfer_function([1], [1]), 2.0, (1, 2, 3, 0)
    R = stability_radius(closed_loop(P, C), certify=True)
    assert R.value == pytest.approx(rho, rel=1e-9)
    assert R.frequency == pytest.approx(math.sqrt(3), rel=1e-9)
    assert R.certified_lower and R.lower < rho < R.upper <= rho * (1 + 2e-3)
    assert R.den == pytest.approx(den, rel=1e-9)


def test_degree_drop_radius():
    # P = (b s + 1)/(s + 2), C = 1: δ = (1 + b) s + 3, b ∈ [0 ± 1/2]: the leading coefficient reaches 0 at
    # ρ = 1/(1/2) = 2; no finite frequency does (δc(jω) = 3 + jω, the generator jω/2 is imaginary)
    P = IntervalPlant.from_bounds([[Fraction(-1, 2), Fraction(1, 2)], [1, 1]], [[1, 1], [2, 2]])
    loop = closed_loop(P, transfer_function([1], [1]))
    R = stability_radius(loop, certify=True)
    assert R.value == pytest.approx(2.0, rel=1e-12) and R.frequency == math.inf
    assert R.certified_lower and R.lower < 2 < R.upper
    assert R.num == pytest.approx((-1.0, 1.0))
    assert np.all(np.isinf(zero_exclusion(loop, np.logspace(-2, 2, 50))))


def test_unstable_centre_has_radius_zero():
    # P = 1/(s − 1) ± 10 % on the pole, C = 1/2: δ = s − 1/2 at the centre
    P = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [Fraction(-11, 10), Fraction(-9, 10)]])
    R = stability_radius(closed_loop(P, transfer_function(["0.5"], [1])))
    assert (R.value, R.lower, R.upper, R.certified_lower) == (0.0, 0.0, 0.0, False)


# --- a second method: bisection with the exact segment certificate -------------------------


def gkt_stable(loop, rho: Fraction) -> bool:
    try:
        scaled = closed_loop(scaled_plant(loop.plant, rho), loop.controller, dob=loop.dob)
    except DobsmcError:      # a leading coefficient interval reaches 0: not a robustly stable family
        return False
    verdict = decide_segments(scaled, margin=0).verdict
    assert verdict is not Verdict.NOT_CERTIFIED
    return verdict is Verdict.CERTIFIED


@pytest.mark.parametrize("with_dob", [False, True], ids=["PID", "PID+DOB"])
def test_radius_agrees_with_segment_bisection(with_dob):
    loop = paper_loop(with_dob)
    # the denominator's leading coefficient 1 ± 0.2ρ vanishes at ρ = 5: the bracket [1, 5] holds ρ*
    lo, hi = Fraction(1), Fraction(5)
    assert gkt_stable(loop, lo) and not gkt_stable(loop, hi)
    while hi - lo > Fraction(1, 1000) * lo:
        mid = (lo + hi) / 2
        mid = Fraction(round(mid * 10**4), 10**4)
        lo, hi = (mid, hi) if gkt_stable(loop, mid) else (lo, mid)
    R = stability_radius(loop, certify=True)
    assert R.value == pytest.approx(float(lo + hi) / 2, rel=1e-3)
    # the exact claims of both methods are consistent: a proven-stable scaling below a refuted one
    assert R.certified_lower and R.lower < float(hi) and float(lo) < R.upper <= R.value * (1 + 2e-3)
    assert relative_tolerance(loop.plant) == Fraction(1, 5)
    assert f"tolerates ±{0.2 * R.value * 100:.4g} % where ±20 % is declared" in R.reason


@pytest.mark.parametrize("with_dob", [False, True], ids=["PID", "PID+DOB"])
def test_destabilizing_plant_in_box_with_root_at_crossing(with_dob):
    loop = paper_loop(with_dob)
    R = stability_radius(loop)
    assert 0 < R.frequency < math.inf
    plant = loop.plant
    for member, fam in ((R.num, plant.num), (R.den, plant.den)):
        for x, lo, hi in zip(member, fam.lower, fam.upper):
            c, r = float(lo + hi) / 2, float(hi - lo) / 2
            assert abs(x - c) <= R.value * r * (1 + 1e-9) + 1e-12
    roots = closed_loop_roots(loop, R.num, R.den)
    scale = max(1.0, np.max(np.abs(roots)))
    assert np.min(np.abs(roots - 1j * R.frequency)) <= 1e-6 * scale


# --- zero exclusion against ω -----------------------------------------------------------


def test_zero_exclusion_of_a_certified_loop():
    loop = paper_loop(False)
    assert decide_segments(loop, margin=0).verdict is Verdict.CERTIFIED     # the declared box
    omega = np.concatenate([[0.0], np.logspace(-3, 3, 20001)])
    rho = zero_exclusion(loop, omega)
    assert np.all(rho > 1)
    R = stability_radius(loop)
    assert np.min(rho) == pytest.approx(R.value, rel=1e-3)
    # at ω = 0, F1 = s (s + 100) vanishes and F2(0) = Ki·n = 200: δ(0) = 200·b with b ∈ [24 ± 4.8ρ], so ρ(0) = 5
    assert rho[0] == pytest.approx(24 / 4.8, rel=1e-12)


def zonotope(loop, w):
    """δc(jω) and the generators as real 2-vectors, computed from the exact polynomials directly."""
    plant = loop.plant
    s = 1j * w
    centre = loop.delta(plant.num.centre(), plant.den.centre()).to_float()
    gens = []
    for fam, F in ((plant.num, loop.F2), (plant.den, loop.F1)):
        for i, (lo, hi) in enumerate(zip(fam.lower, fam.upper)):
            if lo != hi:
                gens.append(float(hi - lo) / 2 * np.polyval(F.to_float(), s) * s ** (fam.degree - i))
    dc = np.polyval(centre, s)
    return np.array([dc.real, dc.imag]), np.array([[g.real for g in gens], [g.imag for g in gens]])


@pytest.mark.parametrize("with_dob", [False, True], ids=["PID", "PID+DOB"])
def test_zero_exclusion_is_the_gauge_linear_program(with_dob):
    # min ρ s.t. δc + G·x = 0, |x_i| <= ρ: a linear program in (x, ρ), solved by HiGHS
    loop = paper_loop(with_dob)
    omega = np.array([0.3, 1.0, 4.0, 20.0, 150.0])
    rho = zero_exclusion(loop, omega)
    for w, got in zip(omega, rho):
        dc, G = zonotope(loop, w)
        K = G.shape[1]
        c = np.r_[np.zeros(K), 1.0]
        A_eq = np.c_[G, np.zeros(2)]
        A_ub = np.r_[np.c_[np.eye(K), -np.ones(K)], np.c_[-np.eye(K), -np.ones(K)]]
        lp = linprog(c, A_ub=A_ub, b_ub=np.zeros(2 * K), A_eq=A_eq, b_eq=-dc, bounds=[(None, None)] * (K + 1),
                     method="highs")
        assert lp.status == 0
        assert got == pytest.approx(lp.fun, rel=1e-7)


def test_value_set_distance_is_the_convex_program():
    # min |δc + G t| over |t_i| <= 1, as a second-order cone program (cvxpy + Clarabel)
    loop = paper_loop(False)
    omega = np.array([0.0, 0.5, 4.0, 30.0])
    got = value_set_distance(loop, omega)
    for w, d in zip(omega, got):
        dc, G = zonotope(loop, w)
        unit = np.abs(dc).max()          # scaled to 1 for the solver's tolerances
        t = cp.Variable(G.shape[1])
        prob = cp.Problem(cp.Minimize(cp.norm(dc / unit + G / unit @ t)), [cp.abs(t) <= 1])
        prob.solve(solver=cp.CLARABEL)
        assert prob.status == cp.OPTIMAL
        assert d == pytest.approx(prob.value * unit, rel=1e-6, abs=1e-9 * unit)
    # at ω = 0: δ(0) = 200·b with b ∈ [19.2, 28.8], so the distance is 200·19.2
    assert got[0] == pytest.approx(3840.0, rel=1e-12)


def test_value_set_distance_is_zero_where_zero_is_inside():
    loop = paper_loop(False)
    R = stability_radius(loop)
    wide = closed_loop(scaled_plant(THIRD, Fraction(R.value) * Fraction(101, 100)), PID)
    assert value_set_distance(wide, np.array([R.frequency]))[0] == 0.0
    assert zero_exclusion(wide, np.array([R.frequency]))[0] < 1


def test_relative_tolerance_only_for_a_common_relative_box():
    assert relative_tolerance(IntervalPlant.from_nominal([24], [1, 9, 26, 24], {"num": 0.1, "den": 0.2})) is None
    assert relative_tolerance(IntervalPlant.from_bounds([[-1, 1]], [[1, 1], [1, 2]])) is None     # centre 0
    assert relative_tolerance(IntervalPlant.fixed([1], [1, 1])) is None
    # fixed coefficients are ignored: only the s coefficient is uncertain, ±1/2 about 2
    assert relative_tolerance(IntervalPlant.from_bounds([[1, 1]], [[1, 1], [1, 3], [5, 5]])) == Fraction(1, 2)


def test_fixed_plant_has_no_radius():
    R = stability_radius(closed_loop(IntervalPlant.fixed([1], [1, 1]), transfer_function([1], [1])))
    assert R.value == math.inf and R.certified_lower and R.num == ()


def test_bad_input_names_the_field():
    loop = paper_loop(False)
    for bad in ([-1.0], [[1.0]], [math.nan]):
        with pytest.raises(VerifyError, match="^omega"):
            zero_exclusion(loop, bad)
    with pytest.raises(VerifyError, match="^loop"):
        stability_radius(THIRD)
    with pytest.raises(VerifyError, match="^certify"):
        stability_radius(loop, certify="yes")
    with pytest.raises(VerifyError, match="^rho"):
        scaled_plant(THIRD, -1)


@pytest.mark.parametrize("with_dob", [False, True], ids=["PID", "PID+DOB"])
def test_value_set_distance_against_kharitonov_rectangles(with_dob):
    # D(jω) and N(jω) fill the rectangles spanned by the Kharitonov polynomials at jω (Dasgupta), so the value
    # set is the convex hull of the 16 points F1·K_i(D) + F2·K_j(N): distance by a convex program over hull weights
    loop = paper_loop(with_dob)
    KD = [k.to_float() for k in loop.plant.den.kharitonov().values()]
    KN = [loop.plant.num.padded(k) for k in loop.plant.num.kharitonov().values()]
    omega = np.array([0.7, 3.0, 12.0])
    got = value_set_distance(loop, omega)
    for w, d in zip(omega, got):
        s = 1j * w
        f1, f2 = np.polyval(loop.F1.to_float(), s), np.polyval(loop.F2.to_float(), s)
        pts = np.array([f1 * np.polyval(kd, s) + f2 * np.polyval([float(c) for c in kn], s) for kd in KD for kn in KN])
        unit = np.abs(pts).max()
        P = np.array([pts.real, pts.imag]) / unit
        lam = cp.Variable(P.shape[1], nonneg=True)
        prob = cp.Problem(cp.Minimize(cp.norm(P @ lam)), [cp.sum(lam) == 1])
        prob.solve(solver=cp.CLARABEL)
        assert prob.status == cp.OPTIMAL
        assert d == pytest.approx(prob.value * unit, rel=1e-6, abs=1e-9 * unit)


def test_value_set_distance_where_generators_vanish():
    # C = (s^2 + 4)/(s + 1)^2 makes F2(2j) = 0: at ω = 2 the numerator's generators vanish, the others not
    # (a box found by a seeded search where a zero generator's undefined edge would give a too small distance)
    P = IntervalPlant.from_nominal(["1.13", "-0.67"], [1, "-2.19", "1.33"], "0.34")
    loop = closed_loop(P, transfer_function([1, 0, 4], [1, 2, 1]))
    omega = np.array([0.0, 1.0, 2.0, 5.0])
    got = value_set_distance(loop, omega)
    for w, d in zip(omega, got):
        dc, G = zonotope(loop, w)
        unit = np.abs(dc).max()
        t = cp.Variable(G.shape[1])
        prob = cp.Problem(cp.Minimize(cp.norm(dc / unit + G / unit @ t)), [cp.abs(t) <= 1])
        prob.solve(solver=cp.CLARABEL)
        assert prob.status == cp.OPTIMAL
        assert d == pytest.approx(prob.value * unit, rel=1e-6, abs=1e-9 * unit)


def test_seeded_random_loops_agree_with_the_segment_certificate():
    # random second-order boxes under random PID gains: the ρ*·(1 − 10⁻²) box certified and the
    # ρ*·(1 + 10⁻²) box refuted (or no longer a constant-degree family) by the generalized Kharitonov theorem
    rng = np.random.default_rng(20261221)
    checked = 0
    while checked < 4:
        num = [round(float(x), 2) for x in rng.uniform(0.5, 3.0, 2)]
        den = [1.0] + [round(float(x), 2) for x in rng.uniform(0.5, 5.0, 2)]
        tol = [[round(float(x), 2) for x in rng.uniform(0.05, 0.5, k)] for k in (2, 3)]
        gains = [round(float(x), 2) for x in rng.uniform(0.1, 4.0, 3)]
        plant = IntervalPlant.from_nominal(num, den, {"num": tol[0], "den": tol[1]})
        loop = closed_loop(plant, pid(*gains, n=20))
        R = stability_radius(loop)
        if not (0 < R.value < math.inf):
            continue
        checked += 1
        assert gkt_stable(loop, Fraction(f"{R.value * 0.99:.6g}")), (num, den, tol, gains, R)
        assert not gkt_stable(loop, Fraction(f"{R.value * 1.01:.6g}")), (num, den, tol, gains, R)
