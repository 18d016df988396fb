"""Sliding-mode certificates: surface Hurwitz, reaching condition, needed switching gain.

Independent sources: the paper's printed u_eq (§IX), a sympy derivation of
u_eq written here from the plant equation, hand-computed mismatch bounds,
and a direct evaluation of dS/dt from the plant's differential equation at
sampled plants, states and disturbances.
"""

from fractions import Fraction

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from design.plant.interval_plant import IntervalPlant
from verify.errors import VerifyError
from verify.sliding.reaching import (
    OperatingRegion,
    SlidingSurface,
    equivalent_control,
    reaching_condition,
)
from verify.verdict import Verdict

F = Fraction


# --- the equivalent control ---------------------------------------------------------


@pytest.mark.parametrize("C", [F(10), F(1, 3), F(24), F(30)])
def test_paper_equivalent_control(C):
    # paper §IX: w = 88.76/(s^2 + 24 s + 53.25), S = C e + ė, e = w_r − w:
    # u_eq = (1/88.76)[53.25 w + ẇ (24 − C)]
    u = equivalent_control(["88.76"], [1, 24, "53.25"], SlidingSurface([1, C]))
    b = F("88.76")
    assert u.output_gains == (F("53.25") / b, (24 - C) / b)
    assert u.error_gain == 0


def _sympy_ueq(b, den, coeffs, integral):
    """Derive u_eq from scratch: Ṡ = 0 with the plant's ODE, constant reference."""
    n = len(den) - 1
    ys = sympy.symbols(f"y0:{n + 1}")  # y, ẏ, …, y^(n)
    e, u = sympy.symbols("e u")
    a = [sympy.Rational(x) / sympy.Rational(den[0]) for x in den]  # descending, a[0] = 1
    beta = sympy.Rational(b) / sympy.Rational(den[0])
    # y^(n) = −Σ α_j y^(j) + β u   (α_j = a[n − j])
    yn = -sum(a[n - j] * ys[j] for j in range(n)) + beta * u
    c = [sympy.Rational(x) for x in coeffs[::-1]]  # c_0 … c_{n−1}
    # e^(i) = −y^(i) for i >= 1; S = c_I ∫e + Σ c_i e^(i)  ⇒  Ṡ = c_I e + Σ c_i e^(i+1)
    deriv = [None] + [-ys[i] for i in range(1, n)] + [-yn]
    Sdot = sympy.Rational(integral) * e + sum(c[i] * deriv[i + 1] for i in range(n))
    sol = sympy.solve(sympy.Eq(Sdot, 0), u)[0]
    return [sympy.Rational(sympy.diff(sol, ys[j])) for j in range(n)], sympy.Rational(sympy.diff(sol, e))


@pytest.mark.parametrize(
    "b, den, coeffs, integral",
    [
        ("88.76", [1, 24, "53.25"], [1, 10], 0),
        (24, [1, 9, 26, 24], [1, 6, 9], 0),
        (8, [2, 4, 8], [3, 5], 2),  # PID surface λ3 = 3, λ1 = 5, λ2 = 2 on a non-monic plant
        (5, [1, 3], [2], 0),  # relative degree 1
        (7, [1, 2, 3, 4, 5], [1, 4, 6, 4], "1/2"),
    ],
)
def test_equivalent_control_matches_sympy_derivation(b, den, coeffs, integral):
    u = equivalent_control([b], den, SlidingSurface(coeffs, integral))
    gains, eg = _sympy_ueq(b, den, coeffs, integral)
    assert list(u.output_gains) == gains
    assert u.error_gain == eg


# --- a direct evaluation of dS/dt ---------------------------------------------------


def _sdot(alpha, beta, surface, ueq, y, e, K, sigma, d):
    """dS/dt from the ODE y^(n) = −Σ α_j y^(j) + β (u + d), with u = u_eq + K·σ."""
    n = len(alpha)
    u = sum(g * yj for g, yj in zip(ueq.output_gains, y)) + ueq.error_gain * e + K * sigma
    yn = -sum(a * yj for a, yj in zip(alpha, y)) + beta * (u + d)
    c = surface.derivative_coeffs[::-1]
    deriv = [None] + [-y[i] for i in range(1, n)] + [-yn]
    return surface.integral * e + sum(c[i] * deriv[i + 1] for i in range(n))


