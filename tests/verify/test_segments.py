"""Generalized Kharitonov segments decided exactly (verify.robust.segments).

Independent answers: numpy roots on dense λ grids (for crossings that are far
from the boundary), Kharitonov's theorem (verify.robust.kharitonov, a different
theorem that must agree when F2 = 0), the edge theorem on every box edge (a
second exact method), and hand-computed Routh conditions for boundary cases.
"""

from fractions import Fraction

import numpy as np
import pytest

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from verify import closed_loop, pid, transfer_function
from verify.robust.kharitonov import interval_hurwitz
from verify.robust.routh import is_hurwitz
from verify.robust.segments import box_edges, decide_segments, generalized_kharitonov_segments, segment_hurwitz
from verify.verdict import Verdict


def grid_max_real(p0, p1, n=2001):
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    return max(np.max(np.roots((1 - l) * a + l * b).real) for l in np.linspace(0, 1, n))


# --- the segment lemma ----------------------------------------------------------------


def test_segment_with_stable_ends_and_unstable_middle():
    # found by a seeded numpy search; numpy on a λ grid: ends stable, max Re ≈ +0.06 near λ = 0.6
    p0, p1 = [1, 8, 5, 5, 1], [1, 1, 7, 4, 11]
    assert np.max(np.roots(p0).real) < 0 and np.max(np.roots(p1).real) < 0
    assert grid_max_real(p0, p1) > 0.05
    d = segment_hurwitz(Poly(p0), Poly(p1))
    assert d.hurwitz is False
    lam = d.unstable_lambda
    member = [(1 - lam) * a + lam * b for a, b in zip(p0, p1)]
    assert not is_hurwitz(member)
    assert np.max(np.roots([float(c) for c in member]).real) >= 0


def test_segment_between_stable_polynomials_that_stays_stable():
    # (s+1)^4 and (s+2)^4: every member has positive coefficients; numpy grid confirms Re < 0
    p0, p1 = np.poly([-1] * 4).round().astype(int).tolist(), np.poly([-2] * 4).round().astype(int).tolist()
    assert grid_max_real(p0, p1, 201) < 0
    assert segment_hurwitz(Poly(p0), Poly(p1)).hurwitz is True


def test_segment_touching_the_axis_at_an_exact_rational_lambda():
    # p0 = s^3 + 2 s^2 + 3 s + 4 (2·3 > 4), p1 = s^3 + 2 s^2 + 3 s + 8 (2·3 < 8, unstable):
    # the member at λ = 1/2 is s^3 + 2 s^2 + 3 s + 6 with roots ±j√3 exactly (hand: (s + 2)(s^2 + 3)).
    p0, p1 = Poly([1, 2, 3, 4]), Poly([1, 2, 3, 6])
    d = segment_hurwitz(p0, p1)
    # λ = 1 is exactly on the boundary: the endpoint test says so
    assert d.hurwitz is False and d.unstable_lambda == 1
    # floating point cannot tell: numpy's real part of ±j√3 is rounding noise
    assert abs(np.max(np.roots([1, 2, 3, 6]).real)) < 1e-12


def test_segment_stopping_just_short_of_the_boundary_is_hurwitz():
    # s^3 + 2 s^2 + 3 s + a0, a0 ∈ [4, 6 − 10^-12]: Hurwitz iff a0 < 6 (Routh by hand), so certified;
    # numpy's roots at the far end are within rounding of the axis
    p1 = Poly([1, 2, 3, Fraction(6) - Fraction(1, 10**12)])
    assert segment_hurwitz(Poly([1, 2, 3, 4]), p1).hurwitz is True
    assert segment_hurwitz(Poly([1, 2, 3, 4]), Poly([1, 2, 3, 6])).hurwitz is False


# --- whole families ------------------------------------------------------------------


