"""Exact closed-loop families δ = F1·D + F2·N (verify.robust.closed_loop).

Expected values come from hand expansion (cited per case), from an
independent sympy solution of the block diagram, from the design package's
symbolic derivation (a second implementation), and from the paper's u_eq.
"""

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from design.control.values import MSMC, PID, PIDSMC, SMC, FreeGain
from design.control.qfilter import umeno_hori_q
from verify import (
    closed_loop, disturbance_observer, linear_controller, pid, sliding_mode_boundary_layer, transfer_function,
    with_low_pass, DisturbanceObserver,
)
from verify.robust.closed_loop import shift


def binomial_q_filter(order, tau, relative_degree):
    q = umeno_hori_q(order, tau, relative_degree)
    return q.num, q.den
from verify.errors import VerifyError

s = sp.Symbol("s")


def expr(p: Poly):
    return sum(sp.Rational(c.numerator, c.denominator) * s ** (p.degree - i) for i, c in enumerate(p.coeffs))


def monic(e):
    poly = sp.Poly(sp.expand(e), s)
    return sp.Poly(poly.monic(), s)


# --- controllers --------------------------------------------------------------------


def test_filtered_pid_is_its_own_exact_rational():
    # Kp + Ki/s + Kd·n·s/(s+n) at a rational point, evaluated directly (independent of the formula)
    kp, ki, kd, n = Fraction(2), Fraction(3, 2), Fraction(3, 10), Fraction(100)
    C = pid(kp, ki, kd, n=n)
    for x in (Fraction(1), Fraction(-7, 3), Fraction(250)):
        assert C.num(x) / C.den(x) == kp + ki / x + kd * n * x / (x + n)
    # by hand: [2 s (s+100) + 1.5 (s+100) + 30 s^2] / [s (s+100)] = (32 s^2 + 201.5 s + 150)/(s^2 + 100 s)
    assert C.num == Poly([32, Fraction(403, 2), 150]) and C.den == Poly([1, 100, 0])


def test_pid_drops_unused_poles():
    assert pid(2, 1, 0, n=100).den == Poly([1, 0])          # PI: (2 s + 1)/s
    assert pid(2, 0, 0, n=100).den == Poly([1])             # P
    assert pid(2, 0, 1, n=10).den == Poly([1, 10])   # PD with filter, no integrator


def test_ideal_form_is_parallel_with_ki_kp_over_ti():
    ideal = pid(4, n=50, form="ideal", ti=2, td="0.25")
    parallel = pid(4, 2, 1, n=50)
    assert (ideal.num, ideal.den) == (parallel.num, parallel.den)


def test_low_pass_multiplies_the_denominator():
    C = with_low_pass(pid(2, 1, n=100), "0.01")
    assert C.den == Poly([Fraction(1, 100), 1, 0])   # s (0.01 s + 1)
    assert C.num == Poly([2, 1])


def test_unity_feedback_polynomial_by_hand():
    # P = 24/(s^3 + 9 s^2 + 26 s + 24), C = (2 s + 1)/s: δ = s^4 + 9 s^3 + 26 s^2 + 24 s + 48 s + 24
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    L = closed_loop(P, pid(2, 1, n=100))
    assert L.delta(Poly([24]), Poly([1, 9, 26, 24])) == Poly([1, 9, 26, 72, 24])
    assert L.degree == 4


def test_agrees_with_the_design_packages_symbolic_derivation():
    # second implementation: design.symbolic (sympy), compared as polynomials
    from design.symbolic.characteristic import characteristic_polynomial
    from design.plant.transfer import TransferFunction

    C = pid(2, "1.5", "0.3", n=100)
    cp = characteristic_polynomial(TransferFunction(C.num, C.den), lpf_tau="0.01")
    P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    L = closed_loop(P, with_low_pass(C, "0.01"))
    for num, den in [(Poly([24]), Poly([1, 9, 26, 24])), (Poly([20]), Poly([1, 8, 25, 21]))]:
        assert L.delta(num, den) == cp.F1 * den + cp.F2 * num


# --- DOB ---------------------------------------------------------------------------


