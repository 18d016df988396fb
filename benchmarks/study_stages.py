"""Time of each stage of the default study (``dobsmc study`` with no argument), and of the whole command.

In one process, wall and CPU seconds (``time.process_time``, which a busy
machine inflates less than the wall) of: the imports, load, build, the
derivation (cold: sympy and the rendering of its equations; warm: read from
the cache folder), the continuous-time certificates, the digital loop's
(falsification and whole-box proof, with the proof's hints cached from the
first run), simulation with metrics, ``run_study`` as a whole, and the write
with its parts — ``report.html`` (figures and template, ``derivation.json``)
and ``report.pdf``. Then the installed command itself, ``dobsmc study --out
DIR``, in a subprocess: its wall time from outside beside the total and the
imports it reports in ``results.json``, with a cold and a warm cache folder.
The load average and the machine's speed (a Python loop of 10⁷ additions)
before and after are printed: on a busy or slow machine the wall
times are not the code's.

Run by hand, from the checkout with its virtual environment:
``.venv/bin/python benchmarks/study_stages.py [--write-readme]``.
"""

import os
import platform
import sys
import time

T0 = time.perf_counter()
C0 = time.process_time()
from reports.output import study_files  # noqa: E402
from reports.run.derive import derive_sections  # noqa: E402
from reports.run.simulate import simulate_study  # noqa: E402
from reports.run.study import run_study  # noqa: E402
from reports.run.verify import verify_study  # noqa: E402
from reports.study import load_study  # noqa: E402
from reports.study.builder import build_study  # noqa: E402
from reports.study.shipped import resolve_study  # noqa: E402
import reports.render.html, reports.render.pdf  # noqa: E401,E402,F401
IMPORTS = (time.perf_counter() - T0, time.process_time() - C0)

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

HERE = Path(__file__).resolve().parent


def timed(times: dict, key: str, call):
    """``call()``, its wall and CPU seconds recorded under ``key``."""
    t, c = time.perf_counter(), time.process_time()
    value = call()
    times[key] = (time.perf_counter() - t, time.process_time() - c)
    return value


def _derive_and_render(study, values):
    """The derivation as the report needs it: the cached runner when there is one, else sympy and the rendering."""
    try:
        from reports.run.derivation_cache import study_derivation
    except ImportError:
        try:
            from reports.run.derive import study_derivation  # where it lived before
        except ImportError:  # a checkout before the derivation was cached
            from reports.render.content import equations_of
            return equations_of(derive_sections(study, values).sections)
    return study_derivation(study, values)


def in_process() -> dict[str, tuple[float, float]]:
    """Every stage's (wall, CPU) seconds in this process."""
    times = {"imports": IMPORTS}
    study = timed(times, "load", lambda: load_study(resolve_study(None)))
    values = timed(times, "build", lambda: build_study(study))
    timed(times, "derive + equations (cold cache)", lambda: _derive_and_render(study, values))
    timed(times, "derive + equations (warm cache)", lambda: _derive_and_render(study, values))
    timed(times, "certify, continuous-time loop", lambda: verify_study(study, values=values, digital=None))
    timed(times, "certify, both loops (empty cache: shipped hints)", lambda: verify_study(study, values=values))
    timed(times, "certify, both loops (proof hints warm)", lambda: verify_study(study, values=values))
    timed(times, "simulate + metrics", lambda: simulate_study(study, values=values))
    result = timed(times, "run_study (warm caches)", lambda: run_study(study))
    with tempfile.TemporaryDirectory() as tmp:
        final = timed(times, "write_study (every file, both reports)", lambda: study_files.write_study(result, tmp))
    # the reports' own stages as write_study measured them (the PDF is typeset in a thread beside the rest)
    times["  report.html (figures, template)"] = (final.timings.render_html, None)
    times["  report.pdf (a thread, beside the other files)"] = (final.timings.render_pdf, None)
    times["runs simulated"] = (float(len(result.simulation.runs)), None)
    return times


def command(cache: str) -> dict[str, float | None]:
    """``dobsmc study --out DIR`` in a subprocess: its wall time, and the total and imports it reports."""
    exe = Path(sys.executable).with_name("dobsmc")
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        subprocess.run([str(exe), "study", "--out", out], env={**os.environ, "DOBSMC_CACHE": cache},
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        wall = time.perf_counter() - t
        timings = json.loads(Path(out, "results.json").read_text(encoding="utf-8"))["timings"]
    return {"wall": wall, "total": timings.get("total"), "imports": timings.get("imports")}


def machine() -> str:
    model = ""
    try:
        model = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo", encoding="ascii")
                     if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    cpu = f", {model}" if model else ""
    return f"{platform.machine()}, {os.cpu_count()} CPUs{cpu}, Python {platform.python_version()}"


def machine_speed() -> float:
    """Seconds of a pure-Python loop of 10^7 additions (local variables): this machine's speed at the moment,
    which changes by about 1.5x on the shared 2-CPU machines; compare it between runs of this script to scale
    their wall times."""
    t = time.perf_counter()
    total = 0
    for i in range(10 ** 7):
        total += i
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write-readme", action="store_true", help="write the table into benchmarks/README.md")
    args = ap.parse_args()
    load_before = os.getloadavg()
    speed = machine_speed()
    try:  # as the command runs them: BLAS on one thread
        from design.simulation.discretize import single_threaded_blas
    except ImportError:  # an older checkout
        from contextlib import nullcontext as single_threaded_blas
    with tempfile.TemporaryDirectory() as cache, single_threaded_blas():
        os.environ["DOBSMC_CACHE"] = cache
        times = in_process()
    with tempfile.TemporaryDirectory() as cache:
        runs = {"empty cache folder": command(cache), "warm cache": command(cache)}
    load_after = os.getloadavg()
    runs_simulated = int(times.pop("runs simulated")[0])
    rows = [(k, w, c) for k, (w, c) in times.items()]
    for k, w, c in rows:
        print(f"{k:44s} {w:6.2f} s wall " + ("" if c is None else f"{c:6.2f} s CPU"))
    for k, r in runs.items():
        print(f"dobsmc study ({k}): {r['wall']:.2f} s wall; it reports total {r['total']:.2f} s"
              + ("" if r["imports"] is None else f" + {r['imports']:.2f} s before it (interpreter, imports)"))
    load = (f"load average {load_before[0]:.2f} before, {load_after[0]:.2f} after (1 min); Python's 10⁷ additions "
            f"{speed:.2f} s before, {machine_speed():.2f} s after")
    print(load)
    if args.write_readme:
        from readme_block import write_block

        start, end = "<!-- study-stages:begin -->", "<!-- study-stages:end -->"
        lines = [start, "", f"Measured {time.strftime('%Y-%m-%d %H:%M')} with `benchmarks/study_stages.py "
                 f"--write-readme` ({machine()}; {load}).", "",
                 f"| stage (default study, {runs_simulated} runs) | wall [s] | CPU [s] |", "|---|---|---|"]
        lines += [f"| {k.strip() if not k.startswith('  ') else '— ' + k.strip()} | {w:.2f} | "
                  f"{'—' if c is None else format(c, '.2f')} |" for k, w, c in rows]
        lines += ["", "| `dobsmc study` | wall from outside [s] | total it reports [s] | before it: interpreter, "
                  "imports [s] |", "|---|---|---|---|"]
        lines += [f"| {k} | {r['wall']:.2f} | {r['total']:.2f} | "
                  f"{'—' if r['imports'] is None else format(r['imports'], '.2f')} |" for k, r in runs.items()]
        lines += ["", end]
        write_block(HERE / "README.md", start, end, "\n".join(lines))


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    main()
