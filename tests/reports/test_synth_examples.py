"""The shipped sliding-mode synthesis examples: SMC, M-SMC and PID-SMC on the paper's third-order family.

``examples/synth-third-order-{smc,msmc,pidsmc}.toml`` leave the gains of each
law free, without and with the DOB. Each study is synthesized once per
session, exactly as ``dobsmc study NAME`` runs it (``synthesized_example``,
tests/reports/conftest.py, shared with test_results.py); every test here
reads that result. What is checked, and against what:

- the verdicts each example's comments claim: the plain SMC without DOB
  certified by its reaching condition (and the DOB's SMC honestly not
  certified, with the reason), the boundary-layer laws certified locally
  over the whole box; no digital-loop counterexample at 1 ms;
- the reaching certificate recomputed by :func:`verify.sliding.reaching.reaching_condition`
  at the synthesized gains (exact rationals, independent of the optimizer):
  ``k >= K_needed``;
- the assumption that certificate rests on — the trajectories stay in the
  declared region ``|y| <= 1.2, |ẏ| <= 4, |ÿ| <= 25`` — on every vertex
  plant and seeded samples of the box, with ``y, ẏ, ÿ`` rebuilt from the
  simulated plant input by an exact ZOH discretization of the plant
  (scipy), itself checked against the simulator's ``y``;
- the synthesized worst-case ITAE (batch simulator, vertex plants, the
  examples' step reference and disturbance) below the hand-tuned controller
  of the same law in ``examples/paper-third-order.toml`` with the same DOB
  setting, both simulated here the same way.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import cont2discrete

from design.simulation.simulate import Run, simulate
from design.plant.transfer import TransferFunction
from reports import load_study
from reports.study.builder import build_controller, build_study
from verify.sliding.reaching import OperatingRegion, SlidingSurface, reaching_condition
from reports.run.verify import Status
from verify.verdict import Verdict

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples" / "paper-third-order.toml"
#: example stem -> (controller name, type, runs with the DOB), in the study's order
EXAMPLES = {
    "synth-third-order-smc": (("SMC", "smc", False), ("SMC + DOB", "smc", True)),
    "synth-third-order-msmc": (("M-SMC", "msmc", False), ("M-SMC + DOB", "msmc", True)),
    "synth-third-order-pidsmc": (("PID-SMC", "pidsmc", False), ("PID-SMC + DOB", "pidsmc", True)),
}
#: The SMC example's declared reaching region and disturbance bound (its study file).
REGION = (Fraction("1.2"), Fraction(4), Fraction(25))
D_MAX, ETA = Fraction("0.5"), Fraction(1)
#: Seeded members of the box besides the vertices for the region check.
SAMPLES = 200


def path_of(stem: str) -> Path:
    return ROOT / "examples" / f"{stem}.toml"


@pytest.fixture(scope="module")
def results(synthesized_example):
    """``{stem: StudyResult}``: each example run as ``dobsmc study`` runs it (once per session)."""
    return {stem: synthesized_example(stem) for stem in EXAMPLES}


def synthesis_of(results, stem: str, name: str):
    """The :class:`reports.run.synth.ControllerSynthesis` of one controller."""
    return results[stem].computed.synthesis.controller(name)


# --------------------------------------------------------------------------- the files


@pytest.mark.parametrize("stem", EXAMPLES)
def test_the_examples_load_with_every_gain_of_their_law_free(stem):
    study = load_study(path_of(stem))
    values = build_study(study)
    assert [(c.name, c.type, c.dob) for c in study.controllers] == list(EXAMPLES[stem])
    # the paper's third-order family, the PID example's scenario: unit step, 0.5 step at 2 s, 10 s, 1 ms
    assert study.plant.relative_degree == 3 and values.plant.nominal().num.to_float().tolist() == [24.0]
    assert values.plant.nominal().den.to_float().tolist() == [1.0, 9.0, 26.0, 24.0]
    assert [(d.type, d.params["amplitude"], d.start) for d in study.disturbances] == [("step", 0.5, 2.0)]
    assert (study.simulation.horizon, study.simulation.reference, study.simulation.sample_time) == (10.0, 1.0, 0.001)
    assert (study.dob.q_order, study.dob.q_tau) == (3, 0.02)
    free = {"smc": ("c", "k"), "msmc": ("c", "k"), "pidsmc": ("lambda1", "lambda2", "k_sw")}
    for c in values.controllers:
        assert c.value.free_gains() == free[c.type], c.name
    if stem.endswith("pidsmc"):
        assert all(c.value.lambda3 == 1 and c.value.phi == Fraction(1, 10) for c in values.controllers)


# --------------------------------------------------------------------------- verdicts


def test_the_plain_smc_without_dob_has_its_continuous_loop_certified_by_its_reaching_condition(results):
    c = synthesis_of(results, "synth-third-order-smc", "SMC")
    assert c.success
    v = c.verification
    # the continuous-time loop is certified; the loop that runs (the sign law at h) is not proven, so the
    # controller is not certified
    assert v.continuous_verdict is Verdict.CERTIFIED and not v.certified
    assert v.status is Status.CONTINUOUS_ONLY
    assert v.certificate.reaching is not None and v.certificate.reaching.verdict is Verdict.CERTIFIED
    assert "reaching" in v.certificate.method
    # the digital sign law is not a linear loop: not certified, and no counterexample
    assert v.digital is not None and v.digital.verdict is Verdict.NOT_CERTIFIED and v.digital.counterexample is None


def test_the_plain_smc_inside_the_dob_is_not_certified_and_says_why(results):
    c = synthesis_of(results, "synth-third-order-smc", "SMC + DOB")
    assert c.success and not c.certified
    v = c.verification
    assert v.continuous_verdict is Verdict.NOT_CERTIFIED and v.digital.counterexample is None
    assert "DOB loop" in v.continuous_why and "d̂" in v.continuous_why
    row = {r.name: r for r in results["synth-third-order-smc"].controllers}["SMC + DOB"]
    assert row.certified is False and row.verdict == "not_certified" and "DOB loop" in row.reason
    assert results["synth-third-order-smc"].certified is False  # dobsmc study / synth exit 1


@pytest.mark.parametrize("stem", ["synth-third-order-msmc", "synth-third-order-pidsmc"])
def test_the_boundary_layer_laws_are_certified_locally_over_the_box(results, stem):
    for name, _, _ in EXAMPLES[stem]:
        c = synthesis_of(results, stem, name)
        assert c.success and c.certified, (name, c.verification.why)
        v = c.verification
        assert v.continuous_verdict is Verdict.CERTIFIED and "local" in v.continuous_why
        assert v.digital is not None and v.digital.counterexample is None, v.digital.reason
    assert results[stem].certified is True  # dobsmc study / synth exit 0


# --------------------------------------------------------------------------- the reaching certificate, independently


def smc_gains(results):
    c = synthesis_of(results, "synth-third-order-smc", "SMC")
    return tuple(Fraction(x) for x in c.synthesis.gains["c"]), Fraction(c.synthesis.gains["k"]), c


def test_the_synthesized_switching_gain_meets_verifys_exact_needed_gain(results):
    surface, k, c = smc_gains(results)
    plant = build_study(load_study(path_of("synth-third-order-smc"))).plant
    # S = ë + c[0] ė + c[1] e, descending; u_eq from the box centre (the simulator's and verify's default)
    cert = reaching_condition(plant, SlidingSurface((1, *surface)), switching_gain=k, d_max=D_MAX, eta=ETA,
                              region=OperatingRegion(REGION))
    assert cert.verdict is Verdict.CERTIFIED, cert.reason
    assert k >= cert.k_needed > 0
    assert c.verification.certificate.reaching.k_needed == cert.k_needed


def _derivatives(traj, h: float):
    """``(y, ẏ, ÿ, |y⁽³⁾|)`` of every run, rebuilt from the plant input ``u + d`` (held over each sample).

    ``b/(a3 s³ + a2 s² + a1 s + a0)`` as ``w⁽³⁾ = (v − a2 ẅ − a1 ẇ − a0 w)/a3``,
    ``y = b w``; ``(w, ẇ, ẅ)`` advanced by scipy's exact ZOH discretization of
    each run's plant. ``|y⁽³⁾|`` is the larger of its values at both ends of
    each sample (the input is constant inside). Arrays of shape (R, K+1), the
    last (R, K).
    """
    v = np.asarray(traj.u) + np.asarray(traj.d)
    R, K = v.shape
    b = np.array([float(run.plant.num.to_float()[0]) for run in traj.runs])
    den = np.array([run.plant.den.to_float() for run in traj.runs])  # a3, a2, a1, a0
    drift = den[:, [3, 2, 1]] / den[:, :1]  # a0/a3, a1/a3, a2/a3
    Ad, Bd = np.empty((R, 3, 3)), np.empty((R, 3))
    for i in range(R):
        A = np.array([[0, 1, 0], [0, 0, 1], -drift[i]])
        B = np.array([[0.0], [0.0], [1 / den[i, 0]]])
        Ad[i], B_d, *_ = cont2discrete((A, B, np.eye(3), np.zeros((3, 1))), h, method="zoh")
        Bd[i] = B_d[:, 0]
    w = np.zeros((K, R, 3))
    for k in range(K - 1):
        w[k + 1] = np.einsum("rij,rj->ri", Ad, w[k]) + Bd * v[:, k, None]
    w = w.transpose(1, 0, 2)

    def third(states, held):
        return b[:, None] * (held / den[:, :1] - np.einsum("rkj,rj->rk", states, drift))

    jerk = np.maximum(np.abs(third(w[:, :-1], v[:, :-1])), np.abs(third(w[:, 1:], v[:, :-1])))
    return b[:, None] * w[..., 0], b[:, None] * w[..., 1], b[:, None] * w[..., 2], jerk


def test_the_smc_trajectories_stay_in_the_declared_region(results):
    """The reaching certificate's assumption, checked on the vertex plants and seeded members of the box."""
    values = results["synth-third-order-smc"].computed.synthesis.values
    smc = next(c for c in values.controllers if c.name == "SMC")
    assert smc.value.region.output_bounds == REGION and smc.value.d_max == D_MAX
    (_, disturbance), = values.disturbances
    family, h = values.plant, values.simulation.sample_time
    nums, dens = family.sample(np.random.default_rng(0), SAMPLES)
    plants = [v.tf for v in family.vertices()] + [TransferFunction(n, d) for n, d in zip(nums, dens)]
    runs = [Run(p, smc.strategy(values.dob), disturbance, 1.0, None, family.nominal()) for p in plants]
    traj = simulate(runs, horizon=values.simulation.horizon, sample_time=h, record=("y", "u", "d"))
    assert np.abs(np.asarray(traj.d)).max() == pytest.approx(float(D_MAX))
    y, dy, ddy, jerk = _derivatives(traj, h)
    np.testing.assert_allclose(y, np.asarray(traj.y), rtol=0, atol=1e-9)  # the rebuilt plant is the simulated one
    # at the samples, and between them within h·max|next derivative| over the sample
    worst = np.array([max(float(np.max(np.abs(sig[:, :-1]) + h * nxt)), float(np.max(np.abs(sig[:, -1]))))
                      for sig, nxt in ((y, np.abs(dy[:, :-1])), (dy, np.abs(ddy[:, :-1])), (ddy, jerk))])
    assert np.all(worst <= np.array([float(b) for b in REGION])), worst
    # the region is not vacuous: the trajectories use a good part of it
    assert np.all(worst >= 0.5 * np.array([float(b) for b in REGION])), worst


