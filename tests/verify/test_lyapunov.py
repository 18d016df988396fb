"""Quadratic stability by a common Lyapunov function (SDP candidate + exact re-check).

Expected answers come from sources independent of the code under test:
scipy's Lyapunov solver, hand-derived eigenvalues, sympy's exact
characteristic polynomials, and textbook examples cited per test.
"""

from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg
import sympy

from design.plant.interval_plant import IntervalPlant
from reports.study.schema import BALANCING_SWEEPS
from verify.lyapunov import lmi_solver
from verify.errors import VerifyError
from verify.lyapunov.quadratic import (
    ClosedLoopVertices,
    check_lyapunov,
    closed_loop_vertex_matrices,
    normalized_box,
    positive_definite_pivots,
    quadratic_stability,
)
from verify.verdict import Verdict

F = Fraction
MARGIN = F(1, 10**6)


def _float(A):
    return np.array([[float(x) for x in row] for row in A])


def _numeric_lyapunov_ok(mats, P, margin):
    """Second method: eigenvalues in floating point (with a tolerance far below the margin)."""
    Pf = _float(P)
    if np.linalg.eigvalsh(Pf).min() <= float(margin) * 0.5:
        return False
    for A in mats:
        Af = _float(A)
        if np.linalg.eigvalsh(-(Af.T @ Pf + Pf @ Af)).max() < 0:
            return False
        if np.linalg.eigvalsh(-(Af.T @ Pf + Pf @ Af)).min() <= float(margin) * 0.5:
            return False
    return True


# --- single matrices ----------------------------------------------------------------


