"""The digital loop's sample-time limits (``--max-sample-time``) in results.json and the reports.

One small study (the DC motor's M-SMC with the DOB at h = 0.1 ms, one
controller, no disturbance) runs through ``dobsmc study --max-sample-time``
and, as a second path, ``dobsmc verify --max-sample-time --json``; the two
must carry the same numbers. The smallest refuted ``h`` is also checked
against the hand formula of the layer's fast mode, the search's bisections
against a stub oracle whose answer is known (monotone and not monotone in
``h``), and the report's cells against results.json's numbers.
"""

from __future__ import annotations

import copy
import io
import json
import re
from types import SimpleNamespace

import jsonschema
import pytest
from typer.testing import CliRunner

from reports import results_schema
from reports.cli import app
from reports.render.content import report_content
from reports.render.html import html_from_folder
from reports.result.study_result import StudyResult
from reports.run import sample_time as search
from verify.verdict import Verdict

runner = CliRunner()

# spelled out, not shared: each test file writes the study it is about (here the motor's M-SMC at 0.1 ms)
MOTOR_MSMC = '''
name = "DC motor M-SMC, digital"
[plant]
num = [0.6]
den = [0.00676, 0.1622, 0.36]
tolerance = 0.20
[dob]
q_order = 2
q_tau = 0.01
[[controller]]
type = "msmc"
c = 5.0
k = 2.0
epsilon = 0.05
[simulation]
horizon = 0.5
sample_time = 0.0001
'''


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``dobsmc study --max-sample-time`` (its folder) and ``dobsmc verify --max-sample-time --json`` (its rows)."""
    root = tmp_path_factory.mktemp("sample-time")
    study = root / "motor.toml"
    study.write_text(MOTOR_MSMC)
    out = root / "study"
    done = runner.invoke(app, ["study", str(study), "--max-sample-time", "--json", "--out", str(out)])
    assert done.exit_code in (0, 1), done.output
    verified = runner.invoke(app, ["verify", str(study), "--max-sample-time", "--json", "--out", str(root / "v")])
    assert verified.exit_code in (0, 1), verified.output
    return out, {r["name"]: r for r in json.loads(verified.stdout)["controllers"]}


def _limits(rows):
    return {r["name"]: r["digital"]["max_sample_time"] for r in rows}


def test_results_json_validates_and_carries_what_verify_prints(runs):
    out, verify_rows = runs
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(results_schema()).validate(data)
    limits = _limits(data["verification"]["controllers"])
    assert limits == _limits(verify_rows.values())  # a second path: dobsmc verify on the same study
    limit = limits["M-SMC"]
    # independent: inside the layer the fast mode is z ≈ 1 − (K/φ)·b·h, K/φ = k/ε = 40 and b up to
    # 0.72/0.005408 (the box's largest gain over its smallest leading coefficient): unstable from
    # h ≈ 2/((K/φ)·b_max) ≈ 0.38 ms
    h_pred = 2 / (40 * 0.72 / 0.005408)
    assert limit["counterexample_h_min"] == pytest.approx(h_pred, rel=0.1)
    assert limit["certified_h_max"] < limit["counterexample_h_min"]
    probes = [p["sample_time"] for p in limit["probes"]]
    assert probes == sorted(probes) and limit["certified_h_max"] in probes
    assert limit["not_certified_below"] == [p["sample_time"] for p in limit["probes"]
                                            if p["sample_time"] < limit["certified_h_max"] and not p["certified"]]
    assert limit["range"] == [1e-5, 0.1]


def test_old_results_without_the_limits_stay_valid_and_render_without_the_table(runs):
    out, _ = runs
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    old = copy.deepcopy(data)
    for row in old["verification"]["controllers"]:
        del row["digital"]["max_sample_time"]
    jsonschema.Draft202012Validator(results_schema()).validate(old)
    assert report_content(StudyResult.from_json(old)).verdicts.sample_times is None
    assert report_content(StudyResult.from_json(data)).verdicts.sample_times is not None


def _ms(h: float) -> str:
    return f"{h * 1000:.3g}"


def test_html_report_shows_both_sample_times_in_ms(runs):
    out, verify_rows = runs
    limit = _limits(verify_rows.values())["M-SMC"]
    for html in ((out / "report.html").read_text(encoding="utf-8"), html_from_folder(out)):
        table = html[html.index('id="sample-time-table"'):]
        table = table[:table.index("</table>")]
        head = re.sub(r"<[^>]+>", "", table[:table.index("</thead>")])
        assert "largest certified h [ms]" in head and "smallest counterexample h [ms]" in head
        assert "at the study's h = 0.1 ms" in head
        row = re.search(r'<tr data-controller="M-SMC">(.*?)</tr>', table, re.S).group(1)
        cells = [re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", row, re.S)]
        assert cells[:3] == ["M-SMC", _ms(limit["certified_h_max"]), _ms(limit["counterexample_h_min"])]
        probed = {p["sample_time"]: p["certified"] for p in limit["probes"]}
        assert cells[3] == ("certified (whole-box test)" if probed[1e-4] else "not certified (whole-box test)")
        text = " ".join(re.sub(r"<[^>]+>", " ", html).split())
        assert "largest sample time at which the sound whole-box test certified the digital loop" in text
        assert "has an unstable digital loop (a pole with |z| ≥ 1)" in text


def test_pdf_report_shows_both_sample_times_in_ms(runs):
    pypdf = pytest.importorskip("pypdf")
    out, verify_rows = runs
    limit = _limits(verify_rows.values())["M-SMC"]
    pages = [p.extract_text() for p in pypdf.PdfReader(io.BytesIO((out / "report.pdf").read_bytes())).pages]
    text = " ".join(" ".join(pages[1:]).split())
    section = text[text.index("Sample time of the digital loop"):]
    assert "largest certified h [ms]" in section and "smallest counterexample h [ms]" in section
    row = re.search(r"at the study's h = 0\.1 ms note M-SMC (\S+) (\S+) ", section)
    assert row.groups() == (_ms(limit["certified_h_max"]), _ms(limit["counterexample_h_min"]))
    assert "|z| ≥ 1" in section


def _stub(monkeypatch, certified, unstable):
    """Replace the search's decisions by a known oracle: certified(h), unstable(h) (h in seconds)."""
    def certify_digital(plant, law, h, *, search=True, **_):
        h = float(h)
        if unstable(h):
            return SimpleNamespace(verdict=Verdict.COUNTEREXAMPLE, certified=False)
        ok = search and certified(h)
        return SimpleNamespace(verdict=Verdict.CERTIFIED if ok else Verdict.NOT_CERTIFIED, certified=ok)

    monkeypatch.setattr(search, "certify_digital", certify_digital)
    monkeypatch.setattr(search, "digital_law", lambda value, plant, lpf=None: object())
    return SimpleNamespace(value=None, lpf=None)


