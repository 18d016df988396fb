"""Exact Routh–Hurwitz test and the boundary-robust max_real_root.

Expected answers come from factorizations done by hand (cited per case) and,
in the property tests, from the roots the polynomials are built from.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from design.errors import InvalidCoefficientError
from design.plant.polynomial import Poly
from verify import VerifyError, is_hurwitz, max_real_root, routh_hurwitz, routh_table


# --- known answers ---------------------------------------------------------------


def test_product_of_stable_factors_is_hurwitz():
    # (s + 2)(s + 3)(s + 4) = s^3 + 9 s^2 + 26 s + 24, roots -2, -3, -4 (expand by hand)
    result = routh_hurwitz([1, 9, 26, 24])
    assert result.hurwitz
    # Routh column by hand: 1, 9, (9·26 − 24)/9 = 70/3, 24
    assert result.first_column == (1, 9, Fraction(70, 3), 24)
    assert result.reason == "all first-column entries positive"


def test_two_right_half_plane_roots_counted_by_sign_changes():
    # s^3 + s^2 + 2 s + 8 = (s + 2)(s^2 − s + 4): roots −2 and 1/2 ± j√15/2 (s = −2 is a root)
    result = routh_hurwitz([1, 1, 2, 8])
    assert not result.hurwitz
    assert result.first_column == (1, 1, -6, 8)
    assert result.reason == "sign changes: 2"
    assert np.isclose(max_real_root([1, 1, 2, 8]).real, 0.5)


def test_zero_in_first_column_is_not_hurwitz():
    # s^4 + s^3 + 2 s^2 + 2 s + 1: row s^2 starts with 2 − 2 = 0. The ε-method gives
    # column 1, 1, ε, 2 − 1/ε, 1: two sign changes, so two roots with Re > 0.
    result = routh_hurwitz([1, 1, 2, 2, 1])
    assert not result.hurwitz
    assert result.reason == "zero in first column at row 2 (s^2)"
    assert max_real_root([1, 1, 2, 2, 1]).real > 0


def test_row_of_zeros_is_not_hurwitz():
    # s^3 + s^2 + s + 1 = (s + 1)(s^2 + 1): roots −1, ±j; row s^1 is all zeros
    result = routh_hurwitz([1, 1, 1, 1])
    assert not result.hurwitz
    assert routh_table([1, 1, 1, 1])[-1] == (0, 0)
    assert max_real_root([1, 1, 1, 1]) == 1j


@pytest.mark.parametrize(
    ("coeffs", "root"),
    [
        ([1, 0, 1], 1j),  # s^2 + 1: roots ±j exactly
        ([1, 1, 0], 0j),  # s (s + 1): roots 0, −1
        ([1, 0, 0], 0j),  # s^2: double root 0
        ([1, 1, 2, 2], complex(0, 2**0.5)),  # (s + 1)(s^2 + 2): roots −1, ±j√2
    ],
)
def test_imaginary_axis_roots_found_exactly(coeffs, root):
    assert not is_hurwitz(coeffs)
    found = max_real_root(coeffs)
    assert found.real == 0.0
    assert found.imag == pytest.approx(root.imag, abs=1e-15)


def test_negative_leading_coefficient_is_normalised():
    # −(s + 2)(s + 3)(s + 4) has the same roots as the monic product
    assert is_hurwitz([-1, -9, -26, -24])
    # −s^2 + s + 1 has roots (1 ± √5)/2, one positive
    assert not is_hurwitz([-1, 1, 1])


def test_constants_and_first_order():
    assert is_hurwitz([5]) and is_hurwitz([-3])  # no roots
    assert is_hurwitz([2, 3])  # root −3/2
    assert not is_hurwitz([2, -3])  # root 3/2
    assert not is_hurwitz([1, 0])  # root 0


def test_accepts_fraction_str_float_and_poly():
    # (s + 1/2)(s + 1/4) = s^2 + 3/4 s + 1/8
    for coeffs in ([1, Fraction(3, 4), Fraction(1, 8)], ["1", "0.75", "1/8"], [1.0, 0.75, 0.125]):
        assert is_hurwitz(coeffs)
    assert is_hurwitz(Poly([1, Fraction(3, 4), Fraction(1, 8)]))


def test_third_order_condition_exactly_at_the_boundary():
    # s^3 + a2 s^2 + a1 s + a0 (a_i > 0) is Hurwitz iff a2·a1 > a0 (Ogata, Modern Control
    # Engineering, Routh's stability criterion; worked out from the 4-row table by hand).
    # s^3 + 2 s^2 + 3 s + 6 = (s + 2)(s^2 + 3): roots −2, ±j√3 — exactly on the boundary.
    assert not is_hurwitz([1, 2, 3, 6])
    assert max_real_root([1, 2, 3, 6]) == pytest.approx(complex(0, 3**0.5), abs=1e-15)
    # a0 = 6 − 10^-12: 2·3 > a0, Hurwitz; the axis pair moves by −ε/p'(j√3), real part −ε/14.
    below = [1, 2, 3, Fraction(6) - Fraction(1, 10**12)]
    assert is_hurwitz(below)
    assert max_real_root(below).real == pytest.approx(-1e-12 / 14, rel=1e-6)
    # a0 = 6 ∓ 10^-20 rounds to the float 6.0, so numpy sees only the boundary polynomial;
    # exact Routh still separates the two sides.
    assert float(Fraction(6) - Fraction(1, 10**20)) == 6.0
    assert is_hurwitz([1, 2, 3, Fraction(6) - Fraction(1, 10**20)])
    assert not is_hurwitz([1, 2, 3, Fraction(6) + Fraction(1, 10**20)])
    assert max_real_root([1, 2, 3, Fraction(6) - Fraction(1, 10**20)]).real < 0
    assert max_real_root([1, 2, 3, Fraction(6) + Fraction(1, 10**20)]).real >= 0


def test_routh_table_shape_and_values():
    # s^4 + 2 s^3 + 3 s^2 + 4 s + 5, the classic textbook table (Ogata, Routh's stability
    # criterion); by hand: (2·3 − 4)/2 = 1, (2·5)/2 = 5, (1·4 − 2·5)/1 = −6, then 5
    table = routh_table([1, 2, 3, 4, 5])
    assert [row[0] for row in table] == [1, 2, 1, -6, 5]
    assert routh_hurwitz([1, 2, 3, 4, 5]).reason == "sign changes: 2"


@pytest.mark.parametrize(
    ("coeffs", "field"),
    [([0, 1, 2], "coeffs[0]"), ([0, 0], "coeffs"), ([], "coeffs")],
)
def test_invalid_polynomials_name_the_field(coeffs, field):
    with pytest.raises(VerifyError) as info:
        is_hurwitz(coeffs)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ")


def test_non_finite_coefficient_is_rejected():
    with pytest.raises(InvalidCoefficientError, match=r"coeffs\[1\]"):
        is_hurwitz([1, float("nan")])


def test_constant_has_no_max_real_root():
    with pytest.raises(VerifyError, match="no roots"):
        max_real_root([4])


# --- property tests: polynomials built from known roots ------------------------------

_real_parts = st.fractions(min_value=-5, max_value=5, max_denominator=8).filter(lambda x: x != 0)
_imag_parts = st.fractions(min_value=Fraction(1, 8), max_value=5, max_denominator=8)
_factors = st.one_of(
    _real_parts.map(lambda a: ((a,), Poly([1, -a]))),
    st.tuples(_real_parts, _imag_parts).map(
        lambda ab: ((ab[0],), Poly([1, -2 * ab[0], ab[0] ** 2 + ab[1] ** 2]))
    ),
)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    st.lists(_factors, min_size=1, max_size=4),
    st.fractions(min_value=-3, max_value=3).filter(lambda x: x != 0),
)
def test_routh_agrees_with_known_roots_and_numpy(factors, gain):
    poly = Poly([gain])
    real_parts = []
    for parts, factor in factors:
        poly = poly * factor
        real_parts.extend(parts)
    expected = all(a < 0 for a in real_parts)  # exact: the roots the polynomial is built from
    assert is_hurwitz(poly) == expected
    assert (max_real_root(poly).real < 0) == expected
    roots = poly.roots()
    assume(np.min(np.abs(roots.real)) > 1e-6)
    assert (np.max(roots.real) < 0) == expected  # second method: numpy eigenvalues


@settings(max_examples=400, deadline=None)
@given(st.lists(st.fractions(min_value=-20, max_value=40, max_denominator=7), min_size=1, max_size=10),
       st.booleans())
def test_is_hurwitz_decides_as_the_routh_table_does(coeffs, negate):
    # is_hurwitz runs the table in python-flint's rationals; routh_hurwitz in Python's Fractions: one decision
    assume(coeffs[0] != 0 and any(coeffs))
    if negate:
        coeffs = [-c for c in coeffs]
    assert is_hurwitz(coeffs) == routh_hurwitz(coeffs).hurwitz


@pytest.mark.parametrize("roots, stable", [
    ([-1, -2, -3], True),                      # (s+1)(s+2)(s+3) = s³ + 6s² + 11s + 6
    ([-1, 1j, -1j], False),                    # (s+1)(s²+1): on the axis
    ([-0.5 + 2j, -0.5 - 2j, -4, -1e-3], True),
    ([0.01 + 1j, 0.01 - 1j, -3], False),       # just right of the axis
])
def test_is_hurwitz_on_polynomials_of_known_roots(roots, stable):
    coeffs = [Fraction(c).limit_denominator(10**9) for c in np.poly(roots).real]
    assert is_hurwitz(coeffs) is stable and is_hurwitz([-c for c in coeffs]) is stable
