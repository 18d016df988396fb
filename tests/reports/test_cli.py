"""Tests of the dobsmc command line (reports.cli), in-process with typer's
CliRunner and as a subprocess (``python -m reports``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from reports.cli import app

ROOT = Path(__file__).resolve().parents[2]
THIRD_ORDER = ROOT / "examples" / "paper-third-order.toml"
COMMANDS = ("study", "derive", "synth", "simulate", "verify", "check")

runner = CliRunner()

BAD_STUDIES = {
    "unknown_key": ('name = "t"\ncolour = 1\n', "colour"),
    "nan_gain": (
        'name = "t"\n[plant]\nnum = [1]\nden = [1, 2]\ntolerance = 0.1\n'
        '[[controller]]\ntype = "pid"\nkp = nan\n',
        "controller[0].kp",
    ),
    "leading_zero": (
        'name = "t"\n[plant]\nnum_bounds = [[1, 2]]\nden_bounds = [[-1, 2], [1, 2]]\n'
        '[[controller]]\ntype = "pid"\n',
        "plant.den_bounds[0]",
    ),
    "invalid_toml": ('name = "t\n', "invalid TOML"),
}


def run_module(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "reports", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


def test_help_lists_the_six_commands():
    result = run_module("--help")
    assert result.returncode == 0
    for command in COMMANDS:
        assert command in result.stdout


@pytest.mark.parametrize("case", sorted(BAD_STUDIES))
def test_bad_study_is_one_line_exit_2_and_writes_nothing(tmp_path, case):
    text, key = BAD_STUDIES[case]
    out = tmp_path / "out"
    result = runner.invoke(app, ["study", str(write(tmp_path, text)), "--out", str(out)])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and key in lines[0]
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert not out.exists()


def test_bad_study_as_subprocess_has_no_traceback(tmp_path):
    text, key = BAD_STUDIES["leading_zero"]
    result = run_module("study", str(write(tmp_path, text)), "--json", "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "error: plant.den_bounds[0]: interval [-1, 2] contains 0; "
        "the leading coefficient must keep one sign over the box"
    ]
    assert result.stdout == "" and not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["study", "derive", "synth", "simulate", "verify"])
def test_unreadable_study_is_exit_2(tmp_path, command):
    result = runner.invoke(app, [command, str(tmp_path / "missing.toml"), "--json"])
    assert result.exit_code == 2
    assert len(result.stderr.splitlines()) == 1 and "cannot read" in result.stderr


def test_synth_validates_first_and_has_nothing_to_do_when_every_gain_is_given(tmp_path):
    bad = runner.invoke(app, ["synth", str(write(tmp_path, BAD_STUDIES["nan_gain"][0])), "--out", str(tmp_path / "o")])
    assert bad.exit_code == 2 and bad.stderr.startswith("error: controller[0].kp")
    assert not (tmp_path / "o").exists()
    good = runner.invoke(app, ["synth", str(THIRD_ORDER), "--json", "--out", str(tmp_path / "o")])
    assert good.exit_code == 0, good.stderr
    data = json.loads(good.stdout)
    assert data["controllers"] == [] and data["certified"] is True
    # nothing synthesized: synthesized.toml is the study itself (after its header comment)
    assert (tmp_path / "o" / "synthesized.toml").read_text(encoding="utf-8").endswith(THIRD_ORDER.read_text(encoding="utf-8"))


def test_check_reads_json(tmp_path):
    bad = tmp_path / "certificate.json"
    bad.write_text("{not json")
    result = runner.invoke(app, ["check", str(bad)])
    assert result.exit_code == 2 and len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith("error: ")
    not_a_certificate = tmp_path / "ok.json"
    not_a_certificate.write_text('{"controllers": []}')
    result = runner.invoke(app, ["check", str(not_a_certificate), "--json"])
    assert result.exit_code == 1 and json.loads(result.stdout)["valid"] is False  # readable but invalid


def test_study_json_summary_of_third_order_example(tmp_path):
    result = run_module("study", str(THIRD_ORDER), "--json", "--no-digital-proof", "--out", str(tmp_path / "out"))
    # Exit 1: the plain SMC (sign switching, inside the DOB loop, no declared
    # operating region) has no certificate, so not every controller is certified.
    assert result.returncode == 1, result.stderr
    results = json.loads(result.stdout)
    summary = results["study"]
    # The numerator 24 ± 20 % is a constant interval, whose Kharitonov
    # polynomials are just its two bounds 19.2 and 28.8; the cubic denominator
    # has 4 distinct ones (all its intervals are non-degenerate): 2 × 4 = 8.
    assert summary["vertices"]["count"] == 8
    assert len(summary["vertices"]["labels"]) == 8
    assert summary["name"] == "third-order interval plant"
    assert summary["plant"]["den_bounds"]["float"][1] == [7.2, 10.8]
    assert [c["name"] for c in summary["controllers"]] == [
        "PID", "SMC", "M-SMC", "PID-SMC", "PID, no DOB", "PID + LPF", "M-SMC, no DOB", "M-SMC + LPF",
        "SMC, no DOB", "SMC + LPF", "PID-SMC, no DOB", "PID-SMC + LPF"]  # the paper's variants: no DOB, LPF
    assert all(c["missing_gains"] == [] for c in summary["controllers"])
    assert len(summary["disturbances"]) == 5
    verdicts = {c["name"]: c["certified"] for c in results["verification"]["controllers"]}
    assert verdicts["SMC"] is False
    # 12 controllers (4 strategies, each also without DOB and with LPF) × (8 vertex plants + the nominal
    # plant) × 5 disturbances
    assert len(results["simulation"]["runs"]) == 12 * (8 + 1) * 5 == 540


def test_study_synthesizes_the_gains_left_out_first(tmp_path):
    text = (
        'name = "t"\n[plant]\nnum = [8]\nden = [1, 4, 8]\ntolerance = 0.2\n'
        '[[controller]]\ntype = "pid"\nkp = 2\nbounds = { ki = [0, 20], kd = [0, 20] }\n'
        '[simulation]\nhorizon = 5.0\n[synthesis]\nsample_time = 0.01\n'
    )
    result = runner.invoke(app, ["study", str(write(tmp_path, text)), "--out", str(tmp_path / "out")])
    assert "synthesized gains (the study below is the synthesized one):" in result.stdout
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    (c,) = data["synthesis"]["controllers"]
    assert c["free_gains"] == ["ki", "kd"] and set(c["gains"]) == {"ki", "kd"}
    # the rest of the flow runs on the synthesized study: gains given, verified and simulated
    assert data["study"]["controllers"][0]["missing_gains"] == []
    assert data["study"]["controllers"][0]["params"]["ki"] == float(c["gains"]["ki"])
    assert data["skipped"] == [] and "8 vertex plants" in result.stdout
    assert result.exit_code == 0, result.stdout  # synthesized and certified over the whole box
    assert c["certified"] is True and data["verification"]["controllers"][0]["certified"] is True


def test_study_out_writes_results_and_a_certificate_that_checks(tmp_path):
    out = tmp_path / "new" / "dir"
    # The SMC motor example's controller is certified by its reaching condition
    # (needed gain 3.78 <= 4, derived by hand in tests/verify/test_reaching.py).
    smc_motor = THIRD_ORDER.parent / "paper-smc-motor.toml"
    result = runner.invoke(app, ["study", str(smc_motor), "--no-digital-proof", "--out", str(out)])
    # 1: the reaching condition certifies the continuous-time loop; the digital loop is tested, not proven
    assert result.exit_code == 1, result.output
    written = json.loads((out / "results.json").read_text())
    assert written["study"]["vertices"]["count"] == 8
    row = written["verification"]["controllers"][0]
    assert row["certified"] is False and row["status"] == "continuous_only"
    assert row["continuous"]["verdict"] == "certified"
    assert {"certificate.json", "trajectories.npz", "metrics.csv", "metrics.json"} <= {p.name for p in out.iterdir()}
    check = runner.invoke(app, ["check", str(out / "certificate.json")])
    assert check.exit_code == 0, check.output


def test_study_bad_input_writes_nothing(tmp_path):
    out = tmp_path / "never"
    bad = THIRD_ORDER.read_text().replace("q_tau = 0.02", "q_tau = -0.02")
    result = runner.invoke(app, ["study", str(write(tmp_path, bad)), "--out", str(out)])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: dob.q_tau") and len(result.stderr.splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("args, says", [
    (("derive", "x.toml", "--out", "d"), "No such option: --out (see 'dobsmc derive --help')"),
    (("derive",), "Missing argument 'STUDY.toml'"),
    (("nosuch",), "No such command 'nosuch'"),
    (("verify", "x.toml", "--lyapunov=maybe"), "--lyapunov"),
])
def test_usage_errors_are_one_line_exit_2(args, says):
    # click's own usage message is a multi-line panel; dobsmc prints one line.
    result = run_module(*args)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ")
    assert says in result.stderr
