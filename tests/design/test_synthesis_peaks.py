"""The peak-sensitivity limits of gain synthesis (design.synthesis.sensitivity and its constraints in minimax).

Independent truths used here:

- the loop gain from the block diagram, evaluated with numpy complex arithmetic: the PID
  ``C(jω) = kp + ki/(jω) + kd·N·jω/(jω + N)``, the low-pass filter ``1/(τ jω + 1)`` on its output,
  the DOB's equivalent controller ``(C + Q/Pn)/(1 − Q)`` (the outer controller's command plus
  ``Q/Pn·y`` and ``Q·u`` fed back, paper Fig. 2), ``S = 1/(1 + C_eq·P)``, ``T = 1 − S``;
- the verifier's generalized Kharitonov segments (``verify.robust.segments``);
- a dense evaluation of ``|S(jω)|`` (numpy) over the segment plants at many positions and
  frequencies, as a second method beside the grid the optimizer constrains.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from design.control.gains import FreeGain
from design.control.linear import PID, LowPass
from design.control.sliding import SMC
from design.control.values import DOB
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.transfer import TransferFunction
from design.simulation.disturbances import Step
from design.synthesis import CertifierVerdict, Limits, SynthesisOptions, SynthesisProblem, synthesize
from design.synthesis.laws_of import decision_entries
from design.synthesis.minimax import PEAK_MARGIN
from design.synthesis.sensitivity import PER_DECADE, frequency_grid, loop_gain_function, segment_plants
from verify.robust.segments import generalized_kharitonov_segments

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
STEP = Step(0.5, 2.0)


def free_pid(upper=50):
    return PID(FreeGain(0, upper), FreeGain(0, upper), FreeGain(0, upper), n=100)


def _polyval(tf_part, s):
    return np.polyval(np.array(tf_part.to_float(), dtype=float), s)


def numpy_sensitivity(gains, plant: TransferFunction, omega, *, lpf_tau=None, dob=None, n=100.0):
    """``S(jω)`` from the block diagram with numpy complex numbers (see the module docstring)."""
    s = 1j * np.asarray(omega, dtype=float)
    kp, ki, kd = gains
    C = kp + ki / s + kd * n * s / (s + n)
    if lpf_tau is not None:
        C = C / (lpf_tau * s + 1)
    if dob is not None:
        Q = _polyval(dob.q.num, s) / _polyval(dob.q.den, s)
        Pn = _polyval(dob.pn.num, s) / _polyval(dob.pn.den, s)
        C = (C + Q / Pn) / (1 - Q)
    P = _polyval(plant.num, s) / _polyval(plant.den, s)
    return 1 / (1 + C * P)


def numpy_complementary(gains, plant: TransferFunction, omega, **kwargs):
    """``T(jω) = L/(1 + L)`` with ``L = 1/S − 1`` from :func:`numpy_sensitivity`'s block diagram."""
    L = 1 / numpy_sensitivity(gains, plant, omega, **kwargs) - 1
    return L / (1 + L)


@pytest.mark.parametrize("with_dob,with_lpf", [(False, False), (False, True), (True, False), (True, True)])
def test_loop_gain_is_the_block_diagrams_to_round_off(with_dob, with_lpf):
    dob = DOB.umeno_hori(THIRD.nominal(), 3, 0.02) if with_dob else None
    lpf = LowPass("0.01") if with_lpf else None
    problem = SynthesisProblem(THIRD, free_pid(), lpf=lpf, dob=dob)
    entries = decision_entries(problem.controller)
    plants = [tf for _, tf in segment_plants(THIRD)][::4]
    omegas = np.array([0.05, 0.7, 3.1, 12.0, 55.0, 400.0])
    fn = loop_gain_function(problem, entries, plants, omegas)
    rng = np.random.default_rng(3)
    for gains in rng.uniform(0.1, 8.0, size=(3, 3)):
        re, im = (np.asarray(v, dtype=float).ravel() for v in fn(gains))
        L = (re + 1j * im).reshape(len(plants), len(omegas))
        for i, tf in enumerate(plants):
            kw = {"lpf_tau": 0.01 if with_lpf else None, "dob": dob}
            S, T = numpy_sensitivity(gains, tf, omegas, **kw), numpy_complementary(gains, tf, omegas, **kw)
            np.testing.assert_allclose(np.abs(1 / (1 + L[i])), np.abs(S), rtol=1e-12, atol=0)
            np.testing.assert_allclose(np.abs(L[i] / (1 + L[i])), np.abs(T), rtol=1e-10, atol=0)


