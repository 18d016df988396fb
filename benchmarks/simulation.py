"""Batch closed-loop simulation: dobsmc against the compiled floor (numba), python-control and scipy LSODA.

Run by hand (never in the test suite), from the checkout with its virtual
environment::

    .venv/bin/pip install numba control     # not dependencies of dobsmc; only for this benchmark
    .venv/bin/python benchmarks/simulation.py [--repeat 3] [--heavy-repeat 1] [--only CASE] [--quick]
                                              [--peer-samples 2500] [--write-readme]

Without numba the floor's column says so (``pip install numba``) and the rest
is measured; without python-control likewise (``pip install control``).

One run measures, side by side, for every case of
:data:`simulation_parts.cases.CASES` (the shipped third-order study's runs, see
:mod:`simulation_parts.cases`; 8, 64, 320, 1,280 and 10,000 runs of 10 s at
h = 1 ms, 8 runs of 1000 s, 8 runs at h = 1e-5, and 10,000 runs recording
y and u):

- **dobsmc**: the public entry ``design.simulation.simulate.simulate(runs,
  horizon=, sample_time=, record=)``, whatever engine the checkout has
  (records ``y`` only unless the case asks for ``u``); the median wall time of
  ``--repeat`` calls after one warm-up call on a tiny batch;
- **numba** (the floor): :func:`simulation_parts.floor.simulate_floor`, a
  ``@numba.njit`` kernel of the same sampled-data loop with dobsmc's own
  matrices (exact ZOH per structure, ``structure_matrix``), the PID and
  sliding laws written out; its wall time includes packing the batch (the
  matrix exponentials), not the one-off JIT compilation (printed apart).
  Before it is timed its ``y`` (and ``u``) is compared with dobsmc's:
  the check passes when max |Δy| ≤ 1e-12;
- **python-control** and **scipy LSODA** (:mod:`simulation_parts.peers`): one run
  at a time, the first run of each controller in the case, over its first
  ``--peer-samples`` samples, extrapolated linearly to the case's samples
  and to its runs (each run costed at its own controller's measured time per
  sample); measured once, not repeated.

Every (case, method) pair runs in its own subprocess, so the peak RSS
(``resource.getrusage(RUSAGE_SELF).ru_maxrss`` in the child) is its own, with
``OPENBLAS_NUM_THREADS = OMP_NUM_THREADS = MKL_NUM_THREADS = NUMBA_NUM_THREADS = 1``
(one BLAS thread; the numba kernel is serial). dobsmc's outputs are handed to
the numba and peer children through a temporary file, for the checks only.
``--write-readme`` writes the table into ``benchmarks/README.md`` (its
``simulation`` block) with the date, the load average before and after and the
versions.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from simulation_parts.cases import CASES, case_runs  # noqa: E402

METHODS = ("dobsmc", "numba", "python-control", "LSODA")
#: Cases whose dobsmc run takes minutes on the numpy engine; ``--heavy-repeat`` applies to them.
HEAVY = ("8 runs x 1000 s", "8 runs, h = 1e-5")
CHECK_TOLERANCE = 1e-12
THREAD_ENV = {k: "1" for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")}


# --------------------------------------------------------------------------- reference outputs (a raw file)


def _save_rows(path: Path, arr, order) -> None:
    """Write ``arr[order]`` as raw float64 rows (C order), a few rows at a time."""
    import numpy as np

    with open(path, "wb") as f:
        for a in range(0, len(order), 64):
            f.write(np.ascontiguousarray(arr[np.asarray(order[a:a + 64])], dtype=float).tobytes())


def _read_rows(path: Path, a: int, b: int, width: int, cols: int | None = None) :
    """Rows ``a … b − 1`` (the first ``cols`` columns) of a raw file of rows of ``width`` floats."""
    import numpy as np

    cols = width if cols is None else cols
    out = np.empty((b - a, cols))
    with open(path, "rb") as f:
        for j in range(a, b):
            f.seek(8 * j * width)
            out[j - a] = np.fromfile(f, dtype=float, count=cols)
    return out


def _peak_rss_mb() -> float:
    """``ru_maxrss`` of this process [MB] (kB on Linux).

    Linux carries the parent's high-water mark into a child started by (v)fork and exec, so the driver
    imports nothing heavy (its own peak stays far below a child's); ``_hwm_mb`` is the check.
    """
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _hwm_mb() -> float | None:
    """``VmHWM`` of ``/proc/self/status`` [MB] (this process image's own peak), None where unavailable."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


# --------------------------------------------------------------------------- the children


def _child_dobsmc(name, quick, repeat, ref):
    import numpy as np

    from design.simulation.simulate import simulate

    runs, T, h, record = case_runs(name, quick)
    simulate(runs[:2], horizon=10 * h, sample_time=h, record=record)  # warm-up: imports, first calls
    times, tr = [], None
    for _ in range(repeat):
        tr = None
        t0 = time.perf_counter()
        tr = simulate(runs, horizon=T, sample_time=h, record=record)
        times.append(time.perf_counter() - t0)
    rss, hwm = _peak_rss_mb(), _hwm_mb()
    out_bytes = sum(getattr(tr, s).nbytes for s in record)
    pos = np.empty(len(runs), dtype=int)
    pos[np.asarray(tr.input_index)] = np.arange(len(runs))
    for s in record:
        _save_rows(Path(ref) / f"{s}.bin", getattr(tr, s), pos)
    return {"times": times, "rss_mb": rss, "hwm_mb": hwm, "out_bytes": out_bytes, "engine_step_time": tr.step_time,
            "groups": [list(g) for g in tr.groups]}


def _child_numba(name, quick, repeat, ref):
    import numpy as np

    from simulation_parts.floor import INSTALL_HINT, numba_module, simulate_floor

    numba = numba_module()
    if numba is None:
        return {"error": INSTALL_HINT}
    runs, T, h, record = case_runs(name, quick)
    t0 = time.perf_counter()
    simulate_floor(runs[:2], horizon=10 * h, sample_time=h, record=record)
    compile_s = time.perf_counter() - t0
    fr = simulate_floor(runs, horizon=T, sample_time=h, record=record)
    width = fr.y.shape[1]
    from design.control.values import SMC

    sign = np.array([isinstance(r.strategy.controller, SMC) for r in runs])  # sign() switching
    diffs, per_run = {}, {}
    for s in record:
        mine = getattr(fr, s)
        worst = np.empty(len(runs))
        for a in range(0, len(runs), 64):
            b = min(len(runs), a + 64)
            worst[a:b] = np.abs(_read_rows(Path(ref) / f"{s}.bin", a, b, width) - mine[a:b]).max(axis=1)
        diffs[s], per_run[s] = float(worst.max()), worst
    mine = fr = None
    ok = diffs["y"] <= CHECK_TOLERANCE
    split = {"sign": float(per_run["y"][sign].max()) if sign.any() else None,
             "other": float(per_run["y"][~sign].max()) if (~sign).any() else None}
    print(f"    numba check: max |Δy| = {diffs['y']:.2e} ({'≤' if ok else '>'} {CHECK_TOLERANCE:g}: "
          f"{'passed' if ok else 'FAILED'}; sign() SMC runs {split['sign'] or 0:.1e}, the others "
          f"{split['other'] or 0:.1e})" + (f", max |Δu| = {diffs['u']:.2e}" if "u" in diffs else ""), flush=True)
    times, loops, setups = [], [], []
    for _ in range(repeat):
        fr = None
        t0 = time.perf_counter()
        fr = simulate_floor(runs, horizon=T, sample_time=h, record=record)
        times.append(time.perf_counter() - t0)
        loops.append(fr.loop_time)
        setups.append(fr.setup_time)
    return {"times": times, "rss_mb": _peak_rss_mb(), "hwm_mb": _hwm_mb(), "compile_s": compile_s, "check": diffs,
            "check_ok": ok, "check_split": split,
            "loop_s": statistics.median(loops), "setup_s": statistics.median(setups),
            "numba": numba.__version__}


def _child_peer(peer, name, quick, ref, peer_samples):
    import numpy as np

    try:
        if peer == "python-control":
            import control  # noqa: F401
    except ImportError:
        return {"error": "python-control is not installed; `pip install control` to measure it"}
    from simulation_parts.floor import pack
    from simulation_parts.peers import peer_run

    runs, T, h, record = case_runs(name, quick)
    P = pack(runs, T, h)
    K = P.K
    samples = min(K + 1, peer_samples)
    first = {}
    for i, r in enumerate(runs):
        first.setdefault(r.describe()["controller"], i)
    per_step, measured, dy, du = {}, 0.0, 0.0, 0.0
    for ctrl, i in first.items():
        t, y, u = peer_run(peer, P, runs, i, samples, "u" in record)
        measured += t
        per_step[ctrl] = t / (samples - 1)
        dy = max(dy, float(np.abs(_read_rows(Path(ref) / "y.bin", i, i + 1, K + 1, samples)[0] - y).max()))
        if u is not None:
            du = max(du, float(np.abs(_read_rows(Path(ref) / "u.bin", i, i + 1, K + 1, samples)[0] - u).max()))
    estimate = sum(per_step[r.describe()["controller"]] for r in runs) * K
    return {"times": [estimate], "measured_s": measured, "measured_runs": len(first), "samples": samples,
            "rss_mb": _peak_rss_mb(), "hwm_mb": _hwm_mb(), "max_dy": dy, "max_du": du if "u" in record else None,
            "extrapolated": samples < K + 1 or len(first) < len(runs)}


def _child(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("method", choices=METHODS)
    ap.add_argument("case")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref", required=True)
    ap.add_argument("--peer-samples", type=int, default=2500)
    a = ap.parse_args(argv)
    if a.method == "dobsmc":
        res = _child_dobsmc(a.case, a.quick, a.repeat, a.ref)
    elif a.method == "numba":
        res = _child_numba(a.case, a.quick, a.repeat, a.ref)
    else:
        res = _child_peer(a.method, a.case, a.quick, a.ref, a.peer_samples)
    print("RESULT " + json.dumps(res), flush=True)


# --------------------------------------------------------------------------- the driver


def _spawn(method, case, args, ref, repeat):
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", method, case, "--repeat", str(repeat),
           "--ref", ref, "--peer-samples", str(args.peer_samples)] + (["--quick"] if args.quick else [])
    env = {**os.environ, **THREAD_ENV}
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"did not finish in {args.timeout:.0f} s"}
    for line in proc.stdout.splitlines():
        if line.startswith("    "):
            print(line)
    results = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode != 0 or not results:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        return {"error": f"failed (exit {proc.returncode}): {tail}"}
    res = json.loads(results[-1][len("RESULT "):])
    res["child_s"] = time.perf_counter() - t0
    return res


def _med(res):
    return statistics.median(res["times"]) if "times" in res else None


def _fmt_s(v, approx=False):
    if v is None:
        return "—"
    txt = f"{v:.3g}" if v < 100 else f"{v:,.0f}"
    return ("≈ " if approx else "") + txt


def _fmt_bytes(n):
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} B"


