"""Disturbance profiles: values against hand formulas, edges on the grid, noise."""

import numpy as np
import pytest

from design.simulation.disturbances import (BandLimitedNoise, Sawtooth, Sine, Square, Staircase, Step, Sum,
                                 check_on_grid, evaluate)
from design.errors import DesignError


def test_step_right_and_left_limits():
    d = Step(0.5, start=1.0, offset=0.1)
    t = np.array([0.0, 0.999, 1.0, 2.0])
    assert evaluate(d, t).tolist() == [0.0, 0.0, 0.6, 0.6]
    assert d.piecewise_linear(np.array([1.0]), "left").tolist() == [0.0]


def test_sine_matches_formula():
    d = Sine(2.0, 3.0, start=0.5)
    t = np.linspace(0, 2, 101)
    expected = np.where(t >= 0.5, 2.0 * np.sin(2 * np.pi * 3.0 * (t - 0.5)), 0.0)
    np.testing.assert_allclose(evaluate(d, t), expected, atol=1e-12)


def test_square_levels_and_edges():
    d = Square(1.0, 2.0, start=0.25, offset=0.5)  # period 0.5
    t = np.array([0.0, 0.25, 0.49, 0.5, 0.74, 0.75, 1.0])
    assert evaluate(d, t).tolist() == [0.0, 1.5, 1.5, -0.5, -0.5, 1.5, -0.5]
    # left limit at an edge is the old level
    assert d.piecewise_linear(np.array([0.5]), "left").tolist() == [1.5]


def test_sawtooth_ramp_and_reset():
    d = Sawtooth(1.0, 1.0)
    t = np.array([0.0, 0.25, 0.5, 0.999, 1.0])
    np.testing.assert_allclose(evaluate(d, t), [-1.0, -0.5, 0.0, 0.998, -1.0], atol=1e-12)
    np.testing.assert_allclose(d.piecewise_linear(np.array([1.0]), "left"), [1.0])


def test_staircase_height_and_levels():
    d = Staircase(0.5, step_height=0.2, start=1.0)
    t = np.array([0.5, 1.0, 1.49, 1.5, 2.0])
    np.testing.assert_allclose(evaluate(d, t), [0.0, 0.2, 0.2, 0.4, 0.6])
    d2 = Staircase(1.0, levels=(1.0, -1.0, 3.0))
    np.testing.assert_allclose(evaluate(d2, np.array([0.0, 1.0, 2.0, 5.0])), [1.0, -1.0, 3.0, 3.0])
    np.testing.assert_allclose(d2.piecewise_linear(np.array([1.0, 2.0]), "left"), [1.0, -1.0])


def test_sum_adds_parts():
    d = Sum((Step(1.0), Sine(1.0, 1.0)))
    t = np.array([0.25])
    np.testing.assert_allclose(evaluate(d, t), [2.0])
    assert len(d.sinusoids()) == 1


def test_edges_must_land_on_the_grid():
    check_on_grid(Square(1.0, 1.0, start=0.5), 0.001, 10.0)
    with pytest.raises(DesignError, match="frequency"):
        check_on_grid(Square(1.0, 3.0), 0.001, 1.0)  # half period 1/6 s
    with pytest.raises(DesignError, match="start"):
        check_on_grid(Step(1.0, start=0.0005), 0.001, 1.0)


def test_invalid_values_name_the_field():
    with pytest.raises(DesignError, match="frequency"):
        Sine(1.0, -1.0)
    with pytest.raises(DesignError, match="step_height"):
        Staircase(1.0)
    with pytest.raises(DesignError, match="amplitude"):
        Step(float("nan"))


def test_noise_is_seeded_band_limited_and_scaled():
    n = BandLimitedNoise(0.1, cutoff=20.0, seed=7)
    a = n.samples(4096, 0.001)
    b = n.samples(4096, 0.001)
    np.testing.assert_array_equal(a, b)
    assert a.std() == pytest.approx(0.1, rel=1e-12)
    freqs = np.fft.rfftfreq(4096, 0.001)
    spec = np.abs(np.fft.rfft(a))
    assert spec[freqs > 20.0].max() < 1e-9 * spec.max()
    assert not np.array_equal(a, BandLimitedNoise(0.1, cutoff=20.0, seed=8).samples(4096, 0.001))


from hypothesis import given, settings, strategies as st


@settings(derandomize=True, max_examples=60, deadline=None)
@given(kind=st.sampled_from(["square", "sawtooth"]), amp=st.floats(-2, 2), freq_k=st.integers(1, 20),
       start_k=st.integers(0, 50), offset=st.floats(-1, 1))
def test_left_and_right_limits_differ_only_at_breakpoints(kind, amp, freq_k, start_k, offset):
    h = 0.01
    freq = 1.0 / (2 * freq_k * h)  # half period = freq_k samples: edges on the grid
    cls = Square if kind == "square" else Sawtooth
    d = cls(amp, freq, start=start_k * h, offset=offset)
    check_on_grid(d, h, 2.0)
    t = np.arange(201) * h
    jumps = np.abs(d.piecewise_linear(t, "right") - d.piecewise_linear(t, "left")) > 1e-9
    edges = {round(bt / h) for _, bt in d.breakpoints(2.0)}
    assert set(np.nonzero(jumps)[0]) <= edges