def test_the_nlps_peak_rows_are_one_minus_the_squared_peaks_over_the_limits():
    from types import SimpleNamespace

    from design.synthesis.minimax import _peaks

    dob = DOB.umeno_hori(THIRD.nominal(), 3, 0.02)
    problem = SynthesisProblem(THIRD, free_pid(), dob=dob, limits=Limits(ms_max=1.8, mt_max=1.3))
    entries = decision_entries(problem.controller)
    plants = [tf for _, tf in segment_plants(THIRD)][:5]
    omegas = [0.3, 2.0, 9.0, 70.0]
    rows, _ = _peaks(problem, entries, SimpleNamespace(peak_plants=[("p", tf) for tf in plants], omegas=omegas))
    gains = [2.5, 3.0, 0.7]
    got = np.asarray(rows(gains), dtype=float).ravel()
    S = np.concatenate([numpy_sensitivity(gains, tf, omegas, dob=dob) for tf in plants])
    T = np.concatenate([numpy_complementary(gains, tf, omegas, dob=dob) for tf in plants])
    ms, mt = (1 - PEAK_MARGIN) * 1.8, (1 - PEAK_MARGIN) * 1.3
    expected = np.concatenate([1 - np.abs(S) ** 2 / ms ** 2, 1 - np.abs(T) ** 2 / mt ** 2])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_segment_plants_are_the_verifiers_segments_at_their_positions():
    ours = {(tf.num.coeffs, tf.den.coeffs) for _, tf in segment_plants(THIRD)}
    theirs = set()
    for seg in generalized_kharitonov_segments(THIRD):
        for lam in (Fraction(0), Fraction(1, 2), Fraction(1)):
            num, den = seg.member(lam)
            theirs.add((TransferFunction(num, den).num.coeffs, TransferFunction(num, den).den.coeffs))
    assert ours == theirs
    # 2 numerator x 4 denominator Kharitonov vertices, and the mid-points of the 12 distinct edges
    assert len(ours) == 8 + 12


def test_the_grid_covers_the_loops_frequencies():
    problem = SynthesisProblem(THIRD, free_pid(), dob=DOB.umeno_hori(THIRD.nominal(), 3, 0.02))
    grid = frequency_grid(problem)
    # nominal poles 2, 3, 4 rad/s; derivative filter 100 rad/s; Q's poles 50 rad/s
    assert grid[0] == pytest.approx(0.2) and grid[-1] == pytest.approx(1000.0)
    assert np.all(np.diff(np.log10(grid)) <= 1 / PER_DECADE + 1e-12)


@pytest.mark.parametrize("kwargs,field", [
    ({"ms_max": 1.0}, "limits.ms_max"), ({"ms_max": float("nan")}, "limits.ms_max"),
    ({"ms_max": "2"}, "limits.ms_max"), ({"mt_max": 0}, "limits.mt_max"), ({"mt_max": float("inf")}, "limits.mt_max"),
])
def test_bad_peak_limits_name_their_field(kwargs, field):
    with pytest.raises(DesignError) as info:
        Limits(**kwargs)
    assert info.value.field == field


def test_peak_limits_are_refused_for_a_sliding_law():
    smc = SMC((FreeGain(1, 100), FreeGain(1, 500)), FreeGain(0, 20))
    with pytest.raises(DesignError) as info:
        SynthesisProblem(THIRD, smc, limits=Limits(ms_max=2.0))
    assert info.value.field == "limits.ms_max" and "linear loops" in info.value.detail


def test_a_frequency_needs_a_counterexample_plant():
    with pytest.raises(DesignError) as info:
        CertifierVerdict(False, "stub", None, frequency=1.0)
    assert info.value.field == "frequency"


