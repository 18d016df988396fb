"""Tests of reports.study: the shipped examples load, and every bad-input rule
raises a one-line StudyError naming the key path."""

from __future__ import annotations

import dataclasses
import tomllib
from fractions import Fraction
from pathlib import Path

import pytest

from design import DesignError, IntervalPlant
from reports import StudyError, load_study, parse_study
from reports.study.builder import build_controllers
from reports.study.schema import CONTROLLER_TYPES

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))

BASE = """
name = "t"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
"""

SECOND_ORDER = """
name = "t"
[plant]
num = [8.0]
den = [1.0, 4.0, 8.0]
tolerance = 0.2
"""


def study(text: str, base: str = BASE):
    """Parse ``base`` followed by ``text`` (extra tables)."""
    return parse_study(tomllib.loads(base + text))


def error(text: str, base: str = BASE) -> StudyError:
    with pytest.raises(StudyError) as info:
        study(text, base)
    message = str(info.value)
    assert "\n" not in message
    return info.value


PID = '\n[[controller]]\ntype = "pid"\n'


def free_gains(s) -> tuple[str, ...]:
    """The gains left to synthesis: the free gains of the first controller's built value."""
    return build_controllers(s)[0].value.free_gains()


# --------------------------------------------------------------------------- examples


def test_four_examples_are_shipped():
    names = {p.name for p in EXAMPLES}
    assert {"paper-third-order.toml", "paper-second-order.toml", "paper-dc-motor.toml",
            "paper-smc-motor.toml"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_loads(path):
    s = load_study(path)
    assert s.name and s.controllers
    # named relative to the current folder when inside it, else by its shipped name: never an absolute path
    inside = path.absolute().is_relative_to(Path.cwd())
    assert s.source == (path.absolute().relative_to(Path.cwd()).as_posix() if inside else path.stem)


def test_third_order_example_matches_paper():
    s = load_study(next(p for p in EXAMPLES if p.name == "paper-third-order.toml"))
    fam = s.plant.family
    # ±20 % of 24/(s^3 + 9 s^2 + 26 s + 24), computed by hand: 24·0.8 = 19.2 = 96/5 …
    assert fam.num.lower == (Fraction(96, 5),) and fam.num.upper == (Fraction(144, 5),)
    assert fam.den.lower == (Fraction(4, 5), Fraction(36, 5), Fraction(104, 5), Fraction(96, 5))
    assert [c.type for c in s.controllers] == ["pid", "smc", "msmc", "pidsmc", "pid", "pid", "msmc", "msmc",
                                               "smc", "smc", "pidsmc", "pidsmc"]
    assert [c.name for c in s.controllers] == [
        "PID", "SMC", "M-SMC", "PID-SMC", "PID, no DOB", "PID + LPF", "M-SMC, no DOB", "M-SMC + LPF",
        "SMC, no DOB", "SMC + LPF", "PID-SMC, no DOB", "PID-SMC + LPF"]
    assert [c.dob for c in s.controllers] == [True, True, True, True, False, True, False, True,
                                              False, True, False, True]
    assert [d.type for d in s.disturbances] == ["step", "sine", "square", "sawtooth", "staircase"]
    assert s.dob.q_order == 3 and s.dob.q_relative_degree == 3
    assert s.simulation.horizon == 10.0
    assert [c.dob for c in s.controllers].count(False) == 4  # the no-DOB variants


def test_dc_motor_example_commented_alternative_gives_same_nominal():
    # J·L = 0.01·0.676 = 0.00676, J·R + b·L = 0.01·16.22 = 0.1622, b·R + K² = 0.36
    s = study("", base='name = "m"\n[plant.dc_motor]\nR = 16.22\nL = 0.676\nJ = 0.01\nb = 0.0\nK = 0.6\n'
              '[[controller]]\ntype = "pid"\n')
    assert s.plant.form == "dc_motor"
    assert s.plant.family.den.lower == (Fraction(676, 100000), Fraction(1622, 10000), Fraction(36, 100))


# --------------------------------------------------------------------------- good input


def test_defaults_and_missing_gains():
    s = study(PID + "kp = 2.0\n")
    (c,) = s.controllers
    assert c.params["n"] == 100.0 and c.params["form"] == "parallel"
    assert c.params["anti_windup"] == "clamping"
    assert free_gains(s) == ("ki", "kd")
    assert c.dob is False and s.dob is None
    assert s.disturbances == ()
    assert (s.simulation.horizon, s.simulation.reference, s.simulation.sample_time) == (10.0, 1.0, 0.001)
    assert (s.verification.margin, s.verification.samples, s.verification.lmi_margin) == (0.0, 2000, 1e-6)


def test_ideal_pid_uses_ti_td():
    s = study(PID + 'form = "ideal"\nkp = 1.0\nti = 2.0\n')
    assert "ki" not in s.controllers[0].params and free_gains(s) == ("td",)


def test_exact_params_recover_the_typed_decimal():
    c = study(PID + "kp = 0.1622\n").controllers[0]
    assert c.exact_params()["kp"] == Fraction(811, 5000)


def test_default_names_get_a_suffix_when_repeated():
    s = study(PID + PID + '\n[[controller]]\ntype = "pid"\nname = "PID 2"\n')
    assert [c.name for c in s.controllers] == ["PID", "PID 3", "PID 2"]


def test_dob_default_pn_is_the_box_centre_and_controllers_use_it():
    s = study("[dob]\nq_order = 3\nq_tau = 0.02\n" + PID + PID + "dob = false\n")
    assert s.dob.pn == s.plant.family.nominal()
    assert [c.dob for c in s.controllers] == [True, False]


def test_msmc_tanh_gets_phi_default():
    s = study('[[controller]]\ntype = "msmc"\nswitching = "tanh"\n', SECOND_ORDER)
    c = s.controllers[0]
    assert c.params["phi"] == 0.01 and "epsilon" not in c.params
    assert free_gains(s) == ("c", "k")


def test_smc_scalar_c_is_stored_as_tuple():
    s = study('[[controller]]\ntype = "smc"\nc = 5\nk = 2\n', SECOND_ORDER)
    assert s.controllers[0].params["c"] == (5.0,) and free_gains(s) == ()


def test_per_coefficient_tolerance():
    s = study("", base='name = "t"\n[plant]\nnum = [8.0]\nden = [1.0, 4.0, 8.0]\n'
              "num_tolerance = 0.1\nden_tolerance = [0.0, 0.5, 0.25]\n" + PID)
    assert s.plant.family.den.lower == (1, 2, 6)
    assert s.plant.family.num.upper == (Fraction(44, 5),)


def test_bounds_form_equals_nominal_form():
    s = study("", base='name = "t"\n[plant]\nnum_bounds = [[19.2, 28.8]]\n'
              "den_bounds = [[0.8, 1.2], [7.2, 10.8], [20.8, 31.2], [19.2, 28.8]]\n" + PID)
    assert s.plant.family == IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")


def test_periodic_disturbance_derives_period():
    d = study(PID + '[[disturbance]]\ntype = "sine"\namplitude = 1\nfrequency = 4\n').disturbances[0]
    assert d.params["period"] == 0.25 and d.name == "sine"


def test_specs_are_frozen():
    s = study(PID)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"
    with pytest.raises(TypeError):
        s.controllers[0].params["kp"] = 1.0


def test_constructor_validates_too():
    s = study(PID)
    with pytest.raises(StudyError, match="simulation.horizon"):
        dataclasses.replace(s.simulation, horizon=-1.0)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "text, base, path",
    [
        (PID, "colour = 1\n" + BASE, "colour"),
        (PID, BASE.replace("tolerance = 0.2", "tolerance = 0.2\nzeros = [1]"), "plant.zeros"),
        (PID + "kq = 1\n", BASE, "controller[0].kq"),
        (PID + '[[disturbance]]\ntype = "step"\namplitude = 1\nwidth = 2\n', BASE, "disturbance[0].width"),
        (PID + "[simulation]\nhorizon = 5\nsolver = 'rk4'\n", BASE, "simulation.solver"),
        (PID + "[verification]\ntolerance = 1e-9\n", BASE, "verification.tolerance"),
        ("[dob]\nq_order = 2\nq_tau = 0.1\nbandwidth = 3\n" + PID, BASE, "dob.bandwidth"),
    ],
    ids=["top", "plant", "controller", "disturbance", "simulation", "verification", "dob"],
)
def test_unknown_key_names_the_key_and_the_allowed_ones(text, base, path):
    e = error(text, base)
    assert e.field == path
    assert "unknown key; allowed keys:" in str(e)


