"""One meaning of "certified": both loops proven — the continuous-time loop and the digital loop at h.

The digital loop's whole-box proof is replaced here by a stand-in
(:func:`proof_stand_in`) that runs the real falsification and then answers
the verdict a test names, per controller: the paths through the status, the
exit codes, the JSON and the report are tested independently of the prover
(which is slow today and being replaced). The continuous-time verdicts are
the real ones: the PID below stabilizes every plant of the ±20 % box of
24/(s³ + 9s² + 26s + 24) (tests/reports/test_verify_cli.py certifies the
same loop), so every continuous-time loop here is certified, and the status
follows from the digital verdict the stand-in gives — CERTIFIED → certified,
NOT_CERTIFIED → continuous_only, COUNTEREXAMPLE → counterexample.
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from fractions import Fraction

import jsonschema
from typer.testing import CliRunner

import reports.run.verify as verify_runner
from design.plant.transfer import TransferFunction
from reports import results_schema
from reports.cli import app
from reports.run.synth import study_certifier
from reports.run.verify import Status, verify_study
from reports.study import loads_study
from reports.study.builder import build_study
from verify.digital.falsify import DigitalCounterexample
from verify.verdict import Verdict

runner = CliRunner()

# spelled out, not shared: two PIDs on the third-order box, no DOB (fast); "proven" is the faster one
TWO_PIDS = '''
name = "two PIDs"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
[[controller]]
type = "pid"
name = "proven"
kp = 2.0
ki = 1.5
kd = 0.3
dob = false
[[controller]]
type = "pid"
name = "tested"
kp = 1.0
ki = 0.5
kd = 0.1
dob = false
[[disturbance]]
type = "step"
amplitude = 0.5
start = 1.0
[simulation]
horizon = 2.0
'''

ONE_PID = TWO_PIDS[:TWO_PIDS.index('[[controller]]\ntype = "pid"\nname = "tested"')] + \
    TWO_PIDS[TWO_PIDS.index("[[disturbance]]"):]


def proof_stand_in(monkeypatch, verdicts: dict[str, Verdict]) -> list[bool]:
    """Replace the whole-box digital proof: the real falsification, then ``verdicts[name]`` when searched.

    Returns the ``search`` argument of every call (to check what was asked).
    """
    real = verify_runner.certify_digital
    searched: list[bool] = []

    def certify_digital(plant, law, h, *, search=True, name="", **kwargs):
        searched.append(search)
        d = real(plant, law, h, search=False, name=name, **kwargs)
        if not search or d.verdict is Verdict.COUNTEREXAMPLE:
            return d
        v = verdicts[name]
        return replace(d, verdict=v, reason=f"{d.scope} {v.value.replace('_', ' ')}: stand-in for the proof")

    monkeypatch.setattr(verify_runner, "certify_digital", certify_digital)
    return searched


def write(tmp_path, text):
    path = tmp_path / "study.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_digital_not_proven_is_continuous_only_and_not_certified(monkeypatch):
    searched = proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED, "tested": Verdict.NOT_CERTIFIED})
    proven, tested = verify_study(loads_study(TWO_PIDS))
    assert searched == [True, True]  # the proof is searched by default
    assert proven.continuous_verdict is Verdict.CERTIFIED and tested.continuous_verdict is Verdict.CERTIFIED
    assert proven.status is Status.CERTIFIED and proven.certified and proven.verdict is Verdict.CERTIFIED
    assert tested.status is Status.CONTINUOUS_ONLY
    assert tested.certified is False and tested.verdict is Verdict.NOT_CERTIFIED
    assert tested.status_text == "continuous-time loop certified; digital loop at h = 1 ms tested, not proven"
    assert "to prove it:" in tested.why and "proof was searched and did not succeed" in tested.why


def test_a_digital_counterexample_stays_a_counterexample(monkeypatch):
    proof_stand_in(monkeypatch, {"proven": Verdict.COUNTEREXAMPLE, "tested": Verdict.CERTIFIED})
    proven, _ = verify_study(loads_study(TWO_PIDS))
    assert proven.status is Status.COUNTEREXAMPLE and proven.verdict is Verdict.COUNTEREXAMPLE
    assert not proven.certified


def test_no_digital_decision_is_continuous_only():
    (r,) = verify_study(loads_study(ONE_PID), digital=None)
    assert r.continuous_verdict is Verdict.CERTIFIED and r.status is Status.CONTINUOUS_ONLY and not r.certified


def test_verify_exit_0_only_when_both_loops_are_proven(monkeypatch, tmp_path):
    proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED, "tested": Verdict.NOT_CERTIFIED})
    one = runner.invoke(app, ["verify", str(write(tmp_path, ONE_PID)), "--json", "--out", str(tmp_path / "a")])
    assert one.exit_code == 0, one.output
    (row,) = json.loads(one.stdout)["controllers"]
    assert (row["certified"], row["status"], row["verdict"], row["digital_proof"]) == \
        (True, "certified", "certified", "searched")
    two = runner.invoke(app, ["verify", str(write(tmp_path, TWO_PIDS)), "--json", "--out", str(tmp_path / "b")])
    assert two.exit_code == 1, two.output
    rows = {r["name"]: r for r in json.loads(two.stdout)["controllers"]}
    assert rows["proven"]["status"] == "certified"
    tested = rows["tested"]
    assert (tested["certified"], tested["status"], tested["verdict"]) == (False, "continuous_only", "not_certified")
    assert tested["continuous"]["certified"] is True and tested["digital"]["verdict"] == "not_certified"
    text = runner.invoke(app, ["verify", str(write(tmp_path, TWO_PIDS)), "--out", str(tmp_path / "c")])
    assert text.exit_code == 1
    assert "tested (pid): continuous-time loop certified; digital loop at h = 1 ms tested, not proven" in text.stdout


def test_the_digital_certificate_flag_is_the_default(monkeypatch, tmp_path):
    searched = proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED})
    path = write(tmp_path, ONE_PID)
    result = runner.invoke(app, ["verify", str(path), "--digital-certificate", "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    assert searched == [True]
    both = runner.invoke(app, ["verify", str(path), "--digital-certificate", "--no-digital-proof"])
    assert both.exit_code == 2 and "--no-digital-proof" in both.stderr


def test_the_skip_flag_is_named_in_text_and_json(monkeypatch, tmp_path):
    searched = proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED})  # never asked: the proof is skipped
    path = write(tmp_path, ONE_PID)
    as_json = runner.invoke(app, ["verify", str(path), "--no-digital-proof", "--json", "--out", str(tmp_path / "a")])
    assert as_json.exit_code == 1, as_json.output  # tested, not proven: not certified
    assert searched == [False]
    (row,) = json.loads(as_json.stdout)["controllers"]
    assert (row["certified"], row["status"], row["digital_proof"]) == (False, "continuous_only", "skipped")
    assert "digital proof skipped (--no-digital-proof)" in row["status_text"]
    assert "--no-digital-proof" in row["reason"] and "--no-digital-proof" in row["digital"]["reason"]
    text = runner.invoke(app, ["verify", str(path), "--no-digital-proof", "--out", str(tmp_path / "b")])
    assert text.exit_code == 1
    assert "digital proof skipped (--no-digital-proof): digital loop at h = 1 ms tested, not proven" in text.stdout
    assert "to prove it: run without --no-digital-proof" in text.stdout


def _verdict_rows(html: str) -> dict[str, str]:
    table = html[html.index('id="verdict-table"'):]
    table = table[: table.index("</table>")]
    return dict(re.findall(r'<tr data-controller="([^"]+)">(.*?)</tr>', table, flags=re.S))


def test_study_continuous_only_is_exit_1_not_green_but_ranked(monkeypatch, tmp_path):
    # not proven is not refuted: the continuous-only controller is ranked (reports.result.ranking), never green
    proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED, "tested": Verdict.NOT_CERTIFIED})
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", str(write(tmp_path, TWO_PIDS)), "--out", str(out)])
    assert result.exit_code == 1, result.output
    results = json.loads((out / "results.json").read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(results_schema()).validate(results)
    rows = {r["name"]: r for r in results["verification"]["controllers"]}
    assert rows["proven"]["status"] == "certified" and rows["tested"]["status"] == "continuous_only"
    html = _verdict_rows((out / "report.html").read_text(encoding="utf-8"))
    assert '<td class="yes" data-status="certified">certified</td>' in html["proven"]
    assert 'class="yes"' not in html["tested"] and 'data-status="continuous_only"' in html["tested"]
    sim = results["simulation"]
    assert sim["not_ranked"] == {}
    # each marked cell is the smaller of the two worst cases (recomputed from the records), and the JSON names it
    (w_proven,), (w_tested,) = ([w for w in sim["worst_case"] if w["controller"] == n] for n in ("proven", "tested"))
    for key in ("itae", "iae", "peak_u", "tv_u"):
        smaller = "proven" if w_proven[key] <= w_tested[key] else "tested"
        assert sim["best"][key] == smaller, key
        assert re.search(rf'<td class="num best" data-key="{key}">', html[smaller]), key


def test_study_with_both_loops_proven_is_exit_0(monkeypatch, tmp_path):
    proof_stand_in(monkeypatch, {"proven": Verdict.CERTIFIED})
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", str(write(tmp_path, ONE_PID)), "--json", "--out", str(out)])
    assert result.exit_code == 0, result.output
    (row,) = json.loads(result.stdout)["verification"]["controllers"]
    assert row["certified"] is True and row["status"] == "certified"


def test_study_skip_flag_is_named_in_the_report(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", str(write(tmp_path, ONE_PID)), "--no-digital-proof", "--out", str(out)])
    assert result.exit_code == 1, result.output
    assert "digital proof skipped (--no-digital-proof)" in result.stdout
    html = _verdict_rows((out / "report.html").read_text(encoding="utf-8"))
    assert "digital proof skipped (--no-digital-proof)" in html["proven"] and "best" not in html["proven"]


def _fake_digital_counterexample(monkeypatch, plant: tuple[tuple, tuple], times: int) -> list[bool]:
    """The first ``times`` digital decisions answer a counterexample at ``plant``; later ones CERTIFIED."""
    real = verify_runner.certify_digital
    calls: list[bool] = []

    def certify_digital(family, law, h, *, search=True, name="", **kwargs):
        calls.append(search)
        d = real(family, law, h, search=False, name=name, **kwargs)
        if len(calls) <= times:
            cx = DigitalCounterexample(tuple(Fraction(x) for x in plant[0]), tuple(Fraction(x) for x in plant[1]),
                                       "stand-in", 1.5, complex(1.5, 0), d.sample_time)
            return replace(d, verdict=Verdict.COUNTEREXAMPLE, reason="stand-in digital counterexample",
                           falsification=replace(d.falsification, counterexample=cx))
        if not search:
            return d
        return replace(d, verdict=Verdict.CERTIFIED, reason=f"{d.scope} certified: stand-in")

    monkeypatch.setattr(verify_runner, "certify_digital", certify_digital)
    return calls


#: A plant inside the ±20 % box, none of its vertices (so not a scenario already).
BOX_PLANT = (("26",), ("1.1", "8", "25", "22"))

SYNTH = ONE_PID.replace('kp = 2.0\nki = 1.5\nkd = 0.3\n', 'bounds = { kp = [0, 20], ki = [0, 20], kd = [0, 5] }\n') \
    + "[synthesis]\nsample_time = 0.01\nlimits = { ms_max = 1000.0 }\n"
# the peak-sensitivity limit (2 by default for a PID) out of the way: these tests are about the digital loop's
# counterexample, which the certifier asks for after the peaks (the hand-tuned PID's worst-case Ms is above 2)


def test_the_certifier_hands_back_a_digital_counterexample_plant(monkeypatch):
    calls = _fake_digital_counterexample(monkeypatch, BOX_PLANT, times=1)
    study = loads_study(SYNTH)
    values = build_study(study)
    certify = study_certifier(study, values, 0)
    value = values.controllers[0].value.with_gains({"kp": 2, "ki": 1.5, "kd": 0.3})  # continuous loop certified
    verdict = certify(value)
    assert verdict.certified is False and verdict.counterexample is not None
    assert verdict.counterexample == TransferFunction(tuple(Fraction(x) for x in BOX_PLANT[0]),
                                                      tuple(Fraction(x) for x in BOX_PLANT[1]))
    assert calls == [True]  # the proof is asked for by default


def test_a_digital_counterexample_joins_the_synthesis_scenarios(monkeypatch):
    from design.synthesis import SynthesisOptions, synthesize
    from reports.run.synth import synthesis_problem

    _fake_digital_counterexample(monkeypatch, BOX_PLANT, times=1)
    study = loads_study(SYNTH)
    values = build_study(study)
    result = synthesize(synthesis_problem(study, values, 0), certifier=study_certifier(study, values, 0),
                        options=SynthesisOptions(starts=1, max_rounds=3, simulate=False))
    assert len(result.rounds) >= 2, [r.reason for r in result.rounds]
    first, second = result.rounds[:2]
    assert first.certified is False and first.counterexample is not None
    assert [float(x) for x in first.counterexample.den.coeffs] == [float(x) for x in BOX_PLANT[1]]
    assert second.scenarios > first.scenarios  # the plant joined the scenarios
    added = [s for s in result.scenario_costs if s.source == "counterexample"]
    assert added and all([float(x) for x in s.plant.den.coeffs] == [1.1, 8.0, 25.0, 22.0] for s in added)


def test_synth_without_the_digital_proof_certifies_nothing(monkeypatch):
    calls = _fake_digital_counterexample(monkeypatch, BOX_PLANT, times=0)
    study = loads_study(SYNTH)
    values = build_study(study)
    certify = study_certifier(study, values, 0, digital_proof=False)
    verdict = certify(values.controllers[0].value.with_gains({"kp": 2, "ki": 1.5, "kd": 0.3}))
    assert calls == [False]
    assert verdict.certified is False and verdict.counterexample is None
    assert "--no-digital-proof" in verdict.reason