def _member(plant, rng):
    """A random member's normalized coefficients (α ascending, β), exact."""
    den = [F(lo) + (F(hi) - F(lo)) * F(int(rng.integers(0, 1001)), 1000) for lo, hi in zip(plant.den.lower, plant.den.upper)]
    b = F(plant.num.lower[0]) + (F(plant.num.upper[0]) - F(plant.num.lower[0])) * F(int(rng.integers(0, 1001)), 1000)
    return [c / den[0] for c in den[::-1][:-1]], b / den[0]


def _check_by_sampling(plant, surface, region, cert, rng, samples=300):
    for _ in range(samples):
        alpha, beta = _member(plant, rng)
        y = [Y * F(int(rng.integers(-100, 101)), 100) for Y in region.output_bounds]
        E = region.error_bound or 0
        e = E * F(int(rng.integers(-100, 101)), 100)
        sigma = 1 if rng.random() < 0.5 else -1
        d = cert.d_max * F(int(rng.integers(-100, 101)), 100)
        sd = _sdot(alpha, beta, surface, cert.equivalent_control, y, e, cert.k_needed, sigma, d)
        assert sigma * sd <= -cert.eta  # S·Ṡ <= −η|S| with K = k_needed


def _worst_case_is_tight(surface, cert):
    """At the reported worst vertex/state, K = k_needed gives equality; a smaller K violates."""
    alpha = list(cert.worst_den[::-1][:-1])
    beta = cert.worst_num[0]
    e = cert.worst_error or 0
    # σ = +1 maximizes −β K; the worst disturbance is d = −d_max
    at = _sdot(alpha, beta, surface, cert.equivalent_control, cert.worst_state, e, cert.k_needed, 1, -cert.d_max)
    assert at == -cert.eta
    below = _sdot(alpha, beta, surface, cert.equivalent_control, cert.worst_state, e,
                  cert.k_needed - F(1, 10**6), 1, -cert.d_max)
    assert below > -cert.eta


# --- known answers ------------------------------------------------------------------


def test_nominal_plant_needs_only_scaled_disturbance_and_eta():
    # Δ = 0 at the nominal plant, so K >= d_max + η/β (module docstring; by hand)
    plant = IntervalPlant.fixed(["88.76"], [1, 24, "53.25"])
    cert = reaching_condition(
        plant, SlidingSurface([1, 10]), switching_gain=3, d_max="0.5", eta=2,
        region=OperatingRegion([10, 100]), initial_surface=4,
    )
    assert cert.max_mismatch == 0
    assert cert.k_needed == F(1, 2) + 2 / F("88.76")
    assert cert.verdict is Verdict.CERTIFIED and cert.surface_hurwitz
    assert cert.reaching_time_bound == 2  # |S(0)|/η = 4/2
    assert cert.vertex_count == 1


def test_hand_computed_mismatch_for_uncertain_denominator():
    # 1/(s^2 + a1 s + a0), a1 ∈ [2, 4], a0 ∈ [1, 3]; nominal = centre (3, 2); ρ = 1.
    # Δ = (a0 − 2) y + (a1 − 3) ẏ; |y|, |ẏ| <= 1 ⇒ max|Δ| = 1 + 1 = 2.
    # K_needed = d_max + (2 + η)/1 = 1/2 + 2 + 1/10 = 13/5 (by hand).
    plant = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [2, 4], [1, 3]])
    surface = SlidingSurface([1, 2])
    cert = reaching_condition(plant, surface, switching_gain=F(13, 5), d_max=F(1, 2),
                              eta=F(1, 10), region=OperatingRegion([1, 1]))
    assert cert.max_mismatch == 2
    assert cert.k_needed == F(13, 5)
    assert cert.verdict is Verdict.CERTIFIED  # K = K_needed exactly suffices (non-strict)
    assert cert.vertex_count == 4
    _worst_case_is_tight(surface, cert)
    low = reaching_condition(plant, surface, switching_gain=F(5, 2), d_max=F(1, 2),
                             eta=F(1, 10), region=OperatingRegion([1, 1]), initial_surface=1)
    assert low.verdict is Verdict.NOT_CERTIFIED and "needed" in low.reason
    assert low.k_needed == F(13, 5) and low.k_given == F(5, 2)
    assert low.reaching_time_bound is None


