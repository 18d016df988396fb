"""Timing of robust-stability certification (run by hand, never in tests).

Target (issue 5): a third-order interval plant with PID + DOB — closed-loop
polynomial of degree 8 — decided in under 2 s. Measured here end to end
(closed loop, 2,000-sample falsification, exact generalized Kharitonov
segments), plus the parts, the margin variant (edge theorem, 80 edges), the
re-check of the certificate file, and, for scale, numpy roots of the same
2,000 samples (what a sampling-only "verifier" costs — and proves nothing).

Run: ``PYTHONPATH=. python benchmarks/verification.py``
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from design.plant import IntervalPlant
from verify.certificate import certificate_document, certificate_entry, check_certificate
from verify.certify import certify
from verify.closed_loop import closed_loop, disturbance_observer, pid
from verify.falsify import batch_max_real_part, falsify
from verify.segments import decide_segments


def timed(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main() -> None:
    plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    dob = disturbance_observer(plant, q_order=3, q_tau="0.02")
    C = pid(2, "1.5", "0.3", n=100)
    loop = closed_loop(plant, C, dob=dob)
    print(f"plant 24/(s^3 + 9 s^2 + 26 s + 24) ±20 %, PID (2, 1.5, 0.3, n = 100) + DOB (Q = 1/(0.02 s + 1)^3)")
    print(f"closed-loop degree {loop.degree}")
    t, cert = timed(lambda: certify(plant, C, dob=dob, margin=0, samples=2000, seed=0))
    print(f"certify, end to end (margin 0, 2000 samples):      {t * 1000:8.1f} ms  -> {cert.verdict.value}")
    t, _ = timed(lambda: decide_segments(loop))
    print(f"  exact generalized Kharitonov segments only:      {t * 1000:8.1f} ms")
    t, _ = timed(lambda: falsify(loop, samples=2000, seed=0))
    print(f"  falsification only (2000 samples, batched):      {t * 1000:8.1f} ms")
    t, c2 = timed(lambda: certify(plant, C, dob=dob, margin="0.1", samples=2000, seed=0), repeat=3)
    print(f"certify with margin 0.1 (edge theorem, 80 edges):   {t * 1000:8.1f} ms  -> {c2.verdict.value}")
    doc = certificate_document([certificate_entry(cert, kind="pid")])
    t, res = timed(lambda: check_certificate(doc))
    print(f"check_certificate (recompute everything exactly):  {t * 1000:8.1f} ms  -> valid={res.valid}")
    rng = np.random.default_rng(0)
    N, D = plant.sample(rng, 2000)
    F1, F2 = loop.F1.to_float(), loop.F2.to_float()

    def loop_roots():
        return max(np.max(np.roots(np.polyadd(np.polymul(F1, d), np.polymul(F2, n))).real) for n, d in zip(N, D))

    t, _ = timed(loop_roots, repeat=3)
    print(f"for scale: np.roots of 2000 samples, Python loop:  {t * 1000:8.1f} ms  (proves nothing)")
    rows = np.array([np.polyadd(np.polymul(F1, d), np.polymul(F2, n)) for n, d in zip(N, D)])
    t, _ = timed(lambda: batch_max_real_part(rows))
    print(f"for scale: batched companion eigvals of 2000:      {t * 1000:8.1f} ms")


if __name__ == "__main__":
    main()
