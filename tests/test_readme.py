"""The README's promises: its commands are the ones CI runs, its example runs."""

import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def shell_blocks():
    return re.findall(r"```sh\n(.*?)```", README, flags=re.S)


def test_readme_has_two_one_line_setup_commands():
    blocks = [b.strip() for b in shell_blocks()]
    assert len(blocks) == 2
    assert all("\n" not in b for b in blocks)
    # install, then the shipped default study with no argument
    assert blocks[0].endswith("dobsmc study")
    assert "pytest" in blocks[1]


def test_ci_runs_exactly_the_readme_test_command():
    test_command = shell_blocks()[1].strip()
    ci = (ROOT / ".ci" / "run").read_text()
    assert test_command in ci.splitlines()


def test_readme_main_job_runs_the_default_shipped_study():
    from reports.study.shipped import DEFAULT_STUDY, resolve_study

    assert re.search(r"dobsmc study\s*$", shell_blocks()[0].strip())
    path = resolve_study(None)
    assert path.is_file() and path.stem == DEFAULT_STUDY
    assert path.parent == ROOT / "reports" / "examples"  # package data, installed with the wheel


def test_readme_python_example_runs():
    code = re.search(r"```python\n(.*?)```", README, flags=re.S).group(1)
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    # The example's last line prints the exact verdict for s^3 + 2s^2 + 3s + 6 (roots ±j√3).
    assert out.stdout.strip().splitlines()[-1] == "False"


def test_readme_synthesis_example_runs():
    """The script-driven synthesis reaches the issue's reference figure with the DOB (0.1484)."""
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    code = next(b for b in blocks if "synthesize(problem)" in b)
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert lines[-2].startswith("True ")
    assert float(lines[-1]) <= 0.1484
