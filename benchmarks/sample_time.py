"""The largest certified sample time against the digital loop's true stability limit.

For every controller with a linear digital loop of the given studies
(default: every shipped example):

* ``certified`` and ``counterexample`` — what ``dobsmc verify
  --max-sample-time`` finds (:func:`reports.run.sample_time.sample_time_limits`
  on the verdicts of ``verify_study(..., digital="certify")``, the command's
  own settings and budget (:func:`reports.run.sample_time.search_seconds` of
  the verdicts' time), or ``--study-seconds S`` for another proof budget);
* ``limit`` — the independent limit of :mod:`benchmarks.stability_limit`
  (a scan over ``h`` with an optimizer of the largest ``|z|`` over the box);
* ``ratio`` — certified / limit (>= 0.8 is the goal for every controller
  stable at its study's ``h``); ``> x`` when the limit lies beyond the scan;
* ``time`` — wall time of the controller's search (the verdict at the study's
  ``h`` not included; the study's total is printed after its rows).

Run by hand (minutes per study; the limit finder dominates):
``.venv/bin/python benchmarks/sample_time.py [--study-seconds S] [STUDY.toml ...]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The independent scan's end [s].
LIMIT_END = 0.3


def _ms(h) -> str:
    return "—" if h is None else f"{float(h) * 1000:.3g}"


def main(argv: list[str]) -> None:
    """Print the table for the given studies."""
    from stability_limit import stability_limit
    from reports.run.sample_time import sample_time_limits, search_seconds
    from reports.run.verify import observer_of, verify_study
    from reports.study.builder import build_dob
    from reports.study.loader import load_study

    parser = argparse.ArgumentParser()
    parser.add_argument("--study-seconds", type=float, default=None,
                        help="proof budget of each study's search (default: the command's, search_seconds)")
    parser.add_argument("--no-limit", action="store_true", help="skip the independent limit (fast)")
    parser.add_argument("studies", nargs="*")
    args = parser.parse_args(argv)
    paths = args.studies or sorted(str(p) for p in (ROOT / "reports" / "examples").glob("*.toml"))
    print(f"{'study':22} {'controller':14} {'at h':>6} {'certified':>9} {'cx':>7} {'limit':>7} {'ratio':>6} "
          f"{'time':>5}   (ms, ms, ms, ms, -, s)")
    for path in paths:
        study = load_study(path)
        plant, h0 = study.plant.family, study.simulation.sample_time
        dob = observer_of(build_dob(study))
        t0 = time.perf_counter()
        rows = verify_study(study, digital="certify")
        t1 = time.perf_counter()
        budget = search_seconds(t1 - t0) if args.study_seconds is None else args.study_seconds
        limits = sample_time_limits(study, rows, seconds=budget)
        t2 = time.perf_counter()
        for r in rows:
            lim = limits.get(r.spec.name)
            if lim is None or r.digital.law is None:
                why = r.digital.reason if r.digital is not None else "not verified"
                print(f"{Path(path).stem[:22]:22} {r.spec.name[:14]:14} ({why[:70]})")
                continue
            true = None if args.no_limit else stability_limit(r.digital.law, plant, dob=dob if r.spec.dob else None,
                                                              start=h0 / 2, end=LIMIT_END)
            if true is None:
                limit_text, ratio = "", ""
            elif true.h_limit is None:
                limit_text = f">{LIMIT_END * 1000:g}"
                ratio = "—" if lim.certified_h_max is None else f"<{lim.certified_h_max / LIMIT_END:.2g}"
            else:
                limit_text = _ms(true.h_limit)
                ratio = "—" if lim.certified_h_max is None else f"{lim.certified_h_max / true.h_limit:.2f}"
            print(f"{Path(path).stem[:22]:22} {r.spec.name[:14]:14} {r.digital.verdict.value[:6]:>6} "
                  f"{_ms(lim.certified_h_max):>9} {_ms(lim.counterexample_h_min):>7} {limit_text:>7} {ratio:>6} "
                  f"{lim.seconds:5.1f}", flush=True)
        print(f"{Path(path).stem}: verdicts at h = {_ms(h0)} ms {t1 - t0:.1f} s, search {t2 - t1:.1f} s", flush=True)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))  # the checkout's packages, not an installed copy
    sys.path.insert(0, str(ROOT / "benchmarks"))  # stability_limit
    main(sys.argv[1:])
