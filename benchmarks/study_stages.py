"""Time of each stage of the default study (``dobsmc study`` with no argument).

Stages: imports, load, build, derive (cold and warm), certify, simulate with
metrics, render HTML (figures and template), render PDF, and the whole write.
A one-process run; the numbers vary with the machine's load, so run it on a
quiet machine.

Run by hand: ``python benchmarks/study_stages.py [OUT_DIR]`` (with dobsmc
installed, or ``PYTHONPATH=.`` from the repository root).
"""

import sys
import tempfile
import time

T0 = time.perf_counter()
from reports.output import study_files  # noqa: E402
from reports.run.derive import derive_sections  # noqa: E402
from reports.run.simulate import simulate_study  # noqa: E402
from reports.run.study import run_study  # noqa: E402
from reports.run.verify import verify_study  # noqa: E402
from reports.study import load_study  # noqa: E402
from reports.study.builder import build_study  # noqa: E402
from reports.study.shipped import resolve_study  # noqa: E402
import reports.render.html, reports.render.pdf  # noqa: E401,E402,F401
IMPORTS = time.perf_counter() - T0


def timed(times: dict, key: str, call):
    t = time.perf_counter()
    value = call()
    times[key] = time.perf_counter() - t
    return value


def stage_timer(times: dict, key: str, function):
    """``function`` wrapped so that its wall time is recorded under ``key``."""
    def wrapped(*args, **kwargs):
        return timed(times, key, lambda: function(*args, **kwargs))
    return wrapped


def main(out: str | None = None) -> dict[str, float]:
    times = {"imports": IMPORTS}
    study = timed(times, "load", lambda: load_study(resolve_study(None)))
    values = timed(times, "build", lambda: build_study(study))
    timed(times, "derive (cold)", lambda: derive_sections(study))
    timed(times, "derive (warm)", lambda: derive_sections(study))
    timed(times, "certify", lambda: verify_study(study, values=values))
    timed(times, "simulate + metrics", lambda: simulate_study(study, values=values))
    result = timed(times, "run_study (certify, simulate, metrics)", lambda: run_study(study))
    study_files.write_report_html = stage_timer(times, "render HTML (figures, template)", study_files.write_report_html)
    study_files.write_report_pdf = stage_timer(times, "render PDF", study_files.write_report_pdf)
    with tempfile.TemporaryDirectory() as tmp:
        timed(times, "write_study (every file, reports)", lambda: study_files.write_study(result, out or tmp))
    for key, seconds in times.items():
        print(f"{key:42s} {seconds:6.2f} s")
    return times


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
