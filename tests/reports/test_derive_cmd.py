"""``dobsmc derive``: every shipped example, the three formats, bad input; F1/F2 in the JSON
checked against DESIGN.md's formula evaluated with design.Poly arithmetic."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest
import sympy as sp
from typer.testing import CliRunner

from design.plant.polynomial import Poly
from design.symbolic import pid_transfer, umeno_hori_q
from reports.render import Entry, Section, render_json, render_latex, render_text
from reports.cli import app
from reports.run.derive import derive_sections
from reports.study import load_study

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
runner = CliRunner()


def test_there_are_examples():
    if not EXAMPLES:
        pytest.skip("no examples/*.toml shipped yet")


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_derive_every_example_in_three_formats(path):
    text = runner.invoke(app, ["derive", str(path)])
    assert text.exit_code == 0, text.stderr
    assert "Plant" in text.stdout and ("u_eq" in text.stdout or "F1" in text.stdout)
    latex = runner.invoke(app, ["derive", str(path), "--latex"])
    assert latex.exit_code == 0 and r"\begin{align*}" in latex.stdout
    js = runner.invoke(app, ["derive", str(path), "--json"])
    assert js.exit_code == 0
    data = json.loads(js.stdout)
    assert data["sections"][0]["title"] == "Plant"
    assert all("text" in e and "latex" in e for sec in data["sections"] for e in sec["entries"])


def test_third_order_json_F1_F2_equal_design_formula():
    path = ROOT / "examples" / "paper-third-order.toml"
    if not path.exists():
        pytest.skip("examples/paper-third-order.toml not shipped")
    data = json.loads(runner.invoke(app, ["derive", str(path), "--json"]).stdout)
    pid = next(s for s in data["sections"] if s["title"].endswith("(pid)"))
    entries = {e["label"]: e for e in pid["entries"]}
    # independent: the study's numbers and DESIGN.md's formula in Poly arithmetic
    study = load_study(path)
    Pn = study.dob.pn
    Q = umeno_hori_q(3, Fraction(1, 50), 3).tf
    C = pid_transfer(2, Fraction(3, 2), Fraction(3, 10), 100)
    F1 = Pn.num * C.den * (Q.den - Q.num)
    F2 = Pn.den * Q.num * C.den + C.num * Pn.num * Q.den
    assert Poly([Fraction(c) for c in entries["F1"]["coefficients"]]) == F1
    assert Poly([Fraction(c) for c in entries["F2"]["coefficients"]]) == F2


def test_derivation_of_the_smc_motor_reproduces_the_paper():
    path = ROOT / "examples" / "paper-smc-motor.toml"
    if not path.exists():
        pytest.skip("examples/paper-smc-motor.toml not shipped")
    derivation = derive_sections(load_study(path))
    sections, timings = derivation.sections, derivation.timings
    smc = next(s for s in sections if s.title.endswith("(smc)"))
    u_eq = next(e.value for e in smc.entries if e.label == "u_eq (constant r)")
    # paper §IX with C = 10: (1/88.76)[53.25 w + ẇ (24 − 10)]
    w, wd = sp.Symbol("y"), sp.Symbol("y^(1)")
    assert sp.simplify(u_eq - (sp.Rational("53.25") * w + 14 * wd) / sp.Rational("88.76")) == 0
    assert set(timings) == {"SMC"}


def test_bad_input_is_one_line_exit_2(tmp_path):
    missing = runner.invoke(app, ["derive", str(tmp_path / "missing.toml"), "--latex"])
    assert missing.exit_code == 2 and len(missing.stderr.splitlines()) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "t"\n[plant]\nnum = [24]\nden = [1, 9, 26, 24]\ntolerance = 0.2\n'
                   '[dob]\nq_order = 3\nq_tau = 0.02\nq_relative_degree = 1\n[[controller]]\ntype = "pid"\n')
    result = runner.invoke(app, ["derive", str(bad)])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "relative degree" in lines[0]
    assert "Traceback" not in result.stderr and result.stdout == ""


def test_missing_gains_stay_symbols(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text('name = "t"\n[plant]\nnum = [24]\nden = [1, 9, 26, 24]\ntolerance = 0.2\n'
                     '[[controller]]\ntype = "pid"\nkp = 2.0\n[[controller]]\ntype = "smc"\n')
    result = runner.invoke(app, ["derive", str(study)])
    assert result.exit_code == 0, result.stderr
    assert "ki" in result.stdout and "c_0" in result.stdout


def test_renderers_only_render():
    sections = (Section("A", (Entry("x", Poly([1, 2]), "note"), Entry("n", 3))),)
    assert render_text(sections) == "A\n-\nx = s + 2    (note)\nn = 3\n"
    assert r"\text{x} &= s + 2" in render_latex(sections)
    assert render_json(sections)["sections"][0]["entries"][0]["coefficients"] == ["1", "2"]


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_latex_is_structurally_sound(path):
    # no LaTeX compiler in CI: check that braces balance and that text mode has no raw specials
    tex = runner.invoke(app, ["derive", str(path), "--latex"]).stdout
    unescaped = tex.replace(r"\{", "").replace(r"\}", "")
    assert unescaped.count("{") == unescaped.count("}")
    assert tex.count(r"\begin{align*}") == tex.count(r"\end{align*}")
    for chunk in tex.split(r"\text{")[1:]:
        body = chunk.split("}", 1)[0]
        assert "_" not in body.replace(r"\_", "") and "^" not in body.replace(r"\^", "")
