"""Every command that writes uses ``./dobsmc-out`` without ``--out``: tests run in their own folder.

The shipped synthesis examples (``examples/synth-*.toml``) are synthesized
once per session (:func:`synthesized_example`): each synthesis costs seconds
to tens of seconds, and more than one test module needs their result.
"""

import os
import shutil
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(autouse=True)
def _run_in_tmp_path(tmp_path, monkeypatch):
    """Run each test of ``tests/reports`` with its ``tmp_path`` as the current directory."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="session")
def shipped_result():
    """``shipped_result(stem) -> StudyResult``: :func:`reports.run_study` of ``examples/STEM.toml``, once.

    The study runs exactly as ``dobsmc study STEM`` runs it (synthesis,
    verification, simulation; nothing written); later calls with the same
    stem return the same result.
    """
    from reports import load_study, run_study

    done = {}

    def result(stem: str):
        if stem not in done:
            done[stem] = run_study(load_study(EXAMPLES / f"{stem}.toml"))
        return done[stem]

    return result


@pytest.fixture(scope="session")
def synthesized_example(shipped_result):
    """``synthesized_example(stem) -> StudyResult``: a shipped synthesis example's :func:`shipped_result`."""
    return shipped_result


@pytest.fixture(scope="session")
def browser():
    """Debian's headless Chromium, launched once per session through Playwright (one Playwright per session:
    a second ``sync_playwright`` inside the first one's event loop is refused).

    Under CI (``CI=true``) a missing Chromium or Playwright is a failure, never a skip: ``.ci/run`` installs it.
    """
    def unavailable(reason: str):
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason}; under CI the browser tests never skip (.ci/run installs chromium)")
        pytest.skip(reason)

    executable = shutil.which("chromium")
    if executable is None:
        unavailable("no `chromium` on PATH (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("the playwright package is not installed (pip install '.[test]')")
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=executable,
                                     args=["--no-sandbox", "--host-resolver-rules=MAP * ~NOTFOUND"])
        try:
            yield chromium
        finally:
            chromium.close()