def block_diagram_characteristic(P, Pn, Q, C):
    """Independent: the DOB loop of the paper's Fig. 2 as polynomial equations in (y, u, d̂),

    D y = N u;  Dc u = Nc (r − y) − Dc d̂;  DQ Nn d̂ = NQ Dn y − NQ Nn u,

    whose determinant (sympy) is the characteristic polynomial of the interconnection
    (Rosenbrock's system matrix; every block a coprime fraction)."""
    (N, D), (Nn, Dn), (NQ, DQ), (Nc, Dc) = ((expr(a), expr(b)) for a, b in (P, Pn, Q, C))
    M = sp.Matrix([[D, -N, 0], [Nc, Dc, Dc], [-NQ * Dn, NQ * Nn, DQ * Nn]])
    return sp.expand(M.det())


def test_dob_polynomial_matches_block_diagram_solution():
    # a plant of the box that differs from the nominal model, so nothing cancels in r → y
    P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    dob = disturbance_observer(P, q_order=3, q_tau="0.05")
    C = pid(2, "1.5", "0.3", n=20)
    L = closed_loop(P, C, dob=dob)
    member = (Poly([20]), Poly([1, 8, 25, 21]))
    delta = L.delta(*member)
    independent = block_diagram_characteristic(member, (dob.pn_num, dob.pn_den), (dob.q_num, dob.q_den),
                                               (C.num, C.den))
    assert monic(expr(delta)) == monic(independent)


def test_dob_with_exact_model_factorizes_by_hand():
    # P = Pn: δ = Dn Nn Dc (DQ − NQ) + Nn (Dn NQ Dc + Nc Nn DQ) = Nn·DQ·(Dn·Dc + Nn·Nc)
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    dob = disturbance_observer(P, q_order=3, q_tau="0.05")
    C = pid(2, "1.5", "0.3", n=20)
    delta = closed_loop(P, C, dob=dob).delta(Poly([24]), Poly([1, 9, 26, 24]))
    assert delta == Poly([24]) * dob.q_den * (Poly([1, 9, 26, 24]) * C.den + Poly([24]) * C.num)


def test_dob_polynomial_with_model_mismatch_matches_design_symbolic():
    from design.symbolic.characteristic import characteristic_polynomial
    from design.plant.transfer import TransferFunction

    P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    dob = disturbance_observer(P, q_order=3, q_tau="0.02")
    C = pid(2, "1.5", "0.3", n=100)
    cp = characteristic_polynomial(TransferFunction(C.num, C.den), nominal=TransferFunction(dob.pn_num, dob.pn_den),
                                   q=TransferFunction(dob.q_num, dob.q_den))
    L = closed_loop(P, C, dob=dob)
    assert (L.F1, L.F2) == (cp.F1, cp.F2)
    assert L.degree == 8  # deg F1 = 0 + 2 + 3, times deg D = 3


def test_binomial_q_is_umeno_hori():
    # 1/(τs+1)^3 for r = 3; for r = 1 the numerator keeps 1 + 3τs + 3(τs)^2 (paper eq. 5, a_k = C(3,k))
    NQ, DQ = binomial_q_filter(3, "0.02", 3)
    assert DQ.to_float() == pytest.approx(np.poly([-50, -50, -50]) / 125000)
    assert NQ == Poly([1])
    NQ1, _ = binomial_q_filter(3, "0.02", 1)
    assert NQ1 == Poly([3 * Fraction(1, 50) ** 2, 3 * Fraction(1, 50), 1])


def test_non_minimum_phase_nominal_is_unbuildable():
    P = IntervalPlant.fixed([1, 1], [1, 3, 2])
    with pytest.raises(VerifyError) as e:
        disturbance_observer(P, q_order=2, q_tau="0.1", pn_num=[1, -1], pn_den=[1, 3, 2])
    assert e.value.field == "dob.pn_num" and "minimum phase" in str(e.value)


def test_q_relative_degree_below_pn_is_unbuildable_and_names_both():
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    with pytest.raises(VerifyError) as e:
        disturbance_observer(P, q_order=3, q_tau="0.02", q_relative_degree=2)
    assert e.value.field == "dob.q_relative_degree"
    assert "relative degree 2" in str(e.value) and "relative degree 3" in str(e.value)


def test_unstable_q_is_unbuildable():
    with pytest.raises(VerifyError) as e:
        DisturbanceObserver(Poly([1]), Poly([1, 1]), Poly([1]), Poly([1, -1]))
    assert e.value.field == "dob.q_den"


# --- degree invariance ---------------------------------------------------------------


