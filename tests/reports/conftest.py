"""Every command that writes uses ``./dobsmc-out`` without ``--out``: tests run in their own folder."""

import pytest


@pytest.fixture(autouse=True)
def _run_in_tmp_path(tmp_path, monkeypatch):
    """Run each test of ``tests/reports`` with its ``tmp_path`` as the current directory."""
    monkeypatch.chdir(tmp_path)