def test_search_names_the_smaller_h_it_did_not_certify(monkeypatch):
    # certified only on [0.2 ms, 1 ms] (a test whose numerics fail below 0.2 ms), unstable from 3 ms
    controller = _stub(monkeypatch, lambda h: 2e-4 <= h <= 1e-3, lambda h: h >= 3e-3)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3)
    # the scan's grid ratio is 1e4^(1/24) ≈ 1.47; 5 bisections in log leave 1.47^(1/32) ≈ 1.012, 3 digits kept
    assert 3e-3 <= limit.counterexample_h_min <= 3e-3 * 1.013
    assert limit.certified_h_max == 1e-3  # every h above 1 ms fails: the bisection stays at the study's h
    probes = dict(limit.probes)
    assert probes[3.33e-4] is True and probes[1e-4] is False and probes[1e-5] is False
    assert limit.not_certified_below == (1e-5, 1e-4)
    assert "not certified at 0.01, 0.1 ms below it" in limit.reason and "not monotone in h" in limit.reason
    row = {"name": "X", "type": "pid", "certified": True, "verdict": "certified", "method": None, "reason": "",
           "scope": "global", "counterexample": None,
           "digital": {"scope": "digital loop at h = 1 ms", "sample_time": 1e-3, "verdict": "not_certified",
                       "reason": "", "max_sample_time": limit.json()}}
    result = SimpleNamespace(controllers=[SimpleNamespace(name="X", row=row)])
    from reports.render.content.verdicts import _sample_times

    table = _sample_times(result)
    assert table.rows[0].certified_h_max == "1" and table.rows[0].at_study_h == "certified (whole-box test)"
    assert table.rows[0].note.startswith("not certified at 0.01, 0.1 ms, below the largest certified h")
    assert "--no-digital-proof" in table.footnote  # the verdict at h was falsification alone: the proof skipped


