"""The hand-run benchmarks still import against the current code (they are not run here)."""

import importlib.util
import pathlib
import sys

import pytest

BENCHMARKS = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"
SCRIPTS = sorted(BENCHMARKS.glob("*.py"))
LIBRARIES = ("paper_matrix", "readme_block")  # imported by the others, no main() of their own


def test_there_are_benchmarks():
    assert len(SCRIPTS) >= 4


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.name for p in SCRIPTS])
def test_benchmark_imports_and_has_a_main(path, monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    spec = importlib.util.spec_from_file_location(f"benchmark_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)  # as an import would (dataclasses look their module up)
    spec.loader.exec_module(module)  # top level only: work runs under `if __name__ == "__main__"`
    if path.stem not in LIBRARIES:
        assert callable(getattr(module, "main", None)), f"{path.name} has no main()"
