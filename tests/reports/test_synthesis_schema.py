"""The ``[synthesis]`` table and the per-controller ``bounds`` and ``start`` of a study file.

Each refusal is one line naming the key path and what is allowed (exit 2 on
the command line); the accepted values reach the design values exactly
(the bounds and starts of :class:`design.control.gains.FreeGain`).
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from typer.testing import CliRunner

from design.control.gains import FreeGain
from reports.cli import app
from reports.study import StudyError, loads_study
from reports.study import schema
from reports.study.builder import build_study
from reports.study.specs import ControllerSpec, SynthesisSpec

BASE = '''name = "synthesis schema"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
'''

PID_FREE = '[[controller]]\ntype = "pid"\n'


def study(extra: str):
    return loads_study(BASE + extra)


def test_bounds_and_starts_reach_the_free_gains_exactly():
    s = study(PID_FREE + 'bounds = { kp = [0, 50], ki = [0.5, 40.25] }\nstart = { kp = 2.0 }\nkd = 0.5\n')
    pid = build_study(s).controllers[0].value
    assert pid.kp == FreeGain(0, 50, 2)
    assert pid.ki == FreeGain(Fraction(1, 2), Fraction(161, 4))
    assert pid.kd == Fraction(1, 2)
    assert pid.free_gains() == ("kp", "ki")


def test_a_free_gain_without_bounds_gets_the_schema_default():
    pid = build_study(study(PID_FREE)).controllers[0].value
    assert pid.kp == FreeGain(0, schema.FREE_GAIN_UPPER)
    ideal = build_study(study(PID_FREE + 'form = "ideal"\n')).controllers[0].value
    assert ideal.ti == FreeGain(Fraction(1, 10**6), schema.FREE_GAIN_UPPER)  # 1e-6 read as the decimal typed


def test_surface_bounds_one_for_all_or_one_per_coefficient():
    # third order: relative degree 3, so the surface has r - 1 = 2 coefficients
    one = build_study(study('[[controller]]\ntype = "smc"\nk = 1.0\nbounds = { c = [0.5, 20] }\n'))
    assert one.controllers[0].value.c == (FreeGain(Fraction(1, 2), 20), FreeGain(Fraction(1, 2), 20))
    each = build_study(study('[[controller]]\ntype = "smc"\nk = 1.0\n[controller.bounds]\n'
                             'c = [[0.5, 20], [1, 30]]\n[controller.start]\nc = [2.0, 3.0]\n'))
    assert each.controllers[0].value.c == (FreeGain(Fraction(1, 2), 20, 2), FreeGain(1, 30, 3))


def test_synthesis_defaults_and_values():
    s = study(PID_FREE)
    assert s.synthesis == SynthesisSpec()
    assert dict(s.synthesis.weights) == {"itae": 1.0, "effort": 0.0, "chattering": 0.0}
    # ms_max left out is None here; the runner holds a PID to schema.DEFAULT_MS_MAX (tests/reports/test_synth_limits.py)
    assert dict(s.synthesis.limits) == {"overshoot": None, "settling_time": None, "u_max": None, "ms_max": None,
                                        "mt_max": None}
    assert (s.synthesis.starts, s.synthesis.seed, s.synthesis.max_rounds, s.synthesis.sample_time,
            s.synthesis.decay_margin) == (3, 0, 5, None, 0.0)
    t = study(PID_FREE + '[synthesis]\nstarts = 2\nseed = 7\nmax_rounds = 3\nsample_time = 0.01\n'
                         'decay_margin = 0.1\nweights = { effort = 0.5 }\n[synthesis.limits]\novershoot = 20\n')
    syn = t.synthesis
    assert (syn.starts, syn.seed, syn.max_rounds, syn.sample_time, syn.decay_margin) == (2, 7, 3, 0.01, 0.1)
    assert dict(syn.weights) == {"itae": 1.0, "effort": 0.5, "chattering": 0.0}
    assert syn.limits["overshoot"] == 20.0 and syn.limits["settling_time"] is None


def test_schema_defaults_are_the_synthesis_defaults():
    """One place for the defaults: the schema's agree with design.synthesis's own."""
    from design.synthesis.problem import Limits, SynthesisOptions, Weights

    spec, options = SynthesisSpec(), SynthesisOptions()
    assert (spec.starts, spec.seed, spec.max_rounds, spec.max_iter, spec.decay_margin) == (
        options.starts, options.seed, options.max_rounds, options.max_iter, options.decay_margin)
    assert Weights(**spec.weights) == Weights() and Limits(**spec.limits) == Limits()


# spelled out, one row a case: each pairs a study text with the exact message the loader must give
REFUSED = {
    "bounds of a given gain": (PID_FREE + "kp = 2.0\nbounds = { kp = [0, 5] }\n", "controller[0].bounds.kp: kp is given"),
    "start of a given gain": (PID_FREE + "ki = 1.0\nstart = { ki = 3 }\n", "controller[0].start.ki: ki is given"),
    "unknown gain": (PID_FREE + "bounds = { kx = [0, 5] }\n", "controller[0].bounds.kx: is not a gain"),
    "gain of the other form": (PID_FREE + "bounds = { ti = [1, 5] }\n", "controller[0].bounds.ti: is not a gain"),
    "lower > upper": (PID_FREE + "bounds = { kp = [5, 1] }\n", "controller[0].bounds.kp: has lower 5 > upper 1"),
    "negative lower": (PID_FREE + "bounds = { kp = [-1, 1] }\n", "controller[0].bounds.kp: lower bound must be >= 0"),
    "zero lower of a positive gain": ('[[controller]]\ntype = "pid"\nform = "ideal"\nbounds = { ti = [0, 1] }\n',
                                      "controller[0].bounds.ti: lower bound must be > 0"),
    "bounds not a table": (PID_FREE + "bounds = [0, 1]\n", "controller[0].bounds: must be a table"),
    "three numbers": (PID_FREE + "bounds = { kp = [0, 1, 2] }\n", "controller[0].bounds.kp: must be an interval"),
    "string bound": (PID_FREE + 'bounds = { kp = ["a", 1] }\n', "controller[0].bounds.kp[0]: must be a finite number"),
    "nan bound": (PID_FREE + "bounds = { kp = [nan, 1] }\n", "controller[0].bounds.kp[0]: must be a finite number"),
    "start outside the bounds": (PID_FREE + "bounds = { kp = [0, 1] }\nstart = { kp = 3 }\n",
                                 "controller[0].start.kp: must lie within the bounds [0, 1]"),
    "start outside the default bounds": (PID_FREE + "start = { kp = 30000 }\n",
                                         "controller[0].start.kp: must lie within the bounds [0, 10000]"),
    "start a list for kp": (PID_FREE + "start = { kp = [1.0] }\n", "controller[0].start.kp: must be one number"),
    "surface intervals miscounted": ('[[controller]]\ntype = "smc"\nbounds = { c = [[1, 2]] }\n',
                                     "controller[0].bounds.c: has 1 intervals, but the surface has 2"),
    "surface starts miscounted": ('[[controller]]\ntype = "smc"\nstart = { c = [1.0] }\n',
                                  "controller[0].start.c: has 1 entries, but the surface has 2"),
    "unknown [synthesis] key": (PID_FREE + "[synthesis]\nfoo = 1\n", "synthesis.foo: unknown key; allowed keys: weights"),
    "unknown weight": (PID_FREE + "[synthesis.weights]\nise = 1\n", "synthesis.weights.ise: unknown key; allowed keys: itae, effort, chattering"),
    "unknown limit": (PID_FREE + "[synthesis.limits]\npeak = 1\n", "synthesis.limits.peak: unknown key; allowed keys: overshoot, settling_time, u_max"),
    "every weight 0": (PID_FREE + "[synthesis.weights]\nitae = 0\n", "synthesis.weights: at least one of itae, effort, chattering must be > 0"),
    "negative weight": (PID_FREE + "[synthesis.weights]\neffort = -1\n", "synthesis.weights.effort: must be a finite number >= 0"),
    "sample time off the horizon": (PID_FREE + "[synthesis]\nsample_time = 0.003\n", "synthesis.sample_time: must divide the horizon"),
    "no starts": (PID_FREE + "[synthesis]\nstarts = 0\n", "synthesis.starts: must be an integer >= 1"),
    "float rounds": (PID_FREE + "[synthesis]\nmax_rounds = 2.5\n", "synthesis.max_rounds: must be an integer"),
    "negative overshoot": (PID_FREE + "[synthesis]\nlimits = { overshoot = -1 }\n", "synthesis.limits.overshoot: must be a finite number >= 0"),
    "limits not a table": (PID_FREE + "[synthesis]\nlimits = 3\n", "synthesis.limits: must be a table"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_refused_with_the_key_path(case):
    text, message = REFUSED[case]
    with pytest.raises(StudyError) as info:
        study(text)
    assert str(info.value).startswith(message), str(info.value)
    assert "\n" not in str(info.value)


def test_synthesis_must_be_a_table():
    with pytest.raises(StudyError, match=r"^synthesis: must be a table, got 1$"):
        loads_study("synthesis = 1\n" + BASE + PID_FREE)


def test_the_command_line_refuses_with_one_line_and_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + REFUSED["bounds of a given gain"][0], encoding="utf-8")
    result = CliRunner().invoke(app, ["synth", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [result.stderr.strip()] and "controller[0].bounds.kp" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_spec_built_by_hand_is_checked_like_a_file():
    with pytest.raises(StudyError, match=r"controller\(P\)\.bounds\.kp: kp is given"):
        ControllerSpec("pid", "P", {"kp": 1.0, "ki": None, "kd": None, "n": 100.0, "form": "parallel",
                                    "anti_windup": "clamping", "kt": None}, bounds={"kp": (0, 5)})
    with pytest.raises(StudyError, match=r"synthesis\.weights\.itae: must be a finite number >= 0"):
        SynthesisSpec(weights={"itae": -1.0})
