"""Typst math of derived expressions (reports.render.typst_math).

Expected strings are written by hand from Typst's math syntax (a fraction is
``(num)/(den)`` with the outer parentheses dropped, juxtaposition is a
product, ``x^(k)`` a superscript, ``"text"`` upright text); every derived
expression of every shipped example must compile in Typst.
"""

from __future__ import annotations

import json
from fractions import Fraction
from importlib import resources

import pytest
import sympy as sp

from design.plant.polynomial import Poly
from design.symbolic import s
from reports.render.typst_math import typst_math, typst_number, typst_string

typst = pytest.importorskip("typst")


@pytest.mark.parametrize("value, expected", [
    (24 / (s**3 + 9 * s**2 + 26 * s + 24), "(24)/(s^(3) + 9 s^(2) + 26 s + 24)"),
    # Q(s) of order 3, tau = 0.02: 1/(tau s + 1)^3 with a monic denominator, 1/tau^3 = 125000
    (1 / (s**3 / 125000 + 3 * s**2 / 2500 + 3 * s / 50 + 1), "(125000)/(s^(3) + 150 s^(2) + 7500 s + 125000)"),
    (Poly([Fraction(24, 125000), Fraction(0), Fraction(-3, 2)]), "0.000192 s^(2) - 1.5"),
    (sp.Symbol("u_eq") + 2 * sp.sign(sp.Symbol("S")), 'u_"eq" + 2 "sign"(S)'),
    (2 * sp.Symbol("S") / (sp.Abs(sp.Symbol("S")) + sp.Rational(1, 20)) + sp.Symbol("u_eq"),
     '(2 S)/(abs(S) + 0.05) + u_"eq"'),
    (sp.Symbol("y") + sp.Symbol("y^(1)") / 24, "y + (y^((1)))/(24)"),
    (10 * sp.Symbol("int_e") - sp.Symbol("y^(2)"), "10 integral e dif t - y^((2))"),
    (sp.Symbol("lambda1") * sp.Symbol("e") + sp.Symbol("omega"), "e lambda_1 + omega"),
    (sp.Symbol("S_DOB"), 'S_"DOB"'),
    (sp.Symbol("P_n") * sp.Symbol("Q"), "P_n Q"),
    (-sp.Symbol("P") * (sp.Symbol("Q") - 1), "-P (Q - 1)"),
    (sp.tanh(sp.Symbol("S") / sp.Symbol("phi")), "tanh((S)/(phi))"),
    (sp.sqrt(sp.Symbol("x") + 1), "sqrt(x + 1)"),
    ((sp.Symbol("x") + 1) ** 2, "(x + 1)^(2)"),
    (Fraction(1, 3), "(1)/(3)"),
    (Fraction(-403, 2), "-201.5"),
    (3, "3"),
    ("25.5 rad/s", '"25.5 rad/s"'),
])
def test_typst_math_by_hand(value, expected):
    assert typst_math(value) == expected


def test_numbers_exact_or_marked():
    assert typst_number(Fraction(7, 8)) == "0.875"
    assert typst_number(Fraction(2, 7)) == "(2)/(7)"
    # a rounded Butterworth coefficient: 10 significant digits, not a 20-digit fraction
    # 123456789123 / 10000019 = 12345.6789123 / 1.0000019 = 12345.655456...
    assert typst_number(Fraction(123456789123, 10**7 + 19)) == "12345.65546"
    assert typst_number(1.5e-9) == "1.5 times 10^(-9)"


def test_strings_are_escaped():
    assert typst_string('a "quoted" \\ path') == '"a \\"quoted\\" \\\\ path"'


def _compile_equations(tmp_path, texts: list[str]) -> bytes:
    (tmp_path / "eq.json").write_text(json.dumps(texts), encoding="utf-8")
    (tmp_path / "eq.typ").write_text(
        '#set page(width: 20cm, height: auto)\n'
        '#for t in json("eq.json") [ #math.equation(block: true, eval(t, mode: "math")) ]\n', encoding="utf-8")
    return typst.compile(str(tmp_path / "eq.typ"), root=str(tmp_path), ignore_system_fonts=True)


def test_hostile_symbol_names_stay_text(tmp_path):
    pypdf = pytest.importorskip("pypdf")
    hostile = sp.Symbol('#set page(width: 1pt)') + sp.Symbol('x_]"$')
    text = typst_math(hostile)
    pdf = _compile_equations(tmp_path, [text])
    reader = pypdf.PdfReader(__import__("io").BytesIO(pdf))
    assert len(reader.pages) == 1
    assert float(reader.pages[0].mediabox.width) > 500  # 20 cm, not 1 pt
    assert "set page(width: 1pt)" in reader.pages[0].extract_text()


@pytest.mark.parametrize("example", sorted(p.name for p in resources.files("reports").joinpath("examples").iterdir()
                                           if p.name.endswith(".toml")) or ["none"])
def test_every_derived_expression_compiles(tmp_path, example):
    if example == "none":
        pytest.skip("no shipped examples found in the reports package")
    from reports.run.derive import derive_sections
    from reports.study.loader import load_study

    study = load_study(str(resources.files("reports").joinpath("examples", example)))
    texts = [typst_math(e.value) for sec in derive_sections(study).sections for e in sec.entries]
    assert texts
    assert _compile_equations(tmp_path, texts).startswith(b"%PDF")
