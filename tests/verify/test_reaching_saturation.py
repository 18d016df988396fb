"""Reaching certificates of the controller as declared: actuator limit ``u_max`` and low-pass
filter ``lpf_tau`` (issue 8).

The counterexamples are the issue's: the paper's 88.76/(s² + 24 s + 53.25) ±10 % SMC study
(c = 10, k = 4, region |y| <= 2, |ẏ| <= 50, d_max = 0.5) with ``u_max = 0.5`` (at y = ẏ = 0,
r = 1, S = 10 and d = −0.5 the command saturates at 0.5, u + d = 0, S stays 10) or
``lpf_tau = 1`` (the filtered command is 0 at t = 0); the PID-surface SMC with ``u_max = 0.5``
or ``lpf_tau = 0.5``. The property test checks every issued certificate pointwise at the
corners of region × box × ±d_max in exact arithmetic, with Ṡ written here from the plant's
differential equation (not from verify.sliding.reaching's Δ/needed-gain algebra).
"""

import itertools
import textwrap
from fractions import Fraction as F

import pytest
from hypothesis import given, settings, strategies as st

from design.plant.interval_plant import IntervalPlant
from reports.study import load_study
from reports.study.builder import build_controller
from reports.run.verify import reaching_spec, verify_study
from verify.certificate import certificate_document, certificate_entry, check_certificate
from verify.sliding.reaching import OperatingRegion, SlidingSurface, reaching_condition
from verify.verdict import NotApplicable, Verdict

STUDY = textwrap.dedent("""
    name = "SMC motor"
    [plant]
    num = [88.76]
    den = [1.0, 24.0, 53.25]
    tolerance = 0.10
    [[controller]]
    {controller}
    [simulation]
    horizon = 3.0
""")
SMC = ('type = "smc"\nc = 10.0\nk = 4.0\nd_max = 0.5\neta = 1.0\noutput_bounds = [2.0, 50.0]\n'
       'initial_surface = 10.0\n')
PIDSMC = ('type = "pidsmc"\nlambda1 = 10.0\nlambda2 = 1.0\nlambda3 = 1.0\nk_sw = 6.0\nphi = 0.05\n'
          'd_max = 0.5\neta = 1.0\noutput_bounds = [2.0, 50.0]\nerror_bound = 2.0\ninitial_surface = 10.0\n')


def verify_one(tmp_path, controller: str):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(controller=controller.replace("\n", "\n    ")))
    study = load_study(path)
    # these are the continuous-time certificates; the PID-surface SMC's digital loop at h = 1 ms is
    # refuted (K/φ·b·h ≈ 12 > 2), which tests/verify/test_digital_loop.py covers
    (result,) = verify_study(study, digital=None)
    return study, result


@pytest.mark.parametrize("base, extra, why", [
    (SMC, "u_max = 0.5", "actuator limit u_max = 0.5"),
    (SMC, "lpf_tau = 1.0", "low-pass filter on the control signal (lpf_tau = 1)"),
    (PIDSMC, "u_max = 0.5", "actuator limit u_max = 0.5"),
    (PIDSMC, "lpf_tau = 0.5", "low-pass filter on the control signal (lpf_tau = 0.5)"),
])
def test_issue_counterexamples_get_no_reaching_certificate(tmp_path, base, extra, why):
    _, plain = verify_one(tmp_path, base)
    assert plain.certificate.certified and plain.certificate.reaching.verdict is Verdict.CERTIFIED
    _, declared = verify_one(tmp_path, base + extra + "\n")
    rc = declared.certificate.reaching
    assert not declared.certificate.certified and rc.verdict is Verdict.NOT_CERTIFIED
    assert rc.reaching_time_bound is None
    assert why in rc.reason and why in declared.certificate.reason


