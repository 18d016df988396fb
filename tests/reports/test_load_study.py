"""load_study by shipped name or path, the study's name in every output, and the commands' help texts.

Expected values come from outside the code under test: the shipped names
from the package's ``examples`` folder listed here, the files a study writes
from the folder an actual run left, relative paths from ``os.path``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from reports import StudyError, load_study
from reports.study.shipped import locate_study, study_source

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p.stem for p in (ROOT / "reports" / "examples").glob("*.toml"))
COMMANDS = ("study", "derive", "synth", "simulate", "verify", "check")


def dobsmc(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """The installed command line (``python -m reports``) run from ``cwd``, help wide enough to keep lines whole."""
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1"}
    return subprocess.run([sys.executable, "-m", "reports", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


def test_a_shipped_name_loads_the_shipped_file_and_is_its_source(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no examples/ here
    by_name = load_study("paper-smc-motor")
    text = (ROOT / "reports" / "examples" / "paper-smc-motor.toml").read_text(encoding="utf-8")
    assert by_name.name == tomllib.loads(text)["name"]
    assert by_name.source == "paper-smc-motor"
    assert [c.name for c in by_name.controllers] == [c.name for c in load_study(ROOT / "examples" /
                                                                               "paper-smc-motor.toml").controllers]


@pytest.mark.parametrize("argument", ["missing.toml", "no/such/study.toml", "not-a-shipped-name"])
def test_a_missing_study_is_one_line_naming_it_and_the_shipped_names(tmp_path, monkeypatch, argument):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(StudyError) as e:
        load_study(argument)
    message = str(e.value)
    assert "\n" not in message and argument in message
    assert all(name in message for name in SHIPPED)


def test_a_path_object_is_never_taken_for_a_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(StudyError, match="cannot read paper-smc-motor"):
        load_study(Path("paper-smc-motor"))


def test_the_source_is_relative_to_the_current_folder_or_the_shipped_name(tmp_path, monkeypatch):
    inner = tmp_path / "a" / "b"
    inner.mkdir(parents=True)
    study = inner / "s.toml"
    study.write_text((ROOT / "examples" / "paper-smc-motor.toml").read_text(encoding="utf-8"))
    monkeypatch.chdir(tmp_path)
    assert load_study(study).source == "a/b/s.toml"
    assert load_study("a/b/s.toml").source == "a/b/s.toml"
    monkeypatch.chdir(inner / "..")
    assert load_study(study).source == "b/s.toml"
    other = tmp_path / "elsewhere"
    other.mkdir()
    monkeypatch.chdir(other)
    assert load_study(study).source == os.path.relpath(study, other) == "../a/b/s.toml"
    # the installed shipped file, given by its absolute path outside the current folder: its shipped name
    assert load_study(locate_study("paper-dc-motor").path).source == "paper-dc-motor"
    assert study_source("/x/y.toml", cwd="/x") == "y.toml"


@pytest.fixture(scope="module")
def shipped_run(tmp_path_factory):
    """``dobsmc study paper-smc-motor`` from a folder outside the checkout: (process, output folder)."""
    cwd = tmp_path_factory.mktemp("run")
    result = dobsmc("study", "paper-smc-motor", "--out", "out", cwd=cwd)
    assert result.returncode in (0, 1), result.stderr
    return result, cwd / "out"


def test_reports_and_results_name_the_study_without_an_absolute_path(shipped_run):
    result, out = shipped_run
    data = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert data["study"]["source"] == "paper-smc-motor"
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "paper-smc-motor" in html
    install = str(Path(locate_study("paper-smc-motor").path).parent)
    for name in ("results.json", "report.html", "certificate.json", "derivation.json", "metrics.json"):
        text = (out / name).read_text(encoding="utf-8")
        assert install not in text and str(ROOT) not in text and str(out) not in text, name
    assert install not in result.stdout and str(ROOT) not in result.stdout


def test_study_help_names_every_file_a_study_writes(shipped_run):
    _, out = shipped_run
    written = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert {"report.html", "report.pdf", "results.json", "derivation.json"} <= set(written)
    help_text = " ".join(dobsmc("study", "--help", cwd=out).stdout.split())
    assert [name for name in written if name not in help_text] == []


@pytest.mark.parametrize("command", COMMANDS)
def test_flags_show_no_value_type(tmp_path, command):
    help_text = dobsmc(command, "--help", cwd=tmp_path).stdout
    assert "--json" in help_text and "--help" in help_text
    assert "<bool>" not in help_text
    assert "<bool>" not in dobsmc("--help", cwd=tmp_path).stdout