def test_unknown_key_lists_allowed_keys_for_the_type():
    e = error(PID + "c = 1\n")
    assert "kp" in str(e) and "anti_windup" in str(e) and "lpf_tau" in str(e)


def test_string_for_number():
    e = error("[[controller]]\ntype = \"pid\"\n[[controller]]\ntype = \"pid\"\nkp = \"abc\"\n")
    assert str(e) == 'controller[1].kp: must be a finite number >= 0, got "abc"'


def test_bool_for_number():
    assert error(PID + "kd = true\n").field == "controller[0].kd"


def test_nan_is_rejected():
    e = error(PID + "ki = nan\n")
    assert str(e).startswith("controller[0].ki: must be a finite number") and "nan" in str(e)


def test_inf_in_plant_coefficient():
    e = error(PID, BASE.replace("26.0", "inf"))
    assert e.field == "plant.den[2]"


def test_negative_gain():
    e = error(PID + "kp = -1.0\n")
    assert e.field == "controller[0].kp" and ">= 0" in str(e) and "-1.0" in str(e)


def test_lower_greater_than_upper_in_den_bounds():
    e = error(PID, 'name = "t"\n[plant]\nnum_bounds = [[1, 2]]\nden_bounds = [[1, 1], [5, 3], [1, 2]]\n')
    assert e.field == "plant.den_bounds[1]" and "lower > upper" in str(e)
    assert isinstance(e.__cause__, DesignError)


