"""Umeno–Hori Q-filters (eq. 5): DC gain, relative degree, coefficients, bandwidth, crossover."""

from fractions import Fraction
from math import comb

import numpy as np
import pytest
from scipy import signal

from design.errors import DesignError
from design.plant.polynomial import Poly
from design.symbolic import (
    bandwidth, butterworth_coefficients, check_relative_degree, explicit_q, sensitivity_crossover, umeno_hori_q,
)
from design.plant.transfer import TransferFunction


def mag(tf, w):
    return np.abs(np.polyval(tf.num.to_float(), 1j * w) / np.polyval(tf.den.to_float(), 1j * w))


@pytest.mark.parametrize("kind", ["binomial", "butterworth"])
@pytest.mark.parametrize("order", [1, 2, 3, 4, 6])
def test_dc_gain_one_and_relative_degree(kind, order):
    for r in range(order + 1):
        q = umeno_hori_q(order, "0.05", r, kind)
        assert q.dc_gain == 1
        assert q.tf.relative_degree == r == q.relative_degree
        assert q.tf.den.degree == order


def test_binomial_denominator_is_power_of_tau_s_plus_one():
    tau = Fraction(1, 50)
    q = umeno_hori_q(3, tau, 3)
    assert q.tf.den == Poly([tau, 1]) * Poly([tau, 1]) * Poly([tau, 1])
    q1 = umeno_hori_q(4, tau, 2)  # numerator repeats the first N − r coefficients
    assert q1.tf.num.ascending() == (1, comb(4, 1) * tau, comb(4, 2) * tau**2)


@pytest.mark.parametrize("order", range(1, 9))
def test_butterworth_coefficients_match_scipy(order):
    b, a = signal.butter(order, 1, analog=True)
    a = a / a[-1]
    ours = np.array([float(c) for c in butterworth_coefficients(order)])[::-1]  # descending
    np.testing.assert_allclose(ours, a, rtol=1e-12)
    q = umeno_hori_q(order, 1, order, "butterworth")
    np.testing.assert_allclose(q.tf.den.to_float(), a, rtol=1e-12)


def test_bandwidth_closed_forms_and_numeric_definition():
    tau = 0.02
    for n in (1, 2, 3, 5):
        q = umeno_hori_q(n, tau, n)
        assert q.bandwidth() == pytest.approx(np.sqrt(2 ** (1 / n) - 1) / tau, rel=1e-9)
        qb = umeno_hori_q(n, tau, n, "butterworth")
        assert qb.bandwidth() == pytest.approx(1 / tau, rel=1e-9)
    q = umeno_hori_q(4, tau, 2, "butterworth")  # a numerator: no closed form, check the definition
    wb = q.bandwidth()
    assert mag(q.tf, wb) == pytest.approx(1 / np.sqrt(2), rel=1e-9)
    grid = np.linspace(1e-3, wb * 0.999, 2000)
    assert np.all(mag(q.tf, grid) > 1 / np.sqrt(2))


def test_sensitivity_crossover_definition():
    for q in (umeno_hori_q(3, 0.02, 3), umeno_hori_q(3, 0.01, 3, "butterworth"), umeno_hori_q(4, 0.01, 3)):
        wc = q.sensitivity_crossover()
        one_minus_q = lambda w: np.abs(1 - np.polyval(q.tf.num.to_float(), 1j * w) / np.polyval(q.tf.den.to_float(), 1j * w))  # noqa: E731
        assert one_minus_q(wc) == pytest.approx(1.0, rel=1e-9)
        assert np.all(one_minus_q(np.linspace(1e-3, wc * 0.999, 1000)) < 1)
    # relative degree 1: |1 − Q| = (τω)^N/|den| stays below 1, e.g. |τjω/(τjω+1)| < 1
    assert sensitivity_crossover(umeno_hori_q(1, 0.1, 1).tf) == float("inf")
    assert sensitivity_crossover(umeno_hori_q(2, 0.1, 1, "butterworth").tf) == float("inf")
    assert bandwidth(TransferFunction([1], [1])) == float("inf")


def test_relative_degree_check_names_both_degrees():
    pn = TransferFunction([24], [1, 9, 26, 24])
    with pytest.raises(DesignError, match=r"relative degree 2 but Pn has relative degree 3") as e:
        check_relative_degree(umeno_hori_q(3, 0.02, 2), pn)
    assert e.value.field == "q_relative_degree"
    check_relative_degree(umeno_hori_q(3, 0.02, 3), pn)
    check_relative_degree(explicit_q(TransferFunction([1], [0.001, 0.03, 0.3, 1])), pn)


@pytest.mark.parametrize(
    "args, field",
    [((0, 0.1, 0), "q_order"), ((2, 0, 1), "q_tau"), ((2, -1, 1), "q_tau"), ((2, 0.1, 3), "q_relative_degree"),
     ((2, 0.1, 1, "chebyshev"), "q_coefficients"), ((2, float("nan"), 1), "q_tau")],
)
def test_invalid_inputs_name_the_field(args, field):
    with pytest.raises(DesignError) as e:
        umeno_hori_q(*args)
    assert e.value.field == field


def test_butterworth_exact_form_is_irrational_for_order_2():
    q = umeno_hori_q(2, 1, 2, "butterworth")
    assert not q.is_rational
    assert umeno_hori_q(3, 1, 3, "butterworth").is_rational
