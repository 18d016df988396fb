"""``dobsmc study`` without synthesis imports neither the synthesis's solvers nor what it does not use.

Checked in a fresh interpreter (``sys.modules`` after the imports of the
command line and after a whole run of a study with every gain given): no
CasADi, no cvxpy, and not scipy's integrators and optimizers, which cost a
third of a second of imports and are not used; and no sympy (half a second)
once the study's derivation is in the cache folder and no loop needs the
exact fallbacks (the segment lemma over ℚ, roots on the imaginary axis). The simulator's compiled laws
are generated with CasADi once, on the first run with an empty cache
(:mod:`design.simulation.compiled`); the whole run is checked with them
cached, as every later run finds them.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOT_IMPORTED = ("casadi", "cvxpy", "scipy.integrate", "scipy.optimize", "sympy")

CODE = """
import json, sys
import reports.cli.app, reports.cli.entry, reports.output.study_files, reports.render.html, reports.render.pdf
imported = {name: name in sys.modules for name in NAMES}
if RUN:
    from reports import load_study, run_study, write_study
    write_study(run_study(load_study(RUN)), OUT)
ran = {name: name in sys.modules for name in NAMES}
print(json.dumps([imported, ran]))
"""


@pytest.mark.parametrize("study", [None, "paper-smc-motor.toml"], ids=["imports", "whole-run"])
def test_the_study_command_does_not_import_the_synthesis_solvers(study, tmp_path):
    code = (CODE.replace("NAMES", repr(NOT_IMPORTED))
            .replace("RUN", repr(None if study is None else str(ROOT / "examples" / study)))
            .replace("OUT", repr(str(tmp_path / "out"))))
    env = {"PATH": "/usr/bin:/bin", "DOBSMC_CACHE": str(tmp_path / "cache"), "HOME": str(tmp_path)}
    if study is not None:  # the first run with an empty cache generates the compiled laws (CasADi), derives (sympy)
        warm = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600,
                              env=env)
        assert warm.returncode == 0, warm.stderr
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600, env=env)
    assert out.returncode == 0, out.stderr
    imported, ran = json.loads(out.stdout.strip().splitlines()[-1])
    assert not any(imported.values()), imported
    assert not any(ran.values()), ran
