"""δ = F1·D + F2·N: the derivation against DESIGN.md's formula, numeric determinants and Poly arithmetic."""

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from design.errors import DesignError
from design.plant.polynomial import Poly
from design.symbolic import (
    LOOP_KINDS, characteristic_polynomial, design_formula, generic_characteristic, pid_transfer, umeno_hori_q,
)
from design.symbolic.characteristic import POLY_SYMBOLS
from design.plant.transfer import TransferFunction

P_TRUE = TransferFunction([26.4], [1.1, 8.0, 29.0, 21.0])
P_NOM = TransferFunction([24], [1, 9, 26, 24])
Q3 = umeno_hori_q(3, 0.02, 3)
PID = pid_transfer(2, 1.5, 0.3, 100)
S_POINTS = 1j * np.random.default_rng(7).uniform(0.05, 200.0, 6) + 0.3


def ev(p, s_):
    return np.polyval(p.to_float(), s_)


def test_dob_delta_derived_equals_design_formula():
    delta, F1, F2 = generic_characteristic("dob+controller")
    assert sp.expand(delta - design_formula()) == 0
    g = POLY_SYMBOLS
    assert sp.expand(F1 - g["N_n"] * g["D_c"] * (g["D_Q"] - g["N_Q"])) == 0
    assert sp.expand(F2 - (g["D_n"] * g["N_Q"] * g["D_c"] + g["N_c"] * g["N_n"] * g["D_Q"])) == 0


@pytest.mark.parametrize("kind", LOOP_KINDS)
def test_generic_delta_is_affine_in_plant(kind):
    delta, F1, F2 = generic_characteristic(kind)
    g = POLY_SYMBOLS
    assert sp.expand(delta - F1 * g["D"] - F2 * g["N"]) == 0
    assert sp.diff(F1, g["D"]) == 0 and sp.diff(F2, g["N"]) == 0


def test_controller_delta_equals_numeric_return_difference():
    # δ = (1 + P·C)·D·Dc  evaluated with numpy
    cp = characteristic_polynomial(PID)
    for s_ in S_POINTS:
        Pv = ev(P_TRUE.num, s_) / ev(P_TRUE.den, s_)
        Cv = ev(PID.num, s_) / ev(PID.den, s_)
        det = np.linalg.det(np.array([[1, -Pv], [Cv, 1]]))
        expected = det * ev(P_TRUE.den, s_) * ev(PID.den, s_)
        assert ev(cp.delta(P_TRUE), s_) == pytest.approx(expected, rel=1e-9)


def test_lpf_delta_equals_numeric_return_difference():
    tau = Fraction(1, 100)
    cp = characteristic_polynomial(PID, lpf_tau=tau)
    for s_ in S_POINTS:
        Pv = ev(P_TRUE.num, s_) / ev(P_TRUE.den, s_)
        Cv = ev(PID.num, s_) / ev(PID.den, s_) / (float(tau) * s_ + 1)
        expected = (1 + Pv * Cv) * ev(P_TRUE.den, s_) * ev(PID.den, s_) * (float(tau) * s_ + 1)
        assert ev(cp.delta(P_TRUE), s_) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("lpf", [None, Fraction(1, 50)])
def test_dob_delta_equals_numeric_loop_determinant(lpf):
    # loop matrix of (y, u, dhat); δ = −det(M)·D·D_Q·D_c·N_n (·(τs+1))
    cp = characteristic_polynomial(PID, nominal=P_NOM, q=Q3, lpf_tau=lpf)
    for s_ in S_POINTS:
        Pv = ev(P_TRUE.num, s_) / ev(P_TRUE.den, s_)
        Pnv = ev(P_NOM.num, s_) / ev(P_NOM.den, s_)
        Qv = ev(Q3.tf.num, s_) / ev(Q3.tf.den, s_)
        L = 1.0 if lpf is None else float(lpf) * s_ + 1
        Cv = ev(PID.num, s_) / ev(PID.den, s_) / L
        M = np.array([[1, -Pv, 0], [-Qv / Pnv, Qv, 1], [Cv, 1, 1]])
        expected = -np.linalg.det(M) * ev(P_TRUE.den, s_) * ev(Q3.tf.den, s_) * ev(PID.den, s_) * ev(P_NOM.num, s_) * L
        assert ev(cp.delta(P_TRUE), s_) == pytest.approx(expected, rel=1e-8)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    kp=st.fractions(0, 20, max_denominator=50),
    ki=st.fractions(0, 20, max_denominator=50),
    kd=st.fractions(0, 5, max_denominator=50),
    tau=st.fractions(Fraction(1, 200), Fraction(1, 5), max_denominator=1000),
)
def test_dob_F1_F2_equal_design_formula_in_poly_arithmetic(kp, ki, kd, tau):
    C = pid_transfer(kp, ki, kd, 50)
    Q = umeno_hori_q(3, tau, 3)
    cp = characteristic_polynomial(C, nominal=P_NOM, q=Q)
    Nn, Dn, NQ, DQ, Nc, Dc = P_NOM.num, P_NOM.den, Q.tf.num, Q.tf.den, C.num, C.den
    assert cp.F1 == Nn * Dc * (DQ - NQ)
    assert cp.F2 == Dn * NQ * Dc + Nc * Nn * DQ
    assert cp.delta(P_TRUE) == P_TRUE.den * cp.F1 + P_TRUE.num * cp.F2


def test_delta_at_nominal_contains_plain_loop_factor():
    # at P = Pn the DOB is invisible to the reference: δ = (Dc·D + Nc·N)·Nn·DQ
    cp = characteristic_polynomial(PID, nominal=P_NOM, q=Q3)
    plain = characteristic_polynomial(PID).delta(P_NOM)
    assert cp.delta(P_NOM) == plain * P_NOM.num * Q3.tf.den


def test_pid_transfer_values():
    s_ = 2.0 + 3.0j
    C = pid_transfer(2, 1.5, 0.3, 100)
    assert ev(C.num, s_) / ev(C.den, s_) == pytest.approx(2 + 1.5 / s_ + 0.3 * 100 * s_ / (s_ + 100))
    C0 = pid_transfer(2, 1.5, 0.3)
    assert C0.num == Poly([Fraction(3, 10), 2, Fraction(3, 2)]) and C0.den == Poly([1, 0])


def test_errors():
    with pytest.raises(DesignError, match="both"):
        characteristic_polynomial(PID, nominal=P_NOM)
    with pytest.raises(DesignError, match="lpf_tau"):
        characteristic_polynomial(PID, lpf_tau=0)
    with pytest.raises(DesignError, match="unknown loop"):
        generic_characteristic("dob")
