"""One Q-filter: the certified Q and the simulated Q are the same object's coefficients.

The DOB a study builds (:func:`reports.builder.build_study`) holds one exact
Q (:func:`design.control.qfilter.umeno_hori_q`); the simulator runs ``dob.q`` and the
verifier certifies ``verify.disturbance_observer_of(dob)``'s ``q_num``/``q_den``.
They must be *equal*, exactly, not close. Independently, the Q coefficients
are checked against textbook values: the binomial denominator is (τs + 1)^N
expanded with numpy, the Butterworth one scipy.signal.butter(N, 1/τ, analog=True)
(and for N = 3 the table value 1, 2, 2, 1 of the normalized Butterworth
polynomial, e.g. Paarmann, *Design and Analysis of Analog Filters*, table 3.1).
"""

from fractions import Fraction

import numpy as np
import pytest
from scipy import signal

from design.control.values import DOB
from design.control.qfilter import umeno_hori_q
from design.symbolic.qfilter import umeno_hori_q as symbolic_q
from design.plant.transfer import TransferFunction
from reports.study.builder import build_study
from reports.study import loads_study
from verify import disturbance_observer_of

ORDERS = [1, 2, 3, 4, 5]

PLANT = """
name = "q"
[plant]
num = [1.0]
den = [1.0, 2.0]
tolerance = 0.1
[[controller]]
type = "pid"
kp = 1.0
ki = 1.0
kd = 0.0
[simulation]
horizon = 1.0
"""


@pytest.mark.parametrize("coefficients", ["binomial", "butterworth"])
@pytest.mark.parametrize("order", ORDERS)
def test_certified_and_simulated_q_are_the_same_exact_coefficients(order, coefficients):
    study = loads_study(PLANT + f'[dob]\nq_order = {order}\nq_tau = 0.02\nq_coefficients = "{coefficients}"\n')
    dob = build_study(study).dob
    certified = disturbance_observer_of(dob)
    assert certified.q_num == dob.q.num and certified.q_den == dob.q.den  # exact Poly equality
    assert all(isinstance(c, Fraction) for c in certified.q_den.coeffs)
    # the DobSpec's own filter (validation) and the symbolic derivation's rational Q are the same numbers
    assert study.dob.filter.num == dob.q.num and study.dob.filter.den == dob.q.den
    sym = symbolic_q(order, Fraction(1, 50), 1, coefficients).tf
    assert sym.den == dob.q.den


def test_butterworth_third_order_is_exact():
    # the normalized Butterworth polynomial of order 3 is s^3 + 2 s^2 + 2 s + 1 (table value): exact, not 2.0000000000000004
    q = umeno_hori_q(3, 0.02, 3, "butterworth")
    assert q.den.coeffs == (Fraction(1, 125000), Fraction(1, 1250), Fraction(1, 25), Fraction(1))


def _normalized(num, den):
    num, den = np.asarray(num, float), np.asarray(den, float)
    return num / den[-1], den / den[-1]


@pytest.mark.parametrize("coefficients", ["binomial", "butterworth"])
@pytest.mark.parametrize("order, r", [(1, 1), (2, 1), (2, 2), (3, 2), (3, 3), (4, 2), (5, 3)])
def test_q_coefficients_match_an_independent_reference(order, r, coefficients):
    tau = 0.02
    q = umeno_hori_q(order, tau, r, coefficients)
    if coefficients == "binomial":
        den_ref = (np.poly1d([tau, 1.0]) ** order).coeffs
    else:
        _, den_ref = signal.butter(order, 1 / tau, analog=True)
    _, den_ref = _normalized([1.0], den_ref)
    num, den = _normalized(q.num.to_float(), q.den.to_float())
    np.testing.assert_allclose(den, den_ref, rtol=1e-9, atol=0)
    # numerator: the low-order N − r + 1 terms of the denominator (eq. 5)
    np.testing.assert_allclose(num, den_ref[-(order - r + 1):], rtol=1e-9, atol=0)


def test_explicit_coefficients_are_read_exactly():
    q = umeno_hori_q(2, "0.1", 2, ["1.5", "1"])
    assert q.den.coeffs == (Fraction(1, 100), Fraction(3, 20), Fraction(1))
    dob = DOB(TransferFunction([1], [1, 1, 1]), q)
    assert disturbance_observer_of(dob).q_den == q.den
