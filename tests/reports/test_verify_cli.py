"""``dobsmc verify`` and ``dobsmc check`` (reports.run.verify through reports.cli).

Expected verdicts are independent of the code under test: the constructed
family's crossing was confirmed with numpy roots (tests/verify/test_segments.py);
counterexamples are re-checked here with numpy roots and the box bounds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from reports.cli import app

ROOT = Path(__file__).resolve().parents[2]
THIRD_ORDER = ROOT / "examples" / "paper-third-order.toml"
runner = CliRunner()

FOOLING = '''
name = "vertices fool"
[plant]
num_bounds = [[4.8, 11.2], [0.8, 3.2]]
den_bounds = [[1, 1], [2.4, 5.6], [4, 16], [1.6, 2.4]]
[[controller]]
type = "tf"
name = "lag"
num = [1, 1, 6]
den = [1, 1, 9, 3]
'''

# spelled out, not shared: each test file writes the study it is about (here the third-order box, two PIDs)
STABLE = '''
name = "stable"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
[dob]
q_order = 3
q_tau = 0.02
[[controller]]
type = "pid"
kp = 2.0
ki = 1.5
kd = 0.3
[[controller]]
type = "pid"
name = "PID no DOB, LPF"
kp = 2.0
ki = 1.5
kd = 0.3
lpf_tau = 0.01
dob = false
'''

BAD = {
    "unbuildable_dob": ('name = "t"\n[plant]\nnum = [24.0]\nden = [1.0, 9.0, 26.0, 24.0]\ntolerance = 0.2\n'
                        '[dob]\nq_order = 3\nq_tau = 0.02\nq_relative_degree = 1\n'
                        '[[controller]]\ntype = "pid"\nkp = 1.0\nki = 1.0\nkd = 0.0\n', "dob.q_relative_degree"),
    "degree_drops": ('name = "t"\n[plant]\nnum_bounds = [[-2, -0.5], [1, 1]]\nden_bounds = [[1, 1], [1, 2]]\n'
                     '[[controller]]\ntype = "tf"\nnum = [1.0]\nden = [1.0]\n', "controller[0]"),
    "unknown_key": ('name = "t"\n[plant]\nnum = [1.0]\nden = [1.0, 1.0]\ntolerance = 0.1\n'
                    '[[controller]]\ntype = "pid"\nkp = 1.0\ngain = 2\n', "controller[0].gain"),
    "nan": ('name = "t"\n[plant]\nnum = [1.0]\nden = [1.0, nan]\ntolerance = 0.1\n'
            '[[controller]]\ntype = "pid"\nkp = 1.0\n', "plant.den"),
}


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_third_order_example_json(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["verify", str(THIRD_ORDER), "--json", "--no-digital-proof", "--out", str(out)])
    assert result.exit_code == 1, result.stderr  # the plain SMC has no linear loop: not certified
    data = json.loads(result.stdout)
    rows = {r["name"]: r for r in data["controllers"]}
    assert set(rows) == set([
        "PID", "SMC", "M-SMC", "PID-SMC", "PID, no DOB", "PID + LPF", "M-SMC, no DOB", "M-SMC + LPF",
        "SMC, no DOB", "SMC + LPF", "PID-SMC, no DOB", "PID-SMC + LPF"])
    for name in ("PID", "M-SMC", "PID-SMC"):  # the digital proof skipped: the continuous-time loop alone is certified
        assert rows[name]["continuous"]["certified"] is True and rows[name]["counterexample"] is None
        assert rows[name]["certified"] is False and rows[name]["status"] == "continuous_only"
        assert "generalized Kharitonov" in rows[name]["method"]
    assert rows["SMC"]["certified"] is False and "not a linear loop" in rows["SMC"]["reason"]
    assert (out / "certificate.json").exists()
    check = runner.invoke(app, ["check", str(out / "certificate.json")])
    assert check.exit_code == 0 and "valid" in check.stdout


def test_stable_study_exit_0_and_check(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["verify", str(write(tmp_path, STABLE)), "--out", str(out)])
    assert result.exit_code == 0, result.stdout + result.stderr
    assert result.stdout.count("certified") >= 2
    doc = json.loads((out / "certificate.json").read_text())
    assert [c["name"] for c in doc["certificates"]] == ["PID", "PID no DOB, LPF"]
    assert doc["certificates"][0]["inputs"]["dob"] is not None and doc["certificates"][1]["inputs"]["dob"] is None
    check = runner.invoke(app, ["check", str(out / "certificate.json"), "--json"])
    assert check.exit_code == 0 and json.loads(check.stdout)["valid"] is True


def test_counterexample_where_vertices_pass(tmp_path):
    result = runner.invoke(app, ["verify", str(write(tmp_path, FOOLING)), "--json", "--no-digital-proof"])
    assert result.exit_code == 1
    row = json.loads(result.stdout)["controllers"][0]
    assert row["certified"] is False and row["verdict"] == "counterexample"
    assert row["vertices_alone_pass"] is True
    cx = row["counterexample"]
    lo_n, hi_n = np.array([4.8, 0.8]), np.array([11.2, 3.2])
    lo_d, hi_d = np.array([1, 2.4, 4, 1.6]), np.array([1, 5.6, 16, 2.4])
    assert np.all(lo_n <= cx["num"]) and np.all(np.array(cx["num"]) <= hi_n)
    assert np.all(lo_d <= cx["den"]) and np.all(np.array(cx["den"]) <= hi_d)
    delta = np.polyadd(np.polymul([1, 1, 9, 3], cx["den"]), np.polymul([1, 1, 6], cx["num"]))
    roots = np.roots(delta)
    assert np.max(roots.real) > 0 and cx["root"][0] >= 0
    assert np.min(np.abs(roots - complex(*cx["root"]))) < 1e-6
    text = runner.invoke(app, ["verify", str(write(tmp_path, FOOLING)), "--no-digital-proof"])
    assert "checking vertices alone would have passed" in text.stdout


def test_gains_left_out_are_reported_not_certified(tmp_path):
    text = FOOLING.replace('type = "tf"\nname = "lag"\nnum = [1, 1, 6]\nden = [1, 1, 9, 3]', 'type = "pid"\nkp = 1.0')
    result = runner.invoke(app, ["verify", str(write(tmp_path, text)), "--json", "--no-digital-proof"])
    assert result.exit_code == 1
    row = json.loads(result.stdout)["controllers"][0]
    assert row["certified"] is False and row["method"] is None
    assert row["continuous"]["reason"] == "gains not given" and "gains not given" in row["digital"]["reason"]


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_exit_2_one_line_no_certificate(tmp_path, case):
    text, key = BAD[case]
    out = tmp_path / "out"
    result = runner.invoke(app, ["verify", str(write(tmp_path, text)), "--json", "--no-digital-proof", "--out", str(out)])
    assert result.exit_code == 2, result.stdout
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and key in lines[0], lines
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert not (out / "certificate.json").exists()


def test_check_tampered_is_exit_1_and_unreadable_is_exit_2(tmp_path):
    out = tmp_path / "out"
    assert runner.invoke(app, ["verify", str(write(tmp_path, FOOLING)), "--no-digital-proof", "--out", str(out)]).exit_code == 1
    path = out / "certificate.json"
    doc = json.loads(path.read_text())
    doc["certificates"][0]["counterexample"]["root"][1] += 1e-9
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(doc))
    result = runner.invoke(app, ["check", str(tampered)])
    assert result.exit_code == 1 and "INVALID" in result.stdout
    assert runner.invoke(app, ["check", str(tmp_path / "missing.json")]).exit_code == 2
    junk = write(tmp_path, "{not json", "junk.json")
    assert runner.invoke(app, ["check", str(junk)]).exit_code == 2


def test_lyapunov_option_records_an_exact_p(tmp_path):
    text = ('name = "lyap"\n[plant]\nnum_bounds = [[1, 2]]\nden_bounds = [[1, 1], [2, 3], [1, 2]]\n'
            '[[controller]]\ntype = "pid"\nkp = 2.0\nki = 1.0\nkd = 0.0\n')
    out = tmp_path / "out"
    result = runner.invoke(app, ["verify", str(write(tmp_path, text)), "--json", "--lyapunov", "--out", str(out)])
    assert result.exit_code == 0, result.stderr
    row = json.loads(result.stdout)["controllers"][0]
    assert row["certified"] is True and row["lyapunov"] == "certified"
    entry = json.loads((out / "certificate.json").read_text())["certificates"][0]
    assert entry["lyapunov"]["P"] is not None and entry["inputs"]["lmi_margin"] == "1/1000000"
    assert runner.invoke(app, ["check", str(out / "certificate.json")]).exit_code == 0


SMC_MOTOR = ROOT / "examples" / "paper-smc-motor.toml"


def test_plain_smc_with_declared_region_is_certified_by_its_reaching_condition():
    # The needed gain 3.78226 of 88.76/(s^2+24s+53.25) ±10 % is derived by hand in
    # tests/verify/test_reaching.py; the example gives K = 4 >= 3.78226.
    out = runner.invoke(app, ["verify", str(SMC_MOTOR), "--json"])
    # the reaching condition certifies the continuous-time loop; the digital sign law has no linear loop to
    # prove (it chatters at h), so the controller is continuous-time only: exit 1
    assert out.exit_code == 1, out.output
    row = json.loads(out.stdout)["controllers"][0]
    assert row["continuous"]["certified"] is True and row["status"] == "continuous_only"
    assert row["reaching"]["k_needed"] == pytest.approx(3.78226, abs=1e-5)
    assert row["reaching"]["reaching_time_bound"] == pytest.approx(10.0)  # |S(0)|/η = 10/1


def test_reaching_condition_not_claimed_inside_the_dob_loop(tmp_path):
    text = SMC_MOTOR.read_text() + "\n[dob]\nq_order = 2\nq_tau = 0.01\n"
    study = tmp_path / "smc-dob.toml"
    study.write_text(text)
    out = runner.invoke(app, ["verify", str(study), "--json", "--no-digital-proof"])
    assert out.exit_code == 1
    row = json.loads(out.stdout)["controllers"][0]
    assert row["certified"] is False and "DOB" in row["reason"]


def test_reaching_keys_are_validated(tmp_path):
    study = tmp_path / "bad.toml"
    study.write_text(SMC_MOTOR.read_text().replace("eta = 1.0", "eta = -1.0"))
    out = runner.invoke(app, ["verify", str(study), "--no-digital-proof"])
    assert out.exit_code == 2
    assert "controller[0].eta" in out.stderr


def test_nonlinear_laws_certified_through_a_linear_loop_say_the_result_is_local():
    out = runner.invoke(app, ["verify", str(ROOT / "examples" / "paper-second-order.toml"), "--json",
                                    "--no-digital-proof"])
    rows = {r["type"]: r for r in json.loads(out.stdout)["controllers"]}
    assert rows["pid"]["scope"] == "global"
    for kind in ("msmc", "pidsmc"):
        if rows[kind]["continuous"]["certified"]:
            assert rows[kind]["scope"].startswith("local") and "local" in rows[kind]["reason"]


MOTOR = '''
name = "DC motor, digital"
[plant]
num = [0.6]
den = [0.00676, 0.1622, 0.36]
tolerance = 0.20
[dob]
q_order = 2
q_tau = 0.01
[[controller]]
type = "pid"
kp = 2.0
ki = 1.5
kd = 0.05
[[controller]]
type = "msmc"
c = 5.0
k = 2.0
epsilon = 0.05
[simulation]
horizon = 1.0
sample_time = SAMPLE
'''


def test_dc_motor_sliding_loop_is_refuted_at_1_ms_and_the_exit_code_counts_it(tmp_path):
    # the continuous loop is certified (GKT), the digital loop at h = 1 ms has a vertex plant with |z| > 1
    # (tests/verify/test_digital_loop.py confirms it by simulation and by 1 − (K/φ)·b·h)
    result = runner.invoke(app, ["verify", str(write(tmp_path, MOTOR.replace("SAMPLE", "0.001"))), "--json",
                                 "--no-digital-proof", "--out", str(tmp_path / "o")])
    assert result.exit_code == 1, result.stderr
    rows = {r["name"]: r for r in json.loads(result.stdout)["controllers"]}
    msmc = rows["M-SMC"]
    assert msmc["continuous"] == {**msmc["continuous"], "scope": "continuous-time loop", "certified": True}
    d = msmc["digital"]
    assert d["scope"] == "digital loop at h = 1 ms" and d["verdict"] == "counterexample"
    assert d["counterexample"]["source"].startswith("vertex") and d["counterexample"]["modulus"] > 1
    assert msmc["certified"] is False and msmc["verdict"] == "counterexample"
    assert "the digital loop at h = 1 ms is unstable at this plant" in msmc["reason"]
    assert rows["PID"]["continuous"]["certified"] is True and rows["PID"]["digital"]["verdict"] == "not_certified"
    assert rows["PID"]["certified"] is False and rows["PID"]["status"] == "continuous_only"  # tested, not proven


def test_digital_certificate_is_rechecked_from_the_file_and_a_tampered_one_fails(tmp_path):
    from verify.certificate import check_certificate

    study = write(tmp_path, MOTOR.replace("SAMPLE", "0.0001"))
    out = tmp_path / "o"
    result = runner.invoke(app, ["verify", str(study), "--json", "--out", str(out)])
    rows = {r["name"]: r for r in json.loads(result.stdout)["controllers"]}
    assert rows["M-SMC"]["digital"]["verdict"] == "certified", rows["M-SMC"]["digital"]["reason"]
    assert rows["M-SMC"]["digital"]["scope"] == "digital loop at h = 0.1 ms"
    checked = runner.invoke(app, ["check", str(out / "certificate.json")])
    assert checked.exit_code == 0, checked.stdout
    assert "digital loop at h = 0.1 ms: certified" in checked.stdout
    doc = json.loads((out / "certificate.json").read_text())
    entry = next(e for e in doc["certificates"] if e["name"] == "M-SMC")
    form = entry["digital"]["subdivision"]["leaves"][0]["form"]
    form[0][0] = "-" + form[0][0] if not form[0][0].startswith("-") else form[0][0][1:]
    from verify.certificate.writer import sha256_of
    body = {k: v for k, v in doc.items() if k != "sha256"}
    doc["sha256"] = sha256_of(body)
    bad = check_certificate(doc)
    assert not bad.valid and any("ball-arithmetic re-proof" in p for p in bad.problems), bad.problems


def test_max_sample_time_brackets_the_refuted_sample_time(tmp_path):
    study = write(tmp_path, MOTOR.replace("SAMPLE", "0.001").replace('[[controller]]\ntype = "pid"\nkp = 2.0\n'
                                                                      'ki = 1.5\nkd = 0.05\n', ""))
    result = runner.invoke(app, ["verify", str(study), "--json", "--max-sample-time", "--out", str(tmp_path / "o")])
    row = json.loads(result.stdout)["controllers"][0]
    limit = row["digital"]["max_sample_time"]
    # independent: inside the layer the fast mode is z ≈ 1 − (K/φ)·b·h with b up to 0.72/0.005408, unstable
    # from h ≈ 2/((K/φ)·b_max) ≈ 0.38 ms; the certified h lies below the refuted one
    h_pred = 2 / (40 * 0.72 / 0.005408)
    assert limit["counterexample_h_min"] == pytest.approx(h_pred, rel=0.1)
    assert limit["certified_h_max"] is None or limit["certified_h_max"] < limit["counterexample_h_min"]
    refused = runner.invoke(app, ["verify", str(study), "--max-sample-time", "--no-digital-proof"])
    assert refused.exit_code == 2 and "contradict" in refused.stderr
