"""Time of the stability radius (``verify.robust.radius``) on every linear loop of a study.

For each controller of the study whose loop is linear, prints ρ*, its exact
bracket ``[lower, upper]``, ω* and the time of :func:`stability_radius`
without and with the exact certificate (best of ``--repeat`` runs; the first
call of the process, which imports scipy's optimizer, is not timed).

Run by hand: ``.venv/bin/python benchmarks/radius.py [STUDY.toml] [--repeat N]``
(default: the shipped third-order study).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from design.errors import DobsmcError
from reports.study import load_study
from reports.study.builder import build_study
from verify import closed_loop, disturbance_observer_of, linear_controller
from verify.robust.radius import stability_radius

DEFAULT = Path(__file__).resolve().parents[1] / "examples" / "paper-third-order.toml"


def loops(path: Path):
    values = build_study(load_study(path))
    dob = None if values.dob is None else disturbance_observer_of(values.dob)
    for c in values.controllers:
        if not c.value.is_fixed:
            continue
        try:
            controller = linear_controller(c.value, values.plant, lpf=c.lpf)
        except DobsmcError:          # a sign-switching law: no linear loop
            continue
        yield c.name, closed_loop(values.plant, controller, dob=dob if c.dob else None)


def best(f, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    found = list(loops(args.study))
    stability_radius(found[0][1])                                  # imports scipy.optimize
    total_plain = total_cert = 0.0
    print(f"{'controller':24s} {'deg':>3s} {'rho*':>9s} {'lower':>9s} {'upper':>9s} {'w* rad/s':>9s} "
          f"{'locus ms':>9s} {'+cert ms':>9s}")
    for name, loop in found:
        t_plain, _ = best(lambda: stability_radius(loop), args.repeat)
        t_cert, R = best(lambda: stability_radius(loop, certify=True), args.repeat)
        total_plain += t_plain
        total_cert += t_cert
        print(f"{name:24s} {loop.degree:3d} {R.value:9.5g} {R.lower:9.5g} {R.upper:9.5g} {R.frequency:9.4g} "
              f"{1e3 * t_plain:9.1f} {1e3 * t_cert:9.1f}" + ("" if R.certified_lower else "  (not certified)"))
    print(f"{len(found)} loops: {total_plain:.3f} s without the certificate, {total_cert:.3f} s with it")


if __name__ == "__main__":
    main()
