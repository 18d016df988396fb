"""The three Q-filter constructions agree: design's numeric one (simulation),
design.symbolic's exact one (derivations) and verify's own (certificates,
written independently on purpose). A fourth, independent reference: the
binomial denominator is (τs + 1)^N expanded with numpy, the Butterworth one
scipy.signal.butter(N, 1/τ, analog=True)."""

import numpy as np
import pytest
from scipy import signal

from design.qfilter import umeno_hori_q as numeric_q
from design.symbolic.qfilter import umeno_hori_q as symbolic_q
from verify.closed_loop import binomial_q_filter as verify_q


def _normalized(num, den):
    num, den = np.asarray(num, float), np.asarray(den, float)
    return num / den[-1], den / den[-1]


@pytest.mark.parametrize("coefficients", ["binomial", "butterworth"])
@pytest.mark.parametrize("order, r", [(1, 1), (2, 1), (2, 2), (3, 2), (3, 3), (4, 2), (5, 3)])
def test_all_three_q_filters_agree_with_an_independent_reference(order, r, coefficients):
    tau = 0.02
    a = numeric_q(order, tau, r, coefficients)
    b = symbolic_q(order, tau, r, coefficients).tf
    nq, dq = verify_q(order, tau, r, coefficients)
    if coefficients == "binomial":
        den_ref = np.poly1d([tau, 1.0]) ** order
        den_ref = den_ref.coeffs
    else:
        _, den_ref = signal.butter(order, 1 / tau, analog=True)
    _, den_ref = _normalized([1.0], den_ref)
    for num, den in ((a.num.to_float(), a.den.to_float()), (b.num.to_float(), b.den.to_float()),
                     (nq.to_float(), dq.to_float())):
        num, den = _normalized(num, den)
        np.testing.assert_allclose(den, den_ref, rtol=1e-9, atol=0)
        # numerator: the low-order N − r + 1 terms of the denominator (eq. 5)
        np.testing.assert_allclose(num, den_ref[-(order - r + 1):], rtol=1e-9, atol=0)
