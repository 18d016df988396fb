"""from_control / from_scipy return the system's structure, not the round-off's.

Expected values: the paper's plants as typed (paper §III, §V, §VI); a
state-space round trip must give them back with the same relative degree and
coefficients equal within round-off (python-control and scipy compute the
realization and ``ss2tf`` independently of dobsmc).
"""

import warnings

import numpy as np
import pytest

control = pytest.importorskip("control")
from scipy import signal

from design import DCMotor, DesignError, TransferFunction, from_control, from_scipy
from design.plant.interop import CONVERSION_RTOL, drop_negligible_leading

PAPER = {
    "third order": ([24], [1, 9, 26, 24]),
    "second order": ([88.76], [1, 24, 53.25]),
    "dc motor": tuple([float(c) for c in p] for p in DCMotor("2", "0.5", "0.02", "0.2", "0.1").coefficients()),
    "paper dc motor": ([0.6], [0.00676, 0.1622, 0.36]),
}


def systems(num, den):
    A, B, C, D = signal.tf2ss(num, den)
    yield "control.ss(tf)", from_control, control.ss(control.tf(num, den))
    yield "control.tf", from_control, control.tf(num, den)
    yield "control.tf2ss", from_control, control.tf2ss(num, den)
    T, _ = np.linalg.qr(np.random.default_rng(0).standard_normal((len(den) - 1,) * 2))  # seeded rotation
    yield "control.ss rotated coordinates", from_control, control.ss(T @ A @ T.T, T @ B, C @ T.T, D)
    yield "scipy StateSpace", from_scipy, signal.StateSpace(A, B, C, D)
    yield "scipy lti(num, den)", from_scipy, signal.lti(num, den)
    yield "scipy lti(A, B, C, D)", from_scipy, signal.lti(A, B, C, D)
    yield "scipy ZerosPolesGain", from_scipy, signal.ZerosPolesGain(*signal.tf2zpk(num, den))


CASES = [(name, label, conv, sys) for name, (num, den) in PAPER.items() for label, conv, sys in systems(num, den)]


@pytest.mark.parametrize("name, label, convert, sys", CASES, ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_paper_plants_keep_relative_degree_and_coefficients(name, label, convert, sys):
    num, den = PAPER[name]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no BadCoefficients or other warning from the conversion
        tf = convert(sys)
    original = TransferFunction(num, den)
    assert tf.relative_degree == original.relative_degree
    got, want = tf.normalized(), original.normalized()
    assert got.den.to_float() == pytest.approx(want.den.to_float(), rel=1e-10)
    assert got.num.to_float() == pytest.approx(want.num.to_float(), rel=1e-10)


def test_round_off_is_kept_with_rtol_zero_so_the_rule_is_what_drops_it():
    sys = control.ss(control.tf([24], [1, 9, 26, 24]))
    assert from_control(sys, rtol=0).relative_degree < 3  # the round-off terms of ss2tf
    assert from_control(sys).relative_degree == 3 and CONVERSION_RTOL == 1e-9


def test_frequency_scale_keeps_genuine_small_leading_coefficients():
    # (s + 1000)^2 / (s + 1000)^3: coefficients span 1 … 1e9, none is round-off
    num, den = np.poly([-1000.0, -1000.0]), np.poly([-1000.0] * 3)
    tf = from_control(control.tf(num, den))
    assert tf.relative_degree == 1 and tf.num.degree == 2
    kept, dropped = drop_negligible_leading([1e-6, 1.0], [1, 1], rtol=1e-9)
    assert dropped == 0 and kept.tolist() == [1e-6, 1.0]


def test_trailing_and_interior_coefficients_are_not_touched():
    kept, dropped = drop_negligible_leading([1.0, 1e-14, 1e-15], [1, 2, 1])
    assert dropped == 0 and kept.tolist() == [1.0, 1e-14, 1e-15]


@pytest.mark.parametrize("rtol", [-1e-9, 1.0, float("nan"), "1e-9", True, None])
def test_rtol_is_checked(rtol):
    with pytest.raises(DesignError, match="^rtol: must be a number in"):
        from_control(control.tf([1], [1, 1]), rtol=rtol)


def test_discrete_time_mimo_and_foreign_objects_are_refused():
    with pytest.raises(DesignError, match="^sys: is discrete time"):
        from_control(control.tf([1], [1, 0.5], 0.1))
    with pytest.raises(DesignError, match="^sys: is discrete time"):
        from_scipy(signal.dlti([1], [1, 0.5], dt=0.1))
    with pytest.raises(DesignError, match="^sys: must be SISO"):
        from_control(control.ss(np.eye(2) * -1, np.eye(2), np.eye(2), np.zeros((2, 2))))
    with pytest.raises(DesignError, match="^sys: must be SISO"):
        from_scipy(signal.StateSpace(-np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))))
    with pytest.raises(DesignError, match="^sys: must be a python-control"):
        from_control(signal.lti([1], [1, 1]))
    with pytest.raises(DesignError, match="^sys: must be a scipy.signal lti"):
        from_scipy(control.tf([1], [1, 1]))
