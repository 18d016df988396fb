"""Kharitonov's theorem on interval polynomials.

Expected verdicts are worked out by hand from the third-order condition
(s^3 + a2 s^2 + a1 s + a0 with a_i > 0 is Hurwitz iff a2·a1 > a0·a3) and
cross-checked by sampling members of the box.
"""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from design.errors import IntervalError
from design.plant.interval import IntervalPoly
from design.plant.polynomial import exact
from verify import (
    Counterexample,
    KharitonovResult,
    Verdict,
    VerifyError,
    interval_hurwitz,
    is_hurwitz,
)


def test_paper_third_order_family_at_20_percent_is_certified():
    # Paper's plant 24/(s^3 + 9 s^2 + 26 s + 24), denominator ±20 % except the monic s^3:
    # a2 ∈ [7.2, 10.8], a1 ∈ [20.8, 31.2], a0 ∈ [19.2, 28.8], a3 = 1. Patterns on (a0..a3):
    #   K1 (l,l,u,u): a2·a1 = 10.8·20.8 = 224.64 > a0 = 19.2
    #   K2 (u,u,l,l): 7.2·31.2 = 224.64 > 28.8
    #   K3 (l,u,u,l): 10.8·31.2 = 336.96 > 19.2
    #   K4 (u,l,l,u): 7.2·20.8 = 149.76 > 28.8       → all four Hurwitz: robustly stable.
    result = interval_hurwitz([1, 7.2, 20.8, 19.2], [1, 10.8, 31.2, 28.8])
    assert isinstance(result, KharitonovResult)
    assert result.certified and result.verdict is Verdict.CERTIFIED
    assert result.verdicts == {"K1": True, "K2": True, "K3": True, "K4": True}
    assert result.counterexample is None
    assert result.polynomials["K4"].coeffs == (1, exact(7.2), exact(20.8), exact(28.8))


def test_paper_family_with_leading_coefficient_also_varied():
    # from_nominal(…, 0.2) also gives a3 ∈ [0.8, 1.2]. Worst case K4 (u,l,l,u):
    # 7.2·20.8 = 149.76 > a0·a3 = 28.8·1.2 = 34.56 → still certified.
    family = IntervalPoly.from_nominal([1, 9, 26, 24], 0.2)
    assert interval_hurwitz(family).certified


def test_extreme_members_stable_but_family_not():
    # Done-criterion of the issue. Box: a2 ∈ [1, 2], a1 ∈ [2, 5], a0 ∈ [1, 4], a3 = 1.
    #   all lower  s^3 + s^2 + 2 s + 1:    a2·a1 = 2 > 1   → Hurwitz
    #   all upper  s^3 + 2 s^2 + 5 s + 4:  a2·a1 = 10 > 4  → Hurwitz
    #   K4 (u,l,l,u) s^3 + s^2 + 2 s + 4:  a2·a1 = 2 < 4   → not Hurwitz
    lower, upper = [1, 1, 2, 1], [1, 2, 5, 4]
    assert is_hurwitz(lower) and is_hurwitz(upper)
    assert np.roots(lower).real.max() < 0 and np.roots(upper).real.max() < 0
    result = interval_hurwitz(lower, upper)
    assert not result.certified
    assert result.verdict is Verdict.COUNTEREXAMPLE
    assert result.verdicts["K4"] is False
    witness = result.counterexample
    assert isinstance(witness, Counterexample)
    assert witness.source == "K4"
    assert witness.coeffs == (1, 1, 2, 4)
    assert IntervalPoly(lower, upper).contains(witness.coeffs)
    assert witness.root.real >= 0
    # the root is a root: residual small, and numpy independently finds Re > 0
    assert abs(np.polyval([float(c) for c in witness.coeffs], witness.root)) < 1e-9
    assert np.roots([float(c) for c in witness.coeffs]).real.max() > 0.1


def test_counterexample_on_the_boundary_has_an_exact_imaginary_root():
    # Box a2 ∈ [1, 2], a1 ∈ [2, 5], a0 ∈ [1, 2]: K4 = s^3 + s^2 + 2 s + 2 = (s + 1)(s^2 + 2),
    # roots −1, ±j√2 (a2·a1 = a0 exactly); both extreme members are Hurwitz (2 > 1, 10 > 2).
    result = interval_hurwitz([1, 1, 2, 1], [1, 2, 5, 2])
    assert result.verdict is Verdict.COUNTEREXAMPLE
    assert result.counterexample.coeffs == (1, 1, 2, 2)
    assert result.counterexample.root.real == 0.0
    assert result.counterexample.root.imag == pytest.approx(2**0.5, abs=1e-15)