# --------------------------------------------------------------------------- worst-case ITAE vs the hand-tuned laws


def _hand_tuned(type_: str, dob: bool):
    """The paper-third-order controller of this law (no low-pass filter) with ``dob`` set as given."""
    paper = load_study(PAPER)
    spec = next(c for c in paper.controllers if c.type == type_ and c.lpf_tau is None)
    return build_controller(dataclasses.replace(spec, name=f"hand-tuned {spec.name}", dob=dob), "controller[0]",
                            relative_degree=3)


def _worst_itae(controllers, values) -> list[float]:
    """Each controller's worst ITAE ∫t|r − y|dt over the vertex plants, one batch simulation."""
    (_, disturbance), = values.disturbances
    sim = values.simulation
    nominal = values.plant.nominal()
    runs = [Run(v.tf, c.strategy(values.dob), disturbance, sim.reference, None, nominal, labels=(("c", str(j)),))
            for j, c in enumerate(controllers) for v in values.plant.vertices()]
    traj = simulate(runs, horizon=sim.horizon, sample_time=sim.sample_time, record=("y",))
    t, y = np.asarray(traj.time), np.asarray(traj.y)
    worst = [0.0] * len(controllers)
    for i, run in enumerate(traj.runs):
        j = int(dict(run.labels)["c"])
        worst[j] = max(worst[j], float(np.trapezoid(t * np.abs(sim.reference - y[i]), t)))
    return worst