def test_hand_computed_mismatch_for_uncertain_gain():
    # b ∈ [1, 2], nominal b̂ = 3/2, s^2 + 3 s + 2 fixed, S = ė + 2 e, |y|, |ẏ| <= 1.
    # ρ = b/b̂; Δ = (2 − 2ρ) y + (3 − 3ρ − 2(1 − ρ)) ẏ = (1 − ρ)(2 y + ẏ) ⇒ max|Δ| = 3|1 − ρ|.
    # b = 1: ρ = 2/3, |Δ| <= 1, need (1 + η)/1; b = 2: ρ = 4/3, |Δ| <= 1, need (1 + η)/2.
    # With η = 1/10, d_max = 0: K_needed = 11/10 at b = 1 (by hand).
    plant = IntervalPlant.from_bounds([[1, 2]], [[1, 1], [3, 3], [2, 2]])
    surface = SlidingSurface([1, 2])
    cert = reaching_condition(plant, surface, switching_gain=2, d_max=0, eta=F(1, 10),
                              region=OperatingRegion([1, 1]))
    assert cert.k_needed == F(11, 10)
    assert cert.worst_num == (1,) and cert.max_mismatch == 1
    _worst_case_is_tight(surface, cert)


def test_unstable_surface_is_not_certified():
    cert = reaching_condition(
        IntervalPlant.fixed([1], [1, 1, 1]), SlidingSurface([1, -2]), switching_gain=100,
        d_max=0, eta=1, region=OperatingRegion([1, 1]),
    )
    assert not cert.surface_hurwitz
    assert cert.verdict is Verdict.NOT_CERTIFIED and "Hurwitz" in cert.reason


def test_pid_surface_polynomial_and_reaching():
    # paper §XI: S = λ1 e + λ2 ∫e + λ3 ė; sliding dynamics λ3 s^2 + λ1 s + λ2
    surface = SlidingSurface.pid(lambda1=6, lambda2=8, lambda3=2)
    assert surface.polynomial() == (2, 6, 8)
    plant = IntervalPlant.from_nominal([8], [1, 4, 8], F(1, 5))
    region = OperatingRegion([2, 5], error_bound=3)
    cert = reaching_condition(plant, surface, switching_gain=50, d_max=1, eta=F(1, 2),
                              region=region, initial_surface=6)
    assert cert.surface_hurwitz and cert.worst_error is not None
    assert cert.verdict is Verdict.CERTIFIED
    _check_by_sampling(plant, surface, region, cert, np.random.default_rng(3))
    _worst_case_is_tight(surface, cert)
    bad = SlidingSurface.pid(lambda1=6, lambda2=-1, lambda3=2)
    assert not reaching_condition(plant, bad, switching_gain=50, d_max=1, eta=1,
                                  region=region).surface_hurwitz


def test_paper_third_order_plant_by_sampling():
    # 24/(s^3 + 9 s^2 + 26 s + 24) ± 20 %, S = ë + 6 ė + 9 e (sliding poly (s + 3)^2)
    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], F(1, 5))
    surface = SlidingSurface([1, 6, 9])
    region = OperatingRegion([2, 4, 8])
    cert = reaching_condition(plant, surface, switching_gain=10, d_max="0.5", eta=1, region=region)
    # every one of a3, a2, a1, a0 and b is uncertain: 2^5 vertices of the plant's own box
    assert cert.vertex_count == 32
    _check_by_sampling(plant, surface, region, cert, np.random.default_rng(11))
    _worst_case_is_tight(surface, cert)


def test_sat_reaching_time_is_to_the_boundary_layer():
    plant = IntervalPlant.fixed([1], [1, 1, 1])
    kw = dict(switching_gain=10, d_max=0, eta=F(1, 2), region=OperatingRegion([1, 1]), initial_surface=3)
    assert reaching_condition(plant, SlidingSurface([1, 1]), **kw).reaching_time_bound == 6
    sat = reaching_condition(plant, SlidingSurface([1, 1]), switching="sat", boundary_layer=1, **kw)
    assert sat.reaching_time_bound == 4 and "boundary layer" in sat.reason


