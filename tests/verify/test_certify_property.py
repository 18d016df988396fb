"""Property: certify is sound on random small families (hypothesis, derandomized).

Whenever it certifies, 2,000 random members of the box are all stable
(numpy roots, batched); whenever it returns a counterexample, that member lies
in the box and its closed loop really has a root with Re >= 0 (exact Routh
and numpy agree).
"""

from fractions import Fraction

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify.certify import certify
from verify import pid, transfer_function
from verify.robust.falsify import batch_max_real_part
from verify.robust.routh import is_hurwitz
from verify.verdict import Verdict

#: The verifier settings the study schema fixes for every study (not [verification] keys).
FIXED = {"edge_fraction": FALSIFICATION_EDGE_FRACTION, "balancing_sweeps": BALANCING_SWEEPS}

small = st.integers(1, 20)
width = st.sampled_from([Fraction(0), Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(9, 10)])


@st.composite
def families(draw):
    order = draw(st.integers(2, 3))
    den_nominal = [1] + [draw(small) for _ in range(order)]
    den = [[c * (1 - w), c * (1 + w)] for c, w in zip(den_nominal, [Fraction(0)] + [draw(width) for _ in range(order)])]
    n = draw(small)
    wn = draw(width)
    plant = IntervalPlant.from_bounds([[n * (1 - wn), n * (1 + wn)]], den)
    kind = draw(st.sampled_from(["pid", "tf"]))
    if kind == "pid":
        kp, ki, kd = (Fraction(draw(st.integers(0, 40)), 10) for _ in range(3))
        C = pid(kp, ki, kd, n=draw(st.sampled_from([5, 20, 100])))
    else:
        C = transfer_function([draw(st.integers(-5, 10)), draw(st.integers(1, 10))],
                              [1, draw(st.integers(0, 10))])
    return plant, C


def members(plant, F1, F2, rng, count):
    N, D = plant.sample(rng, count)
    rows = [np.polyadd(np.polymul(F1, d), np.polymul(F2, n)) for n, d in zip(N, D)]
    width_ = max(len(r) for r in rows)
    return np.array([np.pad(r, (width_ - len(r), 0)) for r in rows])


@settings(derandomize=True, max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(families())
def test_certified_means_stable_samples_and_counterexamples_are_real(family):
    plant, C = family
    cert = certify(plant, C, margin=0, samples=100, seed=0, **FIXED)
    F1, F2 = cert.loop.F1.to_float(), cert.loop.F2.to_float()
    if cert.verdict is Verdict.CERTIFIED:
        worst = batch_max_real_part(members(plant, F1, F2, np.random.default_rng(0), 2000))
        assert np.all(worst < 1e-9), f"certified but a sampled member has Re = {worst.max()}"
    elif cert.verdict is Verdict.COUNTEREXAMPLE:
        cx = cert.counterexample
        num, den = Poly(cx.num), Poly(cx.den)
        assert plant.num.contains(num) and plant.den.contains(den)
        delta = cert.loop.delta(num, den)
        assert not is_hurwitz(delta)
        assert np.max(np.roots(delta.to_float()).real) >= -1e-9
        assert complex(cx.root).real >= 0
    else:
        assert not cert.certified  # NOT_CERTIFIED claims nothing; it must not be reported as certified


@st.composite
def dob_families(draw):
    plant, C = draw(families())
    from verify import disturbance_observer

    centre = plant.nominal()
    gain = draw(st.sampled_from([Fraction(1, 4), Fraction(1), Fraction(3)]))
    dob = disturbance_observer(plant, q_order=plant.relative_degree + draw(st.integers(0, 1)),
                               q_tau=draw(st.sampled_from(["0.01", "0.1", "0.5"])),
                               pn_num=[c * gain for c in centre.num.coeffs], pn_den=centre.den.coeffs)
    return plant, C, dob


@settings(derandomize=True, max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dob_families())
def test_dob_loops_certified_means_stable_samples(family):
    plant, C, dob = family
    cert = certify(plant, C, dob=dob, margin=0, samples=100, seed=0, **FIXED)
    F1, F2 = cert.loop.F1.to_float(), cert.loop.F2.to_float()
    if cert.verdict is Verdict.CERTIFIED:
        worst = batch_max_real_part(members(plant, F1, F2, np.random.default_rng(1), 2000))
        assert np.all(worst < 1e-9)
    elif cert.verdict is Verdict.COUNTEREXAMPLE:
        cx = cert.counterexample
        num, den = Poly(cx.num), Poly(cx.den)
        assert plant.num.contains(num) and plant.den.contains(den)
        assert not is_hurwitz(cert.loop.delta(num, den))
