"""Hostile study files through the *installed* ``dobsmc`` (issue 8, item 7).

Every study that must be refused gets exit code 2 and exactly one line on
stderr, ``error: <key path>: …``, on every command that reads a study, with
no traceback and no output folder. The sweep mutates every shipped example
(each key removed; each number replaced by ``1e400``, ``-0.0``, ``nan``, a
string, an empty list) and runs ``dobsmc derive`` on each mutation inside ONE
Python process of the installed package (``reports.cli.main`` per case, a
subprocess per case would take minutes); a handful of cases run as real
subprocesses of each command.
"""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))
THIRD_ORDER = (ROOT / "examples" / "paper-third-order.toml").read_text(encoding="utf-8")
COMMANDS = ("study", "derive", "simulate", "verify", "synth")


def _sub(pattern: str, replacement: str) -> str:
    text, n = re.subn(pattern, replacement, THIRD_ORDER, count=1, flags=re.M)
    assert n == 1, pattern
    return text


#: The study files listed at the top of issue 8, each with the key its error must name.
REFUSED = {
    "400-digit integer": (_sub(r"^tolerance = 0\.20", "tolerance = 1" + "0" * 400), "plant.tolerance"),
    "5000-digit integer": (_sub(r"^tolerance = 0\.20", "tolerance = 1" + "0" * 5000), "plant.tolerance"),
    "5000-deep nesting": ("foo = " + "[" * 5000 + "]" * 5000 + "\n" + THIRD_ORDER, "foo"),
    "2e9 samples per run": (_sub(r"^horizon = 10\.0\n(.*\n)sample_time = 0\.001",
                                 r"horizon = 1e9\n\1sample_time = 0.5"), "simulation.horizon"),
    "sample_time 1e-12": (_sub(r"^sample_time = 0\.001", "sample_time = 1e-12"), "simulation.sample_time"),
    "subnormal sample_time": (_sub(r"^sample_time = 0\.001", "sample_time = 5e-324"), "simulation.sample_time"),
    "q_tau 1e300": (_sub(r"^q_tau = 0\.02", "q_tau = 1e300"), "dob.q_tau"),
    "q_tau 1e-300": (_sub(r"^q_tau = 0\.02", "q_tau = 1e-300"), "dob.q_tau"),
    "q_order 500": (_sub(r"^q_order = 3", "q_order = 500"), "dob.q_order"),
    "horizon off the sample grid": (_sub(r"^horizon = 10\.0\n(.*\n)sample_time = 0\.001",
                                         r"horizon = 3.0\n\1sample_time = 0.0007"), "simulation.horizon"),
    "tiny sine frequency": (_sub(r"^frequency = 0\.5 ", "frequency = 1e-320 "), "disturbance[1].frequency"),
    "q_tau 1e9 at order 12": (_sub(r"^q_order = 3( .*)?\nq_tau = 0\.02", "q_order = 12\nq_tau = 1e9"), "dob.q_tau"),
}

# --------------------------------------------------------------------------- the harness (runs installed)

HARNESS = r'''
import contextlib, io, json, os, sys
from reports.cli import main

spec = json.load(open(sys.argv[1], encoding="utf-8"))
work = spec["dir"]
results = []
helps = {}
for case in spec["cases"]:
    path = os.path.join(work, f"case-{len(results)}.toml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(case["text"])
    args = [case["command"], path]
    if case.get("out"):
        if case["command"] not in helps:
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
                try:
                    main([case["command"], "--help"])
                except SystemExit:
                    pass
            helps[case["command"]] = "--out" in buf.getvalue()
        if helps[case["command"]]:
            args += ["--out", case["out"]]
    out, err = io.StringIO(), io.StringIO()
    code, crash = 0, None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(args)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        except Exception as e:  # the harness reports any crash as that case's failure
            code, crash = -1, f"{type(e).__name__}: {str(e)[:200]}"
    os.remove(path)
    results.append({"code": code, "stderr": err.getvalue(), "crash": crash,
                    "out_exists": bool(case.get("out")) and os.path.exists(case["out"])})
print(json.dumps({"results": results, "left": sorted(os.listdir(work))}))
'''


