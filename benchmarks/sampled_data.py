"""Conservatism of the digital-loop certificate: certified h_max against the scanned stability limit.

For every shipped study and every controller with a linear digital loop:

* ``h_scan`` — the largest sample time for which every vertex plant, every
  generalized Kharitonov segment point and ``SAMPLES`` seeded plants of the
  box have a stable digital loop (``|z| < 1``; a log scan over ``SCAN``,
  refined by bisection). Not a proof: an upper bound of the true limit;
* ``h_cert`` — the largest sample time the sound whole-box test
  (:func:`verify.digital.certify.certify_digital`: clock-dependent Lyapunov
  function, exactly re-checked) certifies, by bisection below ``h_scan``;
* the ratio ``h_cert / h_scan`` (1 = no conservatism; 0 = never certified).

Run by hand (minutes): ``.venv/bin/python benchmarks/sampled_data.py [STUDY.toml ...]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

SAMPLES = 100
SCAN = (1e-5, 0.3)
BISECTIONS = 6


def _short(h: float) -> str:
    return f"{h:.3g}"


def scanned_limit(law, plant, dob, members) -> float | None:
    """Largest h of the scan (then bisection) with every member stable; None if stable over the whole scan."""
    from verify.digital.loop import hybrid_loop, spectral_radius

    stable = lambda h: all(spectral_radius(hybrid_loop(law, n, d, _short(h), dob=dob))[0] < 1 for n, d, _ in members)
    grid = np.geomspace(*SCAN, 30)
    prev = None
    for h in grid:
        if not stable(h):
            if prev is None:
                return 0.0
            lo, hi = prev, h
            for _ in range(BISECTIONS):
                mid = np.sqrt(lo * hi)
                lo, hi = (mid, hi) if stable(mid) else (lo, mid)
            return float(_short(lo))
        prev = h
    return None


def certified_limit(law, plant, dob, top: float) -> float | None:
    """Largest certified h below ``top`` (first certified of top/2, /4, /10, /100, /1000, then bisection)."""
    from verify.digital.certify import certify_digital

    certified = lambda h: certify_digital(plant, law, _short(h), dob=dob, samples=0, seed=0, pieces=(1,)).certified
    for f in (2, 4, 10, 100, 1000):
        if certified(top / f):
            lo, hi = top / f, top
            for _ in range(BISECTIONS):
                mid = np.sqrt(lo * hi)
                lo, hi = (mid, hi) if certified(mid) else (lo, mid)
            return float(_short(lo))
    return None


def main(paths: list[str]) -> None:
    """Print the table for the given studies (default: every shipped example)."""
    from reports.run.verify import _observer
    from reports.study.builder import build_controllers, build_dob
    from reports.study.loader import load_study
    from verify.digital.falsify import digital_members
    from verify.digital.loop import digital_law
    from verify.verdict import NotApplicable

    paths = paths or sorted(str(p) for p in (ROOT / "examples").glob("*.toml"))
    print(f"{'study':28} {'controller':16} {'h_scan [s]':>11} {'h_cert [s]':>11} {'ratio':>6} {'time [s]':>8}")
    for path in paths:
        study = load_study(path)
        plant = study.plant.family
        dob = _observer(build_dob(study))
        for spec, built in zip(study.controllers, build_controllers(study)):
            law = digital_law(built.value, plant, lpf=built.lpf)
            if isinstance(law, NotApplicable):
                print(f"{study.name[:28]:28} {spec.name[:16]:16} {'—':>11} {'—':>11} {'—':>6}  ({law.reason[:50]})")
                continue
            t0 = time.perf_counter()
            d = dob if spec.dob else None
            members = digital_members(plant, samples=SAMPLES, seed=0)
            h_scan = scanned_limit(law, plant, d, members)
            top = SCAN[1] if h_scan is None else h_scan
            h_cert = certified_limit(law, plant, d, top) if top > 0 else None
            ratio = "—" if h_cert is None or not top else f"{h_cert / top:.2f}"
            scan_text = f">{SCAN[1]:g}" if h_scan is None else f"{h_scan:.3g}"
            cert_text = "none" if h_cert is None else f"{h_cert:.3g}"
            print(f"{study.name[:28]:28} {spec.name[:16]:16} {scan_text:>11} {cert_text:>11} {ratio:>6} "
                  f"{time.perf_counter() - t0:8.1f}")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))  # the checkout's packages, not an installed copy
    main(sys.argv[1:])