def test_single_stable_matrix_certified_and_scipy_P_passes_exact_check():
    # companion matrix of s^2 + 3 s + 2 = (s + 1)(s + 2): eigenvalues −1, −2
    A = [[0, 1], [-2, -3]]
    cert = quadratic_stability([A], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.CERTIFIED
    assert cert.solver.name == "CLARABEL" and cert.solver.version not in ("", "unavailable")
    assert all(isinstance(x, Fraction) for row in cert.P for x in row)
    assert _numeric_lyapunov_ok([A], cert.P, MARGIN)
    # independent P: scipy solves AᵀP + PA = −I exactly up to rounding
    P_scipy = scipy.linalg.solve_continuous_lyapunov(np.array(A, float).T, -np.eye(2))
    P_rat = [[F(P_scipy[i][j]).limit_denominator(10**6) for j in range(2)] for i in range(2)]
    P_rat[1][0] = P_rat[0][1]
    assert check_lyapunov([A], P_rat, F(1, 100))
    # the hand solution of AᵀP + PA = −I for this A: P = [[5/4, 1/4], [1/4, 1/4]]
    assert check_lyapunov([A], [[F(5, 4), F(1, 4)], [F(1, 4), F(1, 4)]], F(1, 100))
    assert not check_lyapunov([A], [[F(5, 4), F(1, 4)], [F(1, 4), F(1, 4)]], F(1))


def test_unstable_matrix_not_certified():
    # eigenvalues 1 and −2: no P ≻ 0 can exist (Lyapunov's theorem)
    cert = quadratic_stability([[[1, 0], [0, -2]]], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED
    assert "sufficient, not necessary" in cert.reason


def test_marginally_stable_matrix_not_certified():
    # harmonic oscillator, eigenvalues ±j: AᵀP + PA = 0 for P = I, never ≺ 0
    cert = quadratic_stability([[[0, 1], [-1, 0]]], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED


# --- families -----------------------------------------------------------------------


def test_family_with_negative_definite_symmetric_parts_is_certified():
    # A = −I + S with S skew-symmetric: AᵀI + I A = −2I, so P = I is a common
    # quadratic Lyapunov function (Khalil, Nonlinear Systems, 3rd ed., Ex. 4.2 idea)
    mats = [[[-1, k], [-k, -1]] for k in (-5, 0, 3, 7)] + [[[-2, 1], [-1, -3]]]
    cert = quadratic_stability(mats, margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.CERTIFIED
    assert cert.vertex_count == 5
    assert _numeric_lyapunov_ok(mats, cert.P, MARGIN)
    assert check_lyapunov(mats, [[1, 0], [0, 1]], F(1, 2))


def test_stable_vertices_with_unstable_convex_combination_have_no_common_P():
    # A1 = [[−1, 10], [0, −1]], A2 = [[−1, 0], [10, −1]]: both have the double
    # eigenvalue −1, but (A1 + A2)/2 = [[−1, 5], [5, −1]] has eigenvalue +4.
    # A common P would prove the whole segment stable, so none exists — the
    # classic warning that vertex stability proves nothing for matrix
    # polytopes (Liberzon, Switching in Systems and Control, 2003, §2.1.4;
    # Boyd et al., LMIs in System and Control Theory, 1994, §5.1).
    A1 = [[-1, 10], [0, -1]]
    A2 = [[-1, 0], [10, -1]]
    for A in (A1, A2):
        assert np.linalg.eigvals(np.array(A, float)).real.max() < 0
    mid = (np.array(A1, float) + np.array(A2, float)) / 2
    assert np.linalg.eigvals(mid).real.max() == pytest.approx(4.0)
    cert = quadratic_stability([A1, A2], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED
    assert "no common quadratic Lyapunov function" in cert.reason
    assert "sufficient, not necessary" in cert.reason
    assert cert.verdict is not Verdict.COUNTEREXAMPLE


def test_interval_plant_with_gain_is_certified_and_samples_are_stable():
    # 1/(s^2 + a1 s + a0), a1 ∈ [3, 4], a0 ∈ [2, 3], controller C = 2:
    # closed loop s^2 + a1 s + (a0 + 2), strongly damped for the whole box.
    plant = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [3, 4], [2, 3]])
    cl = closed_loop_vertex_matrices(plant, [2], [1])
    assert len(cl.matrices) == 4
    cert = quadratic_stability(cl, margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.CERTIFIED
    # second method: the same P decreases along sampled members (numerically)
    rng = np.random.default_rng(5)
    Pf = _float(cert.P)
    for _ in range(200):
        a1, a0 = rng.uniform(3, 4), rng.uniform(2, 3)
        A = np.array([[0, 1], [-(a0 + 2), -a1]])
        assert np.linalg.eigvalsh(A.T @ Pf + Pf @ A).max() < 0


def test_quadratic_stability_is_sufficient_not_necessary_on_the_paper_plant():
    # 24/(s^3 + 9 s^2 + 26 s + 24) with unit feedback: δ = s^3 + a2 s^2 + a1 s + (a0 + b).
    # Kharitonov's theorem (independent method) proves the ±20 % family robustly
    # stable, yet no common quadratic Lyapunov function exists for its box
    # (confirmed infeasible by a second solver, SCS, below); at ±1 % one exists.
    from design.plant.interval import IntervalPoly
    from verify.robust.routh import is_hurwitz

    wide = IntervalPlant.from_nominal([24], [1, 9, 26, 24], F(1, 5))
    lo, hi = wide.den.lower, wide.den.upper
    delta = IntervalPoly(lo[:3] + (lo[3] + wide.num.lower[0],), hi[:3] + (hi[3] + wide.num.upper[0],))
    assert all(is_hurwitz(k) for k in delta.kharitonov().values())
    cl = closed_loop_vertex_matrices(wide, [1], [1])
    cert = quadratic_stability(cl, margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED and cert.verdict is not Verdict.COUNTEREXAMPLE
    assert "sufficient, not necessary" in cert.reason
    cvxpy = pytest.importorskip("cvxpy")
    X = cvxpy.Variable((3, 3), symmetric=True)
    cons = [X >> np.eye(3)] + [-(_float(A).T @ X + X @ _float(A)) >> 1e-3 * np.eye(3) for A in cl.matrices]
    problem = cvxpy.Problem(cvxpy.Minimize(cvxpy.trace(X)), cons)
    problem.solve(solver="SCS")
    assert problem.status in ("infeasible", "infeasible_inaccurate")
    narrow = IntervalPlant.from_nominal([24], [1, 9, 26, 24], F(1, 100))
    cert = quadratic_stability(closed_loop_vertex_matrices(narrow, [1], [1]), margin=MARGIN,
                               balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.CERTIFIED and cert.vertex_count == 16


def test_unstable_vertex_is_not_certified():
    # 1/(s^2 + a1 s + 1) with a1 ∈ [−1, 2] and unit gain: a1 = −1 is unstable
    plant = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [-1, 2], [1, 1]])
    cl = closed_loop_vertex_matrices(plant, [1], [1])
    cert = quadratic_stability(cl, margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED


# --- the exact re-check -------------------------------------------------------------


def test_exact_recheck_rejects_tampered_P():
    A = [[0, 1], [-2, -3]]
    cert = quadratic_stability([A], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert check_lyapunov([A], cert.P, MARGIN)
    tampered = [list(row) for row in cert.P]
    tampered[1][1] = -tampered[1][1]
    assert not check_lyapunov([A], tampered, MARGIN)
    nonsymmetric = [list(row) for row in cert.P]
    nonsymmetric[0][1] += F(1, 10**9)
    assert not check_lyapunov([A], nonsymmetric, MARGIN)
    # an indefinite Lyapunov derivative: P = diag(1, 100) for A = [[−1, 10],[0, −1]]
    # gives −(AᵀP + PA) = [[2, −10], [−10, 200]] (definite), but P = diag(100, 1)
    # gives [[200, −1000], [−1000, 2]] (indefinite: det < 0) — by hand.
    assert check_lyapunov([[[-1, 10], [0, -1]]], [[1, 0], [0, 100]], MARGIN)
    assert not check_lyapunov([[[-1, 10], [0, -1]]], [[100, 0], [0, 1]], MARGIN)


def test_positive_definite_pivots_match_sylvester_minors():
    # pivots are ratios of consecutive leading principal minors (computed by sympy)
    M = [[F(4), F(2), F(1)], [F(2), F(5), F(3)], [F(1), F(3), F(6)]]
    pivots, failed = positive_definite_pivots(M)
    assert failed is None
    S = sympy.Matrix(M)
    minors = [S[:k, :k].det() for k in (1, 2, 3)]
    assert pivots == (minors[0], minors[1] / minors[0], minors[2] / minors[1])
    assert positive_definite_pivots([[F(1), F(1)], [F(1), F(1)]])[1] == 1  # semidefinite: rejected


def test_solver_inaccurate_is_never_certified(monkeypatch):
    # the adapter reports "optimal_inaccurate" with a P that would pass the exact check
    def fake_run(matrices):
        return lmi_solver._RawAnswer("optimal_inaccurate", np.eye(2), 0.5, 7, "x", "y")

    monkeypatch.setattr(lmi_solver, "_run", fake_run)
    cert = quadratic_stability([[[-1, 0], [0, -1]]], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED
    assert cert.solver.status == "optimal_inaccurate"
    assert check_lyapunov([[[-1, 0], [0, -1]]], [[1, 0], [0, 1]], MARGIN)  # the P was fine


@pytest.mark.parametrize("status", ["unbounded", "solver_error: boom", "user_limit", "", "OPTIMAL"])
def test_unknown_solver_status_defaults_to_failure(monkeypatch, status):
    monkeypatch.setattr(
        lmi_solver, "_run", lambda m: lmi_solver._RawAnswer(status, np.eye(2), 0.5, 1, "x", "y")
    )
    sol = lmi_solver.solve_common_lyapunov([np.eye(2) * -1])
    assert sol.status is lmi_solver.LMIStatus.FAILED
    assert quadratic_stability([[[-1, 0], [0, -1]]], margin=MARGIN,
                               balancing_sweeps=BALANCING_SWEEPS).verdict is Verdict.NOT_CERTIFIED


def test_optimal_with_bad_P_fails_exact_check(monkeypatch):
    # the solver claims "optimal" with a P that does not work: exact check refuses
    monkeypatch.setattr(
        lmi_solver, "_run",
        lambda m: lmi_solver._RawAnswer("optimal", np.array([[1.0, 0.0], [0.0, -1.0]]), 0.5, 1, "x", "y"),
    )
    cert = quadratic_stability([[[-1, 0], [0, -1]]], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.NOT_CERTIFIED
    assert "exact re-check" in cert.reason and "pivot 1" in cert.reason


# --- the closed-loop realization ----------------------------------------------------


def test_normalized_box_is_exact_corner_ratio_range():
    # den[1] ∈ [3, 4], den[0] ∈ [1, 2]: ratios 3/1, 3/2, 4/1, 4/2 → [3/2, 4] (by hand)
    plant = IntervalPlant.from_bounds([[-4, -2]], [[1, 2], [3, 4], [-1, 5]])
    box = normalized_box(plant)
    assert box.den_lower == (1, F(3, 2), F(-1, 1))
    assert box.den_upper == (1, 4, 5)
    assert box.num_lower == (-4,) and box.num_upper == (-1,)
    # negative leading coefficient: den[0] ∈ [−2, −1], den[1] ∈ [3, 4] → [−4, −3/2]
    neg = normalized_box(IntervalPlant.from_bounds([[1, 1]], [[-2, -1], [3, 4]]))
    assert (neg.den_lower[1], neg.den_upper[1]) == (-4, F(-3, 2))


def _pid(kp, ki, kd, tau):
    # kp + ki/s + kd s/(tau s + 1) over the common denominator s (tau s + 1)
    kp, ki, kd, tau = map(F, (kp, ki, kd, tau))
    return [kp * tau + kd, kp + ki * tau, ki], [tau, 1, 0]


def test_vertex_characteristic_polynomials_equal_closed_loop_polynomial():
    # second method: det(sI − A) must equal (Dc·D + Nc·N)/(lead) at each vertex (sympy)
    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], F(1, 5))
    num_c, den_c = _pid(2, 1, "0.5", "0.01")
    cl = closed_loop_vertex_matrices(plant, num_c, den_c)
    assert len(cl.matrices) == 16 and cl.plant_states == 3 and cl.controller_states == 2
    s = sympy.symbols("s")
    Nc = sympy.Poly(num_c, s)
    Dc = sympy.Poly(den_c, s)
    for A, values in zip(cl.matrices, cl.vertices):
        named = dict(zip(cl.parameters, values))
        D = sympy.Poly([1] + [named[f"den[{i}]/den[0]"] for i in (1, 2, 3)], s)
        N = sympy.Poly([named["num[0]/den[0]"]], s)
        expected = (Dc * D + Nc * N).monic()
        charpoly = sympy.Matrix(A).charpoly(s)
        assert [sympy.Rational(c) for c in charpoly.all_coeffs()] == expected.all_coeffs()


def test_nonmonic_denominator_is_normalized():
    # 2/(2 s + 4) = 1/(s + 2); with C = 1 the closed loop is s + 3
    cl = closed_loop_vertex_matrices(IntervalPlant.fixed([2], [2, 4]), [1], [1])
    assert cl.matrices == (((F(-3),),),)


def test_improper_controller_is_rejected_naming_it():
    plant = IntervalPlant.fixed([1], [1, 2, 1])
    with pytest.raises(VerifyError, match=r"^controller\.num: .*derivative filter"):
        closed_loop_vertex_matrices(plant, [1, 2, 1], [1, 0])  # PID without filter


def test_biproper_plant_is_rejected():
    with pytest.raises(VerifyError, match=r"^plant\.num"):
        closed_loop_vertex_matrices(IntervalPlant.fixed([1, 1], [1, 2]), [1], [1])


def test_bad_margin_and_empty_input_are_rejected():
    with pytest.raises(VerifyError, match="^margin"):
        quadratic_stability([[[-1]]], margin=0, balancing_sweeps=BALANCING_SWEEPS)
    with pytest.raises(VerifyError, match="^vertex_matrices"):
        quadratic_stability([], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    with pytest.raises(VerifyError, match=r"^vertex_matrices\[0\]"):
        check_lyapunov([[[1, 2]]], [[1]], MARGIN)


def test_result_is_frozen():
    cert = quadratic_stability([[[-1]]], margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
    with pytest.raises(AttributeError):
        cert.verdict = Verdict.CERTIFIED
    assert isinstance(closed_loop_vertex_matrices(IntervalPlant.fixed([1], [1, 1]), [1], [1]), ClosedLoopVertices)


def test_property_certified_families_have_stable_sampled_members():
    # seeded: random second- and third-order boxes with a PI controller; whenever
    # the certificate says CERTIFIED, 200 sampled members have all eigenvalues in
    # the open left half-plane (numpy, an independent method)
    rng = np.random.default_rng(2026)
    certified = 0
    for case in range(20):
        order = 2 + case % 2
        nominal = [1] + [int(x) for x in rng.integers(2, 12, size=order)]
        tol = F(int(rng.integers(1, 15)), 100)
        plant = IntervalPlant.from_nominal([int(rng.integers(1, 10))], nominal, tol)
        kp, ki = F(int(rng.integers(1, 20)), 10), F(int(rng.integers(0, 10)), 10)
        cl = closed_loop_vertex_matrices(plant, [kp, ki], [1, 0])
        cert = quadratic_stability(cl, margin=MARGIN, balancing_sweeps=BALANCING_SWEEPS)
        if cert.verdict is not Verdict.CERTIFIED:
            continue
        certified += 1
        assert check_lyapunov(cl, cert.P, MARGIN)
        lo, hi = np.array([float(x) for x in plant.den.lower]), np.array([float(x) for x in plant.den.upper])
        blo, bhi = float(plant.num.lower[0]), float(plant.num.upper[0])
        for _ in range(200):
            den = rng.uniform(lo, hi)
            b = rng.uniform(blo, bhi)
            # δ = s·D + b (kp s + ki)
            delta = np.polyadd(np.polymul([1, 0], den), b * np.array([float(kp), float(ki)]))
            assert np.roots(delta).real.max() < 0
    assert certified >= 5, f"only {certified} of 20 random cases certified; the test checks too little"


def test_balancing_scale_is_powers_of_two_and_a_similarity():
    from verify.lyapunov.quadratic import balancing_scale

    A = np.array([[0.0, 1e4, 0.0], [0.0, 0.0, 1e4], [-1e-6, -3.0, -5.0]])
    t = balancing_scale([A], sweeps=BALANCING_SWEEPS)
    assert all(x > 0 and (x.numerator & (x.numerator - 1)) == 0 and (x.denominator & (x.denominator - 1)) == 0
               for x in map(F, t))
    tf = np.array([float(x) for x in t])
    B = A * tf[None, :] / tf[:, None]  # T⁻¹ A T
    # a similarity: same eigenvalues (numpy, second method); and much better balanced
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(B)), np.sort_complex(np.linalg.eigvals(A)),
                               rtol=1e-6, atol=1e-9)
    assert np.abs(B).max() < np.abs(A).max() / 10


def test_dob_loop_gets_an_exact_lyapunov_certificate_after_balancing():
    # 8/(s^2 + 4 s + 8) ± 20 %, PID with derivative filter, DOB with Q = 1/(0.02 s + 1)^2.
    # Unbalanced, the SDP's margin is ~1e-11 (below any useful margin); balanced, a
    # P is found, and it must (a) pass the exact re-check, (b) agree with the exact
    # generalized Kharitonov verdict (quadratic stability implies robust stability),
    # (c) satisfy the Lyapunov inequality at random interior members (convexity).
    from design.control.qfilter import umeno_hori_q
    from verify import DisturbanceObserver, closed_loop, pid
    from verify.robust.segments import decide_segments

    plant = IntervalPlant.from_nominal([8], [1, 4, 8], F(1, 5))
    q = umeno_hori_q(2, F(1, 50), 2)
    nq, dq = q.num, q.den
    dob = DisturbanceObserver(plant.nominal().num, plant.nominal().den, nq, dq)
    loop = closed_loop(plant, pid(2, F(3, 2), F(3, 10), n=100), dob=dob)
    vertices = closed_loop_vertex_matrices(plant, loop.F2.coeffs, loop.F1.coeffs)
    cert = quadratic_stability(vertices, margin=F(1, 10**6), balancing_sweeps=BALANCING_SWEEPS)
    assert cert.verdict is Verdict.CERTIFIED, cert.reason
    assert check_lyapunov(vertices, cert.P, F(1, 10**6))
    assert decide_segments(loop, margin=0).verdict is Verdict.CERTIFIED
    P = np.array([[float(x) for x in row] for row in cert.P])
    mats = [np.array([[float(x) for x in row] for row in A]) for A in vertices.matrices]
    rng = np.random.default_rng(5)
    for _ in range(50):
        w = rng.dirichlet(np.ones(len(mats)))
        A = sum(wi * Ai for wi, Ai in zip(w, mats))
        assert np.linalg.eigvalsh(A.T @ P + P @ A).max() < 0