@pytest.mark.parametrize("lower, upper, stable", [
    # Kharitonov's theorem (Kharitonov 1978; Bhattacharyya, Chapellat & Keel 1995, Thm 5.1) with the
    # four polynomials and their cubic Routh test a2·a1 > a0 done by hand. The paper's third-order
    # denominator ±20 %: a0 ∈ [19.2, 28.8], a1 ∈ [20.8, 31.2], a2 ∈ [7.2, 10.8]; even the worst
    # corner a2·a1 = 7.2·20.8 = 149.76 > 28.8 → every member stable
    ([1, 7.2, 20.8, 19.2], [1, 10.8, 31.2, 28.8], True),
    # a0 ∈ [1, 4], a1 ∈ [2, 5], a2 ∈ [1, 2]: K4 = s^3 + s^2 + 2 s + 4, 1·2 < 4 → unstable (hand Routh)
    ([1, 1, 2, 1], [1, 2, 5, 4], False),
])
def test_with_f2_zero_the_theorem_is_kharitonovs(lower, upper, stable):
    plant = IntervalPlant.from_bounds([[1, 1]], list(zip(lower, upper)))
    analysis = decide_segments(closed_loop(plant, transfer_function([0], [1])), margin=0)
    assert (analysis.verdict is Verdict.CERTIFIED) == stable
    assert interval_hurwitz(lower, upper).certified == stable


# The constructed family: found by benchmarks/find_vertex_fooling_family.py (seeded numpy
# screen, then the exact verifier). C = (s^2 + s + 6)/(s^3 + s^2 + 9 s + 3).
FOOLING_NUM = [[4.8, 11.2], [0.8, 3.2]]
FOOLING_DEN = [[1, 1], [2.4, 5.6], [4, 16], [1.6, 2.4]]
FOOLING_C = ([1, 1, 6], [1, 1, 9, 3])


def test_vertices_pass_but_an_edge_plant_is_unstable():
    plant = IntervalPlant.from_bounds(FOOLING_NUM, FOOLING_DEN)
    loop = closed_loop(plant, transfer_function(*FOOLING_C))
    F1, F2 = np.array(FOOLING_C[1], float), np.array(FOOLING_C[0], float)
    delta = lambda n, d: np.polyadd(np.polymul(F1, d), np.polymul(F2, n))
    # independent: the 16 vertex closed loops by numpy, Kharitonov polynomials written by hand
    # (ascending patterns K1 = lluu, K2 = uull, K3 = luul, K4 = ullu)
    nums = {"K1": [4.8, 0.8], "K2": [11.2, 3.2], "K3": [11.2, 0.8], "K4": [4.8, 3.2]}
    dens = {"K1": [1, 5.6, 4, 1.6], "K2": [1, 2.4, 16, 2.4], "K3": [1, 5.6, 16, 1.6], "K4": [1, 2.4, 4, 2.4]}
    assert all(np.max(np.roots(delta(n, d)).real) < -0.01 for n in nums.values() for d in dens.values())
    # independent: the edge D: K2–K4 with N = K2 crosses into the right half-plane (numpy λ grid)
    assert grid_max_real(delta(nums["K2"], dens["K2"]), delta(nums["K2"], dens["K4"])) > 1e-3

    analysis = decide_segments(loop, margin=0)
    assert len(analysis.vertices) == 16 and analysis.vertices_alone_pass
    assert analysis.verdict is Verdict.COUNTEREXAMPLE
    cx = analysis.counterexample
    assert plant.num.contains(Poly(cx.num)) and plant.den.contains(Poly(cx.den))
    assert cx.root.real >= 0
    member = delta([float(c) for c in cx.num], [float(c) for c in cx.den])
    assert np.max(np.roots(member).real) > 0


def test_general_family_has_32_distinct_segments():
    plant = IntervalPlant.from_bounds(FOOLING_NUM, FOOLING_DEN)
    assert len(generalized_kharitonov_segments(plant)) == 32


def test_robustly_stable_third_order_family_agrees_with_the_edge_theorem():
    # the paper's 24/((s+2)(s+3)(s+4)) ±20 % with PID (2, 1.5, 0.3, n = 100)
    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    loop = closed_loop(plant, pid(2, "1.5", "0.3", n=100))
    analysis = decide_segments(loop, margin=0)
    assert analysis.verdict is Verdict.CERTIFIED
    # second exact method: every edge of the 5-dimensional coefficient box (edge theorem)
    edges = box_edges(plant)
    assert len(edges) == 5 * 2**4
    assert all(segment_hurwitz(loop.delta(e.num0, e.den0), loop.delta(e.num1, e.den1)).hurwitz for e in edges)
    # third, numerical: 500 random members
    rng = np.random.default_rng(3)
    N, D = plant.sample(rng, 500)
    for n, d in zip(N, D):
        p = np.polyadd(np.polymul(loop.F1.to_float(), d), np.polymul(loop.F2.to_float(), n))
        assert np.max(np.roots(p).real) < 0


