"""Speed of the batch simulator against python-control and scipy LSODA, side by side.

Run by hand (never in the test suite)::

    .venv/bin/python benchmarks/simulation.py [--repeat 3] [--timeout 60] [--write-readme]

1. The paper's full matrix (:mod:`paper_matrix`: 16 vertex plants × 4
   controllers × LPF off/on × DOB off/on × 5 disturbances = 1,280 runs, 10 s,
   h = 1 ms) through :func:`design.simulation.simulate.simulate`, recording every signal
   and, separately, only the signals the metrics need.
2. A measured subset of the same runs (both families; PID, M-SMC, PID-SMC
   with and without LPF/DOB, and sign() SMC) through

   - python-control ``input_output_response`` on a ``NonlinearIOSystem`` of
     the continuous-time loop (the usual way to simulate a nonlinear loop
     with python-control; default solver RK45), and
   - scipy ``solve_ivp(method="LSODA", rtol=1e-6, atol=1e-9)`` on the same
     right-hand side,

   each on the 10,001-point output grid, each run in a subprocess with a
   timeout (sign() typically does not finish: the discontinuous right-hand
   side drives adaptive step sizes to zero).

Per-run ratios compare a peer's time for one run with the batch's wall time
divided by the number of runs in the batch. The peers integrate the
continuous-time loop, the batch the sampled-data loop (h = 1 ms); the
printed max |Δy| between them is the sampling effect, not an error.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from design.control import PID  # noqa: E402
from design.simulation.disturbances import evaluate  # noqa: E402
from design.simulation.discretize import sliding_rows  # noqa: E402
from design.simulation.simulate import SIGNALS, closed_loop_matrices, simulate  # noqa: E402
from paper_matrix import paper_runs  # noqa: E402
from readme_block import write_block  # noqa: E402

HORIZON, H = 10.0, 1e-3


def scalar_disturbance(dist):
    """A plain-float ``d(t)`` for the peers (so they are not slowed by array evaluation)."""
    from design.simulation.disturbances import Sawtooth, Sine, Square, Staircase, Step

    if dist is None:
        return lambda t: 0.0
    t0, off = dist.start, dist.offset
    if isinstance(dist, Step):
        return lambda t: dist.amplitude + off if t >= t0 else 0.0
    if isinstance(dist, Sine):
        w = 2 * math.pi * dist.frequency
        return lambda t: off + dist.amplitude * math.sin(w * (t - t0)) if t >= t0 else 0.0
    if isinstance(dist, Square):
        return lambda t: (off + (dist.amplitude if ((t - t0) * dist.frequency) % 1.0 < 0.5 else -dist.amplitude)
                          if t >= t0 else 0.0)
    if isinstance(dist, Sawtooth):
        return lambda t: off + dist.amplitude * (2 * (((t - t0) * dist.frequency) % 1.0) - 1) if t >= t0 else 0.0
    if isinstance(dist, Staircase) and dist.step_height is not None:
        return lambda t: off + dist.step_height * (1 + math.floor((t - t0) / dist.step_time)) if t >= t0 else 0.0
    return lambda t: float(evaluate(dist, np.array([t]))[0])


def continuous_rhs(run):
    """``f(t, z)`` of the continuous-time loop of ``run`` (plain floats), and the state size."""
    s = run.strategy
    lin = closed_loop_matrices(run.plant, s.lpf.tau if s.lpf else None, s.dob.pn if s.dob else None,
                               s.dob.q if s.dob else None)
    A, Bv, Bd = lin.A, lin.Bv, lin.Bw[:, 0]
    N = A.shape[0]
    n = run.plant.order
    Cp = lin.rows[0, :n]
    ref = run.reference
    dist = run.disturbance
    t_grid = np.arange(int(round(HORIZON / H)) + 1) * H

    d_of = scalar_disturbance(dist)

    ctrl = s.controller
    if isinstance(ctrl, PID):
        kp, ki, kd, nn, _, _ = ctrl.law_params()

        def f(t, z):
            x = z[:N]
            e = ref - Cp @ x[:n]
            u = kp * e + z[N] + kd * nn * (e - nn * z[N + 1])
            dx = A @ x + Bv * u + Bd * d_of(t)
            return np.concatenate([dx, [ki * e, e - nn * z[N + 1]]])

        return f, N + 2, t_grid
    r = run.model.relative_degree
    drift_row, e_rows, b = sliding_rows(run.plant, run.model)
    p = ctrl.sliding_params(r)
    c, lam, K, width, kind = p["c"], p["ki"], p["k"], p["width"], p["kind"]
    sb = math.copysign(1.0, b)

    def sw(v):
        if kind == "sign":
            return math.copysign(1.0, v) if v != 0 else 0.0
        if kind == "sigmoid":
            return v / (abs(v) + width)
        if kind == "tanh":
            return math.tanh(v / width)
        return min(max(v / width, -1.0), 1.0)

    def f(t, z):
        x = z[:N]
        xp = x[:n]
        e = [ref - Cp @ xp] + [er @ xp for er in e_rows]
        S = lam * z[N] + sum(c[i] * e[i] for i in range(r))
        num = lam * e[0] + sum(c[i] * e[i + 1] for i in range(r - 1))
        u = num / (c[r - 1] * b) - (drift_row @ xp) / b + K * sb * sw(S)
        dx = A @ x + Bv * u + Bd * d_of(t)
        return np.concatenate([dx, [e[0]]])

    return f, N + 1, t_grid


def _peer_worker(kind, run, queue):
    f, nz, t_grid = continuous_rhs(run)
    t0 = time.perf_counter()
    if kind == "lsoda":
        from scipy.integrate import solve_ivp

        sol = solve_ivp(f, (0.0, HORIZON), np.zeros(nz), method="LSODA", t_eval=t_grid, rtol=1e-6, atol=1e-9)
        y = sol.y
    else:
        import control

        sys_ = control.nlsys(lambda t, x, u, params: f(t, x), lambda t, x, u, params: x,
                             states=nz, inputs=0, outputs=nz, name="loop")
        resp = control.input_output_response(sys_, t_grid, 0, np.zeros(nz))
        y = resp.outputs
    elapsed = time.perf_counter() - t0
    n = run.plant.order
    lin_rows = closed_loop_matrices(run.plant, None, None, None).rows[0, :n]
    queue.put((elapsed, np.asarray(lin_rows @ y[:n])))


def peer_time(kind, run, timeout):
    """Seconds for one run by a peer (None if it did not finish within ``timeout``), and its y."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_peer_worker, args=(kind, run, queue))
    proc.start()
    try:
        elapsed, y = queue.get(timeout=timeout)
    except Exception:
        proc.terminate()
        proc.join()
        return None, None
    proc.join()
    return elapsed, y


