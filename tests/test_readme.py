"""The README's promises: its commands are the ones CI runs, its example runs."""

import pathlib
import re
import subprocess
import sys

import pytest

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


def python_blocks():
    return re.findall(r"```python\n(.*?)```", README, flags=re.S)


@pytest.fixture(scope="module")
def snippet_run(tmp_path_factory):
    """``snippet_run(i) -> (CompletedProcess, folder)``: README's i-th ```python block run once, outside the checkout.

    It runs with this interpreter (the venv's) from a fresh temporary folder
    that holds no ``examples/``, as a user would paste it.
    """
    done = {}

    def run(index: int):
        if index not in done:
            folder = tmp_path_factory.mktemp(f"snippet{index}")
            assert not folder.resolve().is_relative_to(ROOT)
            done[index] = subprocess.run([sys.executable, "-c", python_blocks()[index]], cwd=folder,
                                         capture_output=True, text=True, timeout=300), folder
        return done[index]

    return run


def test_readme_has_python_snippets():
    # the two below: a first look, and synthesis from a script; a new snippet is run by the parametrized test
    assert len(python_blocks()) >= 2


@pytest.mark.parametrize("index", range(len(python_blocks())))
def test_every_readme_python_snippet_runs_outside_the_checkout(snippet_run, index):
    out, folder = snippet_run(index)
    assert out.returncode == 0, out.stderr
    assert list(folder.iterdir()) == []  # nothing written into the folder it runs from


def test_readme_python_example_prints_the_exact_verdicts(snippet_run):
    out, _ = snippet_run(0)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    # 24/(s^3 + 9 s^2 + 26 s + 24) ±20 %: constant numerator, so 2 x 4 = 8 vertex plants (DESIGN.md)
    assert sum(line.startswith("N:") for line in lines) == 8
    # The example's last line prints the exact verdict for s^3 + 2s^2 + 3s + 6 (roots ±j√3).
    assert lines[-1] == "False"


def test_readme_synthesis_example_reaches_the_reference(snippet_run):
    """The script-driven synthesis reaches the issue's reference figure with the DOB (0.1484)."""
    out, _ = snippet_run(next(i for i, b in enumerate(python_blocks()) if "synthesize(problem)" in b))
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert lines[-2].startswith("True ")
    assert float(lines[-1]) <= 0.1484
