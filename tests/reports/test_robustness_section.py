"""Robust performance in what a user reads: every linear controller's worst-case margins and stability radius
in ``results.json`` (the ``margins`` object other scripts read), the text output, the HTML and the PDF.

The numbers are checked against the files themselves, not against the code that computed them: each worst
case is re-evaluated with numpy at the plant and frequency ``results.json`` names, from the closed loop's
``F1``, ``F2`` in ``certificate.json`` (|S| = |F1·D / (F1·D + F2·N)| at s = jω); the stability radius's plant
must put a closed-loop root on the imaginary axis at ``±jω*``; the display bands never exceed the rigorous
bounds; a loop with a counterexample gets no margins and a radius below 1.
"""

from __future__ import annotations

import math
import re
import subprocess
from fractions import Fraction

import jsonschema
import numpy as np
import pytest

from reports.result.study_result import results_schema

PID_STUDY = """name = "a PID on the paper's third-order family"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.20
[[controller]]
type = "pid"
name = "PID"
kp = 3.0
ki = 1.0
kd = 0.0
n = 100.0
"""
KEYS = ("ms", "mt", "gain_margin", "phase_margin", "disk_margin", "stability_radius")
STUDIES = ("paper-third-order", "paper-dc-motor", "synth-third-order-pid")


def _loops(result) -> dict:
    """Controller name → (F1, F2) as floats, from the certificate document (certificate.json's content)."""
    out = {}
    for c in result.computed.certificate["certificates"]:
        cl = c.get("closed_loop")
        if cl and cl.get("F1"):
            out[c["name"]] = (np.array([float(Fraction(x)) for x in cl["F1"]]),
                              np.array([float(Fraction(x)) for x in cl["F2"]]))
    return out


def _functions(F1, F2, num, den, w):
    """S, T, L of the continuous-time loop at s = jω for one plant (numpy, independent of the verifier)."""
    s = 1j * w
    f1, f2 = np.polyval(F1, s), np.polyval(F2, s)
    N, D = np.polyval(num, s), np.polyval(den, s)
    delta = f1 * D + f2 * N
    with np.errstate(divide="ignore", invalid="ignore"):  # L is infinite at a pole on the axis (ω = 0)
        return f1 * D / delta, f2 * N / delta, f2 * N / (f1 * D)


@pytest.mark.parametrize("stem", STUDIES)
def test_every_linear_controller_has_every_margin_for_its_loop(stem, shipped_result):
    result = shipped_result(stem)
    loops = _loops(result)
    assert loops, "no linear loop in the study"
    for c in result.controllers:
        m = c.row["margins"]
        if c.name not in loops:  # a sign switching law: no linear loop, no margins
            assert m is None and c.row["frequency_response"] is None
            continue
        assert set(KEYS) <= set(m), (c.name, sorted(m))
        for key in KEYS:
            assert m[key]["loop"] == "continuous-time loop"
            assert "value" in m[key] and "plant" in m[key] and "frequency" in m[key]
        if c.row["continuous"]["certified"]:
            for key in KEYS[:-1]:
                w = m[key]
                assert w["bounded"], (c.name, key, w["reason"])
                assert w["value"] is not None or w["infinite"], (c.name, key)
    jsonschema.validate(result.to_json(), results_schema())


@pytest.mark.parametrize("stem", STUDIES)
def test_each_worst_case_is_attained_at_the_plant_and_frequency_named(stem, shipped_result):
    result = shipped_result(stem)
    loops = _loops(result)
    checked = 0
    for c in result.controllers:
        m = c.row["margins"]
        if m is None or not c.row["continuous"]["certified"]:
            continue
        F1, F2 = loops[c.name]
        for key, index in (("ms", 0), ("mt", 1)):
            w = m[key]
            if w["frequency"] in (None, "inf"):
                continue
            S_T_L = _functions(F1, F2, w["plant"]["num"], w["plant"]["den"], w["frequency"])
            assert abs(S_T_L[index]) == pytest.approx(w["value"], rel=1e-6), (c.name, key)
            assert w["value"] <= w["bound"] * (1 + 1e-12)
            checked += 1
        dm = m["disk_margin"]
        if dm["frequency"] not in (None, "inf"):
            S, _, _ = _functions(F1, F2, dm["plant"]["num"], dm["plant"]["den"], dm["frequency"])
            assert 1 / abs(S - 0.5) == pytest.approx(dm["value"], rel=1e-6), c.name
        gm = m["gain_margin"]
        if gm["value"] is not None and gm["frequency"] not in (None, "inf"):
            _, _, L = _functions(F1, F2, gm["plant"]["num"], gm["plant"]["den"], gm["frequency"])
            assert abs(L.imag) <= 1e-6 * abs(L) and L.real < 0, (c.name, L)
            assert -1 / L.real == pytest.approx(gm["value"], rel=1e-6)
            assert gm["bound"] <= gm["value"] * (1 + 1e-12)
        pm = m["phase_margin"]
        if pm["value"] is not None and pm["frequency"] not in (None, "inf"):
            _, _, L = _functions(F1, F2, pm["plant"]["num"], pm["plant"]["den"], pm["frequency"])
            assert abs(L) == pytest.approx(1.0, rel=1e-6)
            assert 180 - abs(math.degrees(np.angle(L))) == pytest.approx(pm["value"], abs=1e-4)
    assert checked >= 2


