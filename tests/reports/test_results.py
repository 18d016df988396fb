"""``results.json``: the serialization of :class:`reports.result.StudyResult`.

It carries its format tag, validates against the JSON Schema shipped in the
package (and the schema can fail: string booleans, a missing tag, unknown
keys), round-trips through :meth:`StudyResult.from_json`, and holds real
booleans and exact rationals.

Speed: the third-order study (the README's) runs fully, once, and is written;
the SMC motor study is small and runs fully; the synthesis examples
(``synth-*``, one disturbance each) run fully, once per session, shared with
the other modules that need them (``synthesized_example`` in conftest); the
other examples run with their first disturbance only (every controller, the
whole verification, one disturbance), which exercises every key of the
format at a fraction of the time.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import re
from fractions import Fraction
from pathlib import Path

import jsonschema
import pytest

from reports import RESULTS_FORMAT, StudyError, StudyResult, load_study, results_schema, run_study, write_study
from reports.cli.exit_codes import EXIT_BAD_INPUT, EXIT_NOT_CERTIFIED, EXIT_OK
from reports.cli.commands import study_text

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
THIRD_ORDER = ROOT / "examples" / "paper-third-order.toml"
FULL = {"paper-third-order", "paper-smc-motor"}
BOOLEAN_KEYS = {"certified", "dob", "lpf", "pn_given", "vertices_alone_pass", "surface_hurwitz"}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The third-order study, run fully and written: (result, results.json text)."""
    out = tmp_path_factory.mktemp("study") / "out"
    result = write_study(run_study(load_study(THIRD_ORDER)), out)
    return result, (out / "results.json").read_text()


@pytest.fixture(scope="module")
def results(written, synthesized_example):
    """Every shipped example's StudyResult (see the module docstring for which run fully)."""
    out = {THIRD_ORDER.stem: written[0]}
    for path in EXAMPLES:
        if path.stem in out:
            continue
        if path.stem.startswith("synth-"):
            out[path.stem] = synthesized_example(path.stem)
            continue
        study = load_study(path)
        if path.stem not in FULL:
            study = dataclasses.replace(study, disturbances=study.disturbances[:1])
        out[path.stem] = run_study(study)
    return out


@pytest.fixture(scope="module")
def validator():
    schema = results_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def errors(validator, data) -> list[str]:
    return [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(data)]


def test_examples_are_found():
    assert {p.stem for p in EXAMPLES} >= {"paper-third-order", "paper-second-order", "paper-dc-motor",
                                          "paper-smc-motor"}


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_results_of_every_example_validate_against_the_shipped_schema(results, validator, name):
    data = json.loads(results[name].to_text())
    assert data["format"] == RESULTS_FORMAT == "dobsmc-results/1"
    assert errors(validator, data) == []


def test_the_written_file_validates_and_is_what_json_prints(written, validator):
    result, text = written
    data = json.loads(text)
    assert errors(validator, data) == []
    assert data == json.loads(study_text(result, as_json=True))
    assert data["out"] == result.out and Path(data["files"][-1]).name == "results.json"
    assert {Path(f).name for f in data["files"]} == {"trajectories.npz", "metrics.csv", "metrics.json",
                                                      "certificate.json", "derivation.json", "report.html",
                                                      "report.pdf", "results.json"}
    assert all(Path(f).is_file() for f in data["files"])


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_round_trip(results, name):
    result = results[name]
    again = StudyResult.from_json(json.loads(result.to_text()))
    assert again == result
    assert again.to_json() == result.to_json()
    assert again.computed is None and result.computed is not None


def test_round_trip_of_the_written_file(written):
    result, text = written
    assert StudyResult.from_json(json.loads(text)) == result


def _walk(value, key=None):
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _walk(v, k)
    elif isinstance(value, list):
        for v in value:
            yield from _walk(v, key)
    else:
        yield key, value


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_booleans_are_booleans(results, name):
    data = json.loads(results[name].to_text())
    pairs = list(_walk(data))
    assert not [(k, v) for k, v in pairs if v in ("True", "False", "true", "false")]
    flags = [(k, v) for k, v in pairs if k in BOOLEAN_KEYS and v is not None]
    assert flags and all(isinstance(v, bool) for _, v in flags), [f for f in flags if not isinstance(f[1], bool)]
    run = data["simulation"]["runs"][0]
    assert isinstance(run["dob"], bool) and isinstance(run["lpf"], bool)


def test_exact_values_are_exact_strings(results):
    # The third-order family, every coefficient ±20 % (DESIGN.md): den ascending (a0..a3) in
    # [19.2, 28.8], [20.8, 31.2], [7.2, 10.8], [0.8, 1.2]; K1 = (l, l, u, u) on the ascending
    # coefficients is a0 = 96/5, a1 = 104/5, a2 = 54/5, a3 = 6/5 — descending [6/5, 54/5, 104/5, 96/5].
    result = results["paper-third-order"]
    assert dict(result.family.kharitonov_den)["K1"] == (Fraction(6, 5), Fraction(54, 5), Fraction(104, 5),
                                                        Fraction(96, 5))
    data = result.to_json()["family"]
    assert data["kharitonov"]["den"]["K1"] == ["6/5", "54/5", "104/5", "96/5"]
    assert data["den_bounds"][0] == ["4/5", "6/5"] and data["num_bounds"] == [["96/5", "144/5"]]
    # a constant numerator gives 2 x 4 = 8 vertex plants
    assert len(result.family.vertices) == 8 == result.study.summary["vertices"]["count"]