def test_leading_coefficient_vanishing_on_the_box_is_an_error():
    # P = n/(s + a), n ∈ [0.5, 2]; C = −s (improper): δ = (1 − n) s + a, leading 1 − n ∈ [−1, 0.5] ∋ 0
    P = IntervalPlant.from_bounds([[0.5, 2]], [[1, 1], [1, 2]])
    with pytest.raises(VerifyError) as e:
        closed_loop(P, transfer_function([-1, 0], [1]))
    assert "degree invariance" in str(e.value)


def test_shift_moves_roots_right():
    p = Poly([1, 3, 2])  # roots −1, −2
    assert np.sort(shift(p, "0.5").roots().real) == pytest.approx([-1.5, -0.5])


# --- sliding modes in the boundary layer ----------------------------------------------


def test_smc_boundary_layer_reproduces_paper_u_eq():
    # paper §IX: 88.76/(s^2 + 24 s + 53.25), S = C e + ė: u_eq = (1/88.76)[53.25 w + ẇ (24 − C)].
    # With u = u_eq + (K/φ) S the feedback on y is F(s) = (K/φ)(C + s) − u_eq(s)/y.
    Cs, K, phi = Fraction(10), Fraction(2), Fraction(1, 20)
    b = Fraction("88.76")
    law = sliding_mode_boundary_layer(Poly([b]), Poly([1, 24, Fraction("53.25")]), Poly([1, Cs]),
                                      integral=False, gain=K, layer=phi)
    u_eq = Poly([(24 - Cs) / b, Fraction("53.25") / b])   # gains on ẏ, y
    assert law.num == Poly([K / phi, K / phi * Cs]) - u_eq
    assert law.den == Poly([1])
    # nominal closed loop: (s + C)(s + b K/φ) — sliding pole and reaching pole
    L = closed_loop(IntervalPlant.fixed([b], [1, 24, Fraction("53.25")]), law)
    assert L.delta(Poly([b]), Poly([1, 24, Fraction("53.25")])) == Poly([1, Cs]) * Poly([1, b * K / phi])


def test_equivalent_control_agrees_with_reaching_module():
    # second implementation: verify.sliding.reaching.equivalent_control (same u_eq, other derivation)
    from verify.sliding.reaching import SlidingSurface, equivalent_control

    b, den, c = Fraction(24), Poly([1, 9, 26, 24]), (Fraction(10), Fraction(25))
    ueq = equivalent_control([b], den.coeffs, SlidingSurface([1, *c]))
    law = sliding_mode_boundary_layer(Poly([b]), den, Poly([1, *c]), integral=False, gain=0, layer=1)
    # with K = 0, u = u_eq = Σ g_i y^(i) and C acts on −y: C = −Σ g_i s^i
    assert law.num == Poly([-g for g in ueq.output_gains[::-1]])


def test_msmc_and_pidsmc_nominal_factorizations():
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    msmc = linear_controller(MSMC((10.0, 25.0), 2.0, "sigmoid", 0.05), P)
    L = closed_loop(P, msmc)
    # σ(s) = s^2 + 10 s + 25 times the reaching pole s + b K/ε = s + 960
    assert L.delta(Poly([24]), Poly([1, 9, 26, 24])) == Poly([1, 10, 25]) * Poly([1, 960])
    pidsmc = linear_controller(PIDSMC(5.0, 2.0, 1.0, 2.0, 0.05), P)
    L = closed_loop(P, pidsmc)
    # r = 3: σ = (s + λ1/λ3)(λ3 s^2 + λ1 s + λ2) = (s + 5)(s^2 + 5 s + 2); reaching pole s + 960
    assert L.delta(Poly([24]), Poly([1, 9, 26, 24])) == Poly([1, 5]) * Poly([1, 5, 2]) * Poly([1, 960])


def test_plain_smc_has_no_linear_loop():
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    with pytest.raises(VerifyError) as e:
        linear_controller(SMC((10.0, 25.0), 2.0), P)
    assert e.value.field == "controller.phi"


def test_gains_left_out_are_refused():
    P = IntervalPlant.fixed([24], [1, 9, 26, 24])
    with pytest.raises(VerifyError, match="gains not given"):
        linear_controller(PID(1.0, FreeGain(0, 10), FreeGain(0, 10), n=100), P)
