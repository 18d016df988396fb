"""The digital loop's sample-time limits (``--max-sample-time``) in results.json and the reports.

One small study (the DC motor's M-SMC with the DOB at h = 0.1 ms, one
controller, no disturbance) runs through ``dobsmc study --max-sample-time``
and, as a second path, ``dobsmc verify --max-sample-time --json``; the two
must carry the same numbers. The smallest refuted ``h`` is also checked
against the hand formula of the layer's fast mode, and the report's cells
against results.json's numbers. With fake probe outcomes: the words (a
counterexample at one ``h``, never "unstable from"), the study's ``h``
taken from the verdict table and never decided again, and the sub-boxes
handed from probe to probe.
"""

from __future__ import annotations

import copy
import io
import json
import re
from fractions import Fraction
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
    assert limit["not_certified_below"] == [p["sample_time"] for p in limit["probes"] if p["proof"]
                                            and p["sample_time"] < limit["certified_h_max"] and not p["certified"]]
    assert limit["range"] == [probes[0], 0.1]
    assert "a counterexample at h = " in limit["reason"] and "unstable from" not in limit["reason"]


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


H0 = Fraction(1, 1000)


def _fake(monkeypatch, outcome):
    """Replace the probes by ``outcome(h) -> Verdict`` (h in seconds); return the calls ``(h, search, hints)``.

    A certified fake probe's leaves are ``("leaf at <h>",)``, so a test can see which probe's leaves the next
    one was handed.
    """
    calls = []

    def certify_digital(plant, law, h, *, search=True, hints=(), **_):
        h = Fraction(h)
        calls.append((h, search, tuple(hints)))
        verdict = outcome(float(h))
        if verdict is not Verdict.COUNTEREXAMPLE and not search:
            verdict = Verdict.NOT_CERTIFIED  # falsification alone never certifies
        sub = SimpleNamespace(leaves=(f"leaf at {float(h):.3g}",)) if search and verdict is not \
            Verdict.COUNTEREXAMPLE else None
        return SimpleNamespace(verdict=verdict, certified=verdict is Verdict.CERTIFIED, subdivision=sub)

    monkeypatch.setattr(search, "certify_digital", certify_digital)
    monkeypatch.setattr(search, "digital_law", lambda value, plant, lpf=None: object())
    return calls


def _decided(verdict: Verdict, h: Fraction = H0, proof: bool = True):
    """The verdict table's digital verdict at ``h`` (a row's ``digital``), with the leaves of its proof."""
    sub = SimpleNamespace(leaves=("leaf at the study's h",)) if proof else None
    return SimpleNamespace(verdict=verdict, certified=verdict is Verdict.CERTIFIED, sample_time=h, subdivision=sub)


CONTROLLER = SimpleNamespace(value=None, lpf=None)


def _search(decided, seconds=60.0):
    return search.max_sample_time(CONTROLLER, None, None, seed=0, sample_time=1e-3, decided=decided, seconds=seconds)


def _monotone(limit, cx):
    """Certified below ``limit``, a counterexample from ``cx``, not certified between."""
    return lambda h: (Verdict.CERTIFIED if h <= limit else Verdict.COUNTEREXAMPLE if h >= cx
                      else Verdict.NOT_CERTIFIED)


def test_the_study_h_is_never_decided_again(monkeypatch):
    # the fake would refute 1 ms; the verdict table certified it: the search takes the table's answer
    calls = _fake(monkeypatch, lambda h: Verdict.COUNTEREXAMPLE if h == 1e-3 or h >= 3e-3 else
                  Verdict.CERTIFIED if h <= 2.2e-3 else Verdict.NOT_CERTIFIED)
    limit = _search(_decided(Verdict.CERTIFIED))
    assert calls and all(h != H0 for h, _, _ in calls)
    first = limit.probes[[p.sample_time for p in limit.probes].index(H0)]
    assert first.from_verdict and first.certified and limit.certified_h_max >= 1e-3
    # a counterexample in the table: the smallest counterexample h is at most the study's h, not re-decided
    calls = _fake(monkeypatch, _monotone(4e-4, 2e-3))
    limit = _search(_decided(Verdict.COUNTEREXAMPLE, proof=False))
    assert all(h != H0 for h, _, _ in calls) and limit.counterexample_h_min <= 1e-3
    assert 4e-4 / 1.2 <= limit.certified_h_max <= 4e-4
    # a verdict of falsification alone is no answer at h: the search refuses it instead of deciding h itself
    with pytest.raises(ValueError, match="falsification alone"):
        _search(_decided(Verdict.NOT_CERTIFIED, proof=False))
    with pytest.raises(ValueError, match="decided"):
        search.max_sample_time(CONTROLLER, None, None, seed=0, sample_time=2e-3, decided=_decided(Verdict.CERTIFIED),
                               seconds=60.0)