def test_margin_uses_the_edge_theorem_and_can_fail():
    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    loop = closed_loop(plant, pid(2, "1.5", "0.3", n=100))
    ok = decide_segments(loop, margin="0.1")
    assert ok.verdict is Verdict.CERTIFIED and "edge theorem" in ok.method
    # the slowest closed-loop pole of the nominal plant is near −0.5 (numpy): margin 1 must fail
    nominal = loop.delta(plant.num.centre(), plant.den.centre())
    assert -1 < np.max(nominal.roots().real) < -0.1
    bad = decide_segments(loop, margin=1)
    assert bad.verdict is Verdict.COUNTEREXAMPLE
    assert bad.counterexample.root.real >= -1


# --- cross-method: generalized Kharitonov (32 segments) vs edge theorem (every box edge) ----

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(derandomize=True, max_examples=25, deadline=None)
@given(st.lists(st.integers(1, 12), min_size=4, max_size=4), st.lists(st.integers(0, 9), min_size=4, max_size=4),
       st.lists(st.integers(-3, 9), min_size=4, max_size=4))
def test_generalized_kharitonov_agrees_with_the_edge_theorem(centres, widths, c):
    # N = b1 s + b0, D = s^2 + a1 s + a0 (16 vertex plants); C = (c0 s^2 + c1 s + c2)/(s^2 + c3 s + 1)
    b1, b0, a1, a0 = centres
    w = [Fraction(x, 10) for x in widths]
    plant = IntervalPlant.from_bounds([[b1 * (1 - w[0]), b1 * (1 + w[0])], [b0 * (1 - w[1]), b0 * (1 + w[1])]],
                                      [[1, 1], [a1 * (1 - w[2]), a1 * (1 + w[2])], [a0 * (1 - w[3]), a0 * (1 + w[3])]])
    loop = closed_loop(plant, transfer_function([c[0], c[1], c[2]], [1, c[3], 1]))  # proper: degree invariant
    gkt = decide_segments(loop, margin=0)
    edges = [segment_hurwitz(loop.delta(e.num0, e.den0), loop.delta(e.num1, e.den1)).hurwitz for e in box_edges(plant)]
    corner = is_hurwitz(loop.delta(Poly(plant.num.lower), Poly(plant.den.lower)))  # a box without edges
    assert None not in edges
    assert (gkt.verdict is Verdict.CERTIFIED) == (all(edges) and corner)


# --- DOB loops -------------------------------------------------------------------------


@pytest.mark.parametrize("pn_gain, stable", [(24, True), (2, False)])
def test_dob_loop_robust_or_not(pn_gain, stable):
    # Independent reasoning (hand Routh): with a fast binomial Q = 1/(τs+1)^3 the DOB's inner loop
    # behaves like τ³s³ + 3τ²s² + 3τs + ρ, ρ = (n/a3)/(nn/an3) the high-frequency gain ratio
    # plant/model; Hurwitz iff 3τ²·3τ > τ³·ρ, i.e. ρ < 9. For the ±20 % box and nn = 24,
    # ρ ∈ [0.67, 1.5]; for nn = 2, ρ ∈ [8, 18] — a model that underestimates the gain tenfold.
    from verify import disturbance_observer

    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    dob = disturbance_observer(plant, q_order=3, q_tau="0.001", pn_num=[pn_gain], pn_den=[1, 9, 26, 24])
    loop = closed_loop(plant, pid(2, "1.5", "0.3", n=100), dob=dob)
    analysis = decide_segments(loop, margin=0)
    assert (analysis.verdict is Verdict.CERTIFIED) == stable
    if not stable:
        tau, rho = 0.001, 28.8 / 0.8 / pn_gain
        assert np.max(np.roots([tau**3, 3 * tau**2, 3 * tau, rho]).real) > 0  # the fast-loop model
        cx = analysis.counterexample
        member = loop.delta(Poly(cx.num), Poly(cx.den))
        assert np.max(np.roots(member.to_float()).real) > 0
    else:
        rng = np.random.default_rng(5)
        N, D = plant.sample(rng, 300)
        for n, d in zip(N, D):
            p = np.polyadd(np.polymul(loop.F1.to_float(), d), np.polymul(loop.F2.to_float(), n))
            assert np.max(np.roots(p).real) < 0


