"""Documented and actual parameters agree; docstring examples run.

For every public function, method and class of the three packages that has a
numpydoc ``Parameters`` section, the names listed there must be exactly the
signature's parameters (``self``/``cls`` and ``*args``/``**kwargs`` aside).
"""

import doctest
import importlib
import inspect
import pkgutil
import re

import pytest

PACKAGES = ("design", "verify", "reports")


def public_modules():
    for package in PACKAGES:
        pkg = importlib.import_module(package)
        yield pkg
        for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}."):
            if info.name.endswith("__main__"):
                continue
            yield importlib.import_module(info.name)


MODULES = sorted(set(public_modules()), key=lambda m: m.__name__)


def documented_parameters(doc: str) -> list[str] | None:
    match = re.search(r"\n\s*Parameters\n\s*-{3,}\n(.*?)(\n\s*\n\s*[A-Z][a-z]+( [A-Z][a-z]+)?\n\s*-{3,}|\Z)", doc, re.S)
    if not match:
        return None
    block = match.group(1)
    indent = None
    names = []
    for line in block.splitlines():
        if not line.strip():
            continue
        width = len(line) - len(line.lstrip())
        if indent is None:
            indent = width
        if width == indent:
            head = line.strip().split(":")[0]
            names.extend(n.strip().lstrip("*") for n in head.split(","))
    return names


def callables():
    seen = set()
    for module in MODULES:
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(obj):
                targets = [(f"{module.__name__}.{name}", obj)]
            elif inspect.isclass(obj):
                targets = [(f"{module.__name__}.{name}", obj)]
                for mname, meth in vars(obj).items():
                    if inspect.isfunction(meth) and not mname.startswith("_"):
                        targets.append((f"{module.__name__}.{name}.{mname}", meth))
                    elif isinstance(meth, (classmethod, staticmethod)):
                        targets.append((f"{module.__name__}.{name}.{mname}", meth.__func__))
            else:
                continue
            for qual, target in targets:
                if qual not in seen:
                    seen.add(qual)
                    yield qual, target


def signature_parameters(obj) -> list[str] | None:
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return None
    return [
        p.name
        for p in sig.parameters.values()
        if p.name not in ("self", "cls")
        and p.kind not in (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    ]


CASES = [(q, o) for q, o in callables() if o.__doc__ and documented_parameters(inspect.getdoc(o))]


@pytest.mark.parametrize("qualname, obj", CASES, ids=[q for q, _ in CASES])
def test_documented_parameters_match_signature(qualname, obj):
    documented = documented_parameters(inspect.getdoc(obj))
    actual = signature_parameters(obj)
    if actual is None:
        pytest.skip(f"{qualname}: no inspectable signature")
    if inspect.isclass(obj) and obj.__init__ is object.__init__:
        pytest.skip(f"{qualname}: dataclass fields documented as parameters")
    assert set(documented) == set(actual), f"{qualname}: documented {documented}, signature {actual}"


@pytest.mark.parametrize("module", MODULES, ids=[m.__name__ for m in MODULES])
def test_docstring_examples_run(module):
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(module, module.__name__)
    if not any(t.examples for t in tests):
        pytest.skip(f"{module.__name__} has no examples")
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0