def _run_cases(installed, tmp_path: Path, cases: list[dict]) -> tuple[list[dict], list[str]]:
    work = tmp_path / "work"
    work.mkdir()
    spec = tmp_path / "cases.json"
    spec.write_text(json.dumps({"dir": str(work), "cases": cases}), encoding="utf-8")
    proc = installed.python(HARNESS, str(spec), cwd=work, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    return data["results"], data["left"]


def _one_error_line(stderr: str) -> str | None:
    lines = stderr.splitlines()
    if len(lines) != 1 or not lines[0].startswith("error: ") or "Traceback" in stderr:
        return None
    return lines[0][len("error: "):]


# --------------------------------------------------------------------------- (a) the listed cases


def test_listed_cases_refused_by_every_command(installed_dobsmc, tmp_path):
    cases = []
    for name, (text, key) in REFUSED.items():
        for command in COMMANDS:
            out = tmp_path / "outs" / f"{len(cases)}"
            cases.append({"text": text, "command": command, "out": str(out), "name": name, "key": key})
    results, left = _run_cases(installed_dobsmc, tmp_path, cases)
    failures = []
    for case, res in zip(cases, results):
        line = _one_error_line(res["stderr"])
        where = f"{case['name']} / {case['command']}"
        if res["code"] != 2 or line is None or not line.startswith(case["key"] + ":"):
            failures.append(f"{where}: exit {res['code']}, crash {res['crash']}, stderr {res['stderr'][:300]!r}")
        if res["out_exists"]:
            failures.append(f"{where}: created its --out folder")
    assert not failures, "\n".join(failures)
    assert left == [], f"files left in the working directory: {left}"
    assert not (tmp_path / "outs").exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_listed_cases_as_real_subprocesses(installed_dobsmc, tmp_path, command):
    for name in ("2e9 samples per run", "5000-deep nesting"):
        text, key = REFUSED[name]
        cwd = tmp_path / f"cwd-{name.replace(' ', '-')}"
        cwd.mkdir()
        study = tmp_path / f"{cwd.name}.toml"
        study.write_text(text, encoding="utf-8")
        out = tmp_path / f"out-{cwd.name}"
        args = [command, str(study)]
        if command in ("study", "simulate", "verify"):
            args += ["--out", str(out)]
        result = installed_dobsmc.run(*args, cwd=cwd, timeout=120)
        line = _one_error_line(result.stderr)
        assert result.returncode == 2, (name, result.stderr[-2000:])
        assert line is not None and line.startswith(key + ":"), (name, result.stderr[-2000:])
        assert not out.exists(), name
        assert list(cwd.iterdir()) == [], (name, list(cwd.iterdir()))


# --------------------------------------------------------------------------- (b) the sweep


class _Raw(str):
    """A TOML value written as is (``1e400``, ``nan``, ``-0.0``)."""


def _value(v) -> str:
    if isinstance(v, _Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v).__name__)