def subset(runs):
    """One run per (family, controller, LPF, DOB) pattern picked below, first vertex plant."""
    picks = [
        ("second-order", "PID", "False", "False", "square"),
        ("second-order", "M-SMC", "True", "True", "sine"),
        ("second-order", "PID-SMC", "False", "True", "sawtooth"),
        ("second-order", "SMC", "False", "False", "step"),
        ("third-order", "PID", "True", "True", "staircase"),
        ("third-order", "M-SMC", "False", "False", "square"),
        ("third-order", "PID-SMC", "True", "False", "step"),
        ("third-order", "SMC", "False", "True", "sine"),
    ]
    out = []
    for fam, ctrl, lpf, dob, dist in picks:
        for i, r in enumerate(runs):
            lab = r.describe()
            if (lab["family"], lab["controller"], lab["lpf"], lab["dob"], lab["disturbance"]) == (fam, ctrl, lpf, dob, dist):
                out.append(i)
                break
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of the full matrix")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per peer run")
    ap.add_argument("--write-readme", action="store_true", help="write the numbers into benchmarks/README.md")
    args = ap.parse_args(argv)

    runs = paper_runs()
    print(f"machine: {platform.processor() or platform.machine()}, {mp.cpu_count()} CPUs, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    print(f"full matrix: {len(runs)} runs, {HORIZON:g} s, h = {H:g} s ({int(HORIZON / H)} steps)")
    results = {}
    for label, record in (("all signals", SIGNALS), ("metrics signals (y, u, d_hat)", ("y", "u", "d_hat"))):
        walls, steps = [], []
        for _ in range(args.repeat):
            tr = simulate(runs, horizon=HORIZON, sample_time=H, record=record)
            walls.append(tr.wall_time)
            steps.append(tr.step_time)
            del tr
        results[label] = (min(walls), statistics.median(walls))
        print(f"  batch, {label}: best {min(walls):.3f} s, median {statistics.median(walls):.3f} s "
              f"(stepping {min(steps):.3f} s); per run {1e3 * min(walls) / len(runs):.3f} ms")
    # sign() costs the same as the smooth laws: the 320 SMC runs alone vs the 320 M-SMC runs alone
    by_law = {}
    for cname in ("SMC", "M-SMC"):
        sub = [r for r in runs if r.describe()["controller"] == cname]
        walls = [simulate(sub, horizon=HORIZON, sample_time=H).wall_time for _ in range(args.repeat)]
        by_law[cname] = (len(sub), min(walls))
        print(f"  batch, only the {len(sub)} {cname} runs: best {min(walls):.3f} s")
    results["sign vs smooth"] = by_law
    best_wall = results["all signals"][0]
    per_run = best_wall / len(runs)
    traj = simulate(runs, horizon=HORIZON, sample_time=H, record=("y",))

    rows = []
    print(f"\nsubset, per run (batch: {1e3 * per_run:.3f} ms per run = best full-matrix wall / {len(runs)}):")
    print(f"{'run':58s} {'python-control':>15s} {'ratio':>8s} {'LSODA':>9s} {'ratio':>7s} {'max|Δy|':>9s}")
    for i in subset(runs):
        run = runs[i]
        lab = run.describe()
        name = f"{lab['family']} {lab['controller']} lpf={lab['lpf']} dob={lab['dob']} {lab['disturbance']}"
        y_batch = traj.y[traj.row(i)]
        t_pc, y_pc = peer_time("control", run, args.timeout)
        t_ls, y_ls = peer_time("lsoda", run, args.timeout)
        dy = np.abs(y_ls - y_batch).max() if y_ls is not None else float("nan")
        fmt = lambda t: f"{t:9.3f} s" if t is not None else f"> {args.timeout:.0f} s".rjust(11)
        ratio = lambda t: f"{t / per_run:8.0f}×" if t is not None else "   (dnf)"
        print(f"{name:58s} {fmt(t_pc):>15s} {ratio(t_pc):>8s} {fmt(t_ls):>9s} {ratio(t_ls):>7s} {dy:9.2e}")
        rows.append((name, t_pc, t_ls, dy))
    done_pc = [r[1] for r in rows if r[1] is not None]
    done_ls = [r[2] for r in rows if r[2] is not None]
    summary = []
    if done_pc:
        summary.append(f"python-control: median {statistics.median(done_pc) / per_run:.0f}× slower per run "
                       f"(min {min(done_pc) / per_run:.0f}×) on the {len(done_pc)} runs it finished; "
                       f"{len(rows) - len(done_pc)} did not finish in {args.timeout:.0f} s")
    if done_ls:
        summary.append(f"LSODA: median {statistics.median(done_ls) / per_run:.0f}× slower per run "
                       f"(min {min(done_ls) / per_run:.0f}×) on the {len(done_ls)} runs it finished; "
                       f"{len(rows) - len(done_ls)} did not finish in {args.timeout:.0f} s")
    print()
    for line in summary:
        print(line)
    if args.write_readme:
        _write_readme(results, per_run, rows, summary, args.timeout, len(runs))


def _write_readme(results, per_run, rows, summary, timeout, n_runs):
    path = HERE / "README.md"
    start, end = "<!-- simulation:begin -->", "<!-- simulation:end -->"
    lines = [start, "", f"Measured {time.strftime('%Y-%m-%d')} with `benchmarks/simulation.py --write-readme` "
             f"({platform.machine()}, {mp.cpu_count()} CPUs, numpy {np.__version__}).", "",
             f"| full matrix ({n_runs} runs, 10 s, h = 1 ms) | best wall | median wall |", "|---|---|---|"]
    for label, value in results.items():
        if label == "sign vs smooth":
            continue
        best, med = value
        lines.append(f"| batch, {label} | {best:.2f} s | {med:.2f} s |")
    lines += ["", "sign() vs smooth switching in the batch: " + ", ".join(
        f"{n} {c} runs {w:.2f} s" for c, (n, w) in results["sign vs smooth"].items())
        + " (same cost per sample: the law is evaluated once per sample either way)."]
    lines += ["", f"Per run: {1e3 * per_run:.2f} ms (best full-matrix wall, all signals, / {n_runs}).", "",
              "| subset run | python-control | ratio | LSODA | ratio | max abs Δy vs batch |", "|---|---|---|---|---|---|"]
    for name, t_pc, t_ls, dy in rows:
        cell = lambda t: f"{t:.2f} s" if t is not None else f"> {timeout:.0f} s (dnf)"
        ratio = lambda t: f"{t / per_run:.0f}×" if t is not None else "—"
        lines.append(f"| {name} | {cell(t_pc)} | {ratio(t_pc)} | {cell(t_ls)} | {ratio(t_ls)} | {dy:.1e} |")
    lines += [""] + [f"- {s}" for s in summary] + ["", end]
    block = "\n".join(lines)
    write_block(path, start, end, block)


if __name__ == "__main__":
    main()