def _dense_ms(gains, *, positions=33, omegas=np.logspace(-2, 3, 3000)):
    """The largest |S| over the segment plants at ``positions`` points each and a dense grid (numpy)."""
    worst = 0.0
    for seg in generalized_kharitonov_segments(THIRD):
        for lam in np.linspace(0, 1, positions):
            num, den = seg.member(Fraction(lam).limit_denominator(10**6))
            worst = max(worst, float(np.max(np.abs(numpy_sensitivity(gains, TransferFunction(num, den), omegas)))))
    return worst


@pytest.fixture(scope="module")
def tight():
    """A short synthesis with a tight Ms limit and a stub certifier that returns one frequency counterexample."""
    hard = TransferFunction([28.8], [0.8, 7.2, 20.8, 19.2])  # a corner of the box: largest gain, smallest coefficients
    answers = [CertifierVerdict(False, "stub: |S| too large there", hard, frequency=5.0),
               CertifierVerdict(True, "stub: certified")]
    seen = []

    def certifier(controller):
        seen.append(controller)
        return answers[len(seen) - 1]

    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0, sample_time=0.002,
                               limits=Limits(ms_max=1.4))
    return synthesize(problem, certifier=certifier, options=SynthesisOptions(starts=1, simulate=False)), hard


def test_a_tight_ms_limit_is_met_on_the_grid_and_matters(tight):
    res, _ = tight
    assert res.success, res.status
    assert res.grid_peaks["ms"] <= 1.4 * (1 - PEAK_MARGIN) * (1 + 1e-6)
    assert "ms_max" in res.active_limits
    # the limit matters: the unconstrained optimum of this problem (kp 7.27, ki 25.8, kd 4.81) breaks it
    assert _dense_ms([7.27418, 25.8316, 4.81336]) > 1.4


def test_a_frequency_counterexample_joins_the_peak_constraints_not_the_scenarios(tight):
    res, hard = tight
    assert [r.scenarios for r in res.rounds] == [8, 8]  # the time-domain scenarios did not grow
    assert res.peak_plants == len(segment_plants(THIRD)) + 1 and res.certified is True
    assert res.peak_frequencies == len(frequency_grid(res.problem)) + 1
    assert res.rounds[0].frequency == 5.0
    gains = [float(res.gains[k]) for k in ("kp", "ki", "kd")]
    assert abs(numpy_sensitivity(gains, hard, [5.0])[0]) <= 1.4 * (1 - PEAK_MARGIN) * (1 + 1e-6)


def test_the_rigorous_recheck_makes_a_tight_design_meet_its_limit():
    margins = pytest.importorskip("verify.robust.margins", reason="verify.robust.margins is not merged yet")
    from verify.robust.closed_loop import closed_loop
    from verify.robust.linear_controller import linear_controller

    def certifier(controller):  # the rigorous worst case over the box; a violated bound returns its plant and ω
        ms = margins.robust_margins(closed_loop(THIRD, linear_controller(controller, THIRD))).ms
        if ms.bounded and ms.bound <= 1.4:
            return CertifierVerdict(True, f"Ms <= {ms.bound:.4g}")
        return CertifierVerdict(False, f"Ms bound {ms.bound:.4g} > 1.4", TransferFunction(ms.num, ms.den),
                                frequency=ms.frequency)

    problem = SynthesisProblem(THIRD, free_pid(), disturbances=(("step", STEP),), horizon=4.0, sample_time=0.002,
                               limits=Limits(ms_max=1.4))
    res = synthesize(problem, certifier=certifier, options=SynthesisOptions(starts=1, simulate=False))
    assert res.certified is True, res.reason
    ms = margins.robust_margins(closed_loop(THIRD, linear_controller(res.controller, THIRD))).ms
    assert ms.bounded and ms.value <= ms.bound <= 1.4
    # a second method: dense in frequency and along every segment, beyond the optimizer's grid
    assert _dense_ms([float(res.gains[k]) for k in ("kp", "ki", "kd")]) <= 1.4