def test_search_on_a_monotone_oracle_brackets_its_limit(monkeypatch):
    controller = _stub(monkeypatch, lambda h: h <= 5e-4, lambda h: h >= 3e-3)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3)
    # starts at 1 ms, 1.5 ms, 0.75 ms (not certified), 0.3 ms (certified), then 5 log-bisections towards 3 ms:
    # the result lies within a factor 10^(1/32) ≈ 1.075 below 0.5 ms
    assert 5e-4 / 1.08 <= limit.certified_h_max <= 5e-4
    assert limit.not_certified_below == () and "certified too at every h probed below it" in limit.reason
    assert all(ok == (h <= 5e-4) for h, ok in limit.probes)


def _decided(verdict: Verdict, h: float, searched: bool):
    """A study's digital verdict at ``h`` as the verification row carries it."""
    from design.plant.polynomial import exact

    return SimpleNamespace(verdict=verdict, certified=verdict is Verdict.CERTIFIED, sample_time=exact(h),
                           sampled_data=object() if searched else None)


def test_the_study_h_takes_the_verdicts_whole_box_answer(monkeypatch):
    # the search's own settings would not certify 1 ms (certified only below 0.5 ms); the study's verdict,
    # with its own settings, did: the bracket must say what the verdict table says at 1 ms
    controller = _stub(monkeypatch, lambda h: h <= 5e-4, lambda h: h >= 3e-3)
    decided = _decided(Verdict.CERTIFIED, 1e-3, searched=True)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3, decided=decided)
    assert dict(limit.probes)[1e-3] is True and limit.certified_h_max >= 1e-3
    refused = _decided(Verdict.NOT_CERTIFIED, 1e-3, searched=True)
    controller = _stub(monkeypatch, lambda h: h <= 2e-3, lambda h: h >= 3e-3)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3, decided=refused)
    assert dict(limit.probes)[1e-3] is False
    # a falsification-only verdict decides no sound-test probe: the search runs it
    fals = _decided(Verdict.NOT_CERTIFIED, 1e-3, searched=False)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3, decided=fals)
    assert dict(limit.probes)[1e-3] is True
    with pytest.raises(ValueError, match="decided"):
        search.max_sample_time(controller, None, None, seed=0, sample_time=2e-3, decided=fals)


def test_a_counterexample_at_the_study_h_bounds_the_smallest_refuted_h(monkeypatch):
    # the search's falsification finds nothing below 3 ms; the study's verdict has a counterexample at 1 ms
    controller = _stub(monkeypatch, lambda h: h <= 5e-4, lambda h: h >= 3e-3)
    decided = _decided(Verdict.COUNTEREXAMPLE, 1e-3, searched=False)
    limit = search.max_sample_time(controller, None, None, seed=0, sample_time=1e-3, decided=decided)
    assert limit.counterexample_h_min == 1e-3 and "the digital verdict's counterexample" in limit.reason
    assert 1e-3 not in dict(limit.probes) and limit.certified_h_max < 1e-3


def test_the_bracket_agrees_with_the_verdict_at_the_study_h():
    # the real path: verify_study decides the study's h with the whole-box search, sample_time_limits brackets it
    from reports.run.sample_time import sample_time_limits
    from reports.run.verify import verify_study
    from reports.study.loader import loads_study

    study = loads_study(MOTOR_MSMC)
    rows = verify_study(study, digital="certify")
    limits = sample_time_limits(study, rows)
    h = study.simulation.sample_time
    for r in rows:
        limit = limits[r.spec.name]
        assert r.digital.sampled_data is not None  # the verdict ran the sound test at h
        assert dict(limit.probes)[h] == r.digital.certified
        if r.digital.certified:
            assert limit.certified_h_max >= h