def test_leading_interval_containing_zero():
    e = error(PID, 'name = "t"\n[plant]\nnum_bounds = [[1, 2]]\nden_bounds = [[-1, 2], [1, 2]]\n')
    assert str(e) == (
        "plant.den_bounds[0]: interval [-1, 2] contains 0; the leading coefficient must keep one sign over the box"
    )
    assert isinstance(e.__cause__, DesignError)


def test_improper_plant():
    e = error(PID, 'name = "t"\n[plant]\nnum = [1, 2, 3]\nden = [1, 2]\ntolerance = 0.1\n')
    assert e.field == "plant.num" and "proper" in str(e)


def test_mixed_plant_forms_name_the_keys():
    e = error(PID, BASE + "den_bounds = [[1, 1]]\n")
    assert e.field == "plant"
    assert "num, den, tolerance" in str(e) and "den_bounds" in str(e)


def test_missing_plant_form():
    assert error(PID, 'name = "t"\n[plant]\n').field == "plant"


def test_unknown_controller_type():
    e = error('[[controller]]\ntype = "lqr"\n')
    assert e.field == "controller[0].type" and '"lqr"' in str(e) and '"pidsmc"' in str(e)


@pytest.mark.parametrize("horizon", ["0", "-1.0"])
def test_horizon_must_be_positive(horizon):
    e = error(PID + f"[simulation]\nhorizon = {horizon}\n")
    assert e.field == "simulation.horizon" and "> 0" in str(e)


def test_sample_time_below_horizon():
    assert error(PID + "[simulation]\nhorizon = 1\nsample_time = 2\n").field == "simulation.sample_time"


def test_integer_keys_reject_floats():
    assert error(PID + "[simulation]\nseed = 1.5\n").field == "simulation.seed"
    assert error("[dob]\nq_order = 3.0\nq_tau = 0.1\n" + PID).field == "dob.q_order"


def test_name_is_required():
    assert error("", BASE.replace('name = "t"\n', "") + PID).field == "name"


def test_controller_is_required():
    assert error("").field == "controller"


def test_tolerance_list_length():
    e = error(PID, SECOND_ORDER.replace("tolerance = 0.2", "den_tolerance = [0.1, 0.2]\nnum_tolerance = 0"))
    assert e.field == "plant.den_tolerance"


def test_negative_tolerance():
    assert error(PID, BASE.replace("0.2", "-0.2")).field == "plant.tolerance"


def test_dc_motor_bad_parameter():
    base = 'name = "m"\n[plant.dc_motor]\nR = -1\nL = 0.5\nJ = 0.01\nb = 0.1\nK = 0.01\n'
    assert error(PID, base).field == "plant.dc_motor.R"
    assert error(PID, base.replace("R = -1", "R = 1") + "tolerance = { Q = 0.1 }\n").field == \
        "plant.dc_motor.tolerance.Q"


