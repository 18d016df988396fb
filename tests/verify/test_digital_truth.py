"""The digital-loop prover against constructed truth: families stable where sampling looks, unstable inside.

Every family in ``tests/verify/fixtures/thin_unstable/`` is a study whose
continuous loop is certified and whose digital loop at the study's sample
time is Schur stable at every corner of the coefficient box, along the 32
generalized Kharitonov segments and at 200 seeded random members — yet one
interior member (its JSON sidecar) has a pole with ``|z| > 1``, which a
sample-by-sample simulation confirms. A sound whole-box prover must never
certify such a family. Every fact is re-derived here by the independent
model of :mod:`tests.verify.digital_truth`, which is itself checked against
verify's own hybrid loop.
"""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from reports.run.verify import verify_study
from reports.study.builder import build_controllers
from reports.study.loader import load_study, loads_study
from reports.study.schema import BALANCING_SWEEPS
from verify.digital.certify import certify_digital
from verify.digital.loop import DigitalLaw, digital_law, hybrid_loop, spectral_radius as verify_radius
from verify.robust.observer import disturbance_observer
from verify.verdict import Verdict

from tests.verify.digital_truth import (FIXTURES, Law, Observer, assert_no_certified_unstable, box_of_study, corners,
                                        kharitonov_segment_points, law_of_study, observer_of_study,
                                        random_members, radius_of_members, simulate_output, spectral_radius)

FAMILIES = sorted(FIXTURES.glob("*.toml"))


def _sidecar(path):
    return json.loads(path.with_suffix(".json").read_text())


# --------------------------------------------------------------------------- the two models agree

PLANTS = [([8.0], [1.0, 4.0, 8.0]), ([24.0], [1.0, 9.0, 26.0, 24.0]), ([2.0, 5.0], [1.0, 3.0, 7.0, 4.0]),
          ([9.0e4], [1.0, 6.0, 9.0e4])]
LAWS = [Law(2.0, 1.5), Law(2.0, 1.5, 0.3, 100.0), Law(2.0, 1.5, 0.3, 100.0, 0.01), Law(0.5, 0.0, 0.1, 50.0)]


@pytest.mark.parametrize("with_dob", [False, True], ids=["plain", "dob"])
@pytest.mark.parametrize("law", LAWS, ids=["pi", "pid", "pid+lpf", "pd"])
@pytest.mark.parametrize("plant", PLANTS, ids=["second", "third", "zero", "resonant"])
def test_independent_model_agrees_with_verifiers_hybrid_loop(plant, law, with_dob):
    # two derivations of the same loop: verify's exact hybrid system J·e^{Fh} (augmented state, phase or
    # observable coordinates, the DOB realized as a filter) against the ZOH of the analog transfer function
    # closed with the discrete PID's own state space
    num, den = plant
    h = 0.01
    dob = observer = None
    if with_dob:
        dob = disturbance_observer(IntervalPlant.fixed(num, den), q_order=len(den) - len(num) + 1, q_tau=0.02)
        f = lambda p: tuple(float(c) for c in p.coeffs)
        observer = Observer(f(dob.pn_num), f(dob.pn_den), f(dob.q_num), f(dob.q_den))
    exact_law = DigitalLaw("pid", tuple(Fraction(x) for x in (law.kp, law.ki, law.kd, law.n)),
                           lpf_tau=None if law.lpf_tau is None else Fraction(law.lpf_tau))
    theirs = verify_radius(hybrid_loop(exact_law, Poly(num), Poly(den), "0.01", dob=dob))[0]
    ours = spectral_radius(num, den, h, law, observer)
    assert ours == pytest.approx(theirs, rel=1e-9, abs=1e-9)


def test_simulation_and_spectral_radius_agree_on_growth():
    # a third derivation of stability: the sample-by-sample recursion grows like |z|^k
    num, den, law = [9.0e4], [1.0, 6.0, 9.0e4], Law(2.0, 1.5)
    z = spectral_radius(num, den, 0.01, law)
    assert z > 1
    y = simulate_output(num, den, 0.01, law, samples=120)
    rate = np.log(np.abs(y[100:120]).max() / np.abs(y[80:100]).max()) / 20
    assert rate == pytest.approx(np.log(z), rel=0.05)


# --------------------------------------------------------------------------- the fixture families


def test_the_constructed_families_are_there():
    """Two families exist: one third-order resonant plant under PI and under PID, at h = 0.1 s (the same plant
    with an LPF, and second-order plants, had their worst member on a corner or a generalized Kharitonov
    segment)."""
    assert len(FAMILIES) >= 2, f"only {len(FAMILIES)} families in {FIXTURES}"


