"""Metrics of a large batch without holding its full-rate signals: ``simulate(..., metrics=True)``.

Each method runs in its own subprocess (peak RSS = ``ru_maxrss`` of that
child; the driver imports nothing heavy), one BLAS thread:

- **full rate**: ``simulate(record=("y", "u", "d", "d_hat"))`` then
  ``compute_metrics`` — what a caller needed before ``metrics=``;
- **metrics, y and u every 10**: ``simulate(record=("y", "u"), every=10,
  metrics=True)`` — the report's resolution;
- **metrics only**: ``simulate(record=(), metrics=True)``.

The runs are ``benchmarks/simulation_parts/cases.py``'s mixed batch of the
shipped third-order study (12 controllers, 5 disturbances, 8 vertex plants):
10,000 runs of 10 s, and 8 runs of 1000 s, at h = 1 ms. The full-rate child saves its
metrics (rows in the order passed in); each other child compares its own
with them: the same bits, or the largest difference relative to
max(1, |value|), with NaN in the same places.

Run by hand: ``.venv/bin/python benchmarks/streamed_metrics.py [--write-readme]``
(about 2 minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

HERE = Path(__file__).resolve().parent
README = HERE / "README.md"
START, END = "<!-- streamed-metrics:begin -->", "<!-- streamed-metrics:end -->"
CASES = {"10,000 runs x 10 s": (10_000, 10.0), "8 runs x 1000 s": (8, 1000.0)}
METHODS = {
    "full rate, then compute_metrics": {"record": ["y", "u", "d", "d_hat"], "every": 1, "metrics": False},
    "metrics=True, y and u every 10": {"record": ["y", "u"], "every": 10, "metrics": True},
    "metrics=True, nothing recorded": {"record": [], "every": 1, "metrics": True},
}


def child(case: str, method: str, reference: str) -> None:
    import hashlib
    import resource

    import numpy as np

    sys.path.insert(0, str(HERE))
    from simulation_parts.cases import mixed_runs

    from design.simulation.metrics import compute_metrics
    from design.simulation.simulate import simulate

    n, horizon = CASES[case]
    spec = METHODS[method]
    runs = mixed_runs(n)
    simulate(runs[:2], horizon=0.1, record=("y",))  # load the compiled libraries before the clock starts
    t0 = time.perf_counter()
    traj = simulate(runs, horizon=horizon, record=tuple(spec["record"]), every=spec["every"],
                    metrics=spec["metrics"])
    table = traj.metrics if spec["metrics"] else compute_metrics(traj)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    values = np.empty_like(table.values)
    values[np.asarray(traj.input_index, dtype=int)] = table.values
    outputs = sum(getattr(traj, name).nbytes for name in spec["record"])
    path = Path(reference)
    if not path.exists():
        np.save(path, values)
    ref = np.load(path)
    same_nan = bool(np.array_equal(np.isnan(ref), np.isnan(values)))
    finite = ~np.isnan(ref)
    gap = float(np.max(np.abs(values[finite] - ref[finite]) / np.maximum(1.0, np.abs(ref[finite])), initial=0.0))
    print(json.dumps({"wall": wall, "rss": rss, "outputs": outputs, "gap": gap if same_nan else None,
                      "digest": hashlib.sha256(values.tobytes()).hexdigest()[:16]}))


def mb(b: float) -> str:
    return f"{b / 1e6:,.0f} MB"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-readme", action="store_true")
    ap.add_argument("--child", nargs=3, metavar=("CASE", "METHOD", "REFERENCE"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    load0 = os.getloadavg()[0]
    lines = ["| case | method | wall [s] | peak RSS | recorded outputs | metrics against full rate's |",
             "|---|---|---|---|---|---|"]
    for case in CASES:
        ref, reference = None, Path(tempfile.mkdtemp()) / "full_rate.npy"
        for method in METHODS:
            out = subprocess.run([sys.executable, __file__, "--child", case, method, str(reference)], env=env,
                                 capture_output=True, text=True, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            if ref is None:
                ref, same = r["digest"], "—"
            elif r["gap"] is None:
                same = "NaN where it is not (or not where it is)"
            else:
                same = "same bits" if r["digest"] == ref else f"max rel. difference {r['gap']:.1e}"
            row = f"| {case} | {method} | {r['wall']:.2f} | {mb(r['rss'])} | {mb(r['outputs'])} | {same} |"
            print(row, flush=True)
            lines.append(row)
    load1 = os.getloadavg()[0]
    import numpy
    block = "\n".join([START, "", f"Measured {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC with "
                       f"`benchmarks/streamed_metrics.py --write-readme` (python {sys.version.split()[0]}, "
                       f"numpy {numpy.__version__}; one BLAS thread; load average {load0:.2f} before, "
                       f"{load1:.2f} after (1 min)).", "", *lines, "", END])
    print(block)
    if args.write_readme:
        sys.path.insert(0, str(HERE))
        from readme_block import write_block

        write_block(README, START, END, block)


if __name__ == "__main__":
    main()