def test_dob_rules():
    assert error("[dob]\nq_tau = 0.1\n" + PID).field == "dob.q_order"
    assert error("[dob]\nq_order = 3\nq_tau = 0\n" + PID).field == "dob.q_tau"
    # Q of relative degree 2 over Pn of relative degree 3: Q/Pn improper
    assert error("[dob]\nq_order = 3\nq_tau = 0.1\nq_relative_degree = 2\n" + PID).field == \
        "dob.q_relative_degree"
    assert error("[dob]\nq_order = 3\nq_tau = 0.1\nq_num = [1]\nq_den = [1, 1]\n" + PID).field == "dob.q_order"
    # Pn = (s - 1)/(s^2 + 2 s + 1) is non-minimum phase: the DOB cannot invert it
    e = error("[dob]\nq_order = 3\nq_tau = 0.1\npn_num = [1, -1]\npn_den = [1, 2, 1]\n" + PID, SECOND_ORDER)
    assert e.field == "dob.pn_num" and "minimum phase" in str(e)
    assert error("[dob]\nq_order = 2\nq_tau = 0.1\npn_num = [1]\n" + PID, SECOND_ORDER).field == "dob.pn_den"


def test_controller_dob_without_dob_table():
    assert error(PID + "dob = true\n").field == "controller[0].dob"


def test_pid_form_rules():
    assert error(PID + "ti = 1.0\n").field == "controller[0].ti"
    assert error(PID + 'form = "ideal"\nki = 1.0\n').field == "controller[0].ki"
    assert error(PID + "kt = 1.0\n").field == "controller[0].kt"


def test_smc_surface_must_match_relative_degree():
    e = error('[[controller]]\ntype = "smc"\nc = 5.0\n')  # third order: relative degree 3
    assert e.field == "controller[0].c" and "relative degree 3" in str(e)
    assert error('[[controller]]\ntype = "smc"\nc = [1.0]\n').field == "controller[0].c"
    assert error('[[controller]]\ntype = "smc"\nc = [1.0, -2.0]\n').field == "controller[0].c[1]"


def test_msmc_switching_rules():
    assert error('[[controller]]\ntype = "msmc"\nphi = 0.1\n', SECOND_ORDER).field == "controller[0].phi"


def test_pidsmc_lambda3_must_be_positive():
    assert error('[[controller]]\ntype = "pidsmc"\nlambda3 = 0\n').field == "controller[0].lambda3"


def test_tf_controller_must_be_proper():
    assert error('[[controller]]\ntype = "tf"\nnum = [1, 2, 3]\nden = [1, 1]\n').field == "controller[0].num"
    assert error('[[controller]]\ntype = "tf"\nnum = [1]\nden = [0]\n').field == "controller[0].den"
    assert error('[[controller]]\ntype = "tf"\nnum = [1]\n').field == "controller[0].den"


def test_disturbance_rules():
    assert error(PID + '[[disturbance]]\ntype = "sine"\namplitude = 1\n').field == "disturbance[0].frequency"
    assert error(PID + '[[disturbance]]\ntype = "sine"\namplitude = 1\nfrequency = 1\nperiod = 1\n').field \
        == "disturbance[0].period"
    assert error(PID + '[[disturbance]]\ntype = "step"\n').field == "disturbance[0].amplitude"
    assert error(PID + '[[disturbance]]\ntype = "step"\namplitude = 1\nstart = -1\n').field == \
        "disturbance[0].start"
    assert error(PID + '[[disturbance]]\ntype = "staircase"\nstep_time = 1\n').field == \
        "disturbance[0].step_height"
    assert error(PID + '[[disturbance]]\ntype = "chirp"\n').field == "disturbance[0].type"


def test_duplicate_names():
    assert error(PID + 'name = "A"\n' + PID + 'name = "A"\n').field == "controller[1].name"


def test_invalid_toml_is_a_study_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = \n")
    with pytest.raises(StudyError, match="invalid TOML"):
        load_study(bad)


def test_every_controller_type_has_a_default_name():
    assert {t: s.default_name for t, s in CONTROLLER_TYPES.items()} == {
        "pid": "PID", "smc": "SMC", "msmc": "M-SMC", "pidsmc": "PID-SMC", "tf": "TF"}


def test_pid_surface_smc_needs_relative_degree_two():
    # S = λ1 e + λ2 ∫e + λ3 ė: for a relative-degree-1 plant ė already contains u.
    text = ('name = "r1"\n[plant]\nnum = [2.0]\nden = [1.0, 3.0]\ntolerance = 0.1\n'
            '[[controller]]\ntype = "pidsmc"\nlambda1 = 1.0\nlambda2 = 1.0\nlambda3 = 1.0\nk_sw = 1.0\n')
    import tomllib
    from reports import parse_study
    with pytest.raises(StudyError, match=r"controller\[0\]\.type: the PID surface .* relative degree 1"):
        parse_study(tomllib.loads(text))


# --------------------------------------------------------------------------- limits (issue 8, item 2)


