"""The third-order DOB + PID loop and the PID-surface SMC derive well under a second (cold caches)."""

import time

import sympy as sp

from design.symbolic import (
    characteristic_polynomial, derive_sliding, dob_loop, pid_surface, pid_transfer, umeno_hori_q,
)
from design.symbolic import characteristic, loops, qfilter, sliding
from design.transfer import TransferFunction


def _clear_caches():
    for f in (loops.solve_block_diagram, loops._loop_cached, characteristic.generic_characteristic,
              characteristic._characteristic_cached, qfilter._umeno_hori_cached, sliding._derive_cached,
              sliding.variables):
        f.cache_clear()


def test_third_order_dob_pid_and_pid_surface_smc_under_a_second():
    _clear_caches()
    P = TransferFunction([24], [1, 9, 26, 24])
    t0 = time.perf_counter()
    Q = umeno_hori_q(3, 0.02, 3)
    C = pid_transfer(2, 1.5, 0.3, 100)
    loop = dob_loop(P, P, Q, C)
    cp = characteristic_polynomial(C, nominal=P, q=Q)
    t1 = time.perf_counter()
    d = derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
    t2 = time.perf_counter()
    assert loop.to_output[0].has(sp.Symbol("s")) and cp.F1.degree == 5 and d.u_eq.free_symbols
    assert t1 - t0 < 1.0, f"DOB + PID loop took {t1 - t0:.3f} s"
    assert t2 - t1 < 1.0, f"PID-surface SMC took {t2 - t1:.3f} s"
    # warm: cached
    t3 = time.perf_counter()
    dob_loop(P, P, Q, C)
    derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
    assert time.perf_counter() - t3 < 0.01
