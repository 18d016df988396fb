"""DOB loop transfer functions (paper eq. 1–3) against numeric block-diagram algebra.

The independent computation: at random s = jω (seeded) the loop equations
are solved as a complex linear system with numpy, block values computed
with numpy's polyval — no sympy involved.
"""

import numpy as np
import pytest
import sympy as sp

from design.symbolic import dob_inner_loop, dob_loop, feedback_loop, pid_transfer, umeno_hori_q
from design.symbolic import s
from design.symbolic.loops import SYMBOLS
from design.plant.transfer import TransferFunction

RNG = np.random.default_rng(20261212)
S_POINTS = 1j * RNG.uniform(0.05, 200.0, 7)

P_TRUE = TransferFunction([26.4], [1.1, 8.0, 29.0, 21.0])  # a member of the ±20 % box of 24/(s+2)(s+3)(s+4)
P_NOM = TransferFunction([24], [1, 9, 26, 24])
Q3 = umeno_hori_q(3, 0.02, 3)
PID = pid_transfer(2, 1.5, 0.3, 100)


def value(tf, s_):
    return np.polyval(tf.num.to_float(), s_) / np.polyval(tf.den.to_float(), s_)


def numeric_dob(Pv, Pnv, Qv, Cv=None):
    """Solve y = P(u + d), dhat = Q(Pn⁻¹(y + σ) − u), u = u_r − dhat  [u_r = C(r − y − σ)].

    Returns {input: (y, u)} for unit inputs.
    """
    # unknowns (y, u, dhat)
    c = 0 if Cv is None else Cv
    M = np.array([[1, -Pv, 0], [-Qv / Pnv, Qv, 1], [c, 1, 1]], dtype=complex)
    rhs = {
        "ref": np.array([0, 0, 1 if Cv is None else Cv]),
        "d": np.array([Pv, 0, 0]),
        "sigma": np.array([0, Qv / Pnv, -c]),
    }
    return {k: np.linalg.solve(M, b)[:2] for k, b in rhs.items()}


def lam(expr):
    return sp.lambdify(s, expr, "numpy")


@pytest.mark.parametrize("Q", [Q3, umeno_hori_q(4, 0.05, 3, "butterworth")], ids=["binomial", "butterworth"])
def test_inner_loop_matches_numeric_block_algebra(Q):
    loop = dob_inner_loop(P_TRUE, P_NOM, Q)
    for s_ in S_POINTS:
        Pv, Pnv = value(P_TRUE, s_), value(P_NOM, s_)
        Qv = complex(sp.lambdify(s, Q.expr)(s_))
        num = numeric_dob(Pv, Pnv, Qv)
        for k, name in enumerate(("ref", "d", "sigma")):
            assert complex(lam(loop.to_output[k])(s_)) == pytest.approx(num[name][0], rel=1e-9)
            assert complex(lam(loop.to_control[k])(s_)) == pytest.approx(num[name][1], rel=1e-9)
        assert complex(lam(loop.S_DOB)(s_)) == pytest.approx(num["d"][0], rel=1e-9)
        assert complex(lam(loop.T_DOB)(s_)) == pytest.approx(-num["sigma"][0], rel=1e-9)


def test_outer_loop_matches_numeric_block_algebra():
    loop = dob_loop(P_TRUE, P_NOM, Q3, PID)
    assert loop.inputs == ("r", "d", "sigma")
    for s_ in S_POINTS:
        num = numeric_dob(value(P_TRUE, s_), value(P_NOM, s_), value(Q3.tf, s_), value(PID, s_))
        for k, name in enumerate(("ref", "d", "sigma")):
            assert complex(lam(loop.to_output[k])(s_)) == pytest.approx(num[name][0], rel=1e-9)
            assert complex(lam(loop.to_control[k])(s_)) == pytest.approx(num[name][1], rel=1e-9)


def test_feedback_loop_matches_numeric():
    loop = feedback_loop(P_TRUE, PID)
    for s_ in S_POINTS:
        Pv, Cv = value(P_TRUE, s_), value(PID, s_)
        M = np.array([[1, -Pv], [Cv, 1]])
        for k, b in enumerate(([0, Cv], [Pv, 0], [0, -Cv])):
            y, u = np.linalg.solve(M, np.array(b, dtype=complex))
            assert complex(lam(loop.to_output[k])(s_)) == pytest.approx(y, rel=1e-9)
            assert complex(lam(loop.to_control[k])(s_)) == pytest.approx(u, rel=1e-9)


def test_generic_form_is_the_papers_eq_1_to_3():
    P, Pn, Q = SYMBOLS["P"], SYMBOLS["P_n"], SYMBOLS["Q"]
    den = Pn + (P - Pn) * Q
    loop = dob_inner_loop()
    expected = (P * Pn / den, P * Pn * (1 - Q) / den, -P * Q / den)  # paper eq. (1)
    for got, want in zip(loop.to_output, expected):
        assert sp.cancel(got - want) == 0
    assert sp.cancel(loop.S_DOB - P * Pn * (1 - Q) / den) == 0  # eq. (2)
    assert sp.cancel(loop.T_DOB - P * Q / den) == 0  # eq. (3)


def test_nominal_plant_identities():
    P, Pn, Q = SYMBOLS["P"], SYMBOLS["P_n"], SYMBOLS["Q"]
    loop = dob_inner_loop()
    assert sp.cancel(loop.S_DOB.subs(P, Pn) - Pn * (1 - Q)) == 0
    assert sp.cancel(loop.T_DOB.subs(P, Pn) - Q) == 0
    # the same with polynomials
    numeric = dob_inner_loop(P_NOM, P_NOM, Q3)
    pn, q = sp.Integer(24) / (s**3 + 9 * s**2 + 26 * s + 24), Q3.expr
    assert sp.cancel(numeric.S_DOB - pn * (1 - q)) == 0
    assert sp.cancel(numeric.T_DOB - q) == 0


def test_q_to_one_gives_nominal_behaviour_and_q_to_zero_removes_the_dob():
    P, Pn, Q, C = (SYMBOLS[k] for k in ("P", "P_n", "Q", "C"))
    inner = dob_inner_loop()
    assert sp.cancel(inner.to_output[0].subs(Q, 1) - Pn) == 0  # y = Pn u_r
    assert sp.cancel(inner.to_output[1].subs(Q, 1)) == 0  # disturbance rejected
    outer, plain = dob_loop(), feedback_loop()
    for a, b in zip(outer.to_output + outer.to_control, plain.to_output + plain.to_control):
        assert sp.cancel(a.subs(Q, 0) - b) == 0
    # Q = 1 in the outer loop: the plant behaves like Pn
    assert sp.cancel(outer.to_output[0].subs(Q, 1) - C * Pn / (1 + C * Pn)) == 0


def test_transfer_returns_exact_tf_and_rejects_unknown_label():
    loop = dob_inner_loop(P_NOM, P_NOM, Q3)
    assert loop.transfer("T_DOB").dc_gain() == 1
    assert loop.transfer("y/u_r").den.coeffs == P_NOM.den.coeffs
    with pytest.raises(ValueError, match="unknown"):
        loop.transfer("y/x")
