"""Timing of robust-stability certification (run by hand, never in tests).

Target (issue 5): a third-order interval plant with PID + DOB — closed-loop
polynomial of degree 8 — decided in under 2 s. Measured here end to end
(closed loop, 2,000-sample falsification, exact generalized Kharitonov
segments), plus the parts, the margin variant (edge theorem, 80 edges), the
re-check of the certificate file, and, for scale, numpy roots of the same
2,000 samples (what a sampling-only "verifier" costs — and proves nothing).
Then two quality figures: the SMC reaching gain over the plant's own box
versus the normalized over-bound, and the Lyapunov SDP margin with and
without balancing the realization.

Run: ``PYTHONPATH=. python benchmarks/verification.py``
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from design.plant.interval_plant import IntervalPlant
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify.certificate import certificate_document, certificate_entry, check_certificate
from verify.certify import certify
from verify import closed_loop, disturbance_observer, pid
from verify.robust.falsify import batch_max_real_part, falsify
from verify.robust.segments import decide_segments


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
    t, cert = timed(lambda: certify(plant, C, dob=dob, margin=0, samples=2000, seed=0,
                                    edge_fraction=FALSIFICATION_EDGE_FRACTION,
                                    balancing_sweeps=BALANCING_SWEEPS))
    print(f"certify, end to end (margin 0, 2000 samples):      {t * 1000:8.1f} ms  -> {cert.verdict.value}")
    t, _ = timed(lambda: decide_segments(loop, margin=0))
    print(f"  exact generalized Kharitonov segments only:      {t * 1000:8.1f} ms")
    t, _ = timed(lambda: falsify(loop, samples=2000, seed=0, margin=0, edge_fraction=FALSIFICATION_EDGE_FRACTION))
    print(f"  falsification only (2000 samples, batched):      {t * 1000:8.1f} ms")
    t, c2 = timed(lambda: certify(plant, C, dob=dob, margin="0.1", samples=2000, seed=0,
                                  edge_fraction=FALSIFICATION_EDGE_FRACTION,
                                  balancing_sweeps=BALANCING_SWEEPS), repeat=3)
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
    quality()


def quality() -> None:
    """Two quality figures: exact vs over-bounded reaching gain; balanced vs unbalanced LMI."""
    import itertools

    from verify.lyapunov import lmi_solver
    from design.control.qfilter import umeno_hori_q
    from verify import DisturbanceObserver
    from verify.lyapunov.quadratic import balancing_scale, closed_loop_vertex_matrices, quadratic_stability
    from verify.sliding.reaching import OperatingRegion, SlidingSurface, reaching_condition

    print()
    motor = IntervalPlant.from_nominal(["88.76"], [1, 24, "53.25"], "0.1")
    cert = reaching_condition(motor, SlidingSurface([1, 10]), switching_gain=4, d_max="0.5", eta=1,
                              region=OperatingRegion([2, 50]))
    # the same bound over the normalized box (a_i/a_2 and b/a_2 as independent intervals): the over-bound
    c, bn, a1n, a0n = 10, 88.76, 24.0, 53.25
    ratio = lambda lo, hi, dlo, dhi: (lo / dhi, hi / dlo)
    boxes = [ratio(21.6, 26.4, 0.9, 1.1), ratio(47.925, 58.575, 0.9, 1.1), ratio(79.884, 97.636, 0.9, 1.1)]
    worst = 0.0
    for a1, a0, b in itertools.product(*boxes):
        for w, wd in itertools.product((-2, 2), (-50, 50)):
            delta = (a1 - c - b / bn * (a1n - c)) * wd + (a0 - b / bn * a0n) * w
            worst = max(worst, (abs(delta) + 1) / b + 0.5)
    print("SMC reaching condition, 88.76/(s^2 + 24 s + 53.25) ±10 %, S = 10 e + ė, |w| <= 2, |ẇ| <= 50, "
          "d_max 0.5, eta 1:")
    print(f"  needed gain over the plant's own box (exact):       {float(cert.k_needed):.5f}")
    print(f"  needed gain over the normalized box (over-bound):   {worst:.5f}")

    plant = IntervalPlant.from_nominal([8], [1, 4, 8], "0.2")
    q = umeno_hori_q(2, "0.02", 2)
    nq, dq = q.num, q.den
    dob = DisturbanceObserver(plant.nominal().num, plant.nominal().den, nq, dq)
    loop = closed_loop(plant, pid(2, "1.5", "0.3", n=100), dob=dob)
    vertices = closed_loop_vertex_matrices(plant, loop.F2.coeffs, loop.F1.coeffs)
    mats = [np.array([[float(x) for x in row] for row in A]) for A in vertices.matrices]
    t = np.array([float(x) for x in balancing_scale(mats, sweeps=BALANCING_SWEEPS)])
    raw = lmi_solver.solve_common_lyapunov(mats)
    balanced = lmi_solver.solve_common_lyapunov([A * t[None, :] / t[:, None] for A in mats])
    lyap = quadratic_stability(vertices, margin="1/1000000", balancing_sweeps=BALANCING_SWEEPS)
    print("common quadratic Lyapunov function, 8/(s^2 + 4 s + 8) ±20 %, PID + DOB (Q = 1/(0.02 s + 1)^2):")
    print(f"  SDP margin t*, realization as is:   {raw.margin_found:.3g} ({raw.status.value})")
    print(f"  SDP margin t*, balanced:            {balanced.margin_found:.3g} ({balanced.status.value})")
    print(f"  quadratic_stability verdict:        {lyap.verdict.value}")


if __name__ == "__main__":
    main()
