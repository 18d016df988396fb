"""The layout: which package may import which, no import circles, the public API, the map in ARCHITECTURE.md.

The import graph is read from the source (AST), so a lazy import inside a
function counts as much as one at the top: a circle broken only by
importing late is still a circle here. Each rule below is the "May import"
paragraph of the package's ``__init__`` docstring.
"""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("design", "verify", "reports")


def module_files(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the three packages by dotted name (a package by its own name)."""
    out = {}
    for top in PACKAGES:
        for path in sorted((root / top).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """``module -> the modules of the three packages it imports`` (``from pkg import module`` names the module)."""
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[:len(base) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    targets.add(sub if sub in modules else target)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


MODULES = module_files()
GRAPH = import_graph(MODULES)

_DESIGN_BASE = ("design.errors", "design.limits", "design.solver_info", "design.codegen")
_VERIFY_BASE = ("verify.errors", "verify.verdict")
_DESIGN_VALUES = ("design.plant", "design.control.values", "design.control.gains", "design.control.linear",
                  "design.control.sliding", "design.control.qfilter", "design.control") + _DESIGN_BASE

#: package (or root module) -> what its modules may import, by dotted prefix; the most specific key applies
ALLOWED = {
    "design": _DESIGN_BASE + ("design.plant",),  # design/__init__ re-exports the plant values
    "design.errors": (), "design.limits": ("design.errors",), "design.solver_info": (), "design.codegen": (),
    "design.plant": _DESIGN_BASE + ("design.plant",),
    "design.control": _DESIGN_BASE + ("design.plant", "design.control"),
    "design.simulation": _DESIGN_BASE + ("design.plant", "design.control", "design.simulation"),
    "design.symbolic": _DESIGN_BASE + ("design.plant", "design.control.qfilter", "design.symbolic"),
    "design.synthesis": ("design",),
    "verify": ("verify",) + _DESIGN_VALUES,
    "verify.errors": ("design.errors",), "verify.verdict": (),
    "verify.robust": _VERIFY_BASE + ("verify.robust",) + _DESIGN_VALUES,
    "verify.lyapunov": _VERIFY_BASE + ("verify.lyapunov", "design.plant") + _DESIGN_BASE,
    "verify.sliding": _VERIFY_BASE + ("verify.sliding", "verify.robust", "design.plant") + _DESIGN_BASE,
    "verify.digital": _VERIFY_BASE + ("verify.digital", "verify.robust", "verify.lyapunov") + _DESIGN_VALUES,
    "verify.certify": _VERIFY_BASE + ("verify.robust", "verify.lyapunov", "verify.sliding", "verify.digital")
    + _DESIGN_VALUES,
    "verify.certificate": ("verify",) + _DESIGN_VALUES,
    "reports": ("reports", "design", "verify"),
    "reports.study": ("design", "reports.study"),
    "reports.run": ("design", "verify", "reports.study", "reports.result", "reports.render", "reports.run"),
    "reports.result": ("design", "verify", "reports.study", "reports.run", "reports.result"),
}


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def rule_of(module: str) -> str:
    return max((k for k in ALLOWED if _within(module, k)), key=len)


def test_the_graph_sees_every_package_and_the_imports_of_a_known_module():
    assert {"design.plant", "design.control", "design.simulation", "design.symbolic", "design.synthesis",
            "verify.robust", "verify.lyapunov", "verify.sliding", "verify.digital", "verify.certificate"} <= set(MODULES)
    # verify/robust/segments.py imports the segment lemma (relative) and the plant (absolute)
    assert {"verify.robust.segment_lemma", "design.plant.interval_plant"} <= GRAPH["verify.robust.segments"]


def test_no_module_is_in_an_import_circle():
    found = circles(GRAPH)
    assert not found, "import circles (a lazy import counts):\n" + "\n".join(" <-> ".join(c) for c in found)


def test_the_circle_check_can_fail(tmp_path):
    # the checker itself must be able to fail: a lazy import closing a circle is found
    for top in PACKAGES:
        (tmp_path / top).mkdir()
        (tmp_path / top / "__init__.py").write_text("")
    (tmp_path / "design" / "a.py").write_text("from .b import x\n")
    (tmp_path / "design" / "b.py").write_text("def x():\n    from design.c import y\n")
    (tmp_path / "design" / "c.py").write_text("from . import a\ny = 1\n")
    found = circles(import_graph(module_files(tmp_path)))
    assert found == [["design.a", "design.b", "design.c"]]


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_follow_the_layers(module):
    allowed = ALLOWED[rule_of(module)]
    bad = sorted(t for t in GRAPH[module] if not any(_within(t, a) for a in allowed))
    assert not bad, f"{module} (rule {rule_of(module)!r}) may import only {allowed}; it imports {bad}"


def test_the_layer_rules_can_fail():
    assert rule_of("design.plant.transfer") == "design.plant"
    assert not any(_within("design.simulation.engine", a) for a in ALLOWED["design.control"])
    assert not any(_within("reports.run.study", a) for a in ALLOWED["verify.certificate"])


PACKAGE_DIRS = sorted({p.parent for p in MODULES.values()} | {p.parent for p in ROOT.glob("reports/*/*.py")})


@pytest.mark.parametrize("folder", PACKAGE_DIRS, ids=[str(p.relative_to(ROOT)) for p in PACKAGE_DIRS])
def test_every_package_says_what_it_owns(folder):
    init = folder / "__init__.py"
    assert init.is_file(), f"{folder.relative_to(ROOT)} has no __init__.py"
    doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
    assert doc and len(doc.split()) >= 12, f"{init.relative_to(ROOT)}: the docstring must say what the package owns"


# The public API as it was before the packages were split by capability; scripts import these names.
PUBLIC = {
    "design": ["DCMotor", "DesignError", "ImproperPlantError", "IntervalError", "IntervalPlant", "IntervalPoly",
               "InvalidCoefficientError", "Poly", "StateSpace", "TransferFunction", "VertexPlant",
               "controllable_canonical", "dc_motor", "dc_motor_family", "exact", "from_control", "from_scipy",
               "to_control", "to_scipy"],
    "verify": ["Certificate", "CheckResult", "ClosedLoop", "Counterexample", "DisturbanceObserver", "Falsification",
               "KharitonovResult", "LinearController", "ReachingSpec", "RouthResult", "SegmentAnalysis", "Verdict",
               "VerifyError", "certify", "check_certificate", "closed_loop", "decide_segments",
               "disturbance_observer", "disturbance_observer_of", "falsify", "generalized_kharitonov_segments",
               "interval_hurwitz", "is_hurwitz", "linear_controller", "max_real_root", "pid", "routh_hurwitz",
               "routh_table", "segment_hurwitz", "sliding_mode_boundary_layer", "transfer_function",
               "with_low_pass"],
    "reports": ["ControllerSpec", "DisturbanceSpec", "DobSpec", "PlantSpec", "RESULTS_FORMAT", "SimulationSpec",
                "Study", "StudyError", "StudyResult", "VerificationSpec", "load_study", "parse_study",
                "results_schema", "run_study", "write_study"],
    "design.synthesis": ["CertifierVerdict", "GainConstraint", "Limits", "NLPStatus", "NarrowedBound", "Round",
                         "SYNTHESIZED", "ScenarioCost", "Screening", "Synthesis", "SynthesisOptions",
                         "SynthesisProblem", "Weights", "scenario_costs", "synthesize"],
    "verify.certificate": ["CertificateUnreadable", "CheckResult", "FORMAT", "INFORMATIVE_NOTE",
                           "MAX_CERTIFICATE_BYTES", "MAX_JSON_DEPTH", "MAX_NUMBER_CHARS", "REACHING_METHOD",
                           "canonical_json", "certificate_document", "certificate_entry", "check_certificate",
                           "counterexample_json", "dobsmc_version", "json_nesting_depth", "load_certificate",
                           "lyapunov_json", "not_verified_entry", "parse_certificate", "reaching_inputs_json",
                           "reaching_result_json", "sha256_of", "write_certificate_file"],
}


@pytest.mark.parametrize("package", sorted(PUBLIC))
def test_the_public_api_is_unchanged(package):
    module = importlib.import_module(package)
    assert sorted(module.__all__) == sorted(PUBLIC[package])
    missing = [n for n in PUBLIC[package] if getattr(module, n, None) is None]
    assert not missing, f"{package} does not resolve {missing}"


def test_the_public_names_are_the_same_objects_as_in_their_modules():
    import design
    import verify
    from design.plant.interval_plant import IntervalPlant
    from verify.robust.kharitonov import interval_hurwitz

    assert design.IntervalPlant is IntervalPlant and verify.interval_hurwitz is interval_hurwitz


# ---- ARCHITECTURE.md: the map for newcomers, kept true

ARCHITECTURE = ROOT / "ARCHITECTURE.md"
NAMED = re.compile(r"`((?:design|verify|reports|tests|benchmarks|examples)(?:/[\w.-]+)*/?)`")


def named_paths() -> set[str]:
    return {m.group(1).rstrip("/") for m in NAMED.finditer(ARCHITECTURE.read_text(encoding="utf-8"))}


def test_architecture_names_only_paths_that_exist():
    named = named_paths()
    assert len(named) >= 20
    missing = sorted(p for p in named if not (ROOT / p).exists())
    assert not missing, f"ARCHITECTURE.md names paths that do not exist: {missing}"


def test_architecture_names_every_package():
    named = named_paths()
    packages = sorted(str(d.relative_to(ROOT)) for d in PACKAGE_DIRS)
    unnamed = [p for p in packages if p not in named]
    assert not unnamed, f"ARCHITECTURE.md does not name the packages {unnamed}"
