"""The PDF report (reports.render.pdf, Typst): sections, verdict values against results.json, every page
rendered by pdftoppm, hostile study names shown verbatim, rendering from saved files alone.

The verdict table's expected values are recomputed here from ``results.json``
(worst case over every disturbance of ``simulation.worst_case``), not taken
from the content model.
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

pypdf = pytest.importorskip("pypdf")
pytest.importorskip("typst")

from reports.render.content import SECTIONS, format_number, read_trajectories, report_content  # noqa: E402
from reports.render.pdf import compile_document, render_pdf  # noqa: E402
from reports.result.study_result import StudyResult  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "reports" / "examples" / "paper-third-order.toml"
VERDICT_KEYS = ("itae", "iae", "overshoot", "settling_time", "recovery_time", "tv_u", "peak_u")
NEVER_IS_WORST = {"settling_time", "recovery_time"}


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory) -> Path:
    from reports.output.study_files import write_study
    from reports.run.study import run_study
    from reports.study.loader import load_study

    out = tmp_path_factory.mktemp("study")
    write_study(run_study(load_study(str(EXAMPLE))), out)
    return out


def _text(pdf: bytes | Path) -> list[str]:
    reader = pypdf.PdfReader(io.BytesIO(pdf) if isinstance(pdf, bytes) else str(pdf))
    return [page.extract_text() for page in reader.pages]


def _saved_content(out: Path, *, name: str | None = None):
    """The content model from the saved files alone (results.json, certificate.json, trajectories.npz)."""
    result = StudyResult.from_json(json.loads((out / "results.json").read_text(encoding="utf-8")))
    if name is not None:
        result = dataclasses.replace(result, study=dataclasses.replace(result.study, name=name))
    certificate = json.loads((out / "certificate.json").read_text(encoding="utf-8"))
    return report_content(result, trajectories=read_trajectories(out / "trajectories.npz"), certificate=certificate)


def test_study_writes_the_pdf_with_every_section(study_dir):
    pdf = study_dir / "report.pdf"
    assert pdf.read_bytes().startswith(b"%PDF")
    results = json.loads((study_dir / "results.json").read_text(encoding="utf-8"))
    assert str(pdf) in results["files"]
    pages = _text(pdf)
    body = "\n".join(pages[1:])
    titles = dict(SECTIONS)
    for sid in ("verdicts", "family", "diagrams", "equations", "responses", "frequency", "value-sets", "certificate",
                "paper-differences", "metrics", "legend"):
        assert titles[sid] in body, sid
        assert titles[sid] in pages[0], f"{sid} not in the outline"
    assert "1 / " in pages[0] and f"{len(pages)} / {len(pages)}" in pages[-1]  # page numbers


def _expected_worst(results: dict) -> dict[str, list[str]]:
    """Per controller, the verdict table's metric cells recomputed from results.json."""
    acc: dict[str, dict[str, float | None]] = {}
    for w in results["simulation"]["worst_case"]:
        row = acc.setdefault(w["controller"], {})
        for k in VERDICT_KEYS:
            v = w[k]
            if k not in row:
                row[k] = v
            elif k in NEVER_IS_WORST and (row[k] is None or v is None):
                row[k] = None
            elif v is not None:
                row[k] = v if row[k] is None else max(row[k], v)
    return {c: [format_number(row[k]) for k in VERDICT_KEYS] for c, row in acc.items()}


def test_verdict_table_values_equal_results_json(study_dir):
    results = json.loads((study_dir / "results.json").read_text(encoding="utf-8"))
    page = next(p for p in _text(study_dir / "report.pdf")[1:] if "Verdicts" in p)
    lines = page.splitlines()
    expected = _expected_worst(results)
    assert expected
    # a row's wrapped cells (the scope names both loops) are extracted as several lines, the metric
    # cells last: a row is the text from its controller's name to the next row's (or the table's end)
    text = "\n".join(lines)
    table = text.split("peak |u|", 1)[1].replace("-\n", "-")  # a name hyphenated across lines
    names = [c["name"] for c in results["verification"]["controllers"]]
    starts = []
    pos = 0
    for name in names:
        pos = table.index(name.split()[0], pos)
        starts.append(pos)
        pos += 1
    end = table.index(names[0] + " —")  # the reasons below the table start with the first name again
    if "(1) " in table[pos:end]:  # the not-ranked footnotes come first
        end = table.index("(1) ", pos)
    bounds = starts + [end]
    for i, c in enumerate(results["verification"]["controllers"]):
        row = " ".join(table[bounds[i]:bounds[i + 1]].split())
        verdict = "certified" if c["certified"] else "not certified"
        assert verdict in row, (c["name"], row)
        cells = row.split()[-len(VERDICT_KEYS):]
        assert cells == expected[c["name"]], (c["name"], row)