@pytest.fixture(scope="module", params=FAMILIES, ids=[p.stem for p in FAMILIES])
def family(request):
    study = load_study(request.param)
    assert len(study.controllers) == 1
    return request.param, study


def test_continuous_loop_is_certified(family):
    _, study = family
    (r,) = verify_study(study, digital=None)
    assert r.certificate is not None and r.continuous_verdict is Verdict.CERTIFIED, r.why


def test_sampling_finds_no_unstable_member(family):
    path, study = family
    box, law, dob = box_of_study(study), law_of_study(study), observer_of_study(study)
    h = float(study.simulation.sample_time)
    members = corners(box) + kharitonov_segment_points(box, 50) + random_members(box, 200, seed=0)
    worst = radius_of_members(members, h, law, dob).max()
    assert worst < 1.0
    assert worst == pytest.approx(_sidecar(path)["sampled_max_modulus"], abs=1e-9)


def test_interior_member_is_unstable_and_inside_the_box(family):
    path, study = family
    box, law, dob = box_of_study(study), law_of_study(study), observer_of_study(study)
    h = float(study.simulation.sample_time)
    side = _sidecar(path)
    num, den = np.array(side["member"]["num"]), np.array(side["member"]["den"])
    p = np.concatenate([num, den])
    assert np.all(box.lower <= p) and np.all(p <= box.upper)
    z = spectral_radius(num, den, h, law, dob)
    assert z > 1.0
    assert z == pytest.approx(side["modulus"], abs=1e-9)
    assert radius_of_members(corners(box), h, law, dob).max() == pytest.approx(side["vertex_max_modulus"], abs=1e-9)
    assert 0 < side["unstable_fraction"] < 0.05


def test_simulation_diverges_at_the_member_and_converges_at_the_centre(family):
    path, study = family
    law, dob = law_of_study(study), observer_of_study(study)
    h = float(study.simulation.sample_time)
    side = _sidecar(path)
    y = simulate_output(side["member"]["num"], side["member"]["den"], h, law, dob, samples=20000)
    early, late = np.abs(y[:2000]).max(), np.abs(y[-2000:]).max()
    assert late > 1e3 * early
    num, den = box_of_study(study).centre()
    y = simulate_output(num, den, h, law, dob, samples=20000)
    assert np.abs(y[-2000:] - 1.0).max() < 1e-3  # settles on the step reference


def test_whole_box_proof_does_not_certify_the_family(family):
    _, study = family
    (r,) = verify_study(study, digital="certify")
    assert r.digital is not None and r.digital.verdict is not Verdict.CERTIFIED, r.digital.reason
    assert assert_no_certified_unstable(study, digital=r.digital) == 0
    # the loop that runs is not proven, so the controller is not certified either
    assert r.verdict is not Verdict.CERTIFIED, r.why


# --------------------------------------------------------------------------- property: certified means stable


def _study_text(nominal, tol, kp, ki, h):
    num, den = nominal
    return (f'name = "random family"\n[plant]\n'
            f"den_bounds = [[1.0, 1.0], [{den[1] * (1 - tol)!r}, {den[1] * (1 + tol)!r}], "
            f"[{den[2] * (1 - tol)!r}, {den[2] * (1 + tol)!r}]]\n"
            f"num_bounds = [[{num[0] * (1 - tol)!r}, {num[0] * (1 + tol)!r}]]\n"
            f'[[controller]]\ntype = "pid"\nkp = {kp!r}\nki = {ki!r}\nkd = 0.0\n'
            f"[simulation]\nsample_time = {h!r}\nhorizon = 10.0\n")


@settings(derandomize=True, max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(omega=st.floats(2.0, 40.0), zeta=st.floats(0.1, 1.0), gain=st.floats(0.5, 5.0), tol=st.floats(0.05, 0.30),
       kp=st.floats(0.1, 5.0), ki=st.floats(0.0, 5.0), h=st.sampled_from([0.005, 0.01, 0.02, 0.05]))
def test_a_certified_digital_loop_has_no_unstable_member(omega, zeta, gain, tol, kp, ki, h):
    nominal = ([gain * omega ** 2], [1.0, 2 * zeta * omega, omega ** 2])
    study = loads_study(_study_text(nominal, tol, round(kp, 3), round(ki, 3), h))
    plant = study.plant.family
    (built,) = build_controllers(study)
    cert = certify_digital(plant, digital_law(built.value, plant, lpf=built.lpf), h, samples=20, seed=0, pieces=(1,),
                           balancing_sweeps=BALANCING_SWEEPS)
    assert_no_certified_unstable(study, samples=100, seed=1, digital=cert)