def _row(name, case, quick, res):
    runs, T, h, _ = case.settings(quick)
    d, nb, pc, ls = (res.get(m, {}) for m in METHODS)
    td, tn = _med(d), _med(nb)
    ratio = f"{td / tn:.1f}" if td and tn else "—"
    check = nb.get("check", {}).get("y")
    cells = [name, f"{runs} × {case.samples(quick) + 1:,}", _fmt_s(td), _fmt_s(tn), ratio,
             _fmt_s(_med(pc), pc.get("extrapolated", False)), _fmt_s(_med(ls), ls.get("extrapolated", False)),
             " / ".join(f"{r['rss_mb']:.0f}" if "rss_mb" in r else "—" for r in (d, nb, pc, ls)),
             _fmt_bytes(case.output_bytes(quick)), f"{check:.1e}" if check is not None else "—"]
    return cells


HEADER = ["case", "runs × samples", "dobsmc [s]", "numba [s]", "dobsmc/numba", "python-control [s]", "LSODA [s]",
          "peak RSS [MB] dobsmc / numba / p-c / LSODA", "outputs", "max abs Δy numba"]


def _cpu_name() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (or ``platform.processor()``)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _versions():
    """Versions from the installed distributions' metadata (importing numba or control here would raise
    the driver's peak RSS, which Linux carries into every child's ``ru_maxrss``)."""
    from importlib import metadata

    out = {"python": platform.python_version()}
    for dist in ("numpy", "scipy", "numba", "control"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        return _child(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions of dobsmc and numba (median)")
    ap.add_argument("--heavy-repeat", type=int, default=None,
                    help=f"repetitions for {' and '.join(HEAVY)} (default --repeat)")
    ap.add_argument("--only", action="append", choices=list(CASES), help="run only this case (repeatable)")
    ap.add_argument("--quick", action="store_true", help="a short smoke run: fewer runs, shorter horizons")
    ap.add_argument("--peer-samples", type=int, default=2500, help="samples per peer run before extrapolating")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per child process")
    ap.add_argument("--write-readme", action="store_true", help="write the table into benchmarks/README.md")
    args = ap.parse_args(argv)
    names = args.only or list(CASES)
    heavy_repeat = args.repeat if args.heavy_repeat is None else args.heavy_repeat
    load_before = os.getloadavg()
    versions = _versions()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, load average {load_before[0]:.2f} (1 min); "
          + ", ".join(f"{k} {v}" for k, v in versions.items()) + "; one BLAS thread")
    if versions["numba"] == "not installed":
        print("numba is not installed: the floor is not measured (`pip install numba`)")
    rows, notes = [], []
    tmp = tempfile.mkdtemp(prefix="dobsmc-bench-sim-")
    try:
        for name in names:
            case = CASES[name]
            repeat = heavy_repeat if name in HEAVY else args.repeat
            runs, T, h, record = case.settings(args.quick)
            print(f"\n{name}: {runs} runs, {T:g} s, h = {h:g} s, record {', '.join(record)}, repeat {repeat}",
                  flush=True)
            ref = tempfile.mkdtemp(dir=tmp)
            res = {}
            for method in METHODS:
                r = _spawn(method, name, args, ref, repeat)
                res[method] = r
                if "error" in r:
                    print(f"  {method}: {r['error']}", flush=True)
                    continue
                extra = ""
                if method == "numba":
                    extra = (f" (kernel {r['loop_s']:.3g} s, packing {r['setup_s']:.3g} s; JIT compile "
                             f"{r['compile_s']:.2f} s not included)")
                elif method in ("python-control", "LSODA"):
                    extra = (f" (extrapolated from {r['measured_runs']} runs × {r['samples']:,} samples measured in "
                             f"{r['measured_s']:.2f} s; max |Δy| vs dobsmc {r['max_dy']:.1e})")
                times = ", ".join(f"{t:.3f}" for t in r["times"])
                print(f"  {method}: {_med(r):.4g} s [{times}], peak RSS {r['rss_mb']:.0f} MB "
                      f"(VmHWM {r.get('hwm_mb') or float('nan'):.0f} MB){extra}", flush=True)
            shutil.rmtree(ref, ignore_errors=True)
            rows.append(_row(name, case, args.quick, res))
            notes.append((name, res))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    load_after = os.getloadavg()
    print("\n" + _table(rows))
    print(f"\nload average {load_before[0]:.2f} before, {load_after[0]:.2f} after (1 min)")
    if args.write_readme:
        _write_readme(rows, notes, started, load_before, load_after, versions, args, heavy_repeat)


def _table(rows):
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _write_readme(rows, notes, started, load_before, load_after, versions, args, heavy_repeat):
    from readme_block import write_block

    start, end = "<!-- simulation:begin -->", "<!-- simulation:end -->"
    compile_s = [r["numba"]["compile_s"] for _, r in notes if "compile_s" in r.get("numba", {})]
    checks = [r["numba"].get("check_ok") for _, r in notes if "check_ok" in r.get("numba", {})]
    du = [r["numba"]["check"]["u"] for _, r in notes if "u" in r.get("numba", {}).get("check", {})]
    peer_dy = {p: max([r[p]["max_dy"] for _, r in notes if "max_dy" in r.get(p, {})] or [float("nan")])
               for p in ("python-control", "LSODA")}
    lines = [start, "",
             f"Measured {started} with `benchmarks/simulation.py --repeat {args.repeat} --heavy-repeat "
             f"{heavy_repeat}{' --quick' if args.quick else ''} --write-readme` ({platform.machine()}, "
             f"{os.cpu_count()} CPUs, {_cpu_name()}; "
             + ", ".join(f"{k} {v}" for k, v in versions.items())
             + f"; one BLAS thread; load average {load_before[0]:.2f} before, {load_after[0]:.2f} after (1 min)).",
             "", "Times are wall seconds of the whole batch (dobsmc, numba: median of the repetitions; "
             "python-control, LSODA: ≈ extrapolated, see above).", "", _table(rows), ""]
    if checks:
        lines.append(f"- numba check before timing: max |Δy| against dobsmc ≤ {CHECK_TOLERANCE:g} in "
                     f"{sum(bool(c) for c in checks)} of {len(checks)} cases"
                     + (f"; max |Δu| {max(du):.1e} where u is recorded" if du else "") + ".")
    if compile_s:
        lines.append(f"- numba's JIT compilation ({min(compile_s):.2f}–{max(compile_s):.2f} s per process) is "
                     "not in its times; its packing of the batch (dobsmc's matrices, matrix exponentials) is.")
    per_sample = [r["numba"]["loop_s"] / (CASES[n].settings(args.quick)[0] * CASES[n].samples(args.quick)) * 1e9
                  for n, r in notes if "loop_s" in r.get("numba", {})]
    if per_sample:
        lines.append(f"- numba's kernel: {min(per_sample):.0f}–{max(per_sample):.0f} ns per run and sample.")
    for p, v in peer_dy.items():
        lines.append(f"- {p}: max |Δy| against dobsmc on the measured prefixes {v:.1e}; peak RSS of the measured "
                     "subset, one run at a time.")
    if heavy_repeat != args.repeat:
        lines.append(f"- {' and '.join(HEAVY)}: {heavy_repeat} repetition(s), the others {args.repeat}.")
    lines += ["", end]
    write_block(HERE / "README.md", start, end, "\n".join(lines))


if __name__ == "__main__":
    main()