def test_controllers_as_verify_reports_them(results):
    result = results["paper-third-order"]
    by_name = {c.name: c for c in result.controllers}
    # README: the plain sign-switching SMC inside the DOB loop gets no certificate, so exit 1.
    smc = by_name["SMC"]
    assert smc.certified is False and smc.verdict == "not_certified" and smc.reason
    assert result.certified is False
    certified = [c for c in result.controllers if c.certified]
    assert certified and all(c.verdict == "certified" and c.method and c.scope for c in certified)
    row = result.to_json()["verification"]["controllers"][0]
    assert row["name"] == result.controllers[0].name and row["certified"] is result.controllers[0].certified


def test_simulation_metrics_and_worst_cases(results):
    result = results["paper-third-order"]
    sim = result.simulation
    # controllers (with the no-DOB and LPF variants) × (vertex plants + the nominal plant) × disturbances
    assert len(sim.runs) == 12 * (8 + 1) * 5
    assert len(sim.worst_case) == 12 * 5 and all(w.members == 8 for w in sim.worst_case)
    # the worst case is the maximum over the group's vertex-plant runs (the IAE is never NaN here)
    for w in sim.worst_case:
        members = [r.metric("iae") for r in sim.runs
                   if (r.controller, r.disturbance) == (w.controller, w.disturbance) and r.plant != "nominal"]
        assert dict(w.worst)["iae"] == max(members)
    assert result.skipped == () and result.timings.simulate > 0 and result.timings.total >= result.timings.verify


def _invalid(validator, data) -> bool:
    return not validator.is_valid(data)


def test_schema_rejects_a_string_boolean(written, validator):
    data = json.loads(written[1])
    bad = copy.deepcopy(data)
    bad["simulation"]["runs"][0]["dob"] = "True"
    assert _invalid(validator, bad)
    bad = copy.deepcopy(data)
    bad["verification"]["controllers"][0]["certified"] = "True"
    assert _invalid(validator, bad)


def test_schema_rejects_a_missing_or_wrong_format_tag(written, validator):
    data = json.loads(written[1])
    missing = {k: v for k, v in data.items() if k != "format"}
    assert _invalid(validator, missing)
    assert _invalid(validator, {**data, "format": "dobsmc-results/2"})
    with pytest.raises(StudyError, match="^format: "):
        StudyResult.from_json(missing)


@pytest.mark.parametrize("where", ["top", "family", "vertex", "run", "worst_case", "controller", "study"])
def test_schema_rejects_an_unknown_key(written, validator, where):
    data = json.loads(written[1])
    target = {"top": data, "family": data["family"], "vertex": data["family"]["vertices"][0],
              "run": data["simulation"]["runs"][0], "worst_case": data["simulation"]["worst_case"][0],
              "controller": data["verification"]["controllers"][0], "study": data["study"]["plant"]}[where]
    assert validator.is_valid(data)
    target["colour"] = 1
    assert _invalid(validator, data)


def test_schema_rejects_a_float_where_exact(written, validator):
    data = json.loads(written[1])
    data["family"]["den_bounds"][0][0] = 0.8
    assert _invalid(validator, data)


def test_run_study_prints_and_writes_nothing(capsys, tmp_path):
    # tests/reports run in their tmp_path (conftest): nothing may appear there
    study = load_study(ROOT / "examples" / "paper-smc-motor.toml")
    result = run_study(study)
    assert capsys.readouterr() == ("", "")
    assert list(tmp_path.iterdir()) == []
    assert result.out is None and result.files == ()


def test_write_study_refuses_a_result_read_from_json(results, tmp_path):
    again = StudyResult.from_json(results["paper-smc-motor"].to_json())
    with pytest.raises(StudyError, match="^computed: "):
        write_study(again, tmp_path / "never")
    assert not (tmp_path / "never").exists()


def test_result_is_frozen(results):
    result = results["paper-smc-motor"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.out = "elsewhere"  # type: ignore[misc]
    with pytest.raises(TypeError):
        result.study.summary["name"] = "changed"  # type: ignore[index]


def test_exit_codes_are_defined_once():
    assert (EXIT_OK, EXIT_NOT_CERTIFIED, EXIT_BAD_INPUT) == (0, 1, 2)
    definitions = []
    for path in (ROOT / "reports").rglob("*.py"):
        if path.name == "exit_codes.py":
            continue
        definitions += [f"{path.name}: {m}" for m in re.findall(r"^\s*(EXIT_\w+(?:\s*,\s*EXIT_\w+)*)\s*=",
                                                                 path.read_text(), flags=re.M)]
    assert definitions == []
