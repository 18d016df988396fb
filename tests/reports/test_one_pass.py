"""A study flows down once: its controllers are built once, and writing only writes.

:func:`reports.run_study` builds the study's design values once
(:func:`reports.study.builder.build_study`) and hands them to every runner
(synthesis, verification, derivation, simulation, summary). Counted here:
calls of :func:`reports.study.builder.build_controllers` and of
:func:`reports.study.builder.build_controller` during one
``run_study(load_study(...))`` — for a shipped study with every gain given,
for one whose gains are synthesized, and for one whose synthesis fails (the
controller keeps its free gains). The counter replaces the functions at
their source *and* in every loaded module that imported them by name, so a
call site cannot slip past it. Synthesis fills the gains into the values
already built; that this equals a build of the filled table is checked for
every controller type (decimal and non-decimal gains).

:func:`reports.write_study` only serializes and renders what the result
holds: with the derivations and the certificate document's builder made to
raise, it still writes every file.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from reports import load_study, run_study, write_study
import reports.study.builder as builder

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _patch_everywhere(monkeypatch, module, name: str, replacement) -> None:
    """Replace ``module.name`` and every loaded module's attribute bound to the same function."""
    original = getattr(module, name)
    monkeypatch.setattr(module, name, replacement)
    for other in list(sys.modules.values()):
        if other is not None and other is not module and getattr(other, name, None) is original:
            monkeypatch.setattr(other, name, replacement)


def _count(monkeypatch, name: str) -> list:
    """Count the calls of ``reports.study.builder.<name>`` (each call's first argument is recorded)."""
    import reports.run.study  # noqa: F401  (every runner imported before patching)
    import reports.run.derive  # noqa: F401
    import reports.output.study_files  # noqa: F401

    calls = []
    original = getattr(builder, name)

    def counted(*args, **kwargs):
        calls.append(args[0] if args else None)
        return original(*args, **kwargs)

    _patch_everywhere(monkeypatch, builder, name, counted)
    return calls


@pytest.mark.parametrize("stem", ["paper-smc-motor", "paper-third-order", "synth-third-order-pid"])
def test_run_study_builds_the_controllers_once(stem, monkeypatch):
    study = load_study(EXAMPLES / f"{stem}.toml")
    lists = _count(monkeypatch, "build_controllers")
    singles = _count(monkeypatch, "build_controller")
    result = run_study(study)
    assert len(lists) == 1, f"build_controllers was called {len(lists)} times"
    assert lists[0] is study
    assert len(singles) == len(study.controllers), f"build_controller was called {len(singles)} times"
    if stem.startswith("synth-"):
        assert result.computed.synthesis is not None and result.computed.synthesis.controllers


# spelled out, not shared: each test file writes the study it is about (here every type, gains left free)
EVERY_TYPE = """
name = "every type with free gains"
[plant]
num = [24.0]
den = [1.0, 9.0, 26.0, 24.0]
tolerance = 0.2
[dob]
q_order = 3
q_tau = 0.02
[[controller]]
type = "pid"
form = "ideal"
n = 100.0
[[controller]]
type = "pid"
kd = 0.5
[[controller]]
type = "smc"
[[controller]]
type = "msmc"
[[controller]]
type = "pidsmc"
lpf_tau = 0.01
"""


@pytest.mark.parametrize("gain", [Fraction(1234567, 1000000), Fraction(1, 3)])
def test_a_filled_controller_is_what_its_filled_table_builds(gain):
    """Synthesis fills the built value's gains in; the value equals a build of the filled table, every type."""
    from reports.run.synth import _filled_controller, _filled_spec
    from reports.study import loads_study

    study = loads_study(EVERY_TYPE)
    values = builder.build_study(study)
    for i, (spec, built) in enumerate(zip(study.controllers, values.controllers)):
        gains = {}
        for name in built.value.free_gains():
            current = getattr(built.value, name)
            gains[name] = tuple(gain * (k + 1) for k in range(len(current))) if isinstance(current, tuple) else gain
        filled = _filled_spec(spec, gains)
        expected = builder.build_controller(filled, f"controller[{i}]", relative_degree=study.plant.relative_degree)
        assert _filled_controller(built, filled, gains) == expected, spec.type
        assert expected.value.free_gains() == ()


def test_a_failed_synthesis_builds_the_controllers_once(monkeypatch):
    """A controller whose solver fails keeps its free gains, without building the study again."""
    import design.synthesis

    real = design.synthesis.synthesize

    def failing(problem, *, certifier, options, progress=None):
        quick = dataclasses.replace(options, starts=1, max_rounds=1, max_iter=5)
        result = real(problem, certifier=certifier, options=quick, progress=progress)
        return dataclasses.replace(result, success=False, status="Maximum_Iterations_Exceeded")

    monkeypatch.setattr(design.synthesis, "synthesize", failing)
    study = load_study(EXAMPLES / "synth-third-order-pid.toml")
    lists = _count(monkeypatch, "build_controllers")
    result = run_study(study)
    assert len(lists) == 1, f"build_controllers was called {len(lists)} times"
    assert [c.value.free_gains() for c in result.computed.synthesis.values.controllers if c.value.free_gains()] == []
    assert [s.reason.startswith("synthesis failed") for s in result.skipped] == [True] * len(study.controllers)
    assert result.computed.study.controllers == study.controllers
    assert not result.certified


def test_write_study_only_writes_what_the_result_holds(tmp_path, monkeypatch):
    import reports.output.study_files as study_files
    import reports.result.certificate_document as certificate_document
    import reports.run.derive as derive

    result = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))

    def boom(*args, **kwargs):
        raise AssertionError("write_study computed report content")

    _patch_everywhere(monkeypatch, derive, "derive_sections", boom)
    _patch_everywhere(monkeypatch, certificate_document, "study_certificate_document", boom)
    assert getattr(study_files, "study_certificate_document", boom) is boom
    written = write_study(result, tmp_path / "out")
    names = {Path(p).name for p in written.files}
    assert {"certificate.json", "derivation.json", "report.html", "report.pdf", "results.json",
            "metrics.json", "metrics.csv", "trajectories.npz"} <= names
    for name in names:
        assert (tmp_path / "out" / name).is_file(), name
    certificate = json.loads((tmp_path / "out" / "certificate.json").read_text(encoding="utf-8"))
    assert [e["name"] for e in certificate["certificates"]] == [c.name for c in result.controllers]


@pytest.mark.parametrize("name", ["derivation", "certificate"])
def test_write_study_refuses_a_result_without_its_report_content(name, tmp_path):
    from reports import StudyError

    result = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))
    bare = dataclasses.replace(result, computed=dataclasses.replace(result.computed, **{name: None}))
    with pytest.raises(StudyError, match=f"^computed.{name}: is None"):
        write_study(bare, tmp_path / "out")
    assert not (tmp_path / "out").exists()
