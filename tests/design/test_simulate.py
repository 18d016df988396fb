"""Batch simulator against scipy solve_ivp on the same sampled-data loop, and its invariants."""

import numpy as np
import pytest

from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.simulation.disturbances import BandLimitedNoise, Sawtooth, Sine, Square, Staircase, Step
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.control.qfilter import umeno_hori_q
from design.simulation.simulate import Run, simulate
from design.plant.transfer import TransferFunction

from tests.design.sampled_reference import reference

SECOND = IntervalPlant.from_nominal([88.76], [1, 24, 53.25], 0.2)
THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)

# the test's own profiles (onset 0.1 s, for short horizons), not benchmarks/paper_matrix.py's: tests do not
# import the hand-run benchmarks
DISTURBANCES = {
    "step": Step(0.5, start=0.1),
    "sine": Sine(0.5, 5.0, start=0.1),
    "square": Square(0.5, 10.0, start=0.1),
    "sawtooth": Sawtooth(0.5, 10.0, start=0.1),
    "staircase": Staircase(0.05, step_height=0.2, start=0.1),
}


def _strategies(family):
    nominal = family.nominal()
    r = family.relative_degree
    dob = DOB(nominal, umeno_hori_q(3, 0.02, r))
    if r == 2:
        base = [PID(1.0, 3.0, 0.05, n=100.0), MSMC((10.0,), 1.0, "sigmoid", 0.5), PIDSMC(10.0, 20.0, 1.0, 1.0, 0.5)]
    else:
        base = [PID(2.0, 2.0, 0.5, n=100.0), MSMC((20.0, 100.0), 2.0, "tanh", 0.5), PIDSMC(10.0, 20.0, 1.0, 2.0, 0.5, omega=10.0)]
    out = []
    for j, c in enumerate(base):
        out.append(Strategy(c))
        out.append(Strategy(c, LowPass(0.01) if j != 1 else None, dob))
    return out