def test_u_max_and_lpf_tau_are_in_the_certificate_inputs(tmp_path):
    entries = {}
    for extra in ("", "u_max = 0.5\n", "lpf_tau = 1.0\n", "u_max = 100.0\n"):
        _, r = verify_one(tmp_path, SMC + extra)
        entries[extra] = certificate_entry(r.certificate, kind="smc")
    inputs = {k: e["inputs"]["reaching"] for k, e in entries.items()}
    assert inputs[""]["u_max"] is None and inputs[""]["lpf_tau"] is None
    assert inputs["u_max = 0.5\n"]["u_max"] == "1/2"
    assert inputs["lpf_tau = 1.0\n"]["lpf_tau"] == "1"
    assert len({e["inputs_sha256"] for e in entries.values()}) == 4
    for entry in entries.values():
        assert check_certificate(certificate_document([entry])).valid


def test_the_saturation_counterexample_holds_pointwise():
    # the issue's state: nominal plant, y = ẏ = 0, S = 10 > 0, d = −0.5: with u = sat(4) = 0.5,
    # ÿ = b(u + d) = 0 and Ṡ = −c ẏ − ÿ = 0 > −η: the reaching condition fails
    b = F("88.76")
    u = min(F(4), F(1, 2))
    ydd = b * (u - F(1, 2))
    assert -10 * 0 - ydd == 0


def test_saturation_that_never_acts_keeps_the_certificate(tmp_path):
    _, r = verify_one(tmp_path, SMC + "u_max = 100.0\n")
    rc = r.certificate.reaching
    assert r.certificate.certified and "never acts" in rc.reason
    assert rc.command_bound <= 100 and rc.reaching_time_bound == 10


def test_a_limit_above_the_saturated_need_keeps_the_certificate(tmp_path):
    # between the saturated-input level (≈ 12.87) and the command bound (≈ 13.09):
    # saturation acts, and the limit itself satisfies the reaching condition
    _, r = verify_one(tmp_path, SMC + "u_max = 13.0\n")
    rc = r.certificate.reaching
    assert rc.saturation_level_needed <= 13 < rc.command_bound
    assert r.certificate.certified and "saturated command still reaches" in rc.reason


def test_numerator_whose_leading_interval_contains_zero_is_refused_with_the_reason():
    from reports.study import ControllerSpec

    plant = IntervalPlant.from_bounds([[-0.2, 0.5]], [[1, 1], [24, 24], [53, 54]])
    spec = ControllerSpec("smc", "SMC", {"c": (10.0,), "k": 4.0, "d_max": 0.5, "eta": 1.0,
                                          "output_bounds": (2.0, 50.0)}, None, None, False)
    reason = reaching_spec(build_controller(spec, "controller[0]", relative_degree=2), plant, False)
    assert isinstance(reason, NotApplicable) and "changes sign" in reason.reason
    with pytest.raises(ValueError, match="high-frequency gain"):
        reaching_condition(plant, SlidingSurface([1, 10]), switching_gain=4, d_max=F(1, 2), eta=1,
                           region=OperatingRegion([2, 50]))


# --------------------------------------------------------------------------- property test


def _pointwise_ok(plant_box, nominal, surface, integral, K, dmax, eta, Y, E, u_max):
    """σ·Ṡ <= −η at every corner of region × box × ±d_max, for σ = ±1 (S's sign is free: r and ∫e are).

    Plant: a2 ÿ + a1 ẏ + a0 y = b (u + d); e = r − y, so ė = −ẏ, ë = −ÿ.
    S = c_I ∫e + c1 ė + c0 e, Ṡ = c_I e − c0 ẏ − c1 ÿ.
    u_eq: Ṡ = 0 at the nominal plant with d = 0.
    """
    c1, c0 = surface
    A2, A1, A0, B = nominal
    for (a2, a1, a0, b) in itertools.product(*plant_box):
        for y, yd, e, d, sigma in itertools.product((-Y[0], Y[0]), (-Y[1], Y[1]), (-E, E), (-dmax, dmax), (-1, 1)):
            u_eq = (A2 / B) * ((integral * e - c0 * yd) / c1 + (A1 * yd + A0 * y) / A2)
            u = u_eq + K * sigma
            if u_max is not None:
                u = max(-u_max, min(u_max, u))
            ydd = (-a1 * yd - a0 * y + b * (u + d)) / a2
            s_dot = integral * e - c0 * yd - c1 * ydd
            if sigma * s_dot > -eta:
                return False
    return True


