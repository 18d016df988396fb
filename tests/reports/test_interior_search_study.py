"""The study's interior search: the ``simulation.search`` keys, ``results.json``'s ``simulation.search``, the text.

The vertex worst cases must stay what they were (the search is reported beside them, never instead), and
``search = 0`` must leave the simulation's results as they were without the search.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib

import jsonschema
import pytest
from typer.testing import CliRunner

from reports import StudyError, StudyResult, parse_study, results_schema, run_study
from reports.cli import app
from reports.run.simulate import SEARCH_LABELS, simulate_study
from reports.study.builder import build_study

runner = CliRunner()

# spelled out here: a second-order box, a PID and an M-SMC, a step and no disturbance, 1.5 s at 2 ms
BODY = """
name = "t"
[plant]
num = [8.0]
den = [1.0, 4.0, 8.0]
tolerance = 0.2
[[controller]]
type = "pid"
kp = 2.0
ki = 1.0
kd = 0.1
n = 100.0
[[controller]]
type = "msmc"
c = [5.0]
k = 1.0
switching = "sigmoid"
epsilon = 0.05
dob = false
[[disturbance]]
type = "step"
amplitude = 0.5
start = 1.0
[simulation]
horizon = 1.5
sample_time = 0.002
"""

SEARCHED = ("itae", "overshoot", "peak_u", "tv_u")


def study(extra: str = ""):
    return parse_study(tomllib.loads(BODY + extra))


@pytest.fixture(scope="module")
def searched():
    s = study("search = 3\nsearch_rounds = 2\n")
    return s, simulate_study(s)


@pytest.fixture(scope="module")
def unsearched():
    return simulate_study(study("search = 0\n"))


def test_defaults():
    sim = study().simulation
    assert (sim.search, sim.search_rounds, sim.search_directions) == (4, 1, 1)


@pytest.mark.parametrize("line, field", [
    ("search = -1", "simulation.search"), ("search = 2.5", "simulation.search"),
    ('search = "4"', "simulation.search"), ("search = true", "simulation.search"),
    ("search = 100000", "simulation.search"), ("search_rounds = -1", "simulation.search_rounds"),
    ("search_directions = 0", "simulation.search_directions"),
])
def test_a_bad_value_is_one_line_naming_the_key(line, field):
    with pytest.raises(StudyError) as info:
        study(line + "\n")
    assert info.value.field == field and "\n" not in str(info.value)


def test_a_bad_value_is_exit_2_on_the_command_line(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BODY + "search = -3\n")
    result = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: simulation.search:"), lines


def test_every_case_is_searched_from_the_vertex_worst_case(searched):
    s, result = searched
    family = build_study(s).plant
    payload = result.payload()["search"]
    # one case per controller × disturbance (the worst-case groups) × searched metric
    groups = {(w["controller"], w["disturbance"]): w for w in result.payload()["worst_case"]}
    assert len(payload["cases"]) == len(groups) * len(SEARCHED)
    assert payload["labels"] == {"vertex": "vertices", "search": "search (lower bound on the true worst case)"}
    assert payload["settings"]["samples"] == 3 and payload["settings"]["rounds"] == 2
    for c in payload["cases"]:
        # the vertex value is the worst case the table reports over the vertex plants, unchanged
        assert c["vertex"]["value"] == groups[(c["controller"], c["disturbance"])][c["metric"]]
        assert c["search"]["value"] >= c["vertex"]["value"]
        assert c["improved"] == (c["search"]["value"] > c["vertex"]["value"])
        plant = c["search"]["plant"]
        assert family.contains(family.member(plant["num"], plant["den"]))
        assert c["vertex"]["plant"] in {v.label for v in family.vertices()}


def test_search_zero_leaves_the_simulation_as_before(searched, unsearched):
    _, result = searched
    assert unsearched.search is None and "search" not in unsearched.payload()
    with_search, without = result.payload(), unsearched.payload()
    for key in ("runs", "worst_case", "settings"):
        assert with_search[key] == without[key], key


def test_results_json_carries_the_search_and_validates():
    validator = jsonschema.Draft202012Validator(results_schema())
    for extra, present in (("search = 2\n", True), ("search = 0\n", False)):
        result = run_study(study(extra))
        data = json.loads(result.to_text())
        validator.validate(data)
        assert ("search" in data["simulation"]) is present
        assert data["study"]["simulation"]["search"] == (2 if present else 0)
        assert StudyResult.from_json(data) == result  # round trip
        if present:
            assert {c["metric"] for c in data["simulation"]["search"]["cases"]} == set(SEARCHED)
            assert result.simulation.improved() == tuple(
                c for c in result.simulation.search["cases"] if c["improved"])
        bad = json.loads(result.to_text())
        if present:
            bad["simulation"]["search"]["cases"][0]["improved"] = "yes"
            assert not validator.is_valid(bad)


def test_the_text_says_what_the_search_is(tmp_path, searched):
    path = tmp_path / "s.toml"
    path.write_text(BODY + "search = 3\nsearch_rounds = 2\n")
    result = runner.invoke(app, ["simulate", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.stderr
    _, sim = searched
    improved = [c for c in sim.search.cases if c.improved]
    head = [line for line in result.stdout.splitlines() if line.startswith(SEARCH_LABELS["search"])]
    assert len(head) == 1
    if improved:
        assert f"{len(improved)} of {len(sim.search.cases)} cases above the vertices" in head[0]
    else:
        assert "no plant of the box worse than the vertices" in head[0]


def test_the_study_simulation_refuses_a_search_of_the_wrong_type(unsearched):
    with pytest.raises(TypeError, match="StudySimulation.search"):
        dataclasses.replace(unsearched, search="none")


def test_a_search_batch_over_the_memory_budget_names_the_key():
    # 1.5 s at 2 ms: 751 samples; the main batch (2 controllers × 9 plants × 10 arrays) takes 1.1 MB, the
    # search's (at least 200 sample plants × 2 controllers × 2 signals × 751 × 8 B = 4.8 MB) does not fit in 2 MB
    s = study("search = 200\nmemory_budget_gb = 0.002\n")
    with pytest.raises(StudyError) as info:
        simulate_study(s)
    assert info.value.field == "simulation.search" and "memory budget" in info.value.detail
