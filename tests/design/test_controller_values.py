"""Controller values: exact, validated (errors name field and value), free gains and with_gains."""

from fractions import Fraction

import pytest

from design.control.values import DOB, MSMC, PID, PIDSMC, SMC, FreeGain, LowPass, TransferFunctionController
from design.errors import DesignError
from design.plant.transfer import TransferFunction


def test_decimals_are_kept_exact():
    pid = PID(0.1622, 0.05, 0, n=100)
    assert pid.kp == Fraction(811, 5000) and pid.ki == Fraction(1, 20)
    assert pid.law_params()[0] == 0.1622


@pytest.mark.parametrize("make, field, shown", [
    (lambda: PID(float("nan"), n=100), "kp", "nan"),
    (lambda: PID(1, n=-3), "n", "-3"),
    (lambda: PID(1), "n", "required"),
    (lambda: SMC((1.0, -2.0), 1), "c[1]", "-2.0"),
    (lambda: MSMC((1.0,), 1, "sigmoid", 0), "epsilon", "0"),
    (lambda: PIDSMC(1, 1, 1, 1, -0.5), "phi", "-0.5"),
    (lambda: FreeGain(2, 1), "upper", "1"),
    (lambda: PID(1, FreeGain(-1, 1), n=100), "ki", "-1"),
    (lambda: LowPass("x"), "lpf_tau", "'x'"),
])
def test_invalid_values_name_field_and_value(make, field, shown):
    with pytest.raises(DesignError) as info:
        make()
    assert info.value.field == field and shown in str(info.value)


def test_free_gains_in_a_stable_order_and_with_gains():
    pid = PID(FreeGain(0, 10), 1, FreeGain(0, 1, "0.1"), n=100)
    assert pid.free_gains() == ("kp", "kd") and not pid.is_fixed
    filled = pid.with_gains({"kd": "0.25", "kp": 2})
    assert filled.is_fixed and (filled.kp, filled.kd) == (2, Fraction(1, 4))
    assert pid.free_gains() == ("kp", "kd")  # the original is unchanged
    with pytest.raises(DesignError, match=r"\[0, 1\]"):
        pid.with_gains({"kd": 2})
    with pytest.raises(DesignError) as info:
        pid.with_gains({"ki": 2})
    assert info.value.field == "ki" and "free gains: kp, kd" in str(info.value)
    with pytest.raises(DesignError, match="free gain"):
        pid.law_params()


def test_ideal_form_derives_parallel_gains_and_refills():
    pid = PID.ideal(FreeGain(0, 10), FreeGain("0.01", 10), 0, n=50)
    assert pid.free_gains() == ("kp", "ti") and pid.ki is None
    fixed = pid.with_gains({"kp": 2, "ti": "0.5"})
    assert (fixed.ki, fixed.kd, fixed.form) == (4, 0, "ideal")


def test_surface_gain_is_one_name_for_all_coefficients():
    smc = SMC((FreeGain("0.001", 100), FreeGain("0.001", 100)), FreeGain(0, 50))
    assert smc.free_gains() == ("c", "k")
    done = smc.with_gains({"c": [10, 25], "k": 2})
    assert done.c == (10, 25) and done.sliding_params(3)["c"] == (25.0, 10.0, 1.0)
    with pytest.raises(DesignError, match="needs 2 entries"):
        smc.with_gains({"c": [10]})


def test_transfer_function_controller_must_be_proper():
    with pytest.raises(DesignError) as info:
        TransferFunctionController(TransferFunction([1, 2, 3], [1, 1]))
    assert info.value.field == "num"
    assert TransferFunctionController(TransferFunction([1], [1, 1])).free_gains() == ()


def test_dob_holds_the_one_exact_q():
    dob = DOB.umeno_hori(TransferFunction([1], [1, 1]), 2, "0.02", coefficients="butterworth")
    assert dob.q_form == "butterworth" and all(isinstance(c, Fraction) for c in dob.q.den.coeffs)
