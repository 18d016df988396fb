"""Search (by hand, seeded) for an interval plant and a fixed controller whose 16
Kharitonov vertex closed loops are all stable while the family is not.

Vertices suffice when F1, F2 have the special form s^t (a s + b) U(s) R(s)
(Bhattacharyya, Chapellat & Keel 1995, §7.4) — e.g. any PI or first-order
controller — so the search uses second-order controllers with complex poles
and zeros. Numpy screens candidates quickly (vertices stable with a margin, a
λ grid on the 32 segments finds Re > 1e-3); the exact verifier then confirms.

Run: ``PYTHONPATH=. python benchmarks/find_vertex_fooling_family.py``. The
family found is hard-coded in ``tests/verify/test_segments.py``.
"""

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from verify import closed_loop, transfer_function
from verify.robust.segments import decide_segments, generalized_kharitonov_segments


def max_re(p):
    return np.max(np.roots(p).real)


def main() -> None:
    rng = np.random.default_rng(7)
    lams = np.linspace(0, 1, 41)
    for trial in range(200000):
        n = rng.integers(1, 10, 2)
        d = rng.integers(1, 12, 3)
        w = rng.integers(1, 8, 5) / 10
        num_b = [(int(n[0]) * (1 - w[0]), int(n[0]) * (1 + w[0])), (int(n[1]) * (1 - w[1]), int(n[1]) * (1 + w[1]))]
        den_b = [(1, 1)] + [(int(d[i]) * (1 - w[i + 2]), int(d[i]) * (1 + w[i + 2])) for i in range(3)]
        c = rng.integers(0, 10, 5)
        num_c, den_c = [1, int(c[0]), int(c[1]) + 1], [1, int(c[2]), int(c[3]) + 1, int(c[4])]
        plant = IntervalPlant.from_bounds([[round(a, 2), round(b, 2)] for a, b in num_b],
                                          [[round(a, 2), round(b, 2)] for a, b in den_b])
        F1, F2 = np.array(den_c, float), np.array(num_c, float)
        delta = lambda N, D: np.polyadd(np.polymul(F1, D.to_float()), np.polymul(F2, N.to_float()))
        if any(max_re(delta(N, D)) > -0.01 for N in plant.num.kharitonov().values() for D in plant.den.kharitonov().values()):
            continue
        bad = False
        for seg in generalized_kharitonov_segments(plant):
            p0, p1 = delta(seg.num0, seg.den0), delta(seg.num1, seg.den1)
            if max(max_re((1 - l) * p0 + l * p1) for l in lams) > 1e-3:
                bad = True
                break
        if not bad:
            continue
        loop = closed_loop(plant, transfer_function(num_c, den_c))
        a = decide_segments(loop, margin=0)
        if a.vertices_alone_pass and a.counterexample is not None and len(a.vertices) == 16:
            cx = a.counterexample
            f = loop.delta(Poly(cx.num), Poly(cx.den))
            print(trial, "num_bounds", plant.num, "den_bounds", plant.den, "C", num_c, "/", den_c)
            print("   counterexample", [float(x) for x in cx.num], [float(x) for x in cx.den], cx.root,
                  max_re(f.to_float()), cx.segment)
            break


if __name__ == "__main__":
    main()
