"""The study layer turns ``[[disturbance]]`` specs into design profiles (design knows no specs)."""

from __future__ import annotations

import ast
from pathlib import Path
from types import SimpleNamespace

import pytest

from design.simulation.disturbances import Sawtooth, Sine, Square, Staircase, Step
from design.errors import DesignError
from reports.study.disturbance_values import disturbance_from_spec
from reports.study import DisturbanceSpec

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("spec, expected", [
    (DisturbanceSpec("step", "s", {"amplitude": 0.5}, start=2.0), Step(0.5, 2.0)),
    (DisturbanceSpec("sine", "w", {"amplitude": 0.5, "frequency": 2.0}, start=1.0, offset=0.1), Sine(0.5, 2.0, 1.0, 0.1)),
    (DisturbanceSpec("square", "q", {"amplitude": 1.0, "period": 4.0}), Square(1.0, 0.25)),
    (DisturbanceSpec("sawtooth", "t", {"amplitude": 1.0, "frequency": 0.5}), Sawtooth(1.0, 0.5)),
    (DisturbanceSpec("staircase", "c", {"step_time": 1.0, "step_height": 0.1}), Staircase(1.0, 0.1)),
])
def test_each_type_becomes_its_profile(spec, expected):
    # the expected values are built directly from the design constructors' plain parameters
    assert disturbance_from_spec(spec) == expected


def test_a_value_the_profile_rejects_names_the_study_key():
    # a spec the schema would refuse, passed straight in: the profile's own check fires, re-pathed
    spec = SimpleNamespace(type="step", params={"amplitude": float("nan")}, start=0.0, offset=0.0)
    with pytest.raises(DesignError) as info:
        disturbance_from_spec(spec, "disturbance[3]")
    assert info.value.field.startswith("disturbance[3].")
    spec = SimpleNamespace(type="chirp", params={}, start=0.0, offset=0.0)
    with pytest.raises(DesignError, match="step, sine, square, sawtooth or staircase") as info:
        disturbance_from_spec(spec, "disturbance[1]")
    assert info.value.field == "disturbance[1].type"


def test_design_disturbances_does_not_know_study_specs():
    tree = ast.parse((ROOT / "design" / "simulation" / "disturbances.py").read_text(encoding="utf-8"))
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} | {
        n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    imported = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    assert "from_spec" not in names and not any("reports" in m for m in imported)
    assert "spec" not in {a.arg for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) for a in n.args.args}