def _cases():
    cases = []
    for f, family in enumerate((SECOND, THIRD)):
        vertices = family.vertices()
        for i, strat in enumerate(_strategies(family)):
            for j, (dname, dist) in enumerate(DISTURBANCES.items()):
                if (i // 2 + j + f) % 2:  # half the grid (fast); each family covers the other half
                    continue
                cases.append((vertices[(i * 5 + j) % len(vertices)].tf, strat, dname, dist, family.nominal()))
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def batch():
    runs = [Run(p, s, d, 1.0, nominal=nom, labels={"case": k}) for k, (p, s, _, d, nom) in enumerate(CASES)]
    return simulate(runs, horizon=0.3, sample_time=1e-3)


def test_cases_cover_every_controller_and_disturbance():
    kinds = {(type(s.controller).__name__, s.dob is not None, dn) for _, s, dn, _, _ in CASES}
    for c in ("PID", "MSMC", "PIDSMC"):
        for dob in (False, True):
            assert {dn for k, o, dn in kinds if k == c and o == dob} == set(DISTURBANCES)


@pytest.mark.parametrize("k", range(len(CASES)), ids=[f"{type(c[1].controller).__name__}-{c[1].name}-{c[2]}" for c in CASES])
def test_batch_agrees_with_solve_ivp_sampled_loop(batch, k):
    plant, strat, _, dist, nominal = CASES[k]
    row = batch.row(k)
    assert batch.runs[row].describe()["case"] == str(k)
    y_ref, u_ref = reference(plant, strat, dist, horizon=0.3, h=1e-3, model=nominal)
    np.testing.assert_allclose(batch.y[row], y_ref, rtol=0, atol=1e-6)
    np.testing.assert_allclose(batch.u_c[row], u_ref, rtol=0, atol=1e-5)


@pytest.mark.parametrize("strategy", [
    Strategy(PID(1.0, 3.0, 0.05, n=100.0)),
    Strategy(MSMC((10.0,), 1.0, "tanh", 0.5), LowPass(0.01), DOB(SECOND.nominal(), umeno_hori_q(3, 0.02, 2))),
], ids=["PID", "M-SMC+LPF+DOB"])
def test_converges_to_the_continuous_loop_at_least_linearly(strategy):
    plant = SECOND.vertices()[3].tf
    dist = Step(0.5, start=0.2)
    T = 0.4
    y_ct, _ = reference(plant, strategy, dist, horizon=T, h=4e-3, model=SECOND.nominal(), continuous=True)
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        tr = simulate([Run(plant, strategy, dist, nominal=SECOND.nominal())], horizon=T, sample_time=h)
        stride = int(round(4e-3 / h))
        errors.append(np.abs(tr.y[0, ::stride] - y_ct).max())
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[1] > 1.8 and errors[1] / errors[2] > 1.8, errors


def test_sign_smc_quasi_sliding_invariants():
    # Ṡ = −b K sign(S) − b d on the nominal plant: after reaching, |S| stays within one
    # sample's change b (K + |d|) h, and |e| within that band divided by c.
    plant = SECOND.nominal()
    K, c, h, d = 0.5, 10.0, 1e-3, 0.2
    b = 88.76
    tr = simulate([Run(plant, Strategy(SMC((c,), K)), Step(d, start=1.0))], horizon=2.0, sample_time=h)
    band = b * (K + d) * h
    t = tr.time
    s = tr.s[0]
    reach = c * 1.0 / (b * (K - d))  # |S(0)| = c·e(0) = c
    after = t > reach + 0.1
    assert np.abs(s[after]).max() <= 1.05 * band
    assert np.sqrt(np.mean(s[after] ** 2)) <= band
    e = 1.0 - tr.y[0]
    late = t > 1.6
    assert np.abs(e[late]).max() <= 1.05 * band / c + 1e-3
    # the switching actually chatters: u changes sign pattern every sample or so
    assert np.abs(np.diff(tr.u_c[0][after])).max() > 0.9 * K


def test_batch_composition_does_not_change_results():
    p = SECOND.vertices()[0].tf
    runs = [Run(p, Strategy(PID(1.0, 3.0, 0.05, n=100.0)), Step(0.5, start=0.1)),
            Run(p, Strategy(SMC((10.0,), 0.5)), Sine(0.5, 5.0, start=0.1)),
            Run(p, Strategy(MSMC((10.0,), 1.0, "tanh", 0.5)), None)]
    together = simulate(runs, horizon=0.2)
    for i, r in enumerate(runs):
        alone = simulate([r], horizon=0.2)
        # the batch's small GEMMs may sum in another order than a lone run: equal up to round-off
        np.testing.assert_allclose(together.y[together.row(i)], alone.y[0], rtol=0, atol=1e-13)


def test_noise_enters_the_measurement_reproducibly():
    p = SECOND.nominal()
    noise = BandLimitedNoise(0.01, cutoff=50.0, seed=3)
    runs = [Run(p, Strategy(PID(1.0, 3.0, 0.05, n=100.0)), noise=noise), Run(p, Strategy(PID(1.0, 3.0, 0.05, n=100.0)))]
    a = simulate(runs, horizon=0.2)
    b = simulate(runs, horizon=0.2)
    np.testing.assert_array_equal(a.y, b.y)
    np.testing.assert_allclose(a.noise[a.row(0)], noise.samples(201, 1e-3))
    assert np.abs(a.y[a.row(0)] - a.y[a.row(1)]).max() > 1e-5


@pytest.mark.parametrize("kwargs, field", [
    ({"horizon": 0.0}, "horizon"),
    ({"horizon": 1.0, "sample_time": -1.0}, "sample_time"),
    ({"horizon": 1.0005}, "horizon"),
])
def test_bad_settings_name_the_field(kwargs, field):
    run = Run(SECOND.nominal(), Strategy(PID(1.0, n=100.0)))
    with pytest.raises(DesignError) as info:
        simulate([run], **kwargs)
    assert info.value.field == field


def test_disturbance_edge_off_grid_is_rejected():
    run = Run(SECOND.nominal(), Strategy(PID(1.0, n=100.0)), Square(1.0, 3.0))
    with pytest.raises(DesignError, match="sample time"):
        simulate([run], horizon=1.0)


def test_improper_or_biproper_plant_is_rejected():
    with pytest.raises(DesignError, match="strictly proper"):
        Run(TransferFunction([1, 1], [1, 2]), Strategy(PID(1.0, n=100.0)))


def test_sum_of_sinusoids_at_two_frequencies_and_a_ramp():
    # two ω slots and a sawtooth ramp in one profile, PID with an actuator limit (clamping active)
    from design.simulation.disturbances import Sum

    plant = SECOND.vertices()[5].tf
    dist = Sum((Sine(0.3, 5.0, start=0.05), Sine(0.2, 7.0, start=0.1), Sawtooth(0.2, 10.0, start=0.1)))
    strat = Strategy(PID(3.0, 20.0, 0.05, u_max=1.2, n=100.0), LowPass(0.01))
    tr = simulate([Run(plant, strat, dist), Run(plant, Strategy(PID(1.0, 3.0, 0.05, n=100.0)), Step(0.2))], horizon=0.3)
    y_ref, u_ref = reference(plant, strat, dist, horizon=0.3, h=1e-3)
    assert np.max(np.abs(u_ref)) == pytest.approx(1.2)  # the limit is reached
    np.testing.assert_allclose(tr.y[tr.row(0)], y_ref, rtol=0, atol=1e-6)
