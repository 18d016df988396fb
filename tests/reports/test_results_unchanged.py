"""results.json of every shipped example is what it was before the packages were split by capability.

The fixtures (``fixtures/results/STEM.json.gz``) are the ``results.json``
that ``dobsmc study STEM`` wrote with the flat layout, normalized the way
this test normalizes a fresh result: timings dropped (they are measured,
not computed), the study's source reduced to its file name, and the keys
only writing fills in (``out``, ``files``) left out. Everything else — every
verdict, reason, gain, metric and worst case — must be equal: strings,
integers and booleans exactly, floats to 1e-9 relative or 1e-9 absolute
(the same computation on another CPU, or summed in another order, may round
its last bit differently, and a quantity near zero, a steady-state error of
1e-14, is round-off itself; nothing the layout changes moves a number by that
much).

The simulation's rows follow the order of the study's runs since the
compiled engine (:mod:`design.simulation.compiled`) keeps the order passed
in (the numpy engine's rows were in its grid's order). The fixtures of the
paper studies were re-written once for that order, after every value was
checked equal with the rows of both sorted. The synthesis examples' fixtures
were re-written when the synthesis's default search became the screened
multistart (:mod:`design.synthesis.screening`): their gains, and everything
simulated from them, are the new search's. The PID example's fixture was
re-written again when linear loops began to optimize their closed form
(:meth:`design.synthesis.closed_form.ClosedFormLoop.terms`) instead of a
transcription with a smoothed ``|e|``: its costs are now the simulator's exact
ones, a little lower than the transcription's, whose smoothed ``|e|``
over-states them (the gains are unchanged; the PID + DOB's worst case is
0.32536615 against 0.32536705).
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import pytest

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "results"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
STEMS = sorted(p.name.removesuffix(".json.gz") for p in FIXTURES.glob("*.json.gz"))

#: keys whose values are measured time, not results
TIMING_KEYS = {"timings", "timing", "timings_s", "solve_time", "wall_time", "step_time", "seconds"}
#: floats equal within 1e-9 relative, or within this absolute difference: quantities that are round-off
#: themselves, such as the steady-state error of an integrating loop (1e-14), differ by round-off between
#: engines that sum in another order (the metrics are in the study's units, of order 1)
ABS_TOL = 1e-9
#: keys only write_study fills in (the folder and the files written)
WRITTEN_KEYS = {"out", "files"}
#: keys of the synthesis that tell IPOPT's path, not its result: the iterations each round took, which
#: start joined which at what iteration, each start's own optimum, how many reached the best. The path
#: turns on the last bits of the arithmetic, which differ between CPUs: on an AMD EPYC without AVX-512, the
#: PID-SMC example's third start (then with lambda2 in [0, 100]) passed no earlier optimum within 1e-4 and
#: wandered 250 iterations more (628 against 379, reached_best 1 against 2) to the same gains and costs.
#: The gains, costs and verdicts stay compared.
SOLVER_PATH_KEYS = {"iterations", "joined", "solved", "reached_best"}


def normalized(value, top: bool = True, synthesis: bool = False):
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if k in TIMING_KEYS or (top and k in WRITTEN_KEYS) or (synthesis and k in SOLVER_PATH_KEYS):
                continue
            if k == "source" and isinstance(v, str) and v.endswith(".toml"):
                v = Path(v).name
            elif k == "source" and v in STEMS:  # a shipped study named by its name (run outside the checkout)
                v = f"{v}.toml"
            out[k] = normalized(v, False, synthesis or (top and k == "synthesis"))
        return out
    if isinstance(value, list):
        return [normalized(v, False, synthesis) for v in value]
    return value


def differences(new, old, path: str = "") -> list[str]:
    if isinstance(new, bool) or isinstance(old, bool) or type(new) is not type(old):
        if isinstance(new, (int, float)) and isinstance(old, (int, float)) \
                and not isinstance(new, bool) and not isinstance(old, bool):
            return differences(float(new), float(old), path)
        return [] if new == old and type(new) is type(old) else [f"{path}: {new!r} != {old!r}"]
    if isinstance(new, dict):
        out = [f"{path}/{k}: only in {'the result' if k in new else 'the fixture'}" for k in sorted(set(new) ^ set(old))]
        for k in sorted(set(new) & set(old)):
            out += differences(new[k], old[k], f"{path}/{k}")
        return out
    if isinstance(new, list):
        if len(new) != len(old):
            return [f"{path}: {len(new)} items != {len(old)}"]
        return [d for i, (a, b) in enumerate(zip(new, old)) for d in differences(a, b, f"{path}[{i}]")]
    if isinstance(new, float):
        return [] if math.isclose(new, old, rel_tol=1e-9, abs_tol=ABS_TOL) else [f"{path}: {new!r} != {old!r}"]
    return [] if new == old else [f"{path}: {new!r} != {old!r}"]


def fixture(stem: str) -> dict:
    with gzip.open(FIXTURES / f"{stem}.json.gz", "rt", encoding="utf-8") as f:
        return json.load(f)


def test_there_is_a_fixture_for_every_shipped_example():
    assert STEMS == sorted(p.stem for p in EXAMPLES.glob("*.toml"))


def test_the_comparison_can_fail():
    old = {"a": [1.0, "x", True], "timings": {"total": 1.0}, "source": "/somewhere/s.toml"}
    assert differences(normalized({"a": [1.0, "x", True], "timings": {"total": 9.0}, "source": "s.toml"}),
                       normalized(old)) == []
    assert differences(normalized({"a": [1.0 + 1e-6, "x", True]}), normalized({"a": [1.0, "x", True]}))
    assert differences({"a": 2e-9}, {"a": 0.0}) and not differences({"a": 5e-14}, {"a": 4e-15})
    assert differences({"a": [1, "y", True]}, {"a": [1, "x", True]})
    assert differences({"a": 1}, {"a": True}) and differences({"a": None}, {"a": 0.0})
    assert differences({"a": 1, "b": 2}, {"a": 1})


def test_only_the_synthesis_path_is_left_out():
    run = {"iterations": 379, "gains": {"k": 1.5}, "joined": [[3, 2, 51]], "status": "Solve_Succeeded"}
    other = {"iterations": 628, "gains": {"k": 1.5}, "joined": [], "status": "Solve_Succeeded"}
    assert not differences(normalized({"synthesis": {"controllers": [run]}}),
                           normalized({"synthesis": {"controllers": [other]}}))
    # the gains, the status, and iterations outside the synthesis stay compared
    assert differences(normalized({"synthesis": {"controllers": [run]}}),
                       normalized({"synthesis": {"controllers": [{**other, "gains": {"k": 1.6}}]}}))
    assert differences(normalized({"synthesis": {"controllers": [run]}}),
                       normalized({"synthesis": {"controllers": [{**other, "status": "Maximum_Iterations_Exceeded"}]}}))
    assert differences(normalized({"verification": {"iterations": 3}}), normalized({"verification": {"iterations": 4}}))


@pytest.mark.parametrize("stem", STEMS)
def test_results_json_is_unchanged(shipped_result, stem):
    new = normalized(json.loads(shipped_result(stem).to_text()))
    found = differences(new, normalized(fixture(stem)))
    assert not found, f"{stem}: {len(found)} differences, the first:\n" + "\n".join(found[:20])
