"""Truth at the limit: the shipped studies' digital loops at h = 1 ms, as ``dobsmc study`` decides them.

On the DC motor the sliding laws' digital loops are unstable at 1 ms (inside the boundary layer the
switching term's gain times ``b/a_n``, up to ``0.72/0.005408``, pushes the fast mode out of the unit
circle from h ≈ 0.38 ms: benchmarks/README.md), so M-SMC and PID-SMC stay counterexamples, while every
PID is certified in both loops. On the third-order study
every controller with a linear digital loop is certified in both loops. Each certified digital loop is
then sampled by an independent model of the loop (:mod:`tests.verify.digital_truth`: scipy's ZOH and
its own discrete PID), which must find every member stable.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from reports import load_study

from tests.reports.conftest import EXAMPLES
from tests.verify import digital_truth


def _rows(result):
    return {c["name"]: c for c in json.loads(result.to_text())["verification"]["controllers"]}


def test_the_dc_motor_sliding_laws_are_counterexamples_and_its_pids_are_certified(shipped_result):
    rows = _rows(shipped_result("paper-dc-motor"))
    for name in ("M-SMC", "PID-SMC", "M-SMC, no DOB"):
        assert rows[name]["status"] == "counterexample", name
        cx = rows[name]["digital"]["counterexample"] if rows[name]["digital"] else None
        assert rows[name]["digital"]["verdict"] == "counterexample" and cx is not None
        assert cx["modulus"] > 1
    for name in ("PID", "PID, no DOB", "PID + LPF"):
        assert rows[name]["status"] == "certified" and rows[name]["digital"]["verdict"] == "certified", name


def test_every_linear_third_order_loop_is_certified_in_both_loops(shipped_result):
    rows = _rows(shipped_result("paper-third-order"))
    for name, row in rows.items():
        if row["type"] == "smc":  # the sign law: no linear digital loop
            assert row["status"] != "certified"
            continue
        assert row["status"] == "certified", (name, row["reason"])
        assert row["continuous"]["verdict"] == "certified" and row["digital"]["verdict"] == "certified"


@pytest.mark.parametrize("stem", ["paper-third-order", "paper-dc-motor"])
def test_certified_digital_pid_loops_have_no_unstable_sampled_member(shipped_result, stem):
    study = load_study(EXAMPLES / f"{stem}.toml")
    rows = _rows(shipped_result(stem))
    box = digital_truth.box_of_study(study)
    members = digital_truth.corners(box) + digital_truth.random_members(box, 100, seed=7)
    checked = 0
    for i, spec in enumerate(study.controllers):
        if spec.type != "pid" or rows[spec.name]["digital"]["verdict"] != "certified":
            continue
        law, dob = digital_truth.law_of_study(study, i), digital_truth.observer_of_study(study, i)
        radii = digital_truth.radius_of_members(members, float(study.simulation.sample_time), law, dob)
        assert np.max(radii) < 1, (spec.name, float(np.max(radii)))
        checked += 1
    assert checked == 3
