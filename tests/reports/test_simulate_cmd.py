"""`dobsmc simulate` on the shipped examples and on bad studies."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from reports.cli import app

runner = CliRunner()
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _study(tmp_path, body):
    p = tmp_path / "s.toml"
    p.write_text(body)
    return p


# spelled out, not shared: each test file writes the study it is about (here a step on a second-order box)
BASE = """
name = "t"
[plant]
num = [8.0]
den = [1.0, 4.0, 8.0]
tolerance = 0.2
[[controller]]
{controller}
[[disturbance]]
type = "step"
amplitude = 0.5
start = 0.5
[simulation]
horizon = {horizon}
"""


def test_simulate_shipped_example_writes_npz_and_metrics(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["simulate", str(EXAMPLES / "paper-smc-motor.toml"), "--out", str(out), "--json"])
    assert result.exit_code == 0, result.stderr
    payload = json.loads(result.stdout)
    # 1 controller × (8 vertex plants (constant numerator: 2 × 4) + the nominal plant) × 1 disturbance;
    # the worst case is over the 8 vertex plants only
    assert len(payload["runs"]) == 9 and payload["worst_case"][0]["members"] == 8
    assert [r["plant"] for r in payload["runs"]].count("nominal") == 1
    data = np.load(out / "trajectories.npz")
    assert data["y"].shape == (9, data["time"].size)
    labels = data["labels"]  # a structured array, one record per run
    assert set(labels["plant"].tolist()) == {r["plant"] for r in payload["runs"]}
    assert (out / "metrics.csv").read_text().startswith("controller,")


def test_simulate_csv_and_text_table(tmp_path):
    body = BASE.format(controller='type = "pid"\nkp = 2.0\nki = 1.0\nkd = 0.1', horizon=1.0)
    out = tmp_path / "o"
    result = runner.invoke(app, ["simulate", str(_study(tmp_path, body)), "--out", str(out), "--csv"])
    assert result.exit_code == 0, result.stderr
    assert "IAE" in result.stdout and "PID" in result.stdout
    head = (out / "trajectories.csv").read_text().splitlines()[:2]
    assert head[0] == "run,time,y,u,u_c,d,d_hat,s"


@pytest.mark.parametrize("controller, horizon, field", [
    ('type = "lqr"', 1.0, "controller[0].type"),
    ('type = "pid"\nkp = -1.0', 1.0, "controller[0].kp"),
    ('type = "pid"\nkp = 1.0', 0.0, "simulation.horizon"),
    ('type = "pid"\nkp = 1.0', -2.0, "simulation.horizon"),
])
def test_bad_study_is_exit_2_with_one_line(tmp_path, controller, horizon, field):
    result = runner.invoke(app, ["simulate", str(_study(tmp_path, BASE.format(controller=controller, horizon=horizon)))])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}"), lines


def test_missing_gain_is_exit_2(tmp_path):
    body = BASE.format(controller='type = "smc"\nc = 5.0', horizon=1.0)
    result = runner.invoke(app, ["simulate", str(_study(tmp_path, body)), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert result.stderr.startswith("error: controller[0].k:") and "synth" in result.stderr
    assert not (tmp_path / "o").exists()
