"""What ``pip install .`` ships: every module of the source tree, and a console
script whose every command works from a folder outside the checkout.

The rest of the suite imports the source tree; these tests use the wheel built
from it (``tests/conftest.py``), so a subpackage left out of the wheel — as
``design.symbolic`` once was — fails here.
"""

from __future__ import annotations

import json
import subprocess
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("design", "verify", "reports")
THIRD_ORDER = ROOT / "examples" / "paper-third-order.toml"
SECOND_ORDER = ROOT / "examples" / "paper-second-order.toml"


def source_modules() -> set[str]:
    """Every tracked or new (not ignored) ``.py`` file of the three packages."""
    listed = subprocess.run(
        ["git", "-C", str(ROOT), "ls-files", "--cached", "--others", "--exclude-standard", *PACKAGES],
        check=True, capture_output=True, text=True,
    ).stdout.split()
    return {name for name in listed if name.endswith(".py") and (ROOT / name).is_file()}


def test_source_tree_has_subpackages():
    # The boundary the wheel test guards: without subpackages it would prove little.
    assert any(name.count("/") >= 2 for name in source_modules()), "no subpackage found"


def test_wheel_ships_every_module_and_nothing_else(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    missing = sorted(source_modules() - names)
    assert not missing, f"modules missing from {wheel.name}: {missing}"
    top = {name.split("/")[0] for name in names if not name.startswith("dobsmc-")}
    assert top == set(PACKAGES), f"unexpected top-level entries in the wheel: {sorted(top)}"
    # package data: the JSON Schema of results.json (reports.result.results_schema reads it)
    assert "reports/schemas/results-1.schema.json" in names
    # package data: every shipped study (dobsmc study NAME works after a plain pip install)
    shipped = sorted((ROOT / "reports" / "examples").glob("*.toml"))
    assert shipped, "no shipped study found"
    missing = [p.name for p in shipped if f"reports/examples/{p.name}" not in names]
    assert not missing, f"shipped studies missing from {wheel.name}: {missing}"
    # package data: the shipped studies' proof hints (reports.run.proof_cache.shipped_hints) and their index
    hints = sorted((ROOT / "reports" / "examples" / "proof-hints").glob("*.json"))
    assert len(hints) > 1
    missing = [p.name for p in hints if f"reports/examples/proof-hints/{p.name}" not in names]
    assert not missing, f"proof hints missing from {wheel.name}: {missing}"


def test_wheel_declares_the_console_script(wheel):
    with zipfile.ZipFile(wheel) as archive:
        (entry_points,) = [n for n in archive.namelist() if n.endswith(".dist-info/entry_points.txt")]
        text = archive.read(entry_points).decode()
    assert "dobsmc = reports.cli:console" in text


def test_installed_package_is_not_the_checkout(installed_dobsmc):
    result = installed_dobsmc.python("import design.symbolic, reports; print(reports.__file__)")
    assert result.returncode == 0, result.stderr
    where = Path(result.stdout.strip()).resolve()
    assert installed_dobsmc.site.resolve() in where.parents
    assert ROOT not in where.parents


def test_installed_help_lists_every_command(installed_dobsmc):
    result = installed_dobsmc.run("--help")
    assert result.returncode == 0, result.stderr
    for command in ("study", "derive", "synth", "simulate", "verify", "check"):
        assert command in result.stdout


def test_installed_derive_latex(installed_dobsmc):
    result = installed_dobsmc.run("derive", THIRD_ORDER, "--latex")
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    # Eq. (1)'s nominal plant, as LaTeX: 24 / (s^3 + 9 s^2 + 26 s + 24).
    assert r"\frac{24}{s^{3} + 9 s^{2} + 26 s + 24}" in result.stdout


def test_installed_verify_and_check(installed_dobsmc, tmp_path):
    out = tmp_path / "verify"
    result = installed_dobsmc.run("verify", SECOND_ORDER, "--out", out, "--json")
    assert result.returncode in (0, 1), result.stderr
    report = json.loads(result.stdout)
    assert report["controllers"], "no controller verified"
    certificate = out / "certificate.json"
    assert certificate.is_file()
    checked = installed_dobsmc.run("check", certificate)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "valid" in checked.stdout


def test_installed_simulate(installed_dobsmc, tmp_path):
    out = tmp_path / "simulate"
    result = installed_dobsmc.run("simulate", SECOND_ORDER, "--out", out)
    assert result.returncode == 0, result.stderr
    assert (out / "trajectories.npz").is_file()


def test_installed_study(installed_dobsmc, tmp_path):
    # a study file by path, --out and --json (the third-order study itself runs without argument, below)
    out = tmp_path / "study"
    result = installed_dobsmc.run("study", ROOT / "examples" / "paper-smc-motor.toml", "--out", out, "--json")
    # 1: the shipped SMC's continuous-time loop is certified over its region, its digital sign law is not proven
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr
    printed = json.loads(result.stdout)
    assert printed["out"] == str(out) and (out / "results.json").is_file()
    results = json.loads((out / "results.json").read_text())
    assert results["study"]["name"] == printed["study"]["name"]
    assert installed_dobsmc.run("check", out / "certificate.json").returncode == 0


def test_installed_synth_reads_the_study(installed_dobsmc, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "t"\ncolour = 1\n')
    result = installed_dobsmc.run("synth", bad)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "colour" in result.stderr


@pytest.mark.parametrize("command", ["study", "derive", "simulate", "verify", "synth"])
def test_installed_commands_refuse_a_missing_file(installed_dobsmc, command):
    result = installed_dobsmc.run(command, "no-such-study.toml")
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "no-such-study.toml" in result.stderr


def test_installed_version(installed_dobsmc):
    from importlib.metadata import version

    result = installed_dobsmc.run("--version")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"dobsmc {version('dobsmc')}"


def test_installed_study_list_names_every_shipped_study(installed_dobsmc):
    result = installed_dobsmc.run("study", "--list")
    assert result.returncode == 0, result.stderr
    for path in (ROOT / "reports" / "examples").glob("*.toml"):
        assert path.stem in result.stdout


def test_installed_study_without_argument_runs_the_default_study(installed_dobsmc, tmp_path):
    # From a folder outside the checkout: the study comes from the installed package data.
    result = installed_dobsmc.run("study", cwd=tmp_path)
    assert result.returncode == 1, result.stderr  # the plain sign-SMC has no certificate
    assert "Traceback" not in result.stderr
    out = tmp_path / "dobsmc-out"
    assert "wrote dobsmc-out" in result.stdout.splitlines()[-1]
    results = json.loads((out / "results.json").read_text())
    assert results["study"]["name"] == "third-order interval plant"
    size = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
    # 540 runs (12 controllers × 9 plants × 5 disturbances) at plot resolution, both reports, the margins' curves
    # (0.13 MiB) and the interior search's cases (0.1 MiB in results.json and in metrics.json): about 7.5 MiB
    assert size < 8 * 2**20, f"the default study's folder holds {size / 2**20:.1f} MiB; at most 8 MiB"
    assert installed_dobsmc.run("check", out / "certificate.json", cwd=tmp_path).returncode == 0


def test_installed_study_by_name_and_unknown_name(installed_dobsmc, tmp_path):
    result = installed_dobsmc.run("study", "paper-smc-motor", "--out", tmp_path / "o", cwd=tmp_path)
    assert result.returncode in (0, 1), result.stderr
    assert (tmp_path / "o" / "results.json").is_file()
    bad = installed_dobsmc.run("study", "paper-fourth-order", cwd=tmp_path)
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "paper-third-order" in bad.stderr


@pytest.mark.parametrize("command", ["derive", "verify"])
def test_installed_commands_take_a_shipped_study_by_name(installed_dobsmc, command, tmp_path):
    # `dobsmc study --list` names the shipped studies; every command that reads a study takes those names.
    args = [command, "paper-smc-motor"] + (["--out", str(tmp_path / "out")] if command == "verify" else [])
    result = installed_dobsmc.run(*args)
    # verify: 1, the sign law's digital loop is not proven (the continuous-time loop is certified)
    assert result.returncode == {"derive": 0, "verify": 1}[command], result.stderr
    expected = {"derive": "dobsmc derive: SMC motor",
                "verify": "SMC (smc): continuous-time loop certified; digital loop at h = 1 ms not proven"}[command]
    assert expected in result.stdout
