"""Does the default synthesis search find the best design? A suite of problem families, side by side.

Run by hand (never in the test suite)::

    .venv/bin/python benchmarks/synthesis_suite.py [--only NAME ...] [--de-iter 30] [--write-readme]

For each family (second order, DC-motor-like + DOB, fourth order, light
damping, an interval numerator with a zero, open-loop unstable, actuator
saturation, M-SMC, infeasible bounds, a family whose nominal optimum is not
robust) three designs are compared on one figure, the worst case over the
vertex plants and disturbances of the synthesis cost (weighted ITAE) as
:func:`design.simulation.simulate.simulate` + :func:`design.simulation.metrics.compute_metrics`
report it at the study's sample time:

(a) **default** — :func:`design.synthesis.synthesize` with ``SynthesisOptions()``
    (the screened multistart, no certifier: one round);
(b) **best of 8** — the same with ``starts = 8``;
(c) **DE** — ``scipy.optimize.differential_evolution`` over the same bounds
    (narrowed as the synthesis narrows them: the in-layer gain rule of a
    boundary-layer law; seeded, ``popsize`` 10, ``--de-iter`` generations, no
    polish), each generation one batched ``simulate`` call of the whole
    population × plants × disturbances; limit-violating points score ``1e6``,
    and so does a PID result whose continuous loop is not Hurwitz on every
    vertex plant (exact Routh).

Ratio = (a) / min((b), (c)); the goal is ``<= 1.001`` on every family.
Wall times are of one run each on a shared 2-CPU machine.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from design.control.gains import FreeGain  # noqa: E402
from design.control.linear import PID  # noqa: E402
from design.control.sliding import MSMC  # noqa: E402
from design.control.values import DOB  # noqa: E402
from design.plant.interval_plant import IntervalPlant  # noqa: E402
from design.simulation.disturbances import Step  # noqa: E402
from design.synthesis import SynthesisOptions, SynthesisProblem, synthesize  # noqa: E402
from design.synthesis.laws_of import decision_entries  # noqa: E402
from design.synthesis.problem import Limits  # noqa: E402
from design.synthesis.bounds import narrowed_bounds  # noqa: E402
from design.synthesis.screening import _simulated_scores, vertex_stability  # noqa: E402
from readme_block import write_block  # noqa: E402

PENALTY = 1e6


def _pid(hi=50.0, **fixed) -> PID:
    g = {k: fixed.get(k, FreeGain(0, hi)) for k in ("kp", "ki", "kd")}
    return PID(g["kp"], g["ki"], g["kd"], n=100, u_max=fixed.get("u_max"))


def families() -> dict[str, SynthesisProblem]:
    """The suite's problems (10 s or shorter horizons, h = 1 ms, a 0.5 input step disturbance)."""
    step = (("step", Step(0.5, start=2.0)),)
    third = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    kw = dict(disturbances=step, horizon=6.0, sample_time=1e-3)
    motor = IntervalPlant.from_nominal([50], [1, 10.5, 6], 0.2)
    return {
        "second order": SynthesisProblem(IntervalPlant.from_nominal([88.76], [1, 24, 53.25], 0.2), _pid(), **kw),
        "DC-motor-like + DOB": SynthesisProblem(motor, _pid(), dob=DOB.umeno_hori(motor.nominal(), 2, 0.02), **kw),
        "fourth order": SynthesisProblem(IntervalPlant.from_nominal([24], [1, 10, 35, 50, 24], 0.1), _pid(20), **kw),
        "light damping": SynthesisProblem(IntervalPlant.from_nominal([100], [1, 2, 100], 0.1), _pid(20), **kw),
        "numerator zero": SynthesisProblem(IntervalPlant.from_nominal([2, 10], [1, 6, 11, 6], 0.15), _pid(), **kw),
        "open-loop unstable": SynthesisProblem(IntervalPlant.from_nominal([10], [1, 1, -2], 0.1), _pid(), **kw),
        "saturation u_max": SynthesisProblem(third, _pid(u_max=5.0), **kw),
        "M-SMC": SynthesisProblem(third, MSMC((FreeGain("0.1", 50), FreeGain("0.1", 200)), FreeGain(0, 20), "sigmoid",
                                              0.05), **kw),
        "infeasible bounds": SynthesisProblem(third, PID(FreeGain(20, 50), FreeGain(0, 10), 0, n=100), **kw),
        "nominal optimum not robust": SynthesisProblem(
            IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.4), _pid(), limits=Limits(overshoot=10.0), **kw),
    }


