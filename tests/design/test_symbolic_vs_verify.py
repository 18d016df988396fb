"""The two independent derivations of δ = F1·D + F2·N agree: design.symbolic (sympy, from the
block diagram) and verify.robust.closed_loop (hand-written exact Poly formulas, never importing design's
derivations). Controllers are compared up to a common factor (verify drops the factor s of an
unused integrator, pid_transfer keeps it)."""

from fractions import Fraction
from pathlib import Path

import pytest

from design.symbolic import characteristic_polynomial, umeno_hori_q
from reports.study.builder import build_study
from reports.run.derive import controller_transfer
from reports.study import load_study

verify_closed_loop = pytest.importorskip("verify")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))


def _cases():
    for path in EXAMPLES:
        study = load_study(path)
        for spec, built in zip(study.controllers, build_study(study).controllers):
            if spec.type in ("pid", "tf") and not built.value.free_gains():
                for lpf in (None, Fraction(1, 100)):
                    yield pytest.param(path, spec.name, lpf, id=f"{path.stem}-{spec.name}-lpf{lpf}")


@pytest.mark.parametrize("path, name, lpf", list(_cases()))
def test_F1_F2_agree_with_verify(path, name, lpf):
    study = load_study(path)
    spec = next(c for c in study.controllers if c.name == name)
    built = next(c for c in build_study(study).controllers if c.name == name)
    C = controller_transfer(built.value)
    p = spec.exact_params()
    if spec.type == "pid":
        theirs = verify_closed_loop.pid(p.get("kp", 0), p.get("ki", 0), p.get("kd", 0), n=p["n"],
                                        form=spec.params.get("form", "parallel"), ti=p.get("ti"), td=p.get("td"))
    else:
        theirs = verify_closed_loop.transfer_function(p["num"], p["den"])
    if lpf is not None:
        theirs = verify_closed_loop.with_low_pass(theirs, lpf)
    dob = None
    kwargs = {}
    if spec.dob and study.dob is not None and study.dob.q is None and study.dob.q_coefficients == "binomial":
        d = study.dob
        q = build_study(study).dob.q
        dob = verify_closed_loop.DisturbanceObserver(d.pn.num, d.pn.den, q.num, q.den)
        kwargs = {"nominal": d.pn, "q": umeno_hori_q(d.q_order, d.q_tau, d.q_relative_degree)}
    elif spec.dob:
        pytest.skip("only binomial generated Q-filters are compared")
    ours = characteristic_polynomial(C, lpf_tau=lpf, **kwargs)
    loop = verify_closed_loop.closed_loop(study.plant.family, theirs, dob=dob)
    # proportional pairs: F1·F2' = F2·F1'
    assert ours.F1 * loop.F2 == ours.F2 * loop.F1
    if ours.F1.degree == loop.F1.degree:
        assert ours.F1 * loop.F1.leading == loop.F1 * ours.F1.leading
