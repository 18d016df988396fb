"""Derivations are cached by value: a second identical request is served from the cache.

(Their timing is measured in ``benchmarks/derivation.py``, not asserted here.)
"""

import sympy as sp

from design.symbolic import (
    characteristic_polynomial, derive_sliding, dob_loop, pid_surface, pid_transfer, umeno_hori_q,
)
from design.symbolic import loops, sliding
from design.plant.transfer import TransferFunction


def test_repeated_derivations_hit_the_cache_and_return_the_same_values():
    P = TransferFunction([24], [1, 9, 26, 24])
    Q = umeno_hori_q(3, 0.02, 3)
    C = pid_transfer(2, 1.5, 0.3, 100)
    first = dob_loop(P, P, Q, C)
    cp = characteristic_polynomial(C, nominal=P, q=Q)
    d1 = derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
    hits_loop, hits_smc = loops._loop_cached.cache_info().hits, sliding._derive_cached.cache_info().hits
    again = dob_loop(P, P, Q, C)
    d2 = derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
    assert loops._loop_cached.cache_info().hits == hits_loop + 1
    assert sliding._derive_cached.cache_info().hits == hits_smc + 1
    assert again == first and d2 == d1
    assert first.to_output[0].has(sp.Symbol("s")) and cp.F1.degree == 5 and d1.u_eq.free_symbols
