"""Time of the symbolic derivations (issue: "well under a second"), cold and warm caches.

Run by hand: ``python benchmarks/derivation.py`` (with dobsmc installed, or
``PYTHONPATH=.`` from the repository root).
"""

import time

from design.symbolic import (
    characteristic_polynomial, derive_sliding, dob_loop, pid_surface, pid_transfer, umeno_hori_q,
)
from design.symbolic import characteristic, loops, qfilter, sliding
from design.plant.transfer import TransferFunction


def clear_caches():
    for f in (loops.solve_block_diagram, loops._loop_cached, characteristic.generic_characteristic,
              characteristic._characteristic_cached, qfilter._umeno_hori_cached, sliding._derive_cached,
              sliding.variables):
        f.cache_clear()


def main(repeat: int = 5) -> None:
    P = TransferFunction([24], [1, 9, 26, 24])
    cold_loop, cold_smc, warm = [], [], []
    for _ in range(repeat):
        clear_caches()
        t0 = time.perf_counter()
        Q = umeno_hori_q(3, 0.02, 3)
        C = pid_transfer(2, 1.5, 0.3, 100)
        dob_loop(P, P, Q, C)
        characteristic_polynomial(C, nominal=P, q=Q)
        t1 = time.perf_counter()
        derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
        t2 = time.perf_counter()
        dob_loop(P, P, Q, C)
        derive_sliding(3, 3, pid_surface(3, 5, 2, 1, omega=5), P)
        t3 = time.perf_counter()
        cold_loop.append(t1 - t0)
        cold_smc.append(t2 - t1)
        warm.append(t3 - t2)
    print("third-order plant 24/(s^3 + 9 s^2 + 26 s + 24), Q = 1/(0.02 s + 1)^3, PID (2, 1.5, 0.3, n = 100)")
    print(f"DOB + PID loop and exact F1, F2 (cold caches): best {min(cold_loop) * 1e3:.0f} ms")
    print(f"PID-surface SMC, relative degree 3 (cold):     best {min(cold_smc) * 1e3:.0f} ms")
    print(f"both again (warm caches):                      best {min(warm) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