def test_each_probe_starts_from_the_last_certified_probes_leaves(monkeypatch):
    calls = _fake(monkeypatch, _monotone(5e-3, 1.2e-2))
    limit = _search(_decided(Verdict.CERTIFIED))
    proofs = [(h, hints) for h, proof, hints in calls if proof]
    assert proofs[0] == (2 * H0, ("leaf at the study's h",))  # the verdict table's proof hints the first probe
    last = "leaf at the study's h"
    for h, hints in proofs:
        assert hints == (last,)  # the previous certified probe's leaves, not a failed one's
        if float(h) <= 5e-3:
            last = f"leaf at {float(h):.3g}"
    # climbs 2, 4, 8 ms (8 not certified), then bisects between 4 and 8 ms: within 2^(1/8) below 5 ms
    assert [float(h) for h, _ in proofs[:3]] == [2e-3, 4e-3, 8e-3]
    assert 5e-3 / 2 ** (1 / 8) <= limit.certified_h_max <= 5e-3
    assert limit.counterexample_h_min is not None and limit.counterexample_h_min >= 1.2e-2


def test_without_time_left_no_proof_runs_only_falsification(monkeypatch):
    calls = _fake(monkeypatch, _monotone(5e-3, 1.2e-2))
    limit = _search(_decided(Verdict.CERTIFIED), seconds=0.0)
    assert calls and not any(proof for _, proof, _ in calls)
    assert limit.certified_h_max == 1e-3 and limit.counterexample_h_min is not None


def _probes(*pairs):
    """Probes from ``(h in ms, verdict)``; the study's h is 1 ms."""
    return tuple(search.Probe(Fraction(str(h)) / 1000, v, from_verdict=h == 1) for h, v in pairs)


C, X, N = Verdict.CERTIFIED, Verdict.COUNTEREXAMPLE, Verdict.NOT_CERTIFIED


@pytest.mark.parametrize("pairs, every_smaller", [
    (((1, C), (2, C), (2.5, X)), True),       # every smaller h probed certified
    (((1, C), (2, N), (4, X)), False),        # 2 ms not certified: the counterexample is one h, no more
    (((0.5, N), (1, C), (2, X)), False),      # a smaller h not certified, below the certified ones
    (((0.25, N), (0.5, N), (1, X)), False),   # nothing certified, the table's counterexample at the study's h
])
def test_a_counterexample_is_said_at_one_h_never_from_it(pairs, every_smaller):
    text = search.limit_reason(_probes(*pairs), H0)
    low = min(h for h, v in pairs if v is X)
    assert f"a counterexample at h = {low:g} ms (the smallest h probed with one" in text
    assert "unstable from" not in text and "unstable for" not in text
    assert ("every h probed below it is certified" in text) is every_smaller


def test_the_words_name_what_was_not_certified_below_and_when_nothing_was_found():
    text = search.limit_reason(_probes((0.5, N), (1, C), (2, C), (4, N), (8, N)), H0)
    assert text.startswith("certified over the whole box up to h = 2 ms (also certified at 1 ms)")
    assert "not certified at 0.5 ms below it" in text
    assert "no counterexample found at any h probed (up to h = 8 ms)" in text
    text = search.limit_reason(_probes((0.5, N), (1, N)), H0)
    assert text.startswith("not certified over the whole box at any h probed (0.5, 1 ms)")