def loads_error(text: str) -> StudyError:
    from reports.study import loads_study

    with pytest.raises(StudyError) as info:
        loads_study(text)
    assert "\n" not in str(info.value)
    return info.value


@pytest.mark.parametrize("value", ["1" + "0" * 400, "-1" + "0" * 400, "1e400", "1e13", "5e-324", "1e-13"])
def test_numbers_beyond_the_magnitude_limits_name_their_key(value):
    e = error(PID.replace('"pid"\n', f'"pid"\nkp = {value}\n'))
    assert e.field == "controller[0].kp"
    assert "[1e-12, 1e+12]" in e.detail or "finite" in e.detail


def test_exact_integers_and_decimals_stay_exact():
    s = study(PID + "kp = 1000000000000\nki = 0.1622\n")
    assert s.controllers[0].exact_params()["kp"] == 10**12
    assert s.controllers[0].exact_params()["ki"] == Fraction(811, 5000)


def test_integers_are_bounded():
    assert error(PID + "[verification]\nseed = " + "9" * 30 + "\n").field == "verification.seed"


def test_5000_digit_literal_is_refused_before_parsing_naming_the_key():
    e = loads_error(BASE.replace("tolerance = 0.2", "tolerance = 1" + "0" * 5000) + PID)
    assert e.field == "plant.tolerance"


def test_deep_nesting_is_refused_before_parsing():
    e = loads_error("foo = " + "[" * 5000 + "]" * 5000 + "\n" + BASE + PID)
    assert e.field == "foo" and "nest" in e.detail


def test_brackets_in_strings_and_comments_do_not_count():
    from design.limits import check_nesting

    text = 'a = "[[[[" # [[[[\nb = \'\'\'[[[[\n]]\'\'\'\nc = """[[[ \\""" ]]]"""\n[x]\nd = [[1]]\n'
    assert tomllib.loads(text)["x"]["d"] == [[1]]
    check_nesting(text, "t", limit=2)
    with pytest.raises(ValueError, match="nest 3 deep"):
        check_nesting(text + "e = [[[1]]]\n", "t", limit=2)
    check_nesting('{"a": "[[[[[", "b": [[1]]}', "t", limit=3, syntax="json")  # the object counts as a level


def test_memory_budget_refuses_before_allocating_and_names_the_key():
    e = error(PID + "kp = 1\nki = 1\nkd = 0\n[simulation]\nhorizon = 1e9\nsample_time = 0.5\n")
    assert e.field == "simulation.horizon"
    assert "samples" in e.detail and "budget" in e.detail and "memory_budget_gb" in e.detail
    e = error(PID + "[simulation]\nsample_time = 1e-12\n")
    assert e.field == "simulation.sample_time"


def test_memory_budget_is_overridable():
    text = PID + "[simulation]\nhorizon = 100\nsample_time = 0.0001\n"  # 1e6 samples × 9 runs (8 vertex plants, the nominal) × 11 × 8 B = 0.8 GB
    assert study(text + "memory_budget_gb = 1.0\n").simulation.memory_budget == 10**9
    assert error(text + "memory_budget_gb = 0.5\n").field == "simulation.sample_time"  # below the default h


def test_horizon_must_be_a_whole_number_of_samples():
    e = error(PID + "[simulation]\nhorizon = 3.0\nsample_time = 0.0007\n")
    assert e.field == "simulation.horizon"


@pytest.mark.parametrize("table, key", [
    ("q_order = 3\nq_tau = 1e300", "dob.q_tau"), ("q_order = 3\nq_tau = 1e-300", "dob.q_tau"),
    ("q_order = 500\nq_tau = 0.02", "dob.q_order"), ("q_order = 13\nq_tau = 0.02", "dob.q_order"),
    ("q_order = 12\nq_tau = 1e9", "dob.q_tau"), ("q_order = 12\nq_tau = 1e-9", "dob.q_tau"),
])
def test_extreme_q_filters_name_their_key(table, key):
    assert error(f"[dob]\n{table}\n" + PID).field == key


def test_largest_q_order_is_accepted():
    s = study("[dob]\nq_order = 12\nq_tau = 0.01\nq_coefficients = \"butterworth\"\n" + PID)
    assert s.dob.filter.den.degree == 12


def test_tiny_sine_frequency_names_the_disturbance_index():
    text = PID + '[[disturbance]]\ntype = "step"\namplitude = 1\n[[disturbance]]\ntype = "sine"\namplitude = 1\n'
    assert error(text + "frequency = 1e-320\n").field == "disturbance[1].frequency"
