"""Time to draw every figure of a saved study (``figure_svgs``), per kind, and their size.

Run by hand on a study's output folder: ``python benchmarks/figures.py DIR``
(``DIR`` from ``dobsmc study --out DIR``; with no argument the default study
is run into a temporary folder first). The numbers vary with the machine's
load, so run it on a quiet machine; nothing here is asserted.
"""

import json
import sys
import tempfile
import time
from pathlib import Path

T0 = time.perf_counter()
from reports.render import figures  # noqa: E402
from reports.render.content import equations_from_json, read_trajectories, report_content  # noqa: E402
from reports.result.study_result import StudyResult  # noqa: E402
IMPORTS = time.perf_counter() - T0


def content_of(folder: Path):
    result = StudyResult.from_json(json.loads((folder / "results.json").read_text(encoding="utf-8")))
    certificate = json.loads((folder / "certificate.json").read_text(encoding="utf-8"))
    equations = equations_from_json(json.loads((folder / "derivation.json").read_text(encoding="utf-8")))
    return report_content(result, trajectories=read_trajectories(folder / "trajectories.npz"),
                          certificate=certificate, equations=equations)


def main(folder: Path) -> None:
    t = time.perf_counter()
    content = content_of(folder)
    rows = [("content model", time.perf_counter() - t, 0)]
    kinds = (("response grids", figures.responses_svg, content.response_groups),
             ("overlays", figures.overlay_svg, content.overlays),
             ("frequency", figures.frequency_svg, () if content.frequency is None else (content.frequency,)),
             ("value sets", figures.value_set_svg, content.value_sets))
    for name, draw, items in kinds:
        t = time.perf_counter()
        size = sum(len(draw(x)) for x in items)
        rows.append((f"{name} ({len(items)})", time.perf_counter() - t, size))
    t = time.perf_counter()
    size = sum(len(s) for s in figures.figure_svgs(content).values())
    rows.append(("figure_svgs (all)", time.perf_counter() - t, size))
    print(f"{'imports':32s} {IMPORTS:7.3f} s")
    for name, seconds, chars in rows:
        print(f"{name:32s} {seconds:7.3f} s" + (f"  {chars / 1e3:8.0f} kB" if chars else ""))


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        from reports import load_study, run_study
        from reports.output.study_files import write_study
        from reports.study.shipped import resolve_study

        with tempfile.TemporaryDirectory() as tmp:
            write_study(run_study(load_study(resolve_study(None))), Path(tmp))
            main(Path(tmp))
