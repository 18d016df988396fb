"""The ranking rule: best per metric among the controllers neither refuted nor chattering."""

import gzip
import json
from pathlib import Path

import jsonschema
import pytest

from design.simulation.metrics import CHATTER_RATE
from reports.result.ranking import RANKED, Ranking, rank, study_ranking, worst_over
from reports.result.study_result import ControllerResult, StudyResult, results_schema
from reports.result.simulation_result import WorstCase

FIXTURES = Path(__file__).parent / "fixtures" / "results"


def _worst_case(name, dist, **values):
    metrics = {m: values.get(m, 1.0) for m in RANKED + ("tv_rate_u",)}
    return WorstCase(name, dist, 8, tuple(metrics.items()), tuple((m, 0.0) for m in metrics))


def _controller(name, status, digital_verdict="certified"):
    return ControllerResult({"name": name, "type": "pid", "certified": status == "certified", "verdict": status,
                             "status": status, "continuous": {"verdict": "certified", "certified": True},
                             "digital": {"scope": "digital loop at h = 1 ms", "verdict": digital_verdict}})


def test_a_refuted_and_a_chattering_controller_are_not_ranked_however_good_their_numbers():
    # "refuted" has the best IAE, "chatter" the best ITAE; neither may be best: "plain" wins both
    cases = [_worst_case("refuted", "step", iae=0.1, itae=0.5, tv_rate_u=0.2),
             _worst_case("chatter", "step", iae=0.5, itae=0.1, tv_rate_u=1000.0),
             _worst_case("plain", "step", iae=0.3, itae=0.3, tv_rate_u=0.5),
             _worst_case("other", "step", iae=0.4, itae=0.4, tv_rate_u=CHATTER_RATE)]  # at the threshold: ranked
    controllers = [_controller("refuted", "counterexample", "counterexample"), _controller("chatter", "certified"),
                   _controller("plain", "not_certified"), _controller("other", "certified")]
    r = study_ranking(cases, controllers)
    assert dict(r.best)["iae"] == "plain" and dict(r.best)["itae"] == "plain"
    excluded = dict(r.excluded)
    assert list(excluded) == ["refuted", "chatter"]
    assert excluded["refuted"].startswith("refuted") and "digital loop at h = 1 ms" in excluded["refuted"]
    assert excluded["chatter"].startswith("chatters") and "1e+03 /s" in excluded["chatter"]
    assert dict(dict(r.by_disturbance)["step"])["iae"] == "plain"


def test_worst_over_disturbances_takes_never_settled_as_worst_and_signed_errors_by_size():
    w = worst_over([{"settling_time": 1.0, "final_error": -0.3, "dob_lag_rms": None},
                    {"settling_time": None, "final_error": 0.2, "dob_lag_rms": None}],
                   ["settling_time", "final_error", "dob_lag_rms"])
    assert w == {"settling_time": None, "final_error": 0.3, "dob_lag_rms": None}
    # a never-settling controller loses to any settling one; ties go to the first in the study's order
    r = rank({"a": {"settling_time": None}, "b": {"settling_time": 2.0}, "c": {"settling_time": 2.0}},
             {"a": "certified", "b": "certified", "c": "certified"}, metrics=("settling_time",))
    assert r.best == (("settling_time", "b"),)
    none = rank({"a": {"iae": 0.1, "tv_rate_u": 99.0}, "b": {"iae": 0.2}}, {"a": "certified", "b": "certified"},
                metrics=("iae",))
    assert none.best == (("iae", None),)  # "a" chatters: one ranked controller left, nothing to compare


def _fixture(stem):
    with gzip.open(FIXTURES / f"{stem}.json.gz", "rt", encoding="utf-8") as f:
        return json.load(f)


def _independent_best(data):
    """The rule recomputed from the fixture's per-run records (not its worst cases): per controller the worst
    over vertex plants and disturbances, TV rate per run from tv_u and peak_u, refuted from the status."""
    horizon = data["simulation"]["settings"]["horizon"]
    status = {c["name"]: c["status"] for c in data["verification"]["controllers"]}
    worst, rate = {}, {}
    for run in data["simulation"]["runs"]:
        if run["plant"] == "nominal":
            continue
        name = run["controller"]
        rate[name] = max(rate.get(name, 0.0), run["tv_u"] / (horizon * run["peak_u"]))
        acc = worst.setdefault(name, {})
        for m in RANKED:
            v = run[m]
            v = float("inf") if v is None else abs(v)
            acc[m] = max(acc.get(m, 0.0), v)
    ranked = [n for n in worst if status[n] != "counterexample" and rate[n] <= CHATTER_RATE]
    best = {}
    for m in RANKED:
        values = [(worst[n][m], n) for n in ranked if worst[n][m] != float("inf")]
        best[m] = min(values, key=lambda p: p[0])[1] if values and len(ranked) >= 2 else None
    return best, {n for n in worst if n not in ranked}


@pytest.mark.parametrize("stem", ["paper-dc-motor", "paper-third-order"])
def test_the_shipped_studies_record_the_rule(stem):
    # the DC motor: M-SMC, PID-SMC and M-SMC + LPF have digital counterexamples, SMC and M-SMC chatter;
    # the third-order plant: plain SMC chatters (TV(u) ≈ 3.8e4 over 10 s), with or without the DOB, and through
    # the low-pass filter too (TV(u) ≈ 1.8e3: the sign law's switching at 1 kHz, attenuated, not removed)
    data = _fixture(stem)
    best, out = _independent_best(data)
    sim = data["simulation"]
    assert set(sim["not_ranked"]) == out
    for m in RANKED:  # a tie may name another controller with the same value
        if best[m] != sim["best"][m]:
            runs = [r for r in sim["runs"] if r["plant"] != "nominal"]
            value = lambda n: max(abs(r[m]) for r in runs if r["controller"] == n)  # noqa: E731
            assert value(best[m]) == value(sim["best"][m]), m
    assert not set(sim["best"].values()) & out
    if stem == "paper-dc-motor":
        assert {"M-SMC", "PID-SMC", "M-SMC + LPF"} <= out and "refuted" in sim["not_ranked"]["M-SMC"]
    else:
        assert out == {"SMC", "SMC, no DOB", "SMC + LPF"}
        assert all(sim["not_ranked"][n].startswith("chatters") for n in out)


def test_results_json_round_trips_the_ranking_and_validates():
    data = _fixture("paper-dc-motor")
    data.update({"out": None, "files": [], "timings": {"synthesize": None, "verify": 1.0, "simulate": 1.0,
                                                        "total": 2.0}})
    data["study"]["source"] = "paper-dc-motor.toml"
    data["simulation"]["timing"] = {"wall_time": 1.0, "step_time": 0.5, "runs": len(data["simulation"]["runs"])}
    data["simulation"]["search"]["timing"] = {"wall_time": 0.5}  # measured, so not in the fixture either
    result = StudyResult.from_json(data)
    assert isinstance(result.simulation.ranking, Ranking)
    again = result.to_json()
    assert again["simulation"]["best"] == data["simulation"]["best"]
    assert again["simulation"]["not_ranked"] == data["simulation"]["not_ranked"]
    assert [e.message for e in jsonschema.Draft202012Validator(results_schema()).iter_errors(again)] == []
