"""``dobsmc synth``: exit codes, ``--json``, ``synthesized.toml`` and the commands that run it.

The real synthesis runs on a PID without DOB at an optimization sample time
of 10 ms (a couple of seconds); the writer's layout cases run with a stub
``synthesize`` that returns given gains, so that they test the text edit
alone. Expected values are derived independently: the closed-loop roots of
every vertex plant from the PID's transfer function (numpy), the gains read
back from the file as the decimals written, the counterexample plant checked
against the box and its closed loop's roots.
"""

from __future__ import annotations

import json
import re
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from design import exact
from design.solver_info import SolverInfo
from reports.cli import app
from reports.output.synthesized_toml import synthesized_toml
from reports.run.study import run_study
from reports.run.synth import study_certifier, synthesize_study
from reports.study import load_study, loads_study
from reports.study.builder import build_study

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]

#: The paper's third-order family with a PID left free (a comment on every kind of line).
PID_STUDY = '''# a study whose PID gains dobsmc synthesizes
name = "synth test"   # its name

[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2   # every coefficient +-20 %

[[controller]]
type = "pid"      # kp, ki, kd left out
name = "PID free"
bounds = { kp = [0, 50], ki = [0, 50], kd = [0, 50] }   # the issue's box
# the comment closing the free PID

[[controller]]
type = "pid"
name = "PID given"
kp = 2.0
ki = 1.0
kd = 0.5

[[disturbance]]
type = "step"
amplitude = 0.5
start = 2.0

[simulation]
horizon = 10.0

[synthesis]
sample_time = 0.01   # the optimization's
limits = { ms_max = 1000.0 }   # the peak-sensitivity limit out of the way: these tests are of the command
'''

#: ±20 % of 24/(s³ + 9 s² + 26 s + 24), descending powers of s (every coefficient, the leading one too).
FAMILY_BOUNDS = {"num": [(19.2, 28.8)], "den": [(0.8, 1.2), (7.2, 10.8), (20.8, 31.2), (19.2, 28.8)]}
#: The four Kharitonov denominators, by the period-4 pattern K1 = (l,l,u,u), K2 = (u,u,l,l), K3 = (l,u,u,l),
#: K4 = (u,l,l,u) on (a0, a1, a2, a3), written in descending powers.
KHARITONOV_DEN = ((1.2, 10.8, 20.8, 19.2), (0.8, 7.2, 31.2, 28.8), (0.8, 10.8, 31.2, 19.2), (1.2, 7.2, 20.8, 28.8))


def _comments(text: str) -> list[str]:
    return [line[line.index("#"):] for line in text.splitlines() if "#" in line]


def _pid_closed_loop(kp, ki, kd, n, num, den) -> np.ndarray:
    """δ = s(s+N)·D + (kp·s(s+N) + ki·(s+N) + kd·N·s²)·N_plant of C = kp + ki/s + kd·N·s/(s+N)."""
    s_sn = np.array([1.0, n, 0.0])
    numerator_c = np.polyadd(np.polyadd(kp * s_sn, ki * np.array([1.0, n])), kd * n * np.array([1.0, 0.0, 0.0]))
    return np.polyadd(np.polymul(s_sn, den), np.polymul(numerator_c, num))


@pytest.fixture(scope="module")
def synthesized(tmp_path_factory):
    """``dobsmc synth --json`` of :data:`PID_STUDY`, run once."""
    folder = tmp_path_factory.mktemp("synth")
    path = folder / "study.toml"
    path.write_text(PID_STUDY, encoding="utf-8")
    result = runner.invoke(app, ["synth", str(path), "--json", "--out", str(folder / "out")])
    return path, folder / "out", result