def test_accepts_an_interval_poly():
    family = IntervalPoly([1, 1, 2, 1], [1, 2, 5, 4])
    from_bounds = interval_hurwitz(family.lower, family.upper)
    assert interval_hurwitz(family).verdicts == from_bounds.verdicts
    assert interval_hurwitz(family).family == family


def test_negative_leading_family():
    # −(paper family): same roots for every member, so the same verdict.
    result = interval_hurwitz([-1, -10.8, -31.2, -28.8], [-1, -7.2, -20.8, -19.2])
    assert result.certified


def test_bad_bounds_propagate_the_design_error():
    with pytest.raises(IntervalError, match=r"bounds\[1\]: interval \[3, 2\] has lower > upper"):
        interval_hurwitz([1, 3, 1], [1, 2, 1])
    with pytest.raises(IntervalError, match=r"bounds\[0\].*contains 0"):
        interval_hurwitz([-1, 1, 1], [1, 2, 1])
    with pytest.raises(VerifyError, match="upper"):
        interval_hurwitz([1, 2, 1])
    with pytest.raises(VerifyError, match="upper"):
        interval_hurwitz(IntervalPoly([1, 2, 1], [1, 3, 1]), [1, 3, 1])


def test_result_is_frozen():
    result = interval_hurwitz([1, 2, 1], [1, 3, 2])
    with pytest.raises(AttributeError):
        result.verdict = Verdict.NOT_CERTIFIED
    assert Verdict.NOT_CERTIFIED.is_certified is False


# --- property tests ------------------------------------------------------------------


@st.composite
def _boxes(draw):
    """Boxes around polynomials built from stable roots, with relative widths up to 90 %."""
    degree = draw(st.integers(min_value=1, max_value=5))
    root = st.floats(min_value=-4, max_value=-0.05)
    roots = draw(st.lists(root, min_size=degree, max_size=degree))
    centre = [exact(round(c, 3)) for c in np.poly(roots)]
    widths = draw(st.lists(st.fractions(min_value=0, max_value=Fraction(9, 10), max_denominator=20),
                           min_size=degree + 1, max_size=degree + 1))
    lower = [c * (1 - w) for c, w in zip(centre, widths)]
    upper = [c * (1 + w) for c, w in zip(centre, widths)]
    lower[0] = upper[0] = Fraction(1)
    return IntervalPoly(lower, upper)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(_boxes(), st.integers(min_value=0, max_value=2**32 - 1))
def test_verdict_agrees_with_sampling(family, seed):
    result = interval_hurwitz(family)
    if result.certified:
        # Kharitonov's theorem: every member Hurwitz; check 500 members by exact Routh
        members = family.sample(np.random.default_rng(seed), 500)
        assert all(is_hurwitz(list(member)) for member in members)
    else:
        witness = result.counterexample
        assert family.contains(witness.coeffs)
        assert not is_hurwitz(witness.coeffs)
        assert witness.root.real >= 0
        assert abs(np.polyval([float(c) for c in witness.coeffs], witness.root)) < 1e-6 * max(
            1.0, abs(witness.root) ** family.degree
        )


@settings(derandomize=True, max_examples=200, deadline=None)
@given(_boxes())
def test_kharitonov_polynomials_are_vertices_of_the_box(family):
    # Each coefficient of each Ki is a bound of its interval, chosen by the period-4
    # pattern K1 = (l,l,u,u), K2 = (u,u,l,l), K3 = (l,u,u,l), K4 = (u,l,l,u) on (a0, a1, a2, a3)
    patterns = {"K1": "lluu", "K2": "uull", "K3": "luul", "K4": "ullu"}
    result = interval_hurwitz(family)
    for name, poly in result.polynomials.items():
        assert family.contains(poly)
        ascending = poly.coeffs[::-1]
        for k, c in enumerate(ascending):
            index = family.degree - k
            bound = family.lower[index] if patterns[name][k % 4] == "l" else family.upper[index]
            assert c == bound
