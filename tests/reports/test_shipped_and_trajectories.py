"""Shipped studies by name, ``dobsmc --version``, and ``trajectories.npz`` sized for people.

Expected values come from the simulation itself at the full rate (the file
keeps every ``stride``-th sample of it, unchanged but for float32 rounding)
and from the study files (names, variants).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from design.simulation.simulate import SIGNALS, recorded_signals
from reports.cli import app
from reports.output.trajectories_file import PLOT_POINTS, kept_samples, labels_array, read_trajectories
from reports.study.shipped import DEFAULT_STUDY, resolve_study, shipped_studies

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
SMC_MOTOR = ROOT / "examples" / "paper-smc-motor.toml"


def test_every_shipped_study_is_listed_with_its_name_key():
    import tomllib

    listed = {s.name: s.description for s in shipped_studies()}
    files = sorted((ROOT / "reports" / "examples").glob("*.toml"))
    assert files and set(listed) == {p.stem for p in files}
    for p in files:
        assert listed[p.stem] == tomllib.loads(p.read_text())["name"]
    result = runner.invoke(app, ["study", "--list", "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["default"] == DEFAULT_STUDY and {s["name"] for s in data["studies"]} == set(listed)


def test_resolve_study_name_path_and_unknown(tmp_path):
    assert resolve_study("paper-dc-motor").name == "paper-dc-motor.toml"
    assert resolve_study(str(SMC_MOTOR)) == SMC_MOTOR
    result = runner.invoke(app, ["study", "no-such-name"])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and DEFAULT_STUDY in result.stderr


def test_the_default_study_has_the_papers_variants():
    from reports.study.loader import load_study

    study = load_study(resolve_study(None))
    assert any(not c.dob for c in study.controllers), "no controller without DOB"
    assert any(c.dob for c in study.controllers), "no controller with DOB"
    assert any(c.lpf_tau is not None for c in study.controllers), "no controller with a low-pass filter"
    assert any(c.lpf_tau is None for c in study.controllers), "no controller without a low-pass filter"


PAPER_STUDIES = ("paper-third-order", "paper-second-order", "paper-dc-motor")
VARIANTS = {"PID, no DOB": ("PID", False, None), "PID + LPF": ("PID", True, 0.01),
            "M-SMC, no DOB": ("M-SMC", False, None), "M-SMC + LPF": ("M-SMC", True, 0.01),
            "SMC, no DOB": ("SMC", False, None), "SMC + LPF": ("SMC", True, 0.01),
            "PID-SMC, no DOB": ("PID-SMC", False, None), "PID-SMC + LPF": ("PID-SMC", True, 0.01)}


@pytest.mark.parametrize("name", PAPER_STUDIES)
def test_every_paper_study_ships_the_variants_side_by_side(name):
    """The four strategies with the DOB come first; each variant is one of them with only dob / lpf_tau changed."""
    from reports.study.loader import load_study

    study = load_study(resolve_study(name))
    by_name = {c.name: c for c in study.controllers}
    assert [c.name for c in study.controllers] == ["PID", "SMC", "M-SMC", "PID-SMC", *VARIANTS]
    assert all(c.dob and c.lpf_tau is None for c in study.controllers[:4])
    for variant, (base, dob, lpf_tau) in VARIANTS.items():
        v, b = by_name[variant], by_name[base]
        assert (v.type, dict(v.params), v.u_max) == (b.type, dict(b.params), b.u_max), variant
        assert (v.dob, v.lpf_tau) == (dob, lpf_tau), variant


def test_version_option():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.stdout.startswith("dobsmc ")


def test_kept_samples_keep_first_and_last_and_at_most_plot_points():
    for n in (2, 999, 1000, 1001, 10_001, 123_457):
        idx, stride = kept_samples(n)
        assert idx[0] == 0 and idx[-1] == n - 1 and idx.size <= PLOT_POINTS
        assert np.all(np.diff(idx) <= stride)
    idx, stride = kept_samples(10_001, full=True)
    assert stride == 1 and idx.size == 10_001


def test_labels_array_round_trips_records():
    recs = [{"controller": "PID", "lpf": False, "dob": True, "plant": "N:K1/D:K2"},
            {"controller": "M-SMC + LPF", "lpf": True, "dob": False, "plant": "N:K2/D:K4"}]
    a = labels_array(recs)
    assert [dict(zip(a.dtype.names, (v.item() for v in row))) for row in a] == recs


@pytest.mark.parametrize("full", [False, True])
def test_trajectories_file_is_the_full_rate_simulation_decimated(tmp_path, full):
    from reports.run.simulate import simulate_study
    from reports.study.loader import load_study

    study = load_study(SMC_MOTOR)
    sim = simulate_study(study)
    traj = sim.trajectories
    out = tmp_path / "o"
    args = ["simulate", str(SMC_MOTOR), "--out", str(out)] + (["--full-trajectories"] if full else [])
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stderr
    t, signals, labels = read_trajectories(out)
    idx, _ = kept_samples(traj.time.size, full=full)
    np.testing.assert_array_equal(t, traj.time[idx])
    assert signals["y"].dtype == (np.float64 if full else np.float32)
    assert set(signals) == set(recorded_signals(SIGNALS, noise=False))  # no noise in this study: none written
    np.testing.assert_allclose(signals["y"], np.asarray(traj.y)[:, idx], rtol=1e-6 if not full else 0, atol=1e-6)
    np.testing.assert_allclose(signals["d"], np.asarray(traj.d)[:, idx], atol=1e-6)
    assert labels["controller"].tolist() == [r["controller"] for r in traj.describe()]
    # the metrics stay those of the full-rate simulation
    metrics = json.loads((out / "metrics.json").read_text())
    assert [r["iae"] for r in metrics["runs"]] == pytest.approx(list(sim.metrics.column("iae")))


def test_simulation_allocates_no_noise_without_noise():
    from reports.run.simulate import simulate_study
    from reports.study.loader import load_study

    traj = simulate_study(load_study(SMC_MOTOR)).trajectories
    assert traj.noise is None and traj.d is not None


def test_study_text_shows_decimal_bounds_and_the_legend(tmp_path):
    result = runner.invoke(app, ["study", str(SMC_MOTOR), "--no-digital-proof", "--out", str(tmp_path / "o")])
    assert result.exit_code in (0, 1), result.stderr
    text = result.stdout
    assert "[79.884, 97.636]" in text  # 88.76 ± 10 %, as decimals (the exact rationals stay in results.json)
    assert "legend" in text and "TV(u)" in text and "set-point window is [0, t_d)" in text
    assert text.splitlines()[-1].startswith(f"wrote {tmp_path / 'o'}")
