"""The search of the box interior: it finds a worst case no vertex reaches, and never reports less than the vertices.

The family with an interior worst case is a resonance. With the plant
``P = 1/(s² + a1 s + a0)``, a proportional controller ``u = −kp·y`` (reference
0) and an input disturbance ``d = sin(ω t)``, the output is
``Y/D = 1/(s² + a1 s + a0 + kp)``, whose steady-state amplitude

    |y| = 1 / |a0 + kp − ω² + j·a1·ω|

peaks at ``a0 = ω² − kp`` with the value ``1/(a1·ω)``. With ``kp = 1``,
``ω = 2 rad/s``, ``a1 ∈ [0.5, 1]``, ``a0 ∈ [1, 9]`` that is ``a0 = 3`` — a
quarter of the way into the box — at ``a1 = 0.5`` (the amplitude falls with
``a1``): amplitude 1.0, against ``1/|−2 + j| = 0.447`` at the closest vertex
``(a0, a1) = (1, 0.5)``. Every metric of ``y`` or of ``u = −kp·y`` (ITAE, peak
and total variation of u) follows: the worst plant is an interior point of the
``a1 = 0.5`` face, above every Kharitonov vertex (the four corners). A dense
grid of the box simulated directly gives the maximum the search must reach.
"""

import math

import numpy as np
import pytest

from design.control import MSMC, PID, Strategy
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.transfer import TransferFunction
from design.simulation.disturbances import Sine, Step
from design.simulation.interior import box_coordinates, box_plant, latin_hypercube, search_interior, searched_metrics
from design.simulation.metrics import compute_metrics
from design.simulation.simulate import Run, simulate

RESONANT = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [0.5, 1.0], [1.0, 9.0]])
KP, OMEGA = 1.0, 2.0
P_ONLY = Strategy(PID(kp=KP, ki=0, kd=0, n=100))
SINE = Sine(1.0, OMEGA / (2 * math.pi))
HORIZON, H = 20.0, 0.01
METRICS = ("itae", "peak_u", "tv_u")


def _template():
    return Run(RESONANT.nominal(), P_ONLY, SINE, reference=0.0, labels=(("controller", "P"), ("disturbance", "sine")))


def _tf(family, x):
    bp = box_plant(family, x)
    return TransferFunction(list(bp.num), list(bp.den))


@pytest.fixture(scope="module")
def dense_grid():
    """The metrics on a 3 × 81 grid of (a1, a0), simulated directly: (points, values)."""
    points = [(x1, x0) for x1 in (0.0, 0.5, 1.0) for x0 in np.linspace(0.0, 1.0, 81)]
    runs = [Run(_tf(RESONANT, p), P_ONLY, SINE, reference=0.0) for p in points]
    traj = simulate(runs, horizon=HORIZON, sample_time=H)
    table = compute_metrics(traj)  # the study's own metrics, not the search's evaluator
    values = np.column_stack([table.column(m) for m in METRICS])[np.argsort(traj.input_index)]
    return np.array(points), values


@pytest.fixture(scope="module")
def found():
    return search_interior(RESONANT, [_template()], horizon=HORIZON, sample_time=H, metrics=METRICS,
                           samples=8, rounds=8, seed=3)


def test_the_closed_form_puts_the_resonance_inside_the_box():
    a0 = OMEGA**2 - KP
    assert 1.0 < a0 < 9.0
    amplitude = lambda a0, a1: 1 / abs(a0 + KP - OMEGA**2 + 1j * a1 * OMEGA)  # noqa: E731
    assert amplitude(a0, 0.5) == pytest.approx(1.0)
    assert max(amplitude(a0, a1) for a0 in (1.0, 9.0) for a1 in (0.5, 1.0)) == pytest.approx(1 / math.sqrt(5))


def test_the_dense_grid_has_its_worst_plant_inside_above_every_vertex(dense_grid):
    points, values = dense_grid
    corners = [i for i, (x1, x0) in enumerate(points) if x1 in (0.0, 1.0) and x0 in (0.0, 1.0)]
    for j, name in enumerate(METRICS):
        i = int(np.argmax(values[:, j]))
        a0 = 1.0 + 8.0 * points[i, 1]
        assert points[i, 0] == 0.0 and 2.5 < a0 < 3.5, (name, points[i])  # the resonance a0 = ω² − kp = 3
        assert values[i, j] > 1.5 * values[corners, j].max(), name
    # the peak of |u| = kp·|y| is the closed form's resonance amplitude (1.0) plus a transient below 1 %
    assert values[:, METRICS.index("peak_u")].max() == pytest.approx(1.0, rel=0.01)


def test_the_search_finds_the_interior_worst_case(found, dense_grid):
    points, values = dense_grid
    corners = [i for i, (x1, x0) in enumerate(points) if x1 in (0.0, 1.0) and x0 in (0.0, 1.0)]
    for j, name in enumerate(METRICS):
        case = found.case(name, controller="P")
        assert case.value >= 0.99 * values[:, j].max(), name
        assert case.value > values[corners, j].max() and case.improved, name
        assert case.vertex_value == pytest.approx(values[corners, j].max(), rel=1e-9), name
        assert case.vertex_label == "N:K1=K2=K3=K4/D:K1"  # (a0, a1) = (lower, lower): the corner nearest the peak
        assert 2.5 < case.plant.den[2] < 3.5 and case.plant.den[1] == 0.5, (name, case.plant)
        assert RESONANT.contains(TransferFunction(list(case.plant.num), list(case.plant.den)))
    assert found.coordinates == ("den[1]", "den[2]")


