"""Conservatism of the digital-loop certificate: certified h_max against the smallest refuted h.

For every shipped study and every controller with a linear digital loop,
the product's own search (:func:`reports.run.sample_time.max_sample_time`,
what ``dobsmc verify --max-sample-time`` runs), with more draws, a wider
scan and one more bisection step than the command uses:

* ``h_bad`` — the smallest sample time at which falsification (every vertex
  plant, every generalized Kharitonov segment point and ``SAMPLES`` seeded
  plants of the box) finds a plant whose digital loop is unstable (a log
  scan over ``SCAN``, refined by bisection). Not a proof of stability below
  it: an upper bound of the true limit;
* ``h_cert`` — the largest sample time the sound whole-box test
  (:func:`verify.digital.certify.certify_digital`: clock-dependent Lyapunov
  function, exactly re-checked) certifies, by bisection below ``h_bad``;
* the ratio ``h_cert / h_bad`` (1 = no conservatism; 0 = never certified).

Run by hand (minutes): ``.venv/bin/python benchmarks/sampled_data.py [STUDY.toml ...]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SAMPLES = 100
SCAN = (1e-5, 0.3)
BISECTIONS = 6


def main(paths: list[str]) -> None:
    """Print the table for the given studies (default: every shipped example)."""
    from reports.run.sample_time import max_sample_time
    from reports.run.verify import observer_of
    from reports.study.builder import build_controllers, build_dob
    from reports.study.loader import load_study
    from verify.digital.loop import digital_law
    from verify.verdict import NotApplicable

    paths = paths or sorted(str(p) for p in (ROOT / "examples").glob("*.toml"))
    print(f"{'study':28} {'controller':16} {'h_bad [s]':>11} {'h_cert [s]':>11} {'ratio':>6} {'time [s]':>8}")
    for path in paths:
        study = load_study(path)
        plant = study.plant.family
        dob = observer_of(build_dob(study))
        for spec, built in zip(study.controllers, build_controllers(study)):
            law = digital_law(built.value, plant, lpf=built.lpf)
            if isinstance(law, NotApplicable):
                print(f"{study.name[:28]:28} {spec.name[:16]:16} {'—':>11} {'—':>11} {'—':>6}  ({law.reason[:50]})")
                continue
            t0 = time.perf_counter()
            limit = max_sample_time(built, plant, dob if spec.dob else None, seed=0,
                                    sample_time=study.simulation.sample_time, samples=SAMPLES, scan=SCAN,
                                    bisections=BISECTIONS, pieces=(1,))
            h_bad, h_cert = limit.counterexample_h_min, limit.certified_h_max
            top = SCAN[1] if h_bad is None else h_bad
            ratio = "—" if h_cert is None else f"{h_cert / top:.2f}"
            bad_text = f">{SCAN[1]:g}" if h_bad is None else f"{h_bad:.3g}"
            cert_text = "none" if h_cert is None else f"{h_cert:.3g}"
            print(f"{study.name[:28]:28} {spec.name[:16]:16} {bad_text:>11} {cert_text:>11} {ratio:>6} "
                  f"{time.perf_counter() - t0:8.1f}")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))  # the checkout's packages, not an installed copy
    main(sys.argv[1:])
