"""The robustness-margins section: its cost in ``dobsmc study``, and dobsmc's worst case over the box against
python-control's margins of sampled box members, side by side in one run.

For every linear controller of the default study (``paper-third-order``):

* dobsmc: :func:`reports.run.robustness.loop_robustness` — the rigorous worst case over the whole box of Ms,
  Mt, gain, phase and disk margins (branch and bound on the generalized Kharitonov segments), the stability
  radius and the display curves; wall seconds.
* python-control: ``control.stability_margins`` and the peak of |S| on a 2,000-point frequency grid
  (``control.frequency_response``) for each of ``SAMPLES`` random box members plus the box's vertices — a
  sampled estimate (never a bound); wall seconds, and how close its worst case gets to dobsmc's.

Then the study itself: ``run_study`` + ``write_study`` of the default study with and without the section
(``with_robustness`` replaced by the identity), each the median of ``REPEATS`` runs with a warm cache folder.
The load average is printed before and after: on a busy machine the wall times are not the code's.

Run by hand from the checkout: ``.venv/bin/python benchmarks/robustness.py``.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time

import numpy as np

SAMPLES = int(os.environ.get("SAMPLES", 200))
REPEATS = int(os.environ.get("REPEATS", 3))


def _loops():
    from reports.run.verify import verify_study
    from reports.study import load_study

    results = verify_study(load_study("paper-third-order"), digital=None)
    return [(r.spec.name, r.certificate.loop) for r in results
            if r.certificate is not None and r.certificate.loop is not None and r.certificate.certified]


def _members(loop, n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    num_lo, num_hi = loop.plant.num.lower_float(), loop.plant.num.upper_float()
    den_lo, den_hi = loop.plant.den.lower_float(), loop.plant.den.upper_float()
    for _ in range(n):
        yield num_lo + rng.random(num_lo.size) * (num_hi - num_lo), den_lo + rng.random(den_lo.size) * (den_hi - den_lo)
    for v in loop.plant.vertices():
        yield v.tf.num.to_float(), v.tf.den.to_float()


def _python_control(loop, omega):
    import control

    F1, F2 = loop.F1.to_float(), loop.F2.to_float()
    worst = {"ms": 0.0, "gm": np.inf, "pm": np.inf}
    for num, den in _members(loop, SAMPLES):
        L = control.tf(np.polymul(F2, num), np.polymul(F1, den))
        gm, pm, *_ = control.stability_margins(L)
        mag = np.abs(1 / (1 + control.frequency_response(L, omega).complex))
        worst["ms"] = max(worst["ms"], float(np.max(mag)))
        worst["gm"] = min(worst["gm"], float(gm) if np.isfinite(gm) else np.inf)
        worst["pm"] = min(worst["pm"], float(pm) if np.isfinite(pm) else np.inf)
    return worst


def _study_wall(with_section: bool) -> float:
    import reports.run.study as study_mod
    import reports.run.verify as verify_mod
    from reports.output.study_files import write_study
    from reports.study import load_study

    original = verify_mod.with_robustness
    if not with_section:
        verify_mod.with_robustness = study_mod.with_robustness = lambda r: r
    try:
        walls = []
        for _ in range(REPEATS):
            with tempfile.TemporaryDirectory() as out:
                t = time.perf_counter()
                write_study(study_mod.run_study(load_study("paper-third-order")), out)
                walls.append(time.perf_counter() - t)
        return statistics.median(walls)
    finally:
        verify_mod.with_robustness = study_mod.with_robustness = original


def main() -> None:
    from reports.run.robustness import loop_robustness

    print(f"load average before: {os.getloadavg()}")
    loops = _loops()
    omega = np.logspace(-2, 5, 2000)
    total_dobsmc = total_control = 0.0
    print(f"{'controller':18} {'dobsmc [s]':>10} {'python-control [s]':>18} {'ratio':>6}  Ms: rigorous / sampled   "
          "GM: rigorous / sampled   PM: rigorous / sampled")
    for name, loop in loops:
        t = time.perf_counter()
        rob = loop_robustness(loop, certified=True)
        t_dobsmc = time.perf_counter() - t
        t = time.perf_counter()
        sampled = _python_control(loop, omega)
        t_control = time.perf_counter() - t
        total_dobsmc += t_dobsmc
        total_control += t_control
        m = rob.margins
        print(f"{name:18} {t_dobsmc:10.3f} {t_control:18.3f} {t_control / t_dobsmc:6.1f}  "
              f"{m.ms.value:.4g} / {sampled['ms']:.4g}   {m.gain_margin.value:.4g} / {sampled['gm']:.4g}   "
              f"{m.phase_margin.value:.4g} / {sampled['pm']:.4g}")
    print(f"{'all':18} {total_dobsmc:10.3f} {total_control:18.3f} {total_control / total_dobsmc:6.1f}  "
          f"(python-control: {SAMPLES} sampled members + vertices per loop, a lower estimate of each worst case)")
    with_section, without = _study_wall(True), _study_wall(False)
    print(f"dobsmc study paper-third-order, warm, median of {REPEATS}: {with_section:.2f} s with the margins "
          f"section, {without:.2f} s without: +{with_section - without:.2f} s")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