def _is_tables(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _dump(table: dict, prefix: str = "") -> str:
    lines, later = [], []
    for k, v in table.items():
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            later.append(f"\n[{name}]\n" + _dump(v, name))
        elif _is_tables(v):
            for item in v:
                later.append(f"\n[[{name}]]\n" + _dump(item, name))
        else:
            lines.append(f"{json.dumps(k)} = {_value(v)}")
    return "\n".join(lines) + "\n" + "".join(later)


def _path(tokens: tuple) -> str:
    out = ""
    for t in tokens:
        out += f"[{t}]" if isinstance(t, int) else (f".{t}" if out else t)
    return out


def _leaves(obj, tokens=()):
    """(tokens, value) of every key (``("key", …)``) and every number (``("number", …)``)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield "key", tokens + (k,), v
            yield from _leaves(v, tokens + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _leaves(v, tokens + (i,))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield "number", tokens, obj


def _mutated(doc: dict, tokens: tuple, new=None, remove: bool = False) -> dict:
    doc = json.loads(json.dumps(doc))  # a deep copy (examples hold only JSON-able values)
    parent = doc
    for t in tokens[:-1]:
        parent = parent[t]
    if remove:
        del parent[tokens[-1]]
    else:
        parent[tokens[-1]] = new
    return doc


MUTATIONS = (("1e400", _Raw("1e400")), ("-0.0", _Raw("-0.0")), ("nan", _Raw("nan")),
             ("a string", "x"), ("an empty list", []))


def _signature(doc: dict, tokens: tuple) -> tuple:
    """A leaf's place up to repetition: a controller's keys by its type, a disturbance's by its type.

    The shipped studies repeat a controller type as variants (with/without DOB, with LPF) and across
    studies: its keys are validated by the same schema entry, so the sweep mutates each (type, key)
    once; the plant and DOB tables, which differ per study (coefficients, DC motor), once per study.
    """
    if len(tokens) >= 2 and tokens[0] in ("controller", "disturbance") and isinstance(tokens[1], int):
        kind = doc[tokens[0]][tokens[1]].get("type")
        return (tokens[0], kind) + tokens[2:]
    return tokens


def _sweep_cases() -> list[dict]:
    cases = []
    seen = set()
    for example in EXAMPLES:
        doc = tomllib.loads(example.read_text(encoding="utf-8"))
        for kind, tokens, _ in _leaves(doc):
            per_study = tokens[0] in ("plant", "dob")
            sig = (kind, _signature(doc, tokens)) + ((example.name,) if per_study else ())
            if sig in seen:
                continue
            seen.add(sig)
            variants = [("removed", None, True)] if kind == "key" else [(n, v, False) for n, v in MUTATIONS]
            for label, new, remove in variants:
                text = _dump(_mutated(doc, tokens, new, remove))
                cases.append({"text": text, "command": "derive", "example": example.name,
                              "key": _path(tokens), "mutation": label})
    return cases


def _table_of(key: str) -> str:
    """The top-level table (with its array index) a key belongs to: ``controller[1]``, ``plant``."""
    return re.match(r"[^.\[]+(\[\d+\])?", key).group(0)


def test_sweep_of_every_example_key_and_number(installed_dobsmc, tmp_path):
    cases = _sweep_cases()
    assert len(cases) > 300
    results, left = _run_cases(installed_dobsmc, tmp_path, cases)
    failures, refused = [], 0
    for case, res in zip(cases, results):
        where = f"{case['example']} {case['key']} {case['mutation']}"
        if res["crash"] or "Traceback" in res["stderr"] or len(res["stderr"].splitlines()) > 1:
            failures.append(f"{where}: exit {res['code']}, {res['crash']}, stderr {res['stderr'][:300]!r}")
            continue
        if res["code"] == 0:
            continue
        refused += 1
        line = _one_error_line(res["stderr"])
        if res["code"] != 2 or line is None or not line.startswith(_table_of(case["key"])):
            failures.append(f"{where}: exit {res['code']}, stderr {res['stderr'][:300]!r}")
    assert not failures, f"{len(failures)} of {len(cases)} cases:\n" + "\n".join(failures[:40])
    assert refused > len(cases) // 2  # most mutations are invalid; the sweep must really refuse them
    assert left == []


def test_sweep_values_that_stay_valid_are_accepted(installed_dobsmc, tmp_path):
    """-0.0 for a disturbance start and a removed optional key are still valid studies."""
    doc = tomllib.loads(THIRD_ORDER)
    cases = [
        {"text": _dump(_mutated(doc, ("disturbance", 0, "start"), _Raw("-0.0"))), "command": "derive"},
        {"text": _dump(_mutated(doc, ("verification",), remove=True)), "command": "derive"},
        {"text": _dump(_mutated(doc, ("controller", 0, "n"), remove=True)), "command": "derive"},
    ]
    results, _ = _run_cases(installed_dobsmc, tmp_path, cases)
    assert [r["code"] for r in results] == [0, 0, 0], [r["stderr"] for r in results]
