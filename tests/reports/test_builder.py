"""The builder: every shipped example → design values that derive, simulate and verify consume."""

from pathlib import Path

import pytest

from design.control.values import PID, FreeGain, TransferFunctionController
from reports.study.builder import build_study
from reports.run.derive import controller_transfer, derive_sections
from reports.run.simulate import study_runs
from reports.study import load_study, loads_study
from reports.run.verify import verify_study
from verify import closed_loop, disturbance_observer_of, linear_controller

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_every_example_builds_values_the_runners_consume(path):
    study = load_study(path)
    values = build_study(study)
    assert [c.name for c in values.controllers] == [c.name for c in study.controllers]
    dob = None if values.dob is None else disturbance_observer_of(values.dob)
    for c in values.controllers:
        if c.value.is_fixed and not type(c.value).__name__ == "SMC":
            loop = closed_loop(values.plant, linear_controller(c.value, values.plant, lpf=c.lpf),
                               dob=dob if c.dob else None)
            assert loop.degree > 0
        if isinstance(c.value, (PID, TransferFunctionController)):
            assert controller_transfer(c.value) is not None
    fixed = [c for c in values.controllers if c.value.is_fixed and not isinstance(c.value, TransferFunctionController)]
    runs = study_runs(type(values)(values.plant, values.dob, tuple(fixed), values.disturbances, values.simulation))
    # every vertex plant and the nominal plant (the box centre)
    assert len(runs) == len(fixed) * (len(values.plant.vertices()) + 1) * max(1, len(values.disturbances))
    assert derive_sections(study).sections
    assert len(verify_study(study, values=values, digital="falsify")) == len(study.controllers)


BASE = """
name = "b"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
"""


def test_left_out_gains_are_free_gains_with_the_schema_bounds():
    values = build_study(loads_study(BASE + '[[controller]]\ntype = "smc"\n[[controller]]\ntype = "pid"\nkp = 2.0\n'))
    smc, pid = (c.value for c in values.controllers)
    assert smc.free_gains() == ("c", "k") and len(smc.c) == 2  # relative degree 3: two surface coefficients
    assert all(isinstance(g, FreeGain) and g.lower > 0 for g in smc.c)
    assert pid.free_gains() == ("ki", "kd") and pid.n == 100


def test_build_errors_carry_the_full_key_path():
    from reports.study.builder import build_controller
    from reports.study import ControllerSpec

    improper = ControllerSpec("tf", "T", {"num": (1.0, 2.0, 3.0), "den": (1.0, 1.0)})
    with pytest.raises(ValueError) as info:  # dobsmc's input error
        build_controller(improper, "controller[2]", relative_degree=3)
    assert info.value.field == "controller[2].num" and "proper" in str(info.value)