@pytest.mark.parametrize("upper, stable", [("5", False), ("4.999999999999", True)])
def test_closed_loop_family_on_the_boundary_is_decided_exactly(upper, stable):
    # P = 1/(s^3 + 2 s^2 + 3 s + a0), a0 ∈ [0, upper], C = 1: δ = s^3 + 2 s^2 + 3 s + a0 + 1.
    # Hand Routh: Hurwitz iff 2·3 > a0 + 1, i.e. a0 < 5; at a0 = 5, δ = (s + 2)(s^2 + 3), roots ±j√3.
    plant = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [2, 2], [3, 3], [0, upper]])
    loop = closed_loop(plant, transfer_function([1], [1]))
    analysis = decide_segments(loop, margin=0)
    assert (analysis.verdict is Verdict.CERTIFIED) == stable
    corner = np.roots(loop.delta(Poly([1]), Poly([1, 2, 3, upper])).to_float())
    assert abs(np.max(corner.real)) < 1e-9  # floating point cannot tell either case
    if not stable:
        root = analysis.counterexample.root
        assert root.real == 0.0 and abs(abs(root.imag) - 3**0.5) < 1e-12


def test_segment_touching_the_axis_without_crossing():
    # a4 = a3 = 1, a2 = 2 + 2t, a1 = 1 + t, a0 = 1 + 2t, t ∈ [−1/4, 1/4]: the Hurwitz determinant
    # Δ3 = a3 a2 a1 − a1² a4 − a3² a0 = t² (by hand) vanishes only at t = 0, where the member is
    # (s² + 1)(s² + s + 1) with roots ±j: stable on both sides, a touch at one point. Sampling λ
    # on a grid that misses λ = 1/2 sees only stable members; the exact test finds the touch.
    t0, t1 = Fraction(-1, 4), Fraction(1, 4)
    member = lambda t: Poly([1, 1, 2 + 2 * t, 1 + t, 1 + 2 * t])
    assert np.max([np.max(np.roots(member(Fraction(x)).to_float()).real)
                   for x in np.linspace(-0.25, 0.25, 100)]) < 0  # even grid: misses t = 0
    d = segment_hurwitz(member(t0), member(t1))
    assert d.hurwitz is False and d.unstable_lambda == Fraction(1, 2)
    assert member(Fraction(0)) == Poly([1, 0, 1]) * Poly([1, 1, 1])


# --- the ball-arithmetic shortcut ------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(st.lists(st.integers(-6, 6), min_size=2, max_size=6), st.lists(st.integers(-6, 6), min_size=2, max_size=6),
       st.integers(3, 6))
def test_the_ball_shortcut_proves_only_what_the_exact_lemma_proves(roots0, roots1, degree):
    # endpoints with known stable roots (−1 − r²/4 and complex pairs), so both are Hurwitz; the shortcut's
    # True must be the exact lemma's True (sympy over ℚ), and a λ grid of numpy roots must not contradict it
    from verify.robust.segment_lemma import _exact, no_crossing_in_balls

    def stable(picks):
        p = Poly([1])
        for k in range(degree):
            r = Fraction(picks[k % len(picks)], 4)
            p = p * Poly([1, 1 + r * r]) if k % 2 == 0 else p * Poly([1, 2 * (1 + r * r), 1 + r * r + r])
        return p

    p0, p1 = stable(roots0), stable(roots1)
    if p0.degree != p1.degree:
        return
    exact = _exact(p0, p1)
    if no_crossing_in_balls(p0, p1):
        assert exact.hurwitz is True, exact.reason
        assert grid_max_real(p0.to_float(), p1.to_float(), 201) < 0
    elif exact.hurwitz is True:  # the shortcut may give way to the exact lemma; it must then be a near case
        assert exact.reason.startswith(("Hurwitz endpoints", "e0·o1"))


def test_the_ball_shortcut_gives_way_on_a_crossing_and_on_a_touch():
    from verify.robust.segment_lemma import no_crossing_in_balls

    assert not no_crossing_in_balls(Poly([1, 8, 5, 5, 1]), Poly([1, 1, 7, 4, 11]))  # crosses near λ = 0.6
    t0, t1 = Fraction(-1, 4), Fraction(1, 4)  # the touch at λ = 1/2 above: Δ3 = t²
    member = lambda t: Poly([1, 1, 2 + 2 * t, 1 + t, 1 + 2 * t])
    assert not no_crossing_in_balls(member(t0), member(t1))
    assert no_crossing_in_balls(Poly([1, 4, 6, 4, 1]), Poly([1, 8, 24, 32, 16]))  # (s+1)^4 to (s+2)^4
