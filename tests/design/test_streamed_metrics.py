"""``simulate(..., metrics=True)``: the metrics of a batch a block of runs at a time, without its full-rate signals.

The truth is the path that holds everything: the whole batch simulated at
full rate with every signal, then :func:`compute_metrics` on it. The blocked
path must give the same numbers, the recorded signals at ``every`` must be
the full-rate ones decimated, and the rows must be in the order passed in —
on both engines, with blocks small enough that the batch is cut into many.
"The same" is to round-off: every metric is computed per run, but a run's
trajectory depends on the runs simulated beside it through the batch's shared
set-up (the sinusoid frequencies' slots of the discretization; on the numpy
engine also its padded grid and batched products). Measured on this batch:
at most 1e-15 (compiled) and 1.1e-11 (numpy) relative to max(1, |value|).
"""

import numpy as np
import pytest

from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.control.qfilter import umeno_hori_q
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.simulation import simulate as simulate_module
from design.simulation.disturbances import BandLimitedNoise, Sawtooth, Sine, Square, Staircase, Step
from design.simulation.metrics import METRICS, compute_metrics
from design.simulation.simulate import Run, simulate

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
LAWS = (PID(2.0, 2.0, 0.5, n=100.0), PID(2.0, 6.0, 0.5, n=100.0, u_max=1.5), SMC((20.0, 100.0), 2.0),
        MSMC((20.0, 100.0), 2.0, "sigmoid", 0.5), PIDSMC(10.0, 20.0, 1.0, 2.0, 0.5, omega=10.0))
DISTURBANCES = (None, Step(0.5, start=0.8), Sine(0.5, 5.0, start=0.8), Square(0.5, 10.0, start=0.8),
                Sawtooth(0.5, 10.0, start=0.8), Staircase(0.05, step_height=0.2, start=0.8))
HORIZON = 2.0


def _batch():
    """Every law × {plain, LPF, DOB, LPF + DOB} × every disturbance on the vertex plants; some runs with noise."""
    nominal = THIRD.nominal()
    dob = DOB(nominal, umeno_hori_q(3, 0.02, THIRD.relative_degree))
    vertices = THIRD.vertices()
    noise = BandLimitedNoise(0.01, 50.0, seed=3)
    runs = []
    for i, law in enumerate(LAWS):
        for j, strategy in enumerate((Strategy(law), Strategy(law, LowPass(0.01)), Strategy(law, None, dob),
                                      Strategy(law, LowPass(0.01), dob))):
            for k, dist in enumerate(DISTURBANCES):
                runs.append(Run(vertices[(i + j + k) % len(vertices)].tf, strategy, dist, 1.0 + 0.1 * k,
                                noise if (i + k) % 3 == 0 else None, nominal=nominal))
    return runs


#: Round-off allowed per engine, relative to max(1, |value|) (see the module docstring).
TOL = {"compiled": 1e-12, "numpy": 1e-10}


def _close(a, b, tol) -> bool:
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    finite = ~np.isnan(a)
    return bool(np.all(np.abs(a[finite] - b[finite]) <= tol * np.maximum(1.0, np.abs(b[finite]))))


def _in_order(traj, array):
    """Rows of ``array`` (in ``traj``'s order) put in the order the runs were passed in."""
    out = np.empty_like(array)
    out[np.asarray(traj.input_index, dtype=int)] = array
    return out


@pytest.fixture(scope="module")
def runs():
    return _batch()


@pytest.fixture(scope="module", params=["compiled", "numpy"])
def full(request, runs):
    traj = simulate(runs, horizon=HORIZON, engine=request.param)
    return request.param, traj, compute_metrics(traj)


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of a few runs: at 2,001 samples, 4 signals and the metrics' 15 arrays, 1 MB is 3 runs a block."""
    monkeypatch.setattr(simulate_module, "METRICS_BLOCK_BYTES", 1_000_000)


def test_metrics_equal_the_full_rate_batch(runs, full, small_blocks):
    engine, traj, table = full
    streamed = simulate(runs, horizon=HORIZON, engine=engine, record=(), metrics=True)
    assert streamed.metrics.names == METRICS
    assert _close(streamed.metrics.values, _in_order(traj, table.values), TOL[engine])
    assert streamed.input_index == tuple(range(len(runs)))
    assert streamed.runs == tuple(runs)
    assert streamed.y is None and streamed.u is None
    # the labels and onsets follow the rows
    order = list(traj.input_index)
    assert list(streamed.metrics.labels) == [table.labels[order.index(i)] for i in range(len(runs))]
    assert list(streamed.metrics.onsets) == [table.onsets[order.index(i)] for i in range(len(runs))]
    # a finite value of every metric occurs (the batch exercises each one)
    assert all(np.any(np.isfinite(streamed.metrics.column(name))) for name in METRICS)


