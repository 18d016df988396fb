"""Exact polynomials and transfer functions."""

from fractions import Fraction

import numpy as np
import pytest

from design import DesignError, ImproperPlantError, Poly, TransferFunction, exact
from design import controllable_canonical


def test_exact_reads_floats_as_the_decimal_written():
    # 0.1622 as typed by the user is 1622/10000, not the nearest binary double.
    assert exact(0.1622) == Fraction(1622, 10000)
    assert exact("0.1622") == Fraction(1622, 10000)
    assert exact("3/7") == Fraction(3, 7)
    assert exact(np.float64(0.5)) == Fraction(1, 2)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), True, "abc", None, [1]])
def test_exact_rejects_non_numbers(bad):
    with pytest.raises(DesignError, match="finite real number"):
        exact(bad, "plant.num[0]")


def test_poly_strips_leading_zeros_and_multiplies_exactly():
    # (s + 2)(s + 3)(s + 4) = s^3 + 9 s^2 + 26 s + 24 (expanded by hand)
    p = Poly([0, 1, 2]) * Poly([1, 3]) * Poly([1, 4])
    assert p.coeffs == (1, 9, 26, 24)
    assert p.degree == 3
    assert p(-3) == 0 and p(Fraction(-4)) == 0
    assert sorted(p.roots().real) == pytest.approx([-4, -3, -2])


def test_poly_error_names_index():
    with pytest.raises(DesignError, match=r"den\[2\]"):
        Poly([1, 2, float("nan")], "den")


def test_transfer_function_properties():
    P = TransferFunction([24], [1, 9, 26, 24])
    assert P.relative_degree == 3 and P.is_proper
    assert P.dc_gain() == 1
    # |P(j0)| = 1; P(j1) = 24 / (24 - 9 + j(26 - 1)) = 24 / (15 + 25j)
    assert P(1j) == pytest.approx(24 / (15 + 25j))
    assert not TransferFunction([1, 0, 0], [1, 1]).is_proper


def test_controllable_canonical_matches_paper_third_order_realization():
    # Paper §VII, second realization: A = [[0,1,0],[0,0,1],[-24,-26,-9]], B = e3, y = 24 q1.
    ss = controllable_canonical(TransferFunction([24], [1, 9, 26, 24]))
    np.testing.assert_array_equal(ss.A, [[0, 1, 0], [0, 0, 1], [-24, -26, -9]])
    np.testing.assert_array_equal(ss.B, [[0], [0], [1]])
    np.testing.assert_array_equal(ss.C, [[24, 0, 0]])
    np.testing.assert_array_equal(ss.D, [[0]])


def test_controllable_canonical_frequency_response_agrees_with_tf():
    # C (sI - A)^-1 B + D evaluated directly versus num/den, with a biproper
    # non-monic plant (second method: matrix inverse).
    tf = TransferFunction([2, 3, 5], [4, 1, 7])
    ss = controllable_canonical(tf)
    for s in (0.3j, 1j, 2 + 5j):
        G = ss.C @ np.linalg.solve(s * np.eye(2) - ss.A, ss.B) + ss.D
        assert G[0, 0] == pytest.approx(tf(s))


def test_realization_rejects_improper():
    with pytest.raises(ImproperPlantError, match="proper"):
        controllable_canonical(TransferFunction([1, 0, 0], [1, 1]))


def test_state_space_is_read_only():
    ss = controllable_canonical(TransferFunction([8], [1, 4, 8]))
    with pytest.raises(ValueError):
        ss.A[0, 0] = 1.0
