"""The nominal run: one simulation on the box centre per controller × disturbance, drawn, never in a worst case.

A small study (a second-order family given by its bounds, two PIDs — with
and without DOB — two disturbances, 3 s) is run and written once; the tests
read what it wrote. Expected numbers come from the study's bounds: a constant
numerator interval has 2 Kharitonov polynomials, a quadratic denominator with
three non-degenerate intervals has 4, so 2 × 4 = 8 vertex plants; the centre
of the box is (6 + 10)/2 = 8 over (1, 4, 8).
"""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction
from itertools import product

import jsonschema
import numpy as np
import pytest

from design.simulation.metrics import METRICS, SIGNED, compute_metrics, worst_case
from design.simulation.simulate import simulate
from reports import load_study, results_schema, run_study, write_study
from reports.render.content import read_trajectories, report_content
from reports.result.study_result import StudyResult
from reports.run.simulate import simulate_study, study_runs, vertex_metrics
from reports.study.builder import build_study

STUDY = """
name = "nominal run"

[plant]
num_bounds = [[6.0, 10.0]]
den_bounds = [[0.8, 1.2], [3.0, 5.0], [6.0, 10.0]]

[dob]
q_order = 2
q_tau = 0.02

[[controller]]
type = "pid"
kp = 2.0
ki = 1.5
kd = 0.3
n = 100.0

[[controller]]
type = "pid"
name = "PID, no DOB"
dob = false
kp = 2.0
ki = 1.5
kd = 0.3
n = 100.0

[[disturbance]]
type = "step"
amplitude = 0.5
start = 1.0

[[disturbance]]
type = "sine"
amplitude = 0.2
frequency = 0.5
start = 1.0

[simulation]
horizon = 3.0
"""

CONTROLLERS = ("PID", "PID, no DOB")
DISTURBANCES = ("step", "sine")
VERTICES = 2 * 4


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    p = tmp_path_factory.mktemp("nominal") / "nominal.toml"
    p.write_text(STUDY)
    return p


@pytest.fixture(scope="module")
def folder(path):
    out = path.parent / "out"
    write_study(run_study(load_study(path)), out)
    return out


@pytest.fixture(scope="module")
def results(folder):
    return json.loads((folder / "results.json").read_text())


def test_one_nominal_run_per_controller_and_disturbance(results):
    runs = results["simulation"]["runs"]
    assert len(runs) == len(CONTROLLERS) * (VERTICES + 1) * len(DISTURBANCES) == 36
    nominal = sorted((r["controller"], r["disturbance"]) for r in runs if r["plant"] == "nominal")
    assert nominal == sorted(product(CONTROLLERS, DISTURBANCES))
    assert all(r["iae"] is not None and r["iae"] > 0 for r in runs if r["plant"] == "nominal")  # listed with metrics
    assert len({r["plant"] for r in runs}) == VERTICES + 1


def test_results_json_with_the_nominal_run_is_valid(results):
    validator = jsonschema.Draft202012Validator(results_schema())
    assert [e.message for e in validator.iter_errors(results)] == []


def test_the_nominal_run_is_the_box_centre(path):
    runs = study_runs(build_study(load_study(path)))
    nominal = [r for r in runs if r.describe()["plant"] == "nominal"]
    assert len(nominal) == len(CONTROLLERS) * len(DISTURBANCES)
    for r in nominal:
        assert r.plant.num.coeffs == (Fraction(8),)
        assert r.plant.den.coeffs == (Fraction(1), Fraction(4), Fraction(8))


def _worst(values: list[float | None], metric: str) -> float | None:
    """The worst case as the schema describes it: max (of |e| for the signed errors); unknown when any member's
    value is."""
    if any(v is None for v in values):
        return None
    return max(abs(v) for v in values) if metric in SIGNED else max(values)