def test_exit_0_and_the_json_object(synthesized):
    path, out, result = synthesized
    assert result.exit_code == 0, result.stderr + result.stdout
    data = json.loads(result.stdout)
    assert {"study", "source", "certified", "options", "controllers", "timings", "out", "files"} <= set(data)
    assert data["certified"] is True and data["study"] == "synth test" and data["out"] == str(out)
    assert [Path(f).name for f in data["files"]] == ["synthesized.toml", "synthesis.json"]
    assert data["options"]["sample_time"] == 0.01 and data["options"]["weights"] == {
        "itae": 1.0, "effort": 0.0, "chattering": 0.0}
    (c,) = data["controllers"]  # the given PID is not synthesized
    assert c["name"] == "PID free" and c["path"] == "controller[0]" and c["free_gains"] == ["kp", "ki", "kd"]
    assert c["bounds"] == {g: ["0.0", "50.0"] for g in ("kp", "ki", "kd")}
    assert c["success"] is True and c["certified"] is True and c["verdict"] == "certified"
    assert isinstance(c["status"], str) and c["status"]
    assert c["solver"]["name"] == "ipopt" and c["solver"]["interface"] == "casadi"
    assert len(c["rounds"]) >= 1 and c["rounds"][-1]["certified"] is True
    assert {"build", "solve", "certify"} <= set(c["timings"])
    # 8 distinct vertex plants (constant numerator: 2 x 4) x 1 disturbance
    assert len(c["scenario_costs"]) == 8 and {s["source"] for s in c["scenario_costs"]} == {"vertex"}
    sim = c["simulation"]
    assert sim["sample_time"] == 0.001 and len(sim["scenarios"]) == 8
    assert sim["worst_itae"] == max(s["itae"] for s in sim["scenarios"])
    assert (out / "synthesis.json").is_file()
    assert json.loads((out / "synthesis.json").read_text())["controllers"] == data["controllers"]


def test_the_gains_lie_in_their_bounds_and_stabilize_every_vertex(synthesized):
    _, _, result = synthesized
    (c,) = json.loads(result.stdout)["controllers"]
    kp, ki, kd = (float(Fraction(c["gains"][g])) for g in ("kp", "ki", "kd"))
    assert all(0 <= g <= 50 for g in (kp, ki, kd))
    for num_k in (19.2, 28.8):  # the 2 x 4 Kharitonov vertex plants, independently of design's vertices
        for d in KHARITONOV_DEN:
            roots = np.roots(_pid_closed_loop(kp, ki, kd, 100.0, [num_k], list(d)))
            assert roots.real.max() < 0, (num_k, d, roots)


def test_synthesized_toml_is_the_study_with_the_gains_filled_in(synthesized):
    path, out, result = synthesized
    (c,) = json.loads(result.stdout)["controllers"]
    text = (out / "synthesized.toml").read_text(encoding="utf-8")
    # every comment of the study is kept, in order
    at = 0
    for comment in _comments(PID_STUDY):
        at = text.index(comment, at) + len(comment)
    # the bounds are kept as a comment; the given controller is unchanged
    assert "# bounds = { kp = [0, 50], ki = [0, 50], kd = [0, 50] }   # the issue's box" in text
    parsed = tomllib.loads(text)
    free, given = parsed["controller"]
    assert "bounds" not in free and given == tomllib.loads(PID_STUDY)["controller"][1]
    # the gains as exact decimals: read back, they are the synthesized values exactly
    study = load_study(out / "synthesized.toml")
    for g in ("kp", "ki", "kd"):
        assert exact(study.controllers[0].params[g]) == Fraction(c["gains"][g])
        assert re.search(rf"^{g} = {re.escape(c['gains'][g])}$", text, re.M)
    # the comment records the objective and the simulated worst case
    assert f"= {c['objective']['worst_cost']:.6g} (optimization at h = 0.01 s)" in text
    assert f"worst-case ITAE simulated at h = 0.001 s: {c['simulation']['worst_itae']:.6g}" in text


def test_the_screened_search_is_recorded_in_the_json_and_synthesized_toml(synthesized):
    _, out, result = synthesized
    (c,) = json.loads(result.stdout)["controllers"]
    sc = c["screening"]
    assert c["feasible"] is True and c["narrowed"] == []
    # 128 Latin-hypercube points + classical + nominal-optimal + the polished ones (at most 4), scored in closed form
    assert sc["scorer"] == "closed form" and 130 <= sc["points"] <= 134 and 0 < sc["feasible"] <= sc["points"]
    assert "classical" in sc["origins"] and len(sc["solved"]) == len(sc["origins"]) >= 3
    best = min(v for v in sc["solved"] if v is not None)
    # reached_best recounted from the solved starts' worst costs and the stated tolerance
    assert sc["reached_best"] == sum(1 for v in sc["solved"] if v is not None and v <= best * (1 + sc["tolerance"]))
    assert sc["reached_best"] >= 1
    finite = [v for v in sc["best_scores"] if v is not None]
    assert finite == sorted(finite)
    text = (out / "synthesized.toml").read_text(encoding="utf-8")
    assert f"# search: {sc['points']} candidates screened (closed form" in text
    assert f"{sc['reached_best']} reached the best value (within 0.001 relative)." in text
    assert load_study(out / "synthesized.toml").controllers[0].params  # still loads as a study


