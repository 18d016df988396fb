"""The synthesis limits of a study: ``ms_max`` / ``mt_max`` keys, and the shipped PID example meets its limits.

Independent truths used here:

- the batch simulator run here on every Kharitonov vertex plant with the synthesized gains,
  recording the controller's command ``u_c`` (what ``u_max`` limits) and ``y`` (the overshoot
  over the set-point window, before the disturbance at 2 s);
- the loop's sensitivity from the block diagram in numpy (``tests/design/test_synthesis_peaks.py``),
  dense in frequency and along every generalized Kharitonov segment, as a second method beside
  the rigorous bound of ``verify.robust.margins`` (when that module is present).
"""

from __future__ import annotations

import importlib.util
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from design.control.values import Strategy
from design.plant.transfer import TransferFunction
from design.simulation.simulate import Run, simulate
from reports.cli import app
from reports.run.synth import synthesis_problem
from reports.study import StudyError, load_study, loads_study
from reports.study.builder import build_study
from reports.study.schema import DEFAULT_MS_MAX
from verify.robust.segments import generalized_kharitonov_segments

EXAMPLE = Path(__file__).resolve().parents[2] / "reports" / "examples" / "synth-third-order-pid.toml"

BASE = '''name = "synthesis limits"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
'''
PID_FREE = '[[controller]]\ntype = "pid"\nname = "PID"\n'
SMC_FREE = '[[controller]]\ntype = "smc"\nname = "SMC"\nk = 1.0\n'


def _peaks_module():
    spec = importlib.util.spec_from_file_location(
        "_synthesis_peaks", Path(__file__).resolve().parents[1] / "design" / "test_synthesis_peaks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("text,message", [
    ("ms_max = 1.0", "synthesis.limits.ms_max: must be a finite number > 1, got 1.0"),
    ("ms_max = -3", "synthesis.limits.ms_max: must be a finite number > 1, got -3"),
    ("ms_max = nan", "synthesis.limits.ms_max: must be a finite number > 1"),
    ('ms_max = "2"', "synthesis.limits.ms_max: must be a finite number > 1"),
    ("mt_max = 0", "synthesis.limits.mt_max: must be a finite number > 0, got 0"),
    ("m_max = 2", "synthesis.limits.m_max: unknown key"),
])
def test_bad_peak_limits_are_one_line_naming_the_key(text, message):
    with pytest.raises(StudyError) as info:
        loads_study(BASE + PID_FREE + "[synthesis.limits]\n" + text + "\n")
    assert str(info.value).startswith(message), str(info.value)
    assert "\n" not in str(info.value)


def test_the_command_line_refuses_a_bad_ms_max_with_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + PID_FREE + "[synthesis.limits]\nms_max = 0.5\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["synth", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [result.stderr.strip()] and "synthesis.limits.ms_max" in result.stderr


def test_ms_max_is_refused_for_a_synthesized_sliding_law(tmp_path):
    path = tmp_path / "smc.toml"
    path.write_text(BASE + SMC_FREE + "[synthesis.limits]\nms_max = 2.0\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["synth", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    line = result.stderr.strip()
    assert result.stderr.splitlines() == [line]
    assert line.startswith("error: synthesis.limits.ms_max: applies to linear loops (pid) only")
    assert "controller[0]" in line


def test_the_default_ms_max_applies_to_a_pid_only():
    study = loads_study(BASE + PID_FREE + SMC_FREE)
    values = build_study(study)
    assert synthesis_problem(study, values, 0).limits.ms_max == DEFAULT_MS_MAX == 2.0
    assert synthesis_problem(study, values, 1).limits.ms_max is None
    given = loads_study(BASE + PID_FREE + "[synthesis.limits]\nms_max = 1.6\nmt_max = 1.3\n")
    limits = synthesis_problem(given, build_study(given), 0).limits
    assert (limits.ms_max, limits.mt_max) == (1.6, 1.3)


# --------------------------------------------------------------------------- the shipped example


@pytest.fixture(scope="module")
def example(synthesized_example):
    """The shipped example and its synthesis, as ``dobsmc study`` runs it (the session's one run of it)."""
    return load_study(EXAMPLE), synthesized_example("synth-third-order-pid").computed.synthesis


def test_the_shipped_example_declares_sensible_limits(example):
    study, _ = example
    limits = study.synthesis.limits
    assert limits["overshoot"] == 20.0 and limits["ms_max"] == 2.0 and limits["u_max"] == 30.0


def test_the_shipped_pids_meet_their_limits_by_an_independent_simulation(example):
    study, result = example
    limits = study.synthesis.limits
    values = result.values
    for c in result.controllers:
        strategy = Strategy(c.controller.value, c.controller.lpf, values.dob if c.controller.dob else None)
        runs = [Run(v.tf, strategy, None, 1.0, None, values.plant.nominal()) for v in values.plant.vertices()]
        traj = simulate(runs, horizon=2.0, sample_time=study.simulation.sample_time, record=("y", "u_c"))
        y, u_c = np.asarray(traj.y), np.asarray(traj.u_c)
        assert 100 * (y.max() - 1.0) <= limits["overshoot"], c.name  # the set-point window: before the 2 s step
        assert np.abs(u_c).max() <= limits["u_max"] * (1 + 1e-9), c.name


def test_the_shipped_pids_meet_ms_max_densely_and_rigorously(example):
    _, result = example
    peaks = _peaks_module()
    for c in result.controllers:
        value = c.controller.value
        gains = [float(value.kp), float(value.ki), float(value.kd)]
        dob = result.values.dob if c.controller.dob else None
        worst = 0.0
        omegas = np.logspace(-2, 3, 2000)
        for seg in generalized_kharitonov_segments(result.values.plant):
            for lam in np.linspace(0, 1, 9):
                num, den = seg.member(Fraction(lam).limit_denominator(10**6))
                S = peaks.numpy_sensitivity(gains, TransferFunction(num, den), omegas, dob=dob)
                worst = max(worst, float(np.abs(S).max()))
        assert worst <= 2.0, c.name
        assert c.synthesis.grid_peaks["ms"] <= worst * (1 + 1e-9)  # the grid is a subset of the dense points
        assert c.peaks is not None and c.peaks.ms_max == 2.0
        if c.peaks.ms is not None:  # the rigorous re-check (verify.robust.margins)
            assert c.peaks.ms.bounded and worst <= c.peaks.ms.bound * (1 + 1e-9) and c.peaks.ms.bound <= 2.0
            assert c.peaks_met is True


def test_the_shipped_example_is_certified_with_its_limits_active(example):
    _, result = example
    no_dob = result.controller("PID")
    assert no_dob.success and no_dob.certified
    assert set(no_dob.synthesis.active_limits) >= {"overshoot", "u_max"}
    # the limits cost ITAE against the unconstrained optimum 0.3114 (benchmarks/README.md)
    assert no_dob.worst_itae > 0.3114
