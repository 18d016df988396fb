"""The report's figures: the SVG writer's arithmetic, honest axis ranges and marked peaks, the overlays, print sizes.

Expected values are derived by hand (tick steps, page coordinates), from
``results.json`` read as plain JSON (the tables' peak |u|, the IAE that names
the worst vertex plant), from the raw trajectories, and from the page
geometry written in ``report.typ`` (A4, 1.8 cm side margins).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reports.render import svgplot as sp
from reports.render.content import Band, ResponseFigure, ResponseGroup, ResponsePanel, read_trajectories, report_content
from reports.render.content.responses import CLIP_SPANS, control_limits
from reports.render.figures import TICK, WIDTH, figure_svgs, responses_svg
from reports.result.study_result import StudyResult

ROOT = Path(__file__).resolve().parents[2]


# ---- the SVG writer ----

def test_nice_ticks_by_hand():
    # span 10, 4 ticks wanted: raw step 2.5 is itself a nice step
    assert sp.nice_ticks(0, 10, 4) == [0, 2.5, 5, 7.5, 10]
    # span 1.5 / 3 = 0.5: ticks at the multiples of 0.5 inside [-0.3, 1.2]
    assert sp.nice_ticks(-0.3, 1.2, 3) == [0, 0.5, 1.0]
    # span 0.07 / 4 = 0.0175 -> step 0.02
    assert sp.nice_ticks(0.01, 0.08, 4) == pytest.approx([0.02, 0.04, 0.06, 0.08])
    # span 15.5 / 3 = 5.2 -> step 10 leaves only 0 inside: the next smaller step, 5
    assert sp.nice_ticks(-7, 8.5, 3) == [-5, 0, 5]
    assert sp.log_ticks(0.01, 1e4) == [0.01, 0.1, 1, 10, 100, 1000, 1e4]


def test_tick_labels_by_hand():
    # one number of decimals per axis, as its finest step needs
    assert [sp.tick_label(t, [0, 2.5, 5]) for t in (0, 2.5, 5)] == ["0.0", "2.5", "5.0"]
    assert [sp.tick_label(t, [-1, 0, 1]) for t in (-1, 0, 1)] == ["−1", "0", "1"]
    assert sp.tick_label(0.02, [0.02, 0.04]) == "0.02"
    assert sp.decade_label(0.01) == "10⁻²" and sp.decade_label(100) == "100" and sp.decade_label(1e4) == "10⁴"


def test_axes_map_data_to_the_page_by_hand():
    ax = sp.Axes(10, 20, 100, 50, (0, 10), (-1, 1))
    assert float(ax.px(5)) == 60 and float(ax.px(10)) == 110
    assert float(ax.py(1)) == 20 and float(ax.py(-1)) == 70 and float(ax.py(0)) == 45
    assert float(ax.py(7)) == 20  # beyond the range: drawn at the edge
    log = sp.Axes(0, 0, 60, 10, (0.01, 1e4), (0, 1), xlog=True)
    assert float(log.px(1)) == pytest.approx(20)  # 2 of 6 decades
    with pytest.raises(ValueError, match="increasing"):
        sp.Axes(0, 0, 1, 1, (1, 1), (0, 1))


def test_band_is_one_closed_path_through_both_edges():
    ax = sp.Axes(0, 0, 10, 10, (0, 1), (0, 1))
    d = re.search(r' d="([^"]+)"', sp.band(ax, [0, 1], [0, 0.5], [1, 1], color="#000")).group(1)
    # high edge left to right (y = 1 -> page 0), then low edge right to left (0.5 -> 5, 0 -> 10)
    assert d == "M 0 0 L 10 0 10 5 0 10 Z"
    # a level run keeps its ends only
    d = re.search(r' d="([^"]+)"', sp.path(ax, [0, 0.5, 1], [1, 1, 1], color="#000")).group(1)
    assert d == "M 0 0 L 10 0"
    # NaN: a gap, the line starts again after it
    d = re.search(r' d="([^"]+)"', sp.path(ax, [0, 0.25, 0.5, 1], [0, 0.5, np.nan, 1], color="#000")).group(1)
    assert d == "M 0 10 L 2.5 5 M 10 0 L 10 0"


def test_document_has_an_accessible_name_and_point_sizes():
    svg = sp.document("fig-x", 100, 50, "what it shows & why", ["<rect/>"])
    assert svg.startswith('<svg id="fig-x" ') and 'role="img"' in svg and 'aria-labelledby="fig-x-title"' in svg
    assert '<title id="fig-x-title">what it shows &amp; why</title>' in svg
    assert 'width="100pt" height="50pt" viewBox="0 0 100 50"' in svg


def test_distinct_styles_for_twelve_controllers():
    styles = set(zip(sp.PALETTE, sp.DASHES))
    assert len(styles) == 12 and len(set(sp.PALETTE)) == 12


# ---- the clip marker ----

def _band(high: np.ndarray, low: np.ndarray | None = None) -> Band:
    low = np.zeros_like(high) if low is None else low
    mid = (high + low) / 2
    return Band(low, high, mid, low, high)


def test_a_peak_that_would_flatten_the_panel_is_clipped_and_marked():
    t = np.linspace(0, 10, 100)
    high = np.ones(100)
    high[3] = 30.0  # a derivative kick: 30 times the rest of the band
    (lo, hi), marks = control_limits(t, _band(high), peak=30.0)
    # the robust range is [0, 1] (2nd..98th percentile); 30 > 1 + CLIP_SPANS * 1: cut just above 1
    assert 30.0 > 1 + CLIP_SPANS
    # the side not cut keeps a margin of 6 % of the span shown, [0, 1.15]
    assert hi == pytest.approx(1.15) and lo == pytest.approx(-0.06 * 1.15)
    assert len(marks) == 1 and marks[0].clipped and marks[0].value == 30.0 and marks[0].time == t[3]
    assert marks[0].label == "30"


def test_a_full_rate_peak_between_samples_widens_the_axis_and_is_marked():
    t = np.linspace(0, 10, 100)
    high = np.ones(100)
    (lo, hi), marks = control_limits(t, _band(high), peak=1.5)  # the tables' peak, above every plotted sample
    assert hi >= 1.5 and lo <= 0  # not clipped: 1.5 < 1 + CLIP_SPANS * 1
    assert [(m.clipped, m.value, m.label) for m in marks] == [(False, 1.5, "peak 1.5")]
    # equal to the plotted maximum: inside the band, nothing to mark
    assert control_limits(t, _band(high), peak=1.0)[1] == ()
    # a negative extreme keeps its sign
    (lo, _), marks = control_limits(t, _band(np.zeros(100), -np.ones(100)), peak=1.5)
    assert lo <= -1.5 and marks[0].value == -1.5


def test_the_clip_marker_is_drawn_with_its_value():
    t = np.linspace(0, 10, 100)
    high = np.ones(100)
    high[3] = 30.0
    band = _band(high)
    limits, marks = control_limits(t, band, peak=30.0)
    panel = ResponsePanel("control", "control u", band, None, None, limits, marks)
    fig = ResponseFigure("fig-response-a-step", "A", "step", "", t, (panel,), 9, "nominal plant", 2.0,
                         "nominal plant", 8)
    svg = responses_svg(ResponseGroup("fig-responses-step", "step", (fig,), ""))
    assert svg.count('class="clip-mark"') == 1
    assert re.search(r'<text [^>]*class="clip-label">30</text>', svg)
    assert "peak beyond the axis" in svg  # the legend explains the marker


# ---- the default study ----

@pytest.fixture(scope="module")
def study(shipped_result, tmp_path_factory):
    from reports.output.study_files import write_study

    out = tmp_path_factory.mktemp("figures")
    write_study(shipped_result("paper-third-order"), out)
    raw = json.loads((out / "results.json").read_text(encoding="utf-8"))
    result = StudyResult.from_json(raw)
    traj = read_trajectories(out / "trajectories.npz")
    content = report_content(result, trajectories=traj,
                             certificate=json.loads((out / "certificate.json").read_text(encoding="utf-8")))
    return out, raw, traj, content


def test_every_controllers_table_peak_u_is_inside_the_u_axis_or_marked(study):
    _, raw, _, content = study
    table = {(w["controller"], w["disturbance"]): w["peak_u"] for w in raw["simulation"]["worst_case"]}
    figures = {(f.controller, f.disturbance): f for f in content.responses}
    assert set(table) == set(figures)
    clipped = 0
    for key, peak in table.items():
        u = next(p for p in figures[key].panels if p.quantity == "control")
        lo, hi = u.limits
        marked = [m for m in u.marks if m.clipped and abs(m.value) >= peak * (1 - 1e-6)]
        assert max(abs(lo), abs(hi)) >= peak or marked, key
        clipped += bool(marked)
        # everything drawn is inside the axis, but for a side whose extreme is marked
        top = max(float(u.band.high.max()), float(u.band.line_high.max()))
        assert top <= hi or any(m.clipped and m.value >= top for m in u.marks), key
    # the PID's derivative kick (29.3 against a band of about 0..3.5) is cut and marked
    assert clipped >= 1


def test_the_svg_shows_each_marked_peak(study):
    out, _, _, content = study
    html = (out / "report.html").read_text(encoding="utf-8")
    for g in content.response_groups:
        start = html.index(f'<svg id="{g.id}"')
        svg = html[start:html.index("</svg>", start)]
        labels = re.findall(r'class="clip-label">([^<]+)<', svg)
        assert sorted(labels) == sorted(m.label for f in g.figures for p in f.panels for m in p.marks)
        if any(m.clipped for f in g.figures for p in f.panels for m in p.marks):
            assert "u axis is cut" in g.caption
        assert "lumped disturbance" in g.caption and "P − Pn" in g.caption


def test_the_nominal_u_is_a_line(study):
    _, _, traj, content = study
    for f in content.responses:
        u = next(p for p in f.panels if p.quantity == "control")
        assert u.band.line is not None
        i = next(i for i, lab in enumerate(traj.labels)
                 if (lab["controller"], lab["disturbance"], lab["plant"]) == (f.controller, f.disturbance, "nominal"))
        raw = np.asarray(traj.signals["u"][i], dtype=float)
        assert u.band.line.min() >= raw.min() - 1e-5 and u.band.line.max() <= raw.max() + 1e-5


def test_overlay_names_the_worst_vertex_plant_and_every_controller(study):
    out, raw, traj, content = study
    html = (out / "report.html").read_text(encoding="utf-8")
    controllers = [c["name"] for c in raw["verification"]["controllers"]]
    disturbances = [d["name"] for d in raw["study"]["disturbances"]]
    assert [o.id for o in content.overlays] == [f"fig-overlay-{d}" for d in disturbances]
    for o in content.overlays:
        # worst vertex plant: the largest IAE over the controllers, from the full-rate metrics
        iae = {}
        for r in raw["simulation"]["runs"]:
            if r["disturbance"] == o.disturbance and r["plant"] != "nominal":
                iae[r["plant"]] = max(iae.get(r["plant"], 0.0), r["iae"])
        worst = max(iae, key=iae.get)
        assert o.worst_plant == worst and o.worst_iae == pytest.approx(iae[worst])
        assert [p.plant for p in o.panels] == ["nominal", worst] and worst in o.caption
        assert list(o.controllers) == controllers
        start = html.index(f'<svg id="{o.id}"')
        svg = html[start:html.index("</svg>", start)]
        assert f"worst vertex plant {worst}" in svg
        for c in controllers:
            assert f">{c}</text>" in svg.replace("&amp;", "&"), c
        # each line follows its run: the bin means lie within the run's range, close to the raw samples
        for panel in o.panels:
            for c, line in zip(o.controllers, panel.lines):
                i = next(i for i, lab in enumerate(traj.labels)
                         if (lab["controller"], lab["disturbance"], lab["plant"]) == (c, o.disturbance, panel.plant))
                y = np.interp(o.time, traj.time, traj.signals["y"][i])
                assert np.max(np.abs(y - line)) < 0.05
                assert o.limits[0] <= line.min() and line.max() <= o.limits[1]


def test_every_svg_has_an_accessible_name(study):
    out, _, _, _ = study
    html = (out / "report.html").read_text(encoding="utf-8")
    svgs = re.findall(r"<svg [^>]*>\s*<title id=\"([^\"]+)\">([^<]+)</title>", html)
    assert len(svgs) == html.count("<svg ") > 10
    for tid, title in svgs:
        # the title names the figure; a diagram's label also takes its description (``"<title id> <desc id>"``)
        assert re.search(rf'aria-labelledby="(?:[^"]* )?{re.escape(tid)}(?: [^"]*)?"', html) and len(title) > 20


def _column_width_pt() -> float:
    """The PDF's text column [pt]: A4 (210 mm) less both side margins, as ``report.typ`` sets them."""
    typ = (ROOT / "reports/render/templates/report.typ").read_text(encoding="utf-8")
    assert 'paper: "a4"' in typ
    margin_cm = float(re.search(r"margin: \(x: ([\d.]+)cm", typ).group(1))
    return (210 - 2 * 10 * margin_cm) / 25.4 * 72


