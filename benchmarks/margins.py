"""Timing of the worst-case frequency-domain margins over the box (run by hand, never in tests).

Target: every margin of one loop of the paper's third-order plant with a PID
+ DOB (δ of degree 8–9, 20 distinct generalized Kharitonov segments) in
< 0.1 s, and < 2 s for all the linear loops of
``reports/examples/paper-third-order.toml``. Measured per loop (median of 5
wall times and the CPU time), per quantity (cells evaluated), and for scale a
dense sampling of the box (1,500 plants × 1,500 frequencies), which proves
nothing between its points.

Run: ``PYTHONPATH=. python benchmarks/margins.py``
"""

from __future__ import annotations

import re
import statistics
import time
from pathlib import Path

import numpy as np

from design.control.values import SMC
from reports.run.verify import observer_of
from reports.study.builder import build_controllers, build_dob
from reports.study.loader import load_study
from verify.robust.closed_loop import closed_loop
from verify.robust.linear_controller import linear_controller
from verify.robust.margins import robust_margins

EXAMPLES = Path(__file__).resolve().parents[1] / "reports" / "examples"
FIELDS = ("ms", "mt", "gain_margin", "phase_margin", "disk_margin", "s_dob", "t_dob")


def study_loops(path: Path):
    study = load_study(path)
    plant = study.plant.family
    dob = observer_of(build_dob(study))
    for spec, built in zip(study.controllers, build_controllers(study)):
        if isinstance(built.value, SMC) or built.value.free_gains():
            continue
        lin = linear_controller(built.value, plant, lpf=built.lpf)
        yield spec.name or spec.type, closed_loop(plant, lin, dob=dob if spec.dob else None)


def cells(m) -> int:
    total = 0
    for f in FIELDS:
        wc = getattr(m, f)
        hit = wc is not None and re.search(r"on (\d+) \(ω", wc.reason)
        total += int(hit.group(1)) if hit else 0
    return total


def sampled_ms(loop, n=1500, seed=0) -> tuple[float, float]:
    rng = np.random.default_rng(seed)
    N, D = loop.plant.sample(rng, n)
    s = 1j * np.geomspace(1e-3, 1e4, 1500)
    t0 = time.perf_counter()
    Nw = N @ (s[None, :] ** np.arange(N.shape[1] - 1, -1, -1)[:, None])
    Dw = D @ (s[None, :] ** np.arange(D.shape[1] - 1, -1, -1)[:, None])
    f1, f2 = np.polyval(loop.F1.to_float(), s), np.polyval(loop.F2.to_float(), s)
    ms = float(np.max(np.abs(f1 * Dw / (f1 * Dw + f2 * Nw))))
    return ms, time.perf_counter() - t0


def main() -> None:
    for example in ("paper-third-order.toml", "paper-dc-motor.toml"):
        loops = list(study_loops(EXAMPLES / example))
        robust_margins(loops[0][1])                       # warm-up (imports, tables)
        total_wall = total_cpu = 0.0
        print(f"{example}: {len(loops)} linear loops")
        for name, loop in loops:
            walls = []
            c0 = time.process_time()
            for _ in range(5):
                t0 = time.perf_counter()
                m = robust_margins(loop)
                walls.append(time.perf_counter() - t0)
            cpu = (time.process_time() - c0) / 5
            wall = statistics.median(walls)
            total_wall += wall
            total_cpu += cpu
            ms_sampled, t_sampled = sampled_ms(loop)
            text = " ".join(f"{f}={getattr(m, f).value:.4g}" for f in FIELDS if getattr(m, f) is not None)
            print(f"  {name:<16} deg δ {loop.degree}: {1e3 * wall:6.1f} ms wall, {1e3 * cpu:6.1f} ms CPU, "
                  f"{cells(m):6d} cells; {text}; sampled Ms {ms_sampled:.4g} ({1e3 * t_sampled:.0f} ms) "
                  f"vs rigorous bound {m.ms.bound:.4g}")
        print(f"  total: {total_wall:.3f} s wall, {total_cpu:.3f} s CPU")


if __name__ == "__main__":
    main()
