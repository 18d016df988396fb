"""Speed of the whole-box proof of the digital loop (:func:`verify.digital.subdivision.prove_subdivision`).

For every controller of a study with a linear digital loop: the sub-boxes
proven, the sub-boxes visited, the verdict, the wall time of the search
(building the affine flow included) and its CPU time (the fairer figure on a
loaded machine), the part spent in the SDP that
proposes the forms, and the time of the checker's re-proof of every leaf
(:func:`verify.digital.enclosure.contraction_failure` on the recorded forms,
as ``dobsmc check`` runs it).

The peer, measured in the same run: scipy (``scipy.linalg.expm`` and
``numpy.linalg.eigvals``) computing ``|z|`` of ``J·e^{F h}`` at the 244 plants
the falsification tests (vertices, segment points, 200 draws) — what sampling
costs, which refutes but never proves. The ratio is the proof's wall time over
that sampling's.

Run by hand: ``.venv/bin/python benchmarks/digital_proof.py [STUDY.toml ...] [--h H] [--max-boxes N]``
(default: the shipped third-order and DC-motor studies at their own sample time).
"""

from __future__ import annotations

import argparse
import sys
import time
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ("paper-third-order.toml", "paper-dc-motor.toml")


def main(argv: list[str]) -> None:
    """Print one table per study."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", nargs="*")
    parser.add_argument("--h", default=None, help="sample time [s] (default: the study's)")
    parser.add_argument("--max-boxes", type=int, default=400)
    parser.add_argument("--time-limit", type=float, default=120.0)
    args = parser.parse_args(argv)

    from reports.run.verify import observer_of
    from reports.study.builder import build_controllers, build_dob
    from reports.study.loader import load_study
    from reports.study.schema import BALANCING_SWEEPS
    from verify.digital.enclosure import PRECISION, affine_flow, contraction_failure
    from verify.digital.loop import digital_law
    from verify.verdict import NotApplicable
    from verify.digital.subdivision import prove_subdivision
    from verify.digital.falsify import digital_members
    from verify.digital.loop import hybrid_loop
    import numpy as np
    from scipy.linalg import expm

    def sampled(law, dob_, members):
        """scipy's |z| at every member (the peer)."""
        t = time.perf_counter()
        for num, den, _ in members:
            loop = hybrid_loop(law, num, den, h, dob=dob_)
            F, J = loop.float_matrices()
            np.max(np.abs(np.linalg.eigvals(J @ expm(F * float(h)))))
        return time.perf_counter() - t

    paths = args.studies or [str(ROOT / "reports" / "examples" / name) for name in DEFAULT]
    for path in paths:
        study = load_study(path)
        plant = study.plant.family
        h = Fraction(args.h) if args.h else Fraction(str(study.simulation.sample_time))
        dob = observer_of(build_dob(study))
        print(f"\n{study.name} at h = {float(h):g} s")
        print(f"{'controller':18} {'verdict':>15} {'proven':>6} {'visited':>7} {'time [s]':>8} {'SDP [s]':>7} "
              f"{'cpu [s]':>7} {'check [s]':>9} {'scipy 244 [s]':>13} {'ratio':>6}")
        total = peer_total = 0.0
        members = digital_members(plant, samples=200, seed=study.verification.seed)
        for spec, built in zip(study.controllers, build_controllers(study)):
            law = digital_law(built.value, plant, lpf=built.lpf)
            if isinstance(law, NotApplicable):
                continue
            t0, c0 = time.perf_counter(), time.process_time()
            flow = affine_flow(law, plant, h, dob=dob if spec.dob else None)
            sub = prove_subdivision(flow, plant, max_boxes=args.max_boxes, time_limit=args.time_limit,
                                    balancing_sweeps=BALANCING_SWEEPS)
            seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
            total += seconds
            verdict = "certified" if sub.certified else "counterexample" if sub.counterexample else "not certified"
            t1 = time.perf_counter()
            bad = sum(1 for b in sub.leaves if not b.excluded and
                      contraction_failure(flow, b.lower, b.upper, [[Fraction(x) for x in row] for row in b.form],
                                          precision=PRECISION) is not None)
            check = time.perf_counter() - t1
            flag = "" if not bad else f"  ({bad} leaves FAIL the re-check)"
            peer = sampled(law, dob if spec.dob else None, members)
            peer_total += peer
            print(f"{spec.name[:18]:18} {verdict:>15} {sub.proven:6d} {sub.visited:7d} {seconds:8.2f} "
                  f"{sub.sdp_seconds:7.2f} {cpu:7.2f} {check:9.2f} {peer:13.2f} {seconds / peer:6.1f}{flag}",
                  flush=True)
        print(f"{'total':18} {'':>15} {'':>6} {'':>7} {total:8.2f} {'':>7} {'':>7} {'':>9} {peer_total:13.2f} "
              f"{total / peer_total:6.1f}")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))  # the checkout's packages, not an installed copy
    main(sys.argv[1:])