def test_recorded_signals_are_the_full_rate_ones_decimated(runs, full, small_blocks):
    engine, traj, table = full
    every = 4
    streamed = simulate(runs, horizon=HORIZON, engine=engine, record=("u_c", "s", "noise"), every=every,
                        metrics=True)
    assert streamed.every == every
    assert np.array_equal(streamed.time, traj.time[::every])
    for name in ("u_c", "s", "noise"):
        assert _close(getattr(streamed, name), _in_order(traj, getattr(traj, name))[:, ::every], TOL[engine]), name
        assert not getattr(streamed, name).flags.writeable
    assert streamed.y is None and streamed.d is None
    assert _close(streamed.metrics.values, _in_order(traj, table.values), TOL[engine])


def test_metric_settings_are_passed_on(runs, full):
    engine, traj, _ = full
    some = runs[:12]
    streamed = simulate(some, horizon=HORIZON, engine=engine, record=(), metrics={"band": 0.05, "cutoff": 20.0})
    alone = simulate(some, horizon=HORIZON, engine=engine)
    table = compute_metrics(alone, band=0.05, cutoff=20.0)
    assert streamed.metrics.settings == {"band": 0.05, "cutoff": 20.0, "tail": 0.05}
    assert _close(streamed.metrics.values, _in_order(alone, table.values), TOL[engine])
    assert not _close(streamed.metrics.values, _in_order(alone, compute_metrics(alone).values), TOL[engine])


def test_one_block_is_the_same_as_many(runs, small_blocks):
    many = simulate(runs, horizon=HORIZON, record=("y",), metrics=True)
    simulate_module.METRICS_BLOCK_BYTES = 1 << 30
    one = simulate(runs, horizon=HORIZON, record=("y",), metrics=True)
    assert _close(many.metrics.values, one.metrics.values, TOL["compiled"])
    assert _close(many.y, one.y, TOL["compiled"])
    assert dict(many.groups) == dict(one.groups)


def test_an_empty_batch_has_an_empty_table():
    traj = simulate([], horizon=HORIZON, metrics=True)
    assert traj.metrics.values.shape == (0, len(METRICS))


@pytest.mark.parametrize("metrics, field", [
    (1, "metrics"), ("yes", "metrics"), ({"bandwidth": 0.1}, "metrics"), ({"band": 2.0}, "metrics.band"),
    ({"cutoff": 0.0}, "metrics.cutoff"), ({"tail": float("nan")}, "metrics.tail"),
])
def test_bad_metrics_are_refused_naming_the_field(runs, metrics, field):
    with pytest.raises(DesignError) as info:
        simulate(runs[:2], horizon=HORIZON, metrics=metrics)
    assert info.value.field == field


def test_a_budget_below_one_run_at_full_rate_is_refused_before_simulating(runs):
    # 2,001 samples × 19 arrays × 8 bytes = 304 kB per run at full rate; the recorded y at every 4 is 4 kB per run
    with pytest.raises(DesignError) as info:
        simulate(runs[:4], horizon=HORIZON, record=("y",), every=4, metrics=True, memory_budget=100_000)
    assert info.value.field == "horizon"
    assert "one run's metrics at full rate" in info.value.detail


def test_decimated_trajectories_still_refuse_compute_metrics(runs):
    traj = simulate(runs[:2], horizon=HORIZON, every=4, metrics=True)
    with pytest.raises(DesignError):
        compute_metrics(traj)
    alone = simulate(runs[:2], horizon=HORIZON)
    assert _close(traj.metrics.values, _in_order(alone, compute_metrics(alone).values), TOL["compiled"])


def test_the_batch_is_cut_into_blocks_of_the_budget(runs, small_blocks, monkeypatch):
    # 1 MB // (8 bytes × 2,001 samples × (4 signals + 15 arrays) = 304,152 bytes) = 3 runs a block: 120 runs, 40 blocks
    sizes = []
    real = simulate_module.compute_metrics

    def spy(traj, **settings):
        sizes.append(len(traj.runs))
        assert traj.every == 1 and traj.d is not None  # the metrics see every sample of what they need
        return real(traj, **settings)

    monkeypatch.setattr(simulate_module, "compute_metrics", spy)
    simulate(runs, horizon=HORIZON, record=(), metrics=True)
    assert len(runs) == 120 and sizes == [3] * 40
