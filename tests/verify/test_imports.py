"""verify/ imports only numpy, sympy, cvxpy, clarabel (with scipy.sparse, its input format),
python-flint (Arb ball arithmetic, where floating point must not decide), threadpoolctl (speed only),
the standard library and design's data modules (DESIGN.md, layout table): never synthesis, simulation or
symbolic code. Checked on the source (AST), so a lazy import inside a
function counts too."""

import ast
import sys
from pathlib import Path

import pytest

VERIFY = Path(__file__).resolve().parents[2] / "verify"
THIRD_PARTY = {"numpy", "sympy", "cvxpy", "clarabel", "flint", "threadpoolctl", "scipy.sparse"}  # by name or top
# design.plant.transfer: the TransferFunction value (a sliding law's model), which the certificate re-check rebuilds
DESIGN_DATA = {"design.plant.polynomial", "design.plant.interval", "design.plant.interval_plant",
               "design.plant.transfer", "design.errors",
               "design.control.values", "design.control.qfilter", "design.solver_info", "design.limits"}


def imported_modules(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: inside verify
                continue
            yield node.lineno, node.module


FILES = sorted(VERIFY.rglob("*.py"))


def test_there_are_files_to_check():
    assert len(FILES) >= 8


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(VERIFY)) for p in FILES])
def test_verify_imports_only_allowed_modules(path):
    bad = []
    for line, name in imported_modules(path):
        top = name.split(".")[0]
        if top in sys.stdlib_module_names or top in THIRD_PARTY or name in THIRD_PARTY or name in DESIGN_DATA \
                or top == "verify":
            continue
        bad.append(f"{path.name}:{line}: import {name}")
    assert not bad, ("verify may import only numpy, sympy, cvxpy, clarabel, scipy.sparse, flint, threadpoolctl "
                     "and design's data modules:\n" + "\n".join(bad))


def test_the_scan_catches_a_forbidden_import(tmp_path):
    # the checker itself must be able to fail
    f = tmp_path / "x.py"
    f.write_text("from design.synthesis import synthesize\nimport design.simulation.simulate\n")
    names = [n for _, n in imported_modules(f)]
    assert names == ["design.synthesis", "design.simulation.simulate"]
    assert not any(n in DESIGN_DATA for n in names)


def test_importing_verify_loads_no_synthesis_simulation_or_symbolic_code():
    # A second method: run the imports and look at what got loaded.
    import subprocess

    code = ("import sys, verify, verify.certify, verify.certificate, verify.lyapunov.quadratic, verify.sliding.reaching\n"
            "print(','.join(sorted(m for m in sys.modules if m.startswith('design'))))")
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True)
    loaded = set(out.stdout.strip().split(","))
    forbidden = {m for m in loaded if m.split(".")[1:2] and m.split(".")[1] in {"simulation", "symbolic", "synthesis"}
                 or m == "design.control.laws"}
    assert not forbidden, f"verify pulled in {sorted(forbidden)}"
