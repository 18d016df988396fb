"""The synthesis' closed-loop characteristic ``δ`` is derived once and then read from the cache folder.

A cached expression must be the derivation's own polynomial (checked against
sympy's expansion of the block diagram's δ with polynomials in ``s``
substituted, in exact rationals), a damaged or foreign file must be a miss,
and a warm process must not import sympy at all.
"""

import json
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
import sympy as sp

from design.symbolic.characteristic import LOOP_KINDS, POLY_SYMBOLS, generic_characteristic
from design.synthesis import stability
from design.synthesis.stability import Poly

ROOT = Path(__file__).resolve().parents[2]
BLOCKS = {  # ascending-degree test polynomials with distinct exact coefficients, descending in Poly
    "N": [Fraction(24)], "D": [Fraction(1), Fraction(9), Fraction(26), Fraction(24)],
    "N_n": [Fraction(23)], "D_n": [Fraction(1), Fraction(17, 2), Fraction(25), Fraction(22)],
    "N_Q": [Fraction(1)], "D_Q": [Fraction(1, 125000), Fraction(3, 2500), Fraction(3, 50), Fraction(1)],
    "N_c": [Fraction(32, 10), Fraction(201), Fraction(150)], "D_c": [Fraction(1), Fraction(100), Fraction(0)],
    "L": [Fraction(1, 100), Fraction(1)],
}


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("DOBSMC_CACHE", str(folder))
    stability._delta.cache_clear()
    yield folder
    stability._delta.cache_clear()


def _sympy_delta(kind):
    """δ of the block diagram with the test polynomials substituted, expanded by sympy: descending Fractions."""
    s = sp.Symbol("s")
    delta, _, _ = generic_characteristic(kind)
    subs = {POLY_SYMBOLS[k]: sum(sp.Rational(c.numerator, c.denominator) * s ** (len(v) - 1 - i)
                                 for i, c in enumerate(v)) for k, v in BLOCKS.items()}
    coeffs = sp.Poly(sp.expand(delta.subs(subs)), s).all_coeffs()
    return [Fraction(int(c.p), int(c.q)) for c in coeffs]


def _evaluated(names, fn):
    out = fn(*[Poly(BLOCKS[n]) for n in names])
    c = list(out.c)
    while len(c) > 1 and c[0] == 0:
        c = c[1:]
    return c


@pytest.mark.parametrize("kind", LOOP_KINDS)
def test_the_cached_expression_is_the_derivations_polynomial(cache, kind):
    first = stability._delta(kind)
    files = list((cache / "characteristic").glob(f"{kind}-*.json"))
    assert len(files) == 1
    stability._delta.cache_clear()
    again = stability._delta(kind)  # read from the file
    expected = _sympy_delta(kind)
    assert _evaluated(*first) == expected
    assert _evaluated(*again) == expected


@pytest.mark.parametrize("expression", [
    "__import__('os').system('echo owned')",  # a call with a string: refused by the tokens
    "N.c",                                    # an attribute
    "D*D_c + X*N_c",                          # a name that is not a block
    "",
    "D*D_c + N*N_c; 1",
])
def test_a_damaged_or_foreign_cache_file_is_derived_again(cache, expression):
    stability._delta("controller")
    (path,) = (cache / "characteristic").glob("controller-*.json")
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "expression": expression}))
    stability._delta.cache_clear()
    names, fn = stability._delta("controller")
    assert _evaluated(names, fn) == _sympy_delta("controller")
    assert json.loads(path.read_text())["expression"] != expression  # written again by the derivation


def test_another_format_is_a_miss(cache):
    stability._delta("controller")
    (path,) = (cache / "characteristic").glob("controller-*.json")
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "format": "other", "expression": "N"}))
    stability._delta.cache_clear()
    assert _evaluated(*stability._delta("controller")) == _sympy_delta("controller")


def test_a_warm_process_does_not_import_sympy(cache):
    code = ("import sys\n"
            "from design.synthesis import stability\n"
            "names, fn = stability._delta('dob+controller+lpf')\n"
            "print('sympy' in sys.modules)\n")
    env = {**os.environ, "DOBSMC_CACHE": str(cache)}
    run = lambda: subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True,
                                 check=True).stdout.strip()
    assert run() == "True"   # cold: derived with sympy
    assert run() == "False"  # warm: read from the cache folder