def worst_simulated(problem: SynthesisProblem, X: np.ndarray) -> np.ndarray:
    """Worst cost over the runs of each gain vector by one batched simulation (PENALTY where infeasible)."""
    entries = decision_entries(problem.controller)
    cost, ok = _simulated_scores(problem, entries, np.atleast_2d(X), problem.vertex_plants())
    worst = cost.max(axis=1)
    return np.where(np.all(ok, axis=1) & np.isfinite(worst), worst, PENALTY)


@dataclass
class Row:
    name: str
    default: float
    default_s: float
    best8: float
    best8_s: float
    de: float
    de_s: float
    reached: str
    screened: int

    @property
    def ratio(self) -> float:
        ref = min(self.best8, self.de)
        return self.default / ref if ref < PENALTY and self.default < PENALTY else math.nan


def _synth(problem, options) -> tuple[float, float, object]:
    t = time.perf_counter()
    res = synthesize(problem, options=options)
    dt = time.perf_counter() - t
    entries = decision_entries(problem.controller)
    x = np.array([float(res.gains[e.name][e.index]) if e.index is not None else float(res.gains[e.name])
                  for e in entries])
    value = float(worst_simulated(problem, x)[0]) if res.feasible is not False else PENALTY
    return value, dt, res


def _de(problem, iters: int) -> tuple[float, float]:
    from scipy.optimize import differential_evolution

    entries = decision_entries(problem.controller)
    bounds = [(float(e.free.lower), float(e.free.upper)) for e in entries]
    for nb in narrowed_bounds(problem, entries, SynthesisOptions()):  # the same feasible set as the synthesis
        i = [e.name for e in entries].index(nb.field)
        bounds[i] = tuple(nb.effective)
    t = time.perf_counter()
    res = differential_evolution(lambda X: worst_simulated(problem, np.asarray(X).T), bounds, popsize=10,
                                 maxiter=iters, seed=0, polish=False, vectorized=True, updating="deferred", tol=0)
    value = float(res.fun)
    if isinstance(problem.controller, PID) and vertex_stability(problem, entries, np.asarray(res.x))[0] is False:
        value = PENALTY  # a finite cost over the horizon of a loop that is not stable
    return value, time.perf_counter() - t


def run(names, de_iter: int) -> list[Row]:
    rows = []
    for name, problem in families().items():
        if names and name not in names:
            continue
        d, d_s, res = _synth(problem, SynthesisOptions())
        b, b_s, _ = _synth(problem, SynthesisOptions(starts=8))
        de, de_s = _de(problem, de_iter)
        sc = res.screening
        reached = "—" if sc is None else f"{sc.reached_best}/{len(sc.solved)}"
        row = Row(name, d, d_s, b, b_s, de, de_s, reached, 0 if sc is None else sc.points)
        rows.append(row)
        print(f"{name:28s} default {d:.6g} ({d_s:.1f} s, {reached} reached best, {row.screened} screened)  "
              f"best-of-8 {b:.6g} ({b_s:.1f} s)  DE {de:.6g} ({de_s:.1f} s)  ratio {row.ratio:.5f}", flush=True)
    return rows


def table(rows: list[Row], de_iter: int) -> str:
    def f(v):
        return "infeasible" if v >= PENALTY else f"{v:.6g}"
    load = os.getloadavg()
    lines = [f"Measured {time.strftime('%Y-%m-%d')} with `benchmarks/synthesis_suite.py` (load average "
             f"{load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} at the end; DE {de_iter} generations).", "",
             "| family | default worst | default s | starts at best | best of 8 | 8 starts s | DE | DE s | "
             "default / best |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = "—" if math.isnan(r.ratio) else f"{r.ratio:.5f}"
        lines.append(f"| {r.name} | {f(r.default)} | {r.default_s:.1f} | {r.reached} | {f(r.best8)} | "
                     f"{r.best8_s:.1f} | {f(r.de)} | {r.de_s:.1f} | {ratio} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=[])
    ap.add_argument("--de-iter", type=int, default=30)
    ap.add_argument("--write-readme", action="store_true")
    args = ap.parse_args()
    rows = run(args.only, args.de_iter)
    text = table(rows, args.de_iter)
    print(text)
    if args.write_readme:
        start, end = "<!-- synthesis-suite:begin -->", "<!-- synthesis-suite:end -->"
        write_block(HERE / "README.md", start, end, f"{start}\n\n{text}\n\n{end}")


if __name__ == "__main__":
    main()