def test_worst_case_is_over_the_vertex_plants_only(results):
    runs = results["simulation"]["runs"]
    cases = results["simulation"]["worst_case"]
    assert sorted((w["controller"], w["disturbance"]) for w in cases) == sorted(product(CONTROLLERS, DISTURBANCES))
    for w in cases:
        rows = [r for r in runs if (r["controller"], r["disturbance"]) == (w["controller"], w["disturbance"])
                and r["plant"] != "nominal"]
        assert w["members"] == len(rows) == VERTICES
        for m in METRICS:
            assert w[m] == _worst([r[m] for r in rows], m), (w["controller"], w["disturbance"], m)


def test_worst_case_equals_that_of_a_batch_without_the_nominal_run(path):
    study = load_study(path)
    with_nominal = simulate_study(study)
    vertex_runs = [r for r in with_nominal.runs if r.describe()["plant"] != "nominal"]
    assert len(vertex_runs) == len(CONTROLLERS) * VERTICES * len(DISTURBANCES)
    sim = study.simulation
    alone = worst_case(compute_metrics(simulate(vertex_runs, horizon=sim.horizon, sample_time=sim.sample_time)),
                       by=("controller", "disturbance"))
    got = {k: row for k, row in zip(with_nominal.worst_case.keys, with_nominal.worst_case.worst)}
    assert set(got) == set(alone.keys)
    for key, row in zip(alone.keys, alone.worst):
        np.testing.assert_allclose(got[key], row, rtol=1e-12, atol=0, equal_nan=True)
    assert list(with_nominal.worst_case.count) == [VERTICES] * len(alone.keys)


def test_a_nominal_run_worse_than_every_vertex_changes_no_worst_case(path):
    # Here the centre happens to lie inside the vertices' range for every metric; make its row the worst of all.
    sim = simulate_study(load_study(path))
    table = sim.metrics
    nominal = np.array([lab["plant"] == "nominal" for lab in table.labels])
    values = np.array(table.values)
    values[nominal] = 1e9
    worse = dataclasses.replace(table, values=values)
    assert np.all(worst_case(worse, by=("controller", "disturbance")).worst[:, METRICS.index("iae")] == 1e9)
    again = worst_case(vertex_metrics(worse), by=("controller", "disturbance"))
    assert again.keys == sim.worst_case.keys
    np.testing.assert_array_equal(again.worst, sim.worst_case.worst)
    np.testing.assert_array_equal(again.count, [VERTICES] * len(again.keys))


def test_the_envelope_draws_the_nominal_run(folder):
    result = StudyResult.from_json(json.loads((folder / "results.json").read_text()))
    traj = read_trajectories(folder)
    content = report_content(result, trajectories=traj)
    assert len(content.responses) == len(CONTROLLERS) * len(DISTURBANCES)
    for f in content.responses:
        assert f.line_label == "nominal plant" and f.plants == VERTICES + 1 and f.vertex_plants == VERTICES
        assert "nominal" in f.caption
        output = next(p for p in f.panels if p.quantity == "output")
        line = output.band.line
        group = [i for i, lab in enumerate(traj.labels) if (lab["controller"], lab["disturbance"]) ==
                 (f.controller, f.disturbance)]
        # the drawn line follows the nominal run's output, closer than any vertex plant's
        gap = {traj.labels[i]["plant"]: float(np.max(np.abs(np.interp(f.time, traj.time, traj.signals["y"][i]) - line)))
               for i in group}
        assert min(gap, key=gap.get) == "nominal"
        assert gap["nominal"] < 0.5 * min(v for k, v in gap.items() if k != "nominal")
        # and lies inside the envelope, which spans every run of the group
        assert np.all(output.band.low <= line + 1e-6) and np.all(line <= output.band.high + 1e-6)
        y = np.asarray(traj.signals["y"])[group]
        assert np.isclose(output.band.low.min(), y.min(), atol=1e-6) and np.isclose(output.band.high.max(), y.max(),
                                                                                    atol=1e-6)
    html = (folder / "report.html").read_text(encoding="utf-8")
    for g in content.response_groups:
        start = html.index(f'id="{g.id}"')
        svg = html[start:html.index("</svg>", start)]
        assert "y, nominal plant" in svg and "min/max over 9 plants" in svg
        assert "nominal plant (the centre of the coefficient box)" in g.caption