rationals = lambda lo, hi: st.integers(int(lo * 4), int(hi * 4)).map(lambda n: F(n, 4))


@settings(derandomize=True, max_examples=150, deadline=None)
@given(a1=rationals(0.25, 30), a0=rationals(0.25, 60), b=rationals(1, 100), width=st.sampled_from([0, F(1, 20), F(1, 10), F(1, 5)]),
       c0=rationals(0.25, 20), pid=st.booleans(), ci=rationals(0.25, 5), K=rationals(0, 40),
       dmax=rationals(0, 2), eta=rationals(0.25, 3), Y0=rationals(0.25, 5), Y1=rationals(0.25, 20),
       E=rationals(0.25, 5), u_max=st.one_of(st.none(), rationals(0.25, 120)),
       lpf=st.one_of(st.none(), st.just(F(1, 10))))
def test_property_every_issued_certificate_holds_at_the_corners(a1, a0, b, width, c0, pid, ci, K, dmax, eta,
                                                                 Y0, Y1, E, u_max, lpf):
    box = [(x * (1 - width), x * (1 + width)) for x in (F(1), a1, a0, b)]  # a2, a1, a0, b
    plant = IntervalPlant.from_bounds([list(box[3])], [list(box[0]), list(box[1]), list(box[2])])
    nominal = (F(1), a1, a0, b)  # the box centre
    integral = ci if pid else F(0)
    surface = SlidingSurface([1, c0], integral)
    region = OperatingRegion([Y0, Y1], E if pid else None)
    cert = reaching_condition(plant, surface, switching_gain=K, d_max=dmax, eta=eta, region=region,
                              u_max=u_max, lpf_tau=lpf)
    if lpf is not None:
        assert cert.verdict is not Verdict.CERTIFIED
    if cert.verdict is Verdict.CERTIFIED:
        assert _pointwise_ok(box, nominal, (F(1), c0), integral, K, dmax, eta, (Y0, Y1), E if pid else F(0), u_max)
    # without a limit, the exact needed gain is also necessary at the corners (the checker is not vacuous)
    if u_max is None and lpf is None and cert.surface_hurwitz:
        assert (cert.verdict is Verdict.CERTIFIED) == _pointwise_ok(
            box, nominal, (F(1), c0), integral, K, dmax, eta, (Y0, Y1), E if pid else F(0), None)


def test_property_draws_issue_certificates_with_a_limit():
    # the property test above must see certified studies with u_max; one by hand, both arguments
    plant = IntervalPlant.from_bounds([[F(88.76) * F(9, 10), F(88.76) * F(11, 10)]],
                                      [[1, 1], [F(216, 10), F(264, 10)], [F(47925, 1000), F(58575, 1000)]])
    for u_max in (F(100), F(13)):
        cert = reaching_condition(plant, SlidingSurface([1, 10]), switching_gain=4, d_max=F(1, 2), eta=1,
                                  region=OperatingRegion([2, 50]), u_max=u_max)
        assert cert.verdict is Verdict.CERTIFIED
        assert _pointwise_ok([(F(1), F(1)), (F(216, 10), F(264, 10)), (F(47925, 1000), F(58575, 1000)),
                              (F(88.76) * F(9, 10), F(88.76) * F(11, 10))],
                             (F(1), F(24), F(5325, 100), F(88.76)), (F(1), F(10)), F(0), F(4), F(1, 2), F(1),
                             (F(2), F(50)), F(0), u_max)