def test_verify_simulate_and_study_run_the_synthesized_file(synthesized, tmp_path):
    _, out, result = synthesized
    (c,) = json.loads(result.stdout)["controllers"]
    target = out / "synthesized.toml"
    verified = runner.invoke(app, ["verify", str(target), "--json", "--out", str(tmp_path / "v")])
    assert verified.exit_code == 0, verified.stderr
    assert [x["certified"] for x in json.loads(verified.stdout)["controllers"]] == [True, True]
    simulated = runner.invoke(app, ["simulate", str(target), "--json", "--out", str(tmp_path / "s")])
    assert simulated.exit_code == 0, simulated.stderr
    worst = [w["itae"] for w in json.loads(simulated.stdout)["worst_case"] if w["controller"] == "PID free"]
    # what synth reports is what simulate reports (a different batch: equal to round-off)
    assert worst == [pytest.approx(c["simulation"]["worst_itae"], rel=1e-9)]
    study = run_study(load_study(target))
    assert study.certified


def test_no_stabilizing_gains_within_the_bounds_is_said_first_in_one_line_and_exit_1(tmp_path):
    # P gain >= 100 destabilizes every member (a Routh bound of P control is kp < 8.75 at the nominal plant)
    text = PID_STUDY.replace("bounds = { kp = [0, 50], ki = [0, 50], kd = [0, 50] }",
                             "bounds = { kp = [100, 101], ki = [100, 101], kd = [0, 0.01] }")
    path = tmp_path / "study.toml"
    path.write_text(text, encoding="utf-8")
    result = runner.invoke(app, ["synth", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 1, result.stderr
    first = result.stdout.splitlines()[0]
    m = re.fullmatch(r"synthesis: no gain within the declared bounds stabilizes every vertex plant \(proven: the "
                     r"bounds are covered by 1 box in each of which a vertex plant's continuous loop fails its Routh "
                     r"test, in ball arithmetic; best found: worst closed-loop root real part \+([0-9.e+-]+) at "
                     r"kp=([0-9.e+-]+), ki=([0-9.e+-]+), kd=([0-9.e+-]+)\)", first)
    assert m, first
    # the root printed, from numpy's roots of s(s + N)·D + (Nc)·N at every vertex plant (N = 100)
    root, kp, ki, kd = (float(g) for g in m.groups())
    nc = [kp + kd * 100, kp * 100 + ki, ki * 100]
    family = load_study(path).plant.family
    worst = max(float(np.max(np.roots(np.polyadd(np.polymul([1, 100, 0], v.tf.den.to_float()),
                                                 np.polymul(nc, v.tf.num.to_float()))).real))
                for v in family.vertices())
    assert worst == pytest.approx(root, rel=5e-3) and worst > 0
    assert "gains:" not in result.stdout and "rounds (" not in result.stdout  # no report of an unstable iterate
    data = json.loads((tmp_path / "out" / "synthesis.json").read_text())
    (c,) = data["controllers"]
    assert c["feasible"] is False and c["infeasible_reason"] == first.removeprefix("synthesis: ")
    assert c["success"] is False and c["certified"] is False and c["status"]
    assert not (tmp_path / "out" / "synthesized.toml").exists()
    assert "synthesized.toml not written: the solver failed for PID free" in result.stdout


# --------------------------------------------------------------------------- the writer, with a stub synthesize


@dataclass(frozen=True)
class _Round:
    index: int
    scenarios: int
    gains: dict
    worst_cost: float
    status: str
    iterations: int
    certified: object
    reason: str
    counterexample: object = None


@dataclass(frozen=True)
class _Synthesis:
    problem: object
    gains: dict
    controller: object
    success: bool
    status: str
    certified: object
    reason: str
    worst_cost: float
    scenario_costs: tuple
    warm_start: dict
    warm_start_cost: float
    rounds: tuple
    solver: object
    timings: dict
    surrogate: object = None


def stub(gains: dict):
    """A ``synthesize`` returning ``gains`` (decimal strings; a tuple for a surface), certified by the certifier."""
    def synthesize(problem, *, certifier=None, options=None, progress=None):
        values = {g: tuple(Fraction(x) for x in gains[g]) if isinstance(gains[g], tuple) else Fraction(gains[g])
                  for g in problem.free_gains}
        controller = problem.controller.with_gains(values)
        if progress is not None:
            progress("stub start")
        verdict = certifier(controller)
        info = SolverInfo("stub", "0", "none", "0", "ok", 0, 0.0)
        return _Synthesis(problem, values, controller, True, "ok", verdict.certified, verdict.reason, 1.0, (),
                          {}, 2.0, (_Round(1, 8, values, 1.0, "ok", 0, verdict.certified, verdict.reason),), info,
                          {"build": 0.0, "solve": 0.0, "certify": 0.0})
    return synthesize


@pytest.fixture
def falsify_digital(monkeypatch):
    """The digital loop decided by falsification alone (its whole-box certificate search takes seconds; the
    writer's tests are about text)."""
    import reports.run.verify as verify_runner

    original = verify_runner.verify_digital
    monkeypatch.setattr(verify_runner, "verify_digital",
                        lambda *args, search=True, **kwargs: original(*args, search=False, **kwargs))


GAINS = {"kp": "7.4845", "ki": "26.7227", "kd": "4.9818", "c": ("2.5", "1.25"), "k": "3.0"}

LAYOUTS = {
    "bounds as a sub-table, a multi-line array, a string naming [[controller]]": '''
name = """a study whose name mentions
[[controller]] on a line of its own"""
[plant]
num = [24.0]
den = [
  1.0, 9.0,   # s^3, s^2
  26.0, 24.0,
]
tolerance = 0.2
[[controller]]
type = "pid"
[controller.bounds]   # the PID's bounds
kp = [0, 50]
ki = [0, 50]
[controller.start]
kp = 2.0
[[controller]]
type = "smc"  # surface and switching gain left out
start.k = 1.0
bounds.c = [[0.5, 20], [1, 30]]
''',
    "dotted keys and quoted keys": '''
name = 'quoted'
[plant]
"num" = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
[[ controller ]]
"type" = "pid"
kd = 0.5
bounds . kp = [0, 50]
bounds."ki" = [0, 50]
''',
    "an inline array of controller tables": '''
name = "inline"
controller = [{ type = "pid", kd = 0.5 }, { type = "pid", kp = 1.0, ki = 1.0, kd = 1.0 }]
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
''',
}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_the_writer_fills_every_layout(layout, falsify_digital):
    text = LAYOUTS[layout]
    study = loads_study(text)
    result = synthesize_study(study, synthesize=stub(GAINS))
    written = synthesized_toml(text, result)
    again = loads_study(written)
    assert again.controllers == result.filled.controllers
    for c in result.controllers:
        spec = again.controllers[c.index]
        assert not spec.bounds and not spec.start
        for g, value in c.synthesis.gains.items():
            read = spec.params[g]
            assert (tuple(exact(x) for x in read) if isinstance(value, tuple) else exact(read)) == value
    if layout == "an inline array of controller tables":
        assert "comments and layout could not be kept" in written
    else:
        original = [line for line in text.splitlines() if line.strip()]
        kept = [line for line in written.splitlines()]
        for line in original:  # every line stays, as written or commented out (bounds, start)
            assert line in kept or "# " + line in kept, line


def test_the_writer_keeps_crlf_text_valid(falsify_digital):
    text = PID_STUDY.replace("\n", "\r\n")
    study = loads_study(text)
    result = synthesize_study(study, synthesize=stub(GAINS))
    assert loads_study(synthesized_toml(text, result)).controllers == result.filled.controllers


def test_progress_messages_name_the_controller(falsify_digital):
    messages = []
    synthesize_study(loads_study(LAYOUTS["dotted keys and quoted keys"]), progress=messages.append,
                     synthesize=stub(GAINS))
    assert messages[:2] == ["PID: synthesizing kp, ki", "PID: stub start"]
    assert messages[2:] == ["simulating the synthesized controllers at h = 0.001 s"]


def test_the_certifier_hands_back_verify_counterexample_plant():
    study = loads_study(PID_STUDY.replace("kp = [0, 50], ki = [0, 50]", "kp = [0, 200], ki = [0, 200]"))
    values = build_study(study)
    certify = study_certifier(study, values, 0)
    unstable = values.controllers[0].value.with_gains({"kp": 100, "ki": 100, "kd": 0})
    verdict = certify(unstable)
    assert verdict.certified is False and verdict.counterexample is not None
    num = [float(x) for x in verdict.counterexample.num.coeffs]
    den = [float(x) for x in verdict.counterexample.den.coeffs]
    bounds = FAMILY_BOUNDS["num"] + FAMILY_BOUNDS["den"]
    assert len(num + den) == len(bounds)
    for x, (lo, hi) in zip(num + den, bounds):  # a plant of the box
        assert lo <= x <= hi
    roots = np.roots(_pid_closed_loop(100, 100, 0, 100.0, num, den))
    assert roots.real.max() >= 0
    stable = certify(values.controllers[0].value.with_gains({"kp": 2, "ki": 1, "kd": 0.5}))
    assert stable.certified is True and stable.counterexample is None


def test_installed_synth_runs_from_outside_the_checkout(installed_dobsmc, tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(PID_STUDY, encoding="utf-8")
    result = installed_dobsmc.run("synth", path, "--out", tmp_path / "out")
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr and "PID free (pid): certified" in result.stdout
    verified = installed_dobsmc.run("verify", tmp_path / "out" / "synthesized.toml", "--out", tmp_path / "v")
    assert verified.returncode == 0, verified.stderr


def test_the_report_shows_the_synthesized_gains_from_the_saved_files(tmp_path):
    from reports.output.study_files import write_study
    from reports.render.html import html_from_folder
    import pypdf

    path = tmp_path / "study.toml"
    path.write_text(PID_STUDY, encoding="utf-8")
    result = write_study(run_study(load_study(path)), tmp_path / "out")
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    (c,) = data["synthesis"]["controllers"]
    assert result.synthesis is not None and data["timings"]["synthesize"] > 0
    html = html_from_folder(tmp_path / "out")  # from results.json and the saved files alone
    section = html[html.index('<section id="synthesis">'):]
    section = section[: section.index("</section>")]
    for g in ("kp", "ki", "kd"):
        assert f"{g} = {c['gains'][g]}" in section
    assert section.count("<tr><td class=\"mono\">N:") == len(c["simulation"]["scenarios"])  # one row per vertex
    assert section.count('class="num best"') == 1  # the worst scenario, marked once
    text = " ".join(page.extract_text() for page in pypdf.PdfReader(tmp_path / "out" / "report.pdf").pages)
    assert "Synthesized gains" in text and c["gains"]["kp"] in text


def test_a_declared_reaching_region_constrains_the_switching_gain(tmp_path):
    """Plain SMC on 88.76/(s²+24s+53.25) ±10 % with its region declared and k left free: a chattering
    weight pulls k down to the needed gain 3.78226 (derived by hand in tests/verify/test_reaching.py), and
    no further — the reaching condition is met and certified. That certifies the continuous-time loop; the
    loop that runs, the sign law at h, is not a linear loop and is not proven, so synth exits 1."""
    text = (ROOT / "examples" / "paper-smc-motor.toml").read_text(encoding="utf-8")
    text = re.sub(r"^k = 4\.0.*$", "bounds = { k = [0, 20] }", text, count=1, flags=re.M)
    text += "\n[synthesis]\nsample_time = 0.01\nweights = { itae = 1.0, chattering = 0.05 }\n"
    path = tmp_path / "smc.toml"
    path.write_text(text, encoding="utf-8")
    result = runner.invoke(app, ["synth", str(path), "--json", "--out", str(tmp_path / "out")])
    assert result.exit_code == 1, result.stdout
    (c,) = json.loads(result.stdout)["controllers"]
    assert c["verification"]["status"] == "continuous_only"
    reaching = c["verification"]["reaching"]
    assert reaching["verdict"] == "certified"
    assert Fraction(c["gains"]["k"]) >= Fraction(reaching["k_needed_exact"])
    assert float(Fraction(c["gains"]["k"])) == pytest.approx(3.78226, abs=1e-4)


def _without_times(value):
    """A JSON value without its measured seconds (never equal twice)."""
    if isinstance(value, dict):
        return {k: _without_times(v) for k, v in value.items()
                if k not in ("timings", "seconds", "solve_time", "timings_s", "sha256")}
    if isinstance(value, (list, tuple)):
        return [_without_times(v) for v in value]
    return value


def test_the_controllers_synthesized_side_by_side_give_what_they_give_in_sequence(monkeypatch):
    # a forked worker takes one controller whole (synthesis, certificate, peaks); the result is the same as
    # in sequence (DOBSMC_SERIAL), apart from the measured seconds
    import reports.run.beside as beside
    from reports.result.synthesis_json import synthesis_json

    study = loads_study(PID_STUDY.replace('kp = 2.0\nki = 1.0\nkd = 0.5', 'bounds = { kp = [0, 20], ki = [0, 20], '
                                                                          'kd = [0, 5] }'))
    assert len([c for c in build_study(study).controllers if c.value.free_gains()]) == 2
    forks = []
    share = beside.share
    monkeypatch.setattr(beside, "share", lambda *a, fork=True: forks.append(fork and beside.can_fork()) or
                        share(*a, fork=fork))

    parallel = synthesize_study(study)
    monkeypatch.setenv("DOBSMC_SERIAL", "1")
    serial = synthesize_study(study)
    assert forks == [True, False]  # the second: DOBSMC_SERIAL
    assert [c.index for c in parallel.controllers] == [0, 1]
    assert _without_times(synthesis_json(parallel)) == _without_times(synthesis_json(serial))
    assert parallel.filled.controllers == serial.filled.controllers


def test_installed_synth_of_unstabilizable_bounds_says_so_first_and_nothing_else_on_stderr(installed_dobsmc,
                                                                                            tmp_path):
    # IPOPT meets unstable iterates (non-finite costs): CasADi must not print its evaluation warnings on the
    # terminal before the one-line verdict
    path = tmp_path / "study.toml"
    text = PID_STUDY.replace("bounds = { kp = [0, 50], ki = [0, 50], kd = [0, 50] }",
                             "bounds = { kp = [100, 101], ki = [100, 101], kd = [0, 0.01] }")
    path.write_text(text, encoding="utf-8")
    result = installed_dobsmc.run("synth", path, "--out", tmp_path / "out")
    assert result.returncode == 1
    assert result.stderr == ""
    assert result.stdout.splitlines()[0].startswith("synthesis: no gain within the declared bounds stabilizes every "
                                                    "vertex plant (proven: ")


def test_a_controller_synthesized_alone_shares_its_starts_and_gives_what_it_gives_in_sequence(monkeypatch):
    # one free controller: its round's solves (one per start) are shared with a forked worker; the same result
    # as in sequence (DOBSMC_SERIAL), apart from the measured seconds
    import reports.run.beside as beside
    from reports.result.synthesis_json import synthesis_json

    study = loads_study(PID_STUDY)
    calls = []
    share = beside.share
    monkeypatch.setattr(beside, "share", lambda tasks, here, fork=True: calls.append(
        (len(tasks), fork and beside.can_fork())) or share(tasks, here, fork=fork))

    parallel = synthesize_study(study)
    from design.synthesis import SynthesisOptions

    shared = [n for n, forked in calls if forked]
    assert shared and shared[0] == SynthesisOptions().starts  # round 1: one solve per start
    monkeypatch.setenv("DOBSMC_SERIAL", "1")
    calls.clear()
    serial = synthesize_study(study)
    assert not any(forked for _, forked in calls)
    assert _without_times(synthesis_json(parallel)) == _without_times(synthesis_json(serial))


@pytest.mark.parametrize("after", [1.0, 1.5, 2.0])  # after its handlers are in place; the command takes 3.9 s or more
def test_installed_synth_stopped_by_sigterm_during_its_solves_ends_at_once_and_writes_nothing(installed_dobsmc,
                                                                                            tmp_path, after):
    # IPOPT's solves and its NLP's construction run CasADi's own signal check and Python callbacks, which swallow
    # the handler's exception (or turn it into a RuntimeError); the stop must still end the command, at once and
    # in one line (before: exit 0, a traceback, synthesized.toml written)
    import signal
    import time

    out = tmp_path / "out"
    process = installed_dobsmc.popen("synth", "synth-third-order-pid", "--out", str(out))
    try:
        installed_dobsmc.wait_until_catching(process, signal.SIGTERM)  # under load, a fixed delay can land before it
        time.sleep(after)
        assert process.poll() is None, "the synthesis ended before the signal"
        process.send_signal(signal.SIGTERM)
        stopped = time.monotonic()
        _, stderr = process.communicate(timeout=60)
        waited = time.monotonic() - stopped
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert stderr.strip().splitlines() == ["error: interrupted by SIGTERM"], stderr  # no CasADi traceback or warning
    assert waited < 10
    assert not (out / "synthesized.toml").exists() and not (out / "synthesis.json").exists()