def test_the_synthesized_designs_beat_the_hand_tuned_laws_in_the_worst_case(results):
    paper = build_study(load_study(PAPER))
    values = results["synth-third-order-smc"].computed.synthesis.values
    synthesized, hand, reported = [], [], []
    for stem, controllers in EXAMPLES.items():
        own = results[stem].computed.synthesis.values
        # one family, DOB and scenario for all: the paper's family and DOB, its first disturbance
        assert own.dob == paper.dob and own.plant == paper.plant
        assert (own.disturbances, own.simulation) == (values.disturbances, values.simulation)
        assert own.disturbances == paper.disturbances[:1]
        for name, type_, dob in controllers:
            synthesized.append(next(c for c in own.controllers if c.name == name))
            hand.append(_hand_tuned(type_, dob))
            reported.append(synthesis_of(results, stem, name).worst_itae)
    ours = _worst_itae(synthesized, values)
    theirs = _worst_itae(hand, values)
    names = [c.name for c in synthesized]
    # the figure each synthesis reports is the simulator's
    np.testing.assert_allclose(ours, reported, rtol=1e-9)
    assert all(a < b for a, b in zip(ours, theirs)), list(zip(names, ours, theirs))


def test_the_msmc_in_layer_cap_on_k_is_stated_in_the_text_the_json_and_synthesized_toml(results):
    # |b|max = 28.8/0.8 = 36 over the box, h = 1 ms, epsilon = 0.1, surface leading coefficient 1:
    # k <= 0.1/(36·1e-3) = 25/9 inside the declared [0, 50]
    from reports.output.synthesized_toml import synthesized_toml
    from reports.result.synthesis_json import synthesis_json
    from reports.cli.synth_text import synthesis_lines

    stem = "synth-third-order-msmc"
    synthesis = results[stem].computed.synthesis
    for name, _, _ in EXAMPLES[stem]:
        (nb,) = synthesis_of(results, stem, name).synthesis.narrowed
        assert nb.field == "k" and nb.declared == (0.0, 50.0)
        assert nb.effective[1] == pytest.approx(25 / 9, rel=1e-12)
    data = synthesis_json(synthesis)
    assert [c["narrowed"][0]["effective"][1] for c in data["controllers"]] == [pytest.approx(25 / 9)] * 2
    text = "\n".join(synthesis_lines(data))
    assert text.count("bound narrowed: k: declared [0, 50], effective [0, 2.77778]") == 2
    toml = synthesized_toml(path_of(stem).read_text(encoding="utf-8"), synthesis)
    assert toml.count("# bound narrowed: k: declared bound [0, 50] narrowed to [0, 2.77778]") == 2
    assert toml.count("# search: ") == 2