def test_pdftoppm_renders_every_page(study_dir, tmp_path):
    if shutil.which("pdftoppm") is None:
        if os.environ.get("CI"):
            pytest.fail("pdftoppm (poppler-utils) is missing under CI")
        pytest.skip("pdftoppm (poppler-utils) is not installed")
    pdf = study_dir / "report.pdf"
    n = len(pypdf.PdfReader(str(pdf)).pages)
    subprocess.run(["pdftoppm", "-png", "-r", "20", str(pdf), str(tmp_path / "p")], check=True,
                   capture_output=True, timeout=120)
    pngs = sorted(tmp_path.glob("p-*.png"))
    assert len(pngs) == n
    assert all(p.stat().st_size > 200 for p in pngs)


HOSTILE = '#set page(width: 1pt) ] $x$ #"quote" \\ [link]'


def test_hostile_study_name_is_verbatim_and_keeps_the_layout(study_dir):
    plain = _saved_content(study_dir)
    hostile = dataclasses.replace(plain, study_name=HOSTILE, title=f"dobsmc study: {HOSTILE}")
    figures = {}  # the figures do not depend on the name: draw them once
    from reports.render.pdf import figure_svgs
    figures = figure_svgs(plain)
    a, b = render_pdf(plain, figures), render_pdf(hostile, figures)
    ra, rb = pypdf.PdfReader(io.BytesIO(a)), pypdf.PdfReader(io.BytesIO(b))
    assert len(ra.pages) == len(rb.pages)
    assert [tuple(p.mediabox) for p in ra.pages] == [tuple(p.mediabox) for p in rb.pages]
    text = "\n".join(p.extract_text() for p in rb.pages)
    assert HOSTILE in text.replace("\n", " ")


def test_compile_is_deterministic():
    document = {"title": "t", "study": "s ]#", "sections": [
        {"title": "one", "blocks": [{"kind": "paragraph", "text": "$ not math $"},
                                    {"kind": "equations", "rows": [{"label": "Q", "math": "(1)/(s + 1)", "text": ""}]},
                                    {"kind": "table", "header": ["a", "b"], "rows": [["1", "2"]]}]}]}
    first, second = compile_document(document), compile_document(document)
    assert first == second
    assert "$ not math $" in _text(first)[1]


def test_unknown_block_kind_is_refused():
    with pytest.raises(ValueError, match="kind"):
        compile_document({"title": "t", "study": "s", "sections": [{"title": "x", "blocks": [{"kind": "raw-typst"}]}]})


def test_renders_from_saved_files_without_running(study_dir, monkeypatch):
    import reports.run.simulate
    import reports.run.study
    import reports.run.verify

    def refuse(*args, **kwargs):
        raise AssertionError("the report must render from the saved files alone")
    monkeypatch.setattr(reports.run.study, "run_study", refuse)
    monkeypatch.setattr(reports.run.simulate, "simulate_study", refuse)
    monkeypatch.setattr(reports.run.verify, "verify_study", refuse)
    pdf = render_pdf(_saved_content(study_dir))
    pages = _text(pdf)
    assert any("Time responses" in p for p in pages)
    assert len(pages) > 5


def test_no_page_holds_a_section_heading_alone(study_dir):
    # a heading whose first table does not fit below it used to end a page on its own (the worst-case table
    # filled a page); every page holds more than its running header, a heading and its number
    pages = _text(study_dir / "report.pdf")
    titles = set(dict(SECTIONS).values())
    for number, text in enumerate(pages[1:], start=2):
        words = [line.strip() for line in text.splitlines() if line.strip()]
        body = [w for w in words if w not in ("dobsmc study report", f"{number} / {len(pages)}")
                and not w.startswith(("third-order", "DC motor", "second-order", "SMC motor"))]
        assert not (len(body) <= 1 and any(t in " ".join(body) for t in titles)), f"page {number}: {body}"


def test_every_figure_prints_its_smallest_text_at_7_pt_or_more():
    from reports.render.figures import TICK, WIDTH
    from reports.render.pdf import FIGURE_WIDTHS, TEXT_WIDTH

    assert abs(TEXT_WIDTH - (21.0 - 2 * 1.8) / 2.54 * 72) < 1  # A4 less the template's 1.8 cm margins [pt]
    for kind, percent in FIGURE_WIDTHS.items():
        assert TICK * percent / 100 * TEXT_WIDTH / WIDTH >= 7, kind
