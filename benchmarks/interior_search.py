"""The cost and the yield of the search of the box interior on the default study (``simulation.search``).

In one process, the default study's ``simulate_study`` (540 runs: 12
controllers × (8 vertex plants + the nominal) × 5 disturbances, 10 s at
1 ms) without the search (``search = 0``) and with each setting asked for
(``samples,rounds,directions``; default the study's default), interleaved,
``--repeat`` times each; the smallest wall and CPU seconds
(``time.process_time``, which a busy machine inflates less) are printed with
the runs the search simulated and how many of its 240 cases (controller ×
disturbance × ITAE, overshoot, peak |u|, TV(u)) it found above the vertex
worst case, and the largest relative increase per metric. The load average
before and after is printed: on a busy machine the wall times are not the
code's.

Run by hand, from the checkout with its virtual environment:
``.venv/bin/python benchmarks/interior_search.py [4,1,1 8,0,1 4,2,1 ...] [--repeat 3]``.
"""

import argparse
import dataclasses
import os
import time
from pathlib import Path

from reports.run.simulate import simulate_study
from reports.study import load_study
from reports.study.builder import build_study
from reports.study.schema import SIMULATION

STUDY = Path(__file__).resolve().parents[1] / "examples" / "paper-third-order.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("settings", nargs="*", help="samples,rounds,directions (default: the study's default)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    default = (SIMULATION["search"].default, SIMULATION["search_rounds"].default,
               SIMULATION["search_directions"].default)
    settings = [(0, 0, 1)] + ([tuple(int(v) for v in s.split(",")) for s in args.settings] or [default])
    study = load_study(STUDY)
    values = build_study(study)
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    best: dict = {}
    for _ in range(args.repeat):
        for s in settings:
            sim = dataclasses.replace(study.simulation, search=s[0], search_rounds=s[1], search_directions=s[2])
            w, c = time.perf_counter(), time.process_time()
            result = simulate_study(dataclasses.replace(study, simulation=sim), values=values)
            w, c = time.perf_counter() - w, time.process_time() - c
            old = best.get(s)
            best[s] = (min(w, old[0]) if old else w, min(c, old[1]) if old else c, result.search)
    base_w, base_c, _ = best[(0, 0, 1)]
    print(f"search = 0: {base_w:.2f} s wall, {base_c:.2f} s CPU (the simulation and its metrics)")
    for s in settings[1:]:
        w, c, search = best[s]
        improved = [x for x in search.cases if x.improved]
        print(f"search = {s[0]}, search_rounds = {s[1]}, search_directions = {s[2]}: +{w - base_w:.2f} s wall, "
              f"+{c - base_c:.2f} s CPU; {search.runs} runs in {search.simulations} call(s); "
              f"{len(improved)} of {len(search.cases)} cases above the vertices")
        for metric in search.metrics:
            ups = [x for x in improved if x.metric == metric]
            if ups:
                top = max(ups, key=lambda x: (x.value - x.vertex_value) / abs(x.vertex_value))
                print(f"  {metric}: {len(ups)} cases, largest {top.describe()['controller']} / "
                      f"{top.describe()['disturbance']}: {top.vertex_value:.4g} -> {top.value:.4g} "
                      f"(+{100 * (top.value - top.vertex_value) / abs(top.vertex_value):.2g} %)")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