@settings(max_examples=25, derandomize=True, deadline=None)
@given(
    a1=st.integers(1, 20), a0=st.integers(1, 20), b=st.integers(1, 20),
    width=st.integers(0, 30), c0=st.integers(1, 10), Y0=st.integers(0, 5), Y1=st.integers(0, 5),
)
def test_property_needed_gain_satisfies_reaching_on_samples(a1, a0, b, width, c0, Y0, Y1):
    t = F(width, 100)
    plant = IntervalPlant.from_nominal([b], [1, a1, a0], t)
    surface = SlidingSurface([1, c0])
    region = OperatingRegion([Y0, Y1])
    cert = reaching_condition(plant, surface, switching_gain=0, d_max=F(1, 3), eta=F(1, 4), region=region)
    _check_by_sampling(plant, surface, region, cert, np.random.default_rng(a1 * 1000 + a0), samples=40)
    _worst_case_is_tight(surface, cert)


# --- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(plant=IntervalPlant.fixed([1, 1], [1, 2, 1])), "plant.num"),
        (dict(plant=IntervalPlant.fixed([-1], [1, 2, 1])), "plant.num"),
        (dict(surface=SlidingSurface([1, 2, 3])), "surface.derivative_coeffs"),
        (dict(surface=SlidingSurface([1, 2], 1)), "region.error_bound"),
        (dict(region=OperatingRegion([1, 1], error_bound=1)), "region.error_bound"),
        (dict(region=OperatingRegion([1])), "region.output_bounds"),
        (dict(eta=0), "eta"),
        (dict(d_max=-1), "d_max"),
        (dict(switching_gain=-1), "switching_gain"),
        (dict(switching="sigmoid"), "switching"),
        (dict(switching="sat"), "boundary_layer"),
        (dict(boundary_layer=1), "boundary_layer"),
        (dict(nominal_num=[1]), "nominal_num"),
        (dict(initial_surface=-1), "initial_surface"),
    ],
)
def test_bad_input_names_the_field(change, field):
    kw = dict(
        plant=IntervalPlant.fixed([1], [1, 2, 1]), surface=SlidingSurface([1, 2]),
        switching_gain=1, d_max=0, eta=1, region=OperatingRegion([1, 1]),
    )
    kw.update(change)
    plant, surface = kw.pop("plant"), kw.pop("surface")
    with pytest.raises(VerifyError) as info:
        reaching_condition(plant, surface, **kw)
    assert info.value.field == field


def test_surface_and_region_validation():
    with pytest.raises(VerifyError, match=r"^surface\.derivative_coeffs\[0\]"):
        SlidingSurface([0, 1])
    with pytest.raises(VerifyError, match=r"^surface\.derivative_coeffs"):
        SlidingSurface([])
    with pytest.raises(VerifyError, match=r"^region\.output_bounds\[1\]"):
        OperatingRegion([1, -1])
    cert = reaching_condition(IntervalPlant.fixed([1], [1, 1]), SlidingSurface([1]),
                              switching_gain=1, d_max=0, eta=1, region=OperatingRegion([1]))
    with pytest.raises(AttributeError):
        cert.k_needed = 0


def test_needed_gain_is_exact_over_the_plant_box_not_the_normalized_one():
    # The paper's SMC plant 88.76/(s^2 + 24 s + 53.25), every coefficient ±10 %
    # (leading one included), S = 10 e + ė, |w| <= 2, |ẇ| <= 50, d_max = 0.5, η = 1.
    # By hand: a2·Ṡ = (a1 − 10 a2 − (b/88.76)·14)·ẇ + (a0 − (b/88.76)·53.25)·w − b·K·sgn S − b·d,
    # so K >= (|Δ| + η a2)/b + d_max, maximal at a2 = 0.9, a1 = 26.4, a0 = 58.575,
    # b = 79.884, w = −2, ẇ = −50: |Δ| = 2.44·50 + 10.65·2 ... evaluated exactly below.
    plant = IntervalPlant.from_nominal(["88.76"], [1, 24, "53.25"], F(1, 10))
    cert = reaching_condition(plant, SlidingSurface([1, 10]), switching_gain=1, d_max="0.5", eta=1,
                              region=OperatingRegion([2, 50]))
    a2, a1, a0, b = F("0.9"), F("26.4"), F("58.575"), F("79.884")
    delta = (a1 - 10 * a2 - b / F("88.76") * 14) * 50 + (a0 - b / F("88.76") * F("53.25")) * 2
    assert cert.k_needed == (abs(delta) + a2) / b + F(1, 2)
    assert float(cert.k_needed) == pytest.approx(3.78226, abs=1e-5)
    assert cert.verdict is Verdict.NOT_CERTIFIED