@pytest.mark.parametrize("stem", STUDIES)
def test_stability_radius_plant_has_a_root_on_the_axis_and_agrees_with_the_verdict(stem, shipped_result):
    result = shipped_result(stem)
    loops = _loops(result)
    for c in result.controllers:
        m = c.row["margins"]
        if m is None:
            continue
        r = m["stability_radius"]
        if r["value"] is None:
            continue
        F1, F2 = loops[c.name]
        # ρ > 1 exactly when the declared box is robustly stable (the certificate's verdict, decided otherwise)
        verdict = c.row["continuous"]["verdict"]
        if verdict == "certified":
            assert r["value"] > 1, c.name
        elif verdict == "counterexample":
            assert r["value"] < 1, c.name
        if r["frequency"] == "inf":
            continue
        delta = np.polyadd(np.polymul(F1, r["plant"]["den"]), np.polymul(F2, r["plant"]["num"]))
        roots = np.roots(delta)
        closest = np.min(np.abs(roots - 1j * r["frequency"]))
        assert closest <= 1e-5 * max(1.0, r["frequency"]), (c.name, closest)


@pytest.mark.parametrize("stem", ("paper-third-order", "paper-dc-motor"))
def test_display_bands_never_exceed_the_rigorous_peaks(stem, shipped_result):
    result = shipped_result(stem)
    for c in result.controllers:
        f, m = c.row["frequency_response"], c.row["margins"]
        if not f or not f["s"]:
            continue
        s_max, t_max = np.array(f["s"]["max"], float), np.array(f["t"]["max"], float)
        # the curves are rounded to 4 significant digits for display
        assert s_max.max() <= m["ms"]["bound"] * (1 + 1e-3), c.name
        assert t_max.max() <= m["mt"]["bound"] * (1 + 1e-3), c.name
        for band in ("s", "t"):
            lo, hi, nom = (np.array(f[band][k], float) for k in ("min", "max", "nominal"))
            assert np.all(lo <= nom * (1 + 1e-3)) and np.all(nom <= hi * (1 + 1e-3)), (c.name, band)
        rho = np.array([np.inf if x is None else x for x in f["zero_exclusion"]])
        assert rho.min() >= m["stability_radius"]["value"] * (1 - 1e-3), c.name


def test_a_refuted_loop_has_no_margins_and_a_radius_below_one(tmp_path):
    from reports.result.verification_json import verify_json
    from reports.run.verify import verify_study
    from reports.study.loader import load_study

    study = tmp_path / "refuted.toml"
    study.write_text(PID_STUDY.replace("kp = 3.0", "kp = 8.0"))
    rows = verify_json(verify_study(load_study(study), digital=None))["controllers"]
    row = rows[0]
    # kp = 8, ki = 1: δ = s⁴ + 9s³ + 26s² + 216s + 24 at the centre, Routh's first column 1, 9, 2, 108, 24: stable
    # at the centre (so ρ* > 0), and refuted over the ±20 % box by the certificate (so ρ* < 1)
    assert row["continuous"]["verdict"] == "counterexample"
    m = row["margins"]
    assert m["ms"]["value"] is None and not m["ms"]["bounded"] and "not certified" in m["ms"]["reason"]
    assert 0 < m["stability_radius"]["value"] < 1


@pytest.fixture(scope="module")
def written(tmp_path_factory, shipped_result):
    from reports.output.study_files import write_study

    out = tmp_path_factory.mktemp("robustness")
    return write_study(shipped_result("paper-third-order"), out), out


def test_text_html_and_pdf_show_every_linear_controllers_margins(written):
    from reports.cli.commands import study_text

    result, out = written
    linear = [c.name for c in result.controllers if c.row["margins"] is not None]
    text = study_text(result)
    assert text.count("margins (continuous-time loop, worst case over the box): Ms ") == len(linear)
    assert text.count("stability radius: ρ = ") == len(linear)
    html = (out / "report.html").read_text(encoding="utf-8")
    section = html[html.index('<section id="robustness">'):]
    section = section[:section.index("</section>")]
    for name in linear:
        assert f'<tr data-controller="{name}">' in section
    assert re.search(r'<svg id="fig-sensitivity"[^>]*aria-labelledby="fig-sensitivity-title"', section)
    assert re.search(r'<svg id="fig-zero-exclusion"[^>]*aria-labelledby', section)
    pdf = subprocess.run(["pdftotext", str(out / "report.pdf"), "-"], capture_output=True, text=True)
    if pdf.returncode != 0:
        pytest.skip("pdftotext not available")
    assert "Robustness margins" in pdf.stdout and "stability radius" in pdf.stdout


def test_the_dob_figure_is_a_band_for_every_controller(written):
    result, out = written
    html = (out / "report.html").read_text(encoding="utf-8")
    section = html[html.index('<section id="frequency">'):]
    section = section[:section.index("</section>")]
    assert "min/max over the whole plant box" in section and "holds for every controller" in section
    # the band's data are the worst-case peaks' own: |S_DOB| never above the rigorous peak
    for c in result.controllers:
        f, m = c.row["frequency_response"], c.row["margins"]
        if f and f["s_dob"]:
            assert max(f["s_dob"]["max"]) <= m["s_dob"]["bound"] * (1 + 1e-3)
            assert max(f["t_dob"]["max"]) <= m["t_dob"]["bound"] * (1 + 1e-3)


def test_the_margins_of_the_verify_command(tmp_path):
    """``dobsmc verify --json`` carries the ``margins`` object, as results.json does."""
    import contextlib
    import io
    import json

    from reports.cli.entry import main

    study = tmp_path / "pid.toml"
    study.write_text(PID_STUDY)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            code = main(["verify", str(study), "--json", "--no-digital-proof"])
        except SystemExit as e:
            code = e.code
    assert code in (0, 1)
    rows = json.loads(buf.getvalue())["controllers"]
    assert any(r["margins"] is not None for r in rows)
    for r in rows:
        if r["margins"] is not None:
            assert set(KEYS) <= set(r["margins"])
