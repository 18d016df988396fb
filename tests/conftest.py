"""Shared fixtures: the *installed* dobsmc, as a user gets it from ``pip install .``.

The suite imports the source tree (``pythonpath = ["."]``), so a module left
out of the wheel would go unnoticed. The session fixture :func:`wheel` builds
the wheel from this checkout once; :func:`installed_dobsmc` installs it
(without dependencies: the test interpreter already has them) into a private
folder and runs its console script from a working directory outside the
checkout, with nothing of the checkout on ``sys.path``.

Before anything imports numpy, the suite pins the arithmetic of x86-64 CPUs
with AVX2 to one path: OpenBLAS's Haswell kernels (numpy's, scipy's and
CasADi's OpenBLAS pick a kernel by CPU) and none of numpy's AVX-512 loops.
A result's last bits otherwise depend on the CPU: sign-law loops that
chatter amplify a last-bit difference in the sampled plant to 1e-6 of their
metrics (``paper-dc-motor``, OpenBLAS's Haswell against its Sandybridge
kernels), and IPOPT's path turns on them, so the shipped examples' results
(``tests/reports/test_results_unchanged.py``) would be the fixtures' only on
the kind of CPU that wrote them. Subprocesses inherit the pin, which
overrides any value already set.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _pin_arithmetic() -> bool:
    """Pin the arithmetic (see the module docstring); whether this CPU has AVX2 and FMA, so it was pinned."""
    try:
        flags = Path("/proc/cpuinfo").read_text().split()
    except OSError:
        return False
    if not {"avx2", "fma"} <= set(flags):
        return False
    os.environ["OPENBLAS_CORETYPE"] = "Haswell"
    os.environ["NPY_DISABLE_CPU_FEATURES"] = "X86_V4 AVX512_ICL AVX512_SPR"
    return True


PINNED = _pin_arithmetic()


@pytest.fixture(scope="session")
def arithmetic_pinned() -> bool:
    """Whether the suite pinned the arithmetic (an x86-64 CPU with AVX2 and FMA)."""
    return PINNED


def _pip(*args: str, cwd: Path) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "pip", "--disable-pip-version-check", *args],
        cwd=cwd, capture_output=True, text=True, timeout=600,
    )
    if result.returncode != 0:
        raise RuntimeError(f"pip {' '.join(args)} failed:\n{result.stdout}\n{result.stderr}")


@pytest.fixture(scope="session")
def wheel(tmp_path_factory) -> Path:
    """The wheel built from this checkout (``pip wheel --no-deps``)."""
    out = tmp_path_factory.mktemp("wheel")
    # A private copy of the tree keeps build/ and *.egg-info out of the checkout.
    src = out / "src"
    files = subprocess.run(
        ["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        check=True, capture_output=True,
    ).stdout.decode().split("\0")
    for name in filter(None, files):
        source = ROOT / name
        if source.is_file():
            target = src / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(source.read_bytes())
    _pip("wheel", "--no-deps", "-w", str(out), str(src), cwd=out)
    (built,) = out.glob("dobsmc-*.whl")
    return built


@dataclass(frozen=True)
class Installed:
    """The installed package: its folder, its console script and a place to run it from."""

    site: Path
    script: Path
    cwd: Path

    def env(self) -> dict[str, str]:
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        env["PYTHONPATH"] = str(self.site)
        env["PYTHONSAFEPATH"] = "1"   # the working directory is never on sys.path
        env["COLUMNS"] = "200"
        return env

    def run(self, *args: str, cwd: Path | None = None, timeout: float = 300,
            input: str | None = None) -> subprocess.CompletedProcess:
        """Run ``dobsmc ARGS`` (the installed console script); text output captured."""
        return subprocess.run(
            [str(self.script), *map(str, args)], cwd=cwd or self.cwd, env=self.env(),
            capture_output=True, text=True, timeout=timeout, input=input,
        )

    def popen(self, *args: str, cwd: Path | None = None) -> subprocess.Popen:
        """Start ``dobsmc ARGS`` without waiting (for signal tests)."""
        return subprocess.Popen(
            [str(self.script), *map(str, args)], cwd=cwd or self.cwd, env=self.env(),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )

    @staticmethod
    def wait_until_catching(process: subprocess.Popen, signum: int, timeout: float = 60.0) -> None:
        """Wait until ``process`` has its handler of ``signum`` (its ``SigCgt`` mask in /proc; no wait
        without /proc): a signal sent a fixed delay after the start can land, on a loaded machine,
        while the interpreter is still starting and the default action ends it."""
        import time

        end = time.monotonic() + timeout
        while time.monotonic() < end and process.poll() is None:
            try:
                with open(f"/proc/{process.pid}/status", encoding="ascii") as f:
                    caught = next(int(line.split()[1], 16) for line in f if line.startswith("SigCgt:"))
            except (OSError, StopIteration):
                return
            if caught >> (signum - 1) & 1:
                return
            time.sleep(0.01)
        assert process.poll() is not None, f"dobsmc installed no handler of signal {signum} in {timeout:g} s"

    def python(self, code: str, *args: str, cwd: Path | None = None,
               timeout: float = 600) -> subprocess.CompletedProcess:
        """Run Python code with the installed package (not the checkout) importable."""
        return subprocess.run(
            [sys.executable, "-c", code, *args], cwd=cwd or self.cwd, env=self.env(),
            capture_output=True, text=True, timeout=timeout,
        )


@pytest.fixture(scope="session")
def installed_dobsmc(wheel, tmp_path_factory) -> Installed:
    """dobsmc installed from :func:`wheel` into a private folder, run from outside the checkout."""
    site = tmp_path_factory.mktemp("site")
    _pip("install", "--no-deps", "--no-compile", "--target", str(site), str(wheel), cwd=site)
    script = site / "bin" / "dobsmc"
    if not script.is_file():
        raise RuntimeError(f"the wheel installed no console script {script}")
    cwd = tmp_path_factory.mktemp("user")
    assert ROOT not in cwd.parents and cwd != ROOT
    return Installed(site=site, script=script, cwd=cwd)


def pytest_configure(config):
    config.addinivalue_line("markers", "xdist_group(name): tests pytest-xdist runs on one worker")


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist (``--dist loadgroup``, pyproject's addopts), keep what shares a costly fixture together.

    The tests of one module share its module-scoped fixtures, so each module
    is one group; every test that uses the session's shipped-example results
    (``shipped_result``, ``synthesized_example``: two minutes to compute) joins
    one group across modules, so that they are computed once, on one worker.
    """
    shared = {"shipped_result", "synthesized_example"}
    for item in items:
        names = set(getattr(item, "fixturenames", ()))
        group = "shipped-examples" if shared & names else item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(group))