def test_the_value_is_the_metric_of_the_plant_reported(found):
    """Re-simulate each plant found on its own: its metric is the value reported (a lower bound attained)."""
    cases = [found.case(m, controller="P") for m in METRICS]
    runs = [Run(TransferFunction(list(c.plant.num), list(c.plant.den)), P_ONLY, SINE, reference=0.0) for c in cases]
    traj = simulate(runs, horizon=HORIZON, sample_time=H)
    table = compute_metrics(traj)
    for i, c in enumerate(cases):
        assert table.column(c.metric)[traj.row(i)] == pytest.approx(c.value, rel=1e-9)


def test_same_seed_same_result_and_the_seed_is_used():
    args = dict(horizon=HORIZON, sample_time=H, metrics=("itae",), samples=8, rounds=2, directions=1)
    a = search_interior(RESONANT, [_template()], seed=5, **args)
    b = search_interior(RESONANT, [_template()], seed=5, **args)
    c = search_interior(RESONANT, [_template()], seed=6, **args)
    assert a.cases == b.cases and a.runs == b.runs
    assert a.cases[0].plant != c.cases[0].plant  # other samples and directions, another point


def test_never_below_the_vertex_worst_on_the_paper_family():
    third = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    controllers = (("PID", PID(2.0, 1.5, 0.3, n=100.0)), ("M-SMC", MSMC((10.0, 25.0), 2.0, "sigmoid", 0.05)))
    templates = [Run(third.nominal(), Strategy(c), d, labels=(("controller", name), ("disturbance", dn)))
                 for name, c in controllers
                 for dn, d in (("step", Step(0.5, start=1.0)), ("none", None))]
    result = search_interior(third, templates, horizon=2.0, sample_time=2e-3, samples=3, rounds=1, directions=2)
    assert len(result.cases) == 4 * 4
    for c in result.cases:
        assert c.value >= c.vertex_value and c.improved == (c.value > c.vertex_value)
        assert all(0.0 <= x <= 1.0 for x in c.plant.coordinates)
    # one call for the vertices, one for the samples with the first round
    assert result.simulations == 2 and result.non_finite == 0


def test_a_monotone_metric_keeps_its_vertex():
    """P-control of ``1/(s + a0)``: the error ``a0/(a0 + kp)·(...)`` grows with ``a0`` at every instant, so the
    ITAE is worst at the upper vertex ``a0 = 3`` and no interior plant can beat it."""
    family = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [1.0, 3.0]])
    run = Run(family.nominal(), Strategy(PID(kp=2.0, ki=0, kd=0, n=100)), labels=(("controller", "P"),))
    result = search_interior(family, [run], horizon=3.0, sample_time=0.01, metrics=("itae",), samples=6, rounds=4)
    case = result.cases[0]
    assert not case.improved and case.value == case.vertex_value
    assert case.plant.coordinates == (1.0,) and case.plant.den == (1.0, 3.0)


def test_given_vertex_values_are_used_as_simulated():
    vertices = RESONANT.vertices()
    traj = simulate([Run(v.tf, P_ONLY, SINE, reference=0.0) for v in vertices], horizon=HORIZON, sample_time=H)
    vv = searched_metrics(traj, METRICS)[np.argsort(traj.input_index)][None]
    args = dict(horizon=HORIZON, sample_time=H, metrics=METRICS, samples=4, rounds=1)
    given = search_interior(RESONANT, [_template()], vertex_values=vv, **args)
    simulated = search_interior(RESONANT, [_template()], **args)
    assert given.cases == simulated.cases and given.simulations == simulated.simulations - 1


def test_searched_metrics_are_compute_metrics():
    third = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    runs = [Run(v.tf, Strategy(PID(2.0, 1.5, 0.3, n=100.0)), d, reference=r)
            for v in third.vertices()[:3] for d in (Step(0.5, start=1.0), None) for r in (1.0, -2.0)]
    traj = simulate(runs, horizon=2.0, sample_time=2e-3)
    names = ("iae", "ise", "itae", "itse", "overshoot", "peak_u", "energy_u", "tv_u")
    table = compute_metrics(traj)
    expected = np.column_stack([table.column(n) for n in names])
    np.testing.assert_allclose(searched_metrics(traj, names), expected, rtol=1e-12, atol=0)


def test_latin_hypercube_fills_every_stratum():
    pts = latin_hypercube(7, 3, np.random.default_rng(1))
    assert pts.shape == (7, 3) and np.all((pts >= 0) & (pts < 1))
    for j in range(3):
        assert sorted(np.floor(pts[:, j] * 7).astype(int)) == list(range(7))


def test_box_plant_and_coordinates():
    names, lo, hi, free = box_coordinates(RESONANT)
    assert names == ("den[1]", "den[2]") and free.tolist() == [2, 3]
    assert box_plant(RESONANT, [1.0, 0.25]).den == (1.0, 1.0, 3.0)
    with pytest.raises(DesignError) as e:
        box_plant(RESONANT, [1.5, 0.0])
    assert e.value.field == "x"


@pytest.mark.parametrize("kwargs, field", [
    ({"samples": -1}, "samples"), ({"rounds": 1.5}, "rounds"), ({"seed": True}, "seed"),
    ({"directions": 0}, "directions"), ({"metrics": ("rise_time",)}, "metrics"), ({"metrics": ()}, "metrics"),
    ({"vertex_values": np.zeros((1, 2, 4))}, "vertex_values"),
])
def test_bad_settings_name_their_argument(kwargs, field):
    with pytest.raises(DesignError) as e:
        search_interior(RESONANT, [_template()], horizon=1.0, sample_time=0.01, **kwargs)
    assert e.value.field == field