def test_the_bracket_agrees_with_the_verdict_at_the_study_h(monkeypatch):
    # the real path: verify_study decides the study's h with the whole-box proof, sample_time_limits brackets
    # it without deciding that h again (a spy on the real certify_digital)
    from reports.run.sample_time import sample_time_limits
    from reports.run.verify import verify_study
    from reports.study.loader import loads_study

    study = loads_study(MOTOR_MSMC)
    rows = verify_study(study, digital="certify")
    real, seen = search.certify_digital, []

    def spy(plant, law, h, **kw):
        seen.append((Fraction(h), len(kw.get("hints", ()))))
        return real(plant, law, h, **kw)

    monkeypatch.setattr(search, "certify_digital", spy)
    limits = sample_time_limits(study, rows, seconds=10.0)
    h = Fraction(1, 10000)
    assert seen and all(s != h for s, _ in seen)
    for r in rows:
        limit = limits[r.spec.name]
        at_h = next(p for p in limit.probes if p.sample_time == h)
        assert at_h.from_verdict and at_h.verdict is r.digital.verdict
        if r.digital.certified:
            assert limit.certified_h_max >= float(h)
            assert seen[0] == (2 * h, len(r.digital.subdivision.leaves))  # the table's proof hints the climb


def test_the_bisection_aims_at_a_fraction_of_the_counterexample_h(monkeypatch):
    # certified up to 1.15 ms, a counterexample from 1.4 ms. 2 ms refutes; falsification alone (cheap) then
    # refines it first: 1.41 ms refutes, 1.19 and 1.3 ms do not (not settled: no proof ran there). The proofs
    # bisect [1, 1.41] ms: 1.19 ms fails, then not the midpoint 1.09 ms but 0.81 × 1.41 = 1.14 ms (within 0.81
    # of the limit, which is at most 1.41 ms): certified; then 1.16 ms fails
    calls = _fake(monkeypatch, _monotone(1.15e-3, 1.4e-3))
    limit = _search(_decided(Verdict.CERTIFIED))
    assert [float(h) for h, proof, _ in calls if not proof] == [1.41e-3, 1.19e-3, 1.3e-3]
    assert [float(h) for h, proof, _ in calls if proof] == [2e-3, 1.19e-3, 1.14e-3, 1.16e-3]
    assert limit.certified_h_max == 1.14e-3 and limit.counterexample_h_min == 1.41e-3
    assert limit.not_certified_below == ()  # falsification alone below 1.14 ms would not count; none here


def test_the_study_budget_goes_to_the_costlier_proofs(monkeypatch):
    # shares in proportion to each verdict's proof time at the study's h, cheapest first; what the first leaves
    # (here all of it: the fake search is instant) goes to the next; a loop that is not searched gets none
    seen = {}

    def fake(controller, plant, dob, *, decided, seconds, **_):
        seen[decided.name] = seconds
        return decided.name

    monkeypatch.setattr(search, "max_sample_time", fake)
    row = lambda name, law, proof: SimpleNamespace(  # noqa: E731
        spec=SimpleNamespace(name=name, dob=False), controller=None,
        digital=SimpleNamespace(name=name, law=law, timings={"proof": proof} if proof else {}))
    rows = (row("costly", object(), 6.0), row("not linear", None, None), row("cheap", object(), 1.0))
    study = SimpleNamespace(plant=SimpleNamespace(family=None), verification=SimpleNamespace(seed=0),
                            simulation=SimpleNamespace(sample_time=1e-3))
    out = search.sample_time_limits(study, rows, observer=object(), seconds=8.0)
    assert list(out) == ["costly", "not linear", "cheap"]  # the rows' order, whatever the search's
    # weights 6 and 2 (1 s is raised to MIN_SHARE_WEIGHT = 2 s): the cheap one's share is 8 × 2/8
    assert search.MIN_SHARE_WEIGHT == 2.0
    assert seen["not linear"] == 0.0 and seen["cheap"] == pytest.approx(2.0, abs=0.01)
    assert seen["costly"] == pytest.approx(8.0, abs=0.05)