def test_pdf_figure_text_prints_at_7_pt_or_more(study):
    from reports.render.pdf import pdf_document

    _, _, _, content = study
    svgs = figure_svgs(content)
    document, files = pdf_document(content, svgs)
    blocks = [b for s in document["sections"] for b in s["blocks"] if b["kind"] == "figure"]
    assert {b["file"] for b in blocks} == {f"{k}.svg" for k in svgs}
    column = _column_width_pt()
    typ = (ROOT / "reports/render/templates/report.typ").read_text(encoding="utf-8")
    landscape_cm = float(re.search(r"page\(flipped: true, margin: \(x: ([\d.]+)cm", typ).group(1))
    landscape = (297 - 2 * 10 * landscape_cm) / 25.4 * 72  # A4's long side less the landscape pages' margins
    in_landscape = {b["file"] for s in document["sections"] if s["landscape"] for b in s["blocks"] if "file" in b}
    assert in_landscape == {f"{d.id}.svg" for d in content.diagrams}
    for b in blocks:
        svg = files[b["file"]]
        width = float(re.match(r'<svg [^>]*width="([\d.]+)(?:pt)?"', svg).group(1))
        sizes = [float(x) for x in re.findall(r'font-size="([\d.]+)"', svg)]
        printed = b["width"] / 100 * (landscape if b["file"] in in_landscape else column)
        assert min(sizes) * printed / width >= 7.0, (b["file"], min(sizes), printed, width)
    assert TICK * column / WIDTH >= 7.0


def test_drawing_imports_no_plotting_library():
    # matplotlib's font lookup printed "findfont: Font family ... not found" on every study
    code = ("import sys, reports.render.figures, reports.render.html, reports.render.pdf; "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False" and "findfont" not in out.stderr


def test_a_grid_of_twelve_controllers_fits_a_printed_page(study):
    import dataclasses

    _, _, _, content = study
    g = content.response_groups[0]
    typ = (ROOT / "reports/render/templates/report.typ").read_text(encoding="utf-8")
    top_cm, bottom_cm = (float(x) for x in re.search(r"top: ([\d.]+)cm, bottom: ([\d.]+)cm", typ).groups())
    text_height = (297 - 10 * (top_cm + bottom_cm)) / 25.4 * 72  # A4 less the top and bottom margins [pt]
    for n in (8, 12):
        svg = responses_svg(dataclasses.replace(g, figures=(g.figures * 2)[:n]))
        height = float(re.match(r'<svg [^>]*height="([\d.]+)pt"', svg).group(1))
        # printed at the full column width; a caption of about six lines (70 pt) below it
        assert height * _column_width_pt() / WIDTH + 70 <= text_height, n
        assert svg.count(">time t [s]</text>") == 3
