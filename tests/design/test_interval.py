"""Interval polynomials: validation, Kharitonov polynomials and edges."""

from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from design import IntervalError, IntervalPoly, Poly


def third_order_box():
    # Paper: s^3 + 9 s^2 + 26 s + 24, every coefficient ±20 %.
    return IntervalPoly.from_nominal([1, 9, 26, 24], 0.2)


def test_from_nominal_bounds():
    f = third_order_box()
    assert f.lower == (F(4, 5), F(36, 5), F(104, 5), F(96, 5))
    assert f.upper == (F(6, 5), F(54, 5), F(156, 5), F(144, 5))
    assert f.centre() == Poly([1, 9, 26, 24])


def test_kharitonov_pattern_by_hand():
    # Ascending (a0, a1, a2, a3): K1 = (l,l,u,u), K2 = (u,u,l,l), K3 = (l,u,u,l), K4 = (u,l,l,u).
    # For a0 ∈ [19.2, 28.8], a1 ∈ [20.8, 31.2], a2 ∈ [7.2, 10.8], a3 ∈ [0.8, 1.2]:
    k = third_order_box().kharitonov()
    assert k["K1"] == Poly(["1.2", "10.8", "20.8", "19.2"])
    assert k["K2"] == Poly(["0.8", "7.2", "31.2", "28.8"])
    assert k["K3"] == Poly(["0.8", "10.8", "31.2", "19.2"])
    assert k["K4"] == Poly(["1.2", "7.2", "20.8", "28.8"])


def test_paper_all_upper_and_all_lower_are_not_kharitonov_polynomials():
    # The paper's eq. (8) D1 (all upper) and D2 (all lower) are members but not Kharitonov polynomials.
    f = third_order_box()
    k = set(f.kharitonov().values())
    assert Poly(f.upper) not in k
    assert Poly(f.lower) not in k


def test_kharitonov_period_four_on_degree_five():
    # Degree 5: ascending a0..a5 follows the pattern with period 4: K1 = l l u u l l.
    f = IntervalPoly([10, 20, 30, 40, 50, 60], [11, 21, 31, 41, 51, 61])
    assert f.kharitonov()["K1"].coeffs == (10, 20, 31, 41, 50, 60)
    assert f.kharitonov()["K2"].coeffs == (11, 21, 30, 40, 51, 61)


def test_edges_are_the_four_of_the_generalized_theorem():
    edges = third_order_box().kharitonov_edges()
    assert set(edges) == {"K1-K3", "K1-K4", "K2-K3", "K2-K4"}
    k = third_order_box().kharitonov()
    assert edges["K2-K4"] == (k["K2"], k["K4"])


@pytest.mark.parametrize(
    "lower, upper, match",
    [
        ([1, 3], [1, 2], r"bounds\[1\]: interval \[3, 2\] has lower > upper"),
        ([-1, 1], [2, 2], r"bounds\[0\]: interval \[-1, 2\] contains 0"),
        ([0, 1], [0, 2], r"bounds\[0\]: interval \[0, 0\] contains 0"),
        ([1, 2], [1, 2, 3], "lower has 2 coefficients and upper has 3"),
        ([1, float("nan")], [1, 2], r"bounds.lower\[1\]: must be a finite real number"),
        ([1, 2], [1, float("inf")], r"bounds.upper\[1\]: must be a finite real number"),
    ],
)
def test_bad_bounds_name_the_coefficient(lower, upper, match):
    with pytest.raises(IntervalError if "finite" not in match else ValueError, match=match):
        IntervalPoly(lower, upper)


def test_negative_tolerance_rejected():
    with pytest.raises(IntervalError, match="tolerance"):
        IntervalPoly.from_nominal([1, 2], -0.1)


def test_negative_nominal_coefficient_gets_ordered_bounds():
    f = IntervalPoly.from_nominal([1, -2], 0.5)
    assert f.lower[1] == -3 and f.upper[1] == -1


def test_sampling_is_seeded_and_inside_box():
    f = third_order_box()
    a = f.sample(np.random.default_rng(7), 100)
    b = f.sample(np.random.default_rng(7), 100)
    np.testing.assert_array_equal(a, b)
    assert np.all(a >= f.lower_float()) and np.all(a <= f.upper_float())


boxes = st.lists(
    st.tuples(st.fractions(min_value=-5, max_value=5, max_denominator=50),
              st.fractions(min_value=0, max_value=3, max_denominator=50)),
    min_size=1, max_size=8,
).filter(lambda pairs: pairs[0][0] > 0 or pairs[0][0] + pairs[0][1] < 0)


@settings(derandomize=True, max_examples=200)
@given(boxes)
def test_every_kharitonov_polynomial_and_edge_point_lies_in_the_box(pairs):
    f = IntervalPoly([a for a, _ in pairs], [a + w for a, w in pairs])
    for p in f.kharitonov().values():
        assert f.contains(p)
    for a, b in f.kharitonov_edges().values():
        mid = a * F(1, 3) + b * F(2, 3)
        assert f.contains(mid)
    assert f.contains(f.centre())
