"""Synthesized coefficients read as decimals in the report's MathML; the exact rationals stay in the JSON.

The expected decimals are the rationals rounded by hand to 6 significant
digits (24430509/50000 = 488.61018 → 488.610; 470781/625 = 753.2496 →
753.250; 64579/25 = 2583.16).
"""

from __future__ import annotations

import re
from fractions import Fraction

import pytest
import sympy as sp

from design.symbolic import s
from reports.render.content.equations import equations_of, equations_to_json
from reports.render.content.formatting import decimal_coefficients
from reports.render.derivation import Entry, Section

C = (sp.Rational(24430509, 50000) * s**2 + sp.Rational(470781, 625) * s + sp.Rational(64579, 25)) / (s**2 + 100 * s)


def numbers(mathml: str) -> list[str]:
    return re.findall(r"<mn>([^<]*)</mn>", mathml)


def test_decimal_coefficients_round_to_six_significant_digits():
    x = sp.Symbol("x")
    out = decimal_coefficients(sp.Rational(24430509, 50000) * x**2 + x / 3 + sp.Rational(1, 7) + 24)
    coeffs = sp.Poly(out, x).all_coeffs()
    assert [float(c) for c in coeffs] == [488.610, 0.333333, 24.1429]  # 1/7 + 24 = 169/7 = 24.142857...
    assert decimal_coefficients(24 * x**3 + x) == 24 * x**3 + x  # integers untouched
    # 20477.9904 (a synthesized product) rounds to the whole 20478: an integer, not "20478.0"
    whole = decimal_coefficients(sp.Rational(204779904, 10000) * x + sp.Float(0.1234567891, 10))
    assert whole.coeff(x, 1) == 20478 and isinstance(whole.coeff(x, 1), sp.Integer)
    assert float(whole.coeff(x, 0)) == 0.123457
    assert decimal_coefficients(sp.sqrt(x)) == sp.sqrt(x)  # an exponent is not a coefficient
    # with a denominator floor: 1/24 (a derivation's) stays exact, 363709/50000 (a synthesized gain) does not
    kept = decimal_coefficients(x / 24 + sp.Rational(363709, 50000) * x**2, min_denominator=10**4)
    assert kept.coeff(x, 1) == sp.Rational(1, 24) and float(kept.coeff(x, 2)) == 7.27418
    with pytest.raises(ValueError, match="digits"):
        decimal_coefficients(x, digits=0)


def test_a_synthesized_controller_reads_in_decimals_and_stays_exact_in_json():
    groups = equations_of([Section("PID (pid)", (Entry("C(s)", C, ""), Entry("F2", sp.expand(C * (s**2 + 100 * s)),
                                                                              "")))])
    c, f2 = groups[0].equations
    for equation in (c, f2):
        assert [float(v) for v in numbers(equation.mathml) if "." in v] == [488.61, 753.25, 2583.16]
        # no integer-over-integer fraction: every coefficient is one number
        assert not re.search(r"<mfrac><mn>\d+</mn><mn>\d+</mn></mfrac>", equation.mathml)
        assert "24430509" not in equation.mathml
    data = equations_to_json(groups)["groups"][0]["equations"][0]
    assert [Fraction(x) for x in data["num"]] == [Fraction(24430509, 50000), Fraction(470781, 625),
                                                 Fraction(64579, 25)]
