"""The HTML report: rendered from the saved files alone, self-contained, every section and figure present.

The study is run once (module fixture); the report is then rendered again
from ``results.json``, ``certificate.json``, ``trajectories.npz`` and
``derivation.json`` with every runner patched to fail, so nothing is re-run.
"""

from __future__ import annotations

import json
import re
from fractions import Fraction

import pytest

from reports.render import content as content_mod
from reports.render.content import SECTIONS, PaperPlant, report_content
from reports.render.content.family import _paper_plant
from reports.render.html import html_from_folder
from reports.result.study_result import StudyResult

EXAMPLE = "reports/examples/paper-third-order.toml"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    from reports.output.study_files import write_study
    from reports.run.study import run_study
    from reports.study.loader import load_study

    out = tmp_path_factory.mktemp("study")
    write_study(run_study(load_study(EXAMPLE)), out)
    return out


@pytest.fixture(scope="module")
def saved_html(folder):
    """The report re-rendered from the saved files with every runner made to fail."""
    import reports.run.derive as derive
    import reports.run.simulate as simulate
    import reports.run.study as study
    import reports.run.verify as verify

    mp = pytest.MonkeyPatch()

    def boom(*a, **k):
        raise AssertionError("a runner was called while rendering from saved files")

    for mod, names in ((study, ["run_study"]), (simulate, ["simulate_study"]), (verify, ["verify_study"]),
                       (derive, ["derive_sections"])):
        for n in names:
            mp.setattr(mod, n, boom)
    try:
        return html_from_folder(folder)
    finally:
        mp.undo()


def test_study_writes_report_html(folder):
    text = (folder / "report.html").read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    assert str(folder / "report.html") in results["files"]


def test_renders_from_saved_files_with_every_section(saved_html):
    for sid, title in SECTIONS:
        if sid == "synthesis":  # only when the study leaves gains free (tests/reports/test_synth_cli.py)
            continue
        assert f'<section id="{sid}">' in saved_html, sid
        assert f"<h2>{title}</h2>" in saved_html, title


def test_verdict_table_equals_results_json(folder, saved_html):
    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    table = saved_html[saved_html.index('id="verdict-table"'):]
    table = table[: table.index("</table>")]
    rows = re.findall(r'<tr data-controller="([^"]+)">(.*?)</tr>', table, flags=re.S)
    verdicts = {c["name"]: c["certified"] for c in results["verification"]["controllers"]}
    assert [name for name, _ in rows] == list(verdicts)
    worst = results["simulation"]["worst_case"]
    for name, row in rows:
        cells = dict(re.findall(r'data-key="(\w+)">([^<]*)</td>', row))
        assert ('<td class="yes" data-status="certified">certified</td>' in row) == verdicts[name]
        mine = [w for w in worst if w["controller"] == name]
        for key in ("itae", "iae", "peak_u", "tv_u"):  # worst over disturbances, formatted to 4 digits
            assert cells[key] == content_mod.format_number(max(w[key] for w in mine)), (name, key)
        over = max(w["overshoot"] for w in mine)
        assert cells["overshoot"] == content_mod.format_number(over)
        if any(w["settling_time"] is None for w in mine):
            assert cells["settling_time"] == "—"


def test_best_value_marked_per_column(saved_html):
    table = saved_html[saved_html.index('id="verdict-table"'):]
    table = table[: table.index("</table>")]
    for key in ("itae", "iae", "tv_u", "peak_u"):
        assert re.search(rf'class="num best" data-key="{key}"', table), key


def test_no_external_resources(saved_html):
    # the MathML and SVG namespace declarations are names, not requests
    stripped = re.sub(r'xmlns(:\w+)?="http://www\.w3\.org/[^"]*"', "", saved_html)
    assert not re.search(r'(src|href)\s*=\s*"(https?:)?//', stripped)
    assert "@import" not in stripped
    assert not re.search(r"url\((?!#)", stripped)
    assert "<script" not in stripped and "<link" not in stripped
    assert "http://" not in stripped and "https://" not in stripped


def test_every_figure_is_inline_svg_with_paths(saved_html):
    ids = re.findall(r'<figure id="([^"]+)-figure"', saved_html)
    assert any(i.startswith("fig-responses-") for i in ids)
    assert "fig-dob-frequency" in ids and any(i.startswith("fig-value-set-") for i in ids)
    for fid in ids:
        start = saved_html.index(f'<svg id="{fid}"')
        svg = saved_html[start: saved_html.index("</svg>", start)]
        assert svg.count("<path") > 10, fid
        assert re.search(r'<path[^>]* d="M [\d.]+ [\d.]+ L', svg), fid


def test_ids_unique(saved_html):
    ids = re.findall(r'\sid="([^"]+)"', saved_html)
    assert len(ids) == len(set(ids))


def test_equations_are_mathml(saved_html):
    section = saved_html[saved_html.index('<section id="equations">'):]
    section = section[: section.index("</section>")]
    assert section.count('<math xmlns="http://www.w3.org/1998/Math/MathML"') > 20
    assert "S_DOB" in section and "u_eq" in section and "F1" in section


def test_paper_plants_membership_is_exact(folder):
    # expected values from the paper's printed coefficients and the ±20 % box of 24/(s³+9s²+26s+24):
    # the numerator interval is [19.2, 28.8], so Fig. 20's 18.6 lies below it; Fig. 17's plant is the
    # vertex with every coefficient at a bound
    result = StudyResult.from_json(json.loads((folder / "results.json").read_text(encoding="utf-8")))
    fig17 = _paper_plant("Fig. 17", ("28.8",), ("1.2", "7.2", "20.8", "28.8"), result)
    fig20 = _paper_plant("Fig. 20", ("18.6",), ("1", "9.9", "23.4", "26.6"), result)
    assert isinstance(fig17, PaperPlant) and fig17.in_box and fig17.vertex is not None
    assert not fig20.in_box and fig20.vertex is None
    assert fig20.outside == ("num s⁰: 18.6 < 19.2",)
    lo, hi = Fraction(192, 186), min(Fraction(108, 99), Fraction(288, 266), Fraction(12, 10))
    assert fig20.scaled == f"λ ∈ [{float(lo):.4g}, {float(hi):.4g}]"


def test_value_sets_exclude_the_origin(folder):
    result = StudyResult.from_json(json.loads((folder / "results.json").read_text(encoding="utf-8")))
    cert = json.loads((folder / "certificate.json").read_text(encoding="utf-8"))
    c = report_content(result, certificate=cert)
    certified = {r.controller for r in c.verdicts.rows if r.certified}
    assert {v.controller for v in c.value_sets} >= certified
    for v in c.value_sets:
        assert min(v.distances) > 0, v.controller


def test_block_diagrams_one_per_loop_structure(folder, saved_html):
    # the structures the study holds, from results.json's controllers: outer law × DOB × LPF
    import xml.etree.ElementTree as ET

    results = json.loads((folder / "results.json").read_text(encoding="utf-8"))
    expected = {f"{c['type']}-{'dob' if c['dob'] else 'nodob'}" + ("-lpf" if c["lpf_tau"] is not None else "")
                for c in results["study"]["controllers"]}
    assert len(expected) == 12  # 4 strategies, each with the DOB, without it and with the low-pass filter
    section = saved_html[saved_html.index('<section id="diagrams">'):]
    section = section[: section.index("</section>")]
    ids = re.findall(r'<figure id="fig-diagram-([a-z-]+)-figure"', section)
    assert sorted(ids) == sorted(expected)
    for structure in ids:
        start = section.index(f'<svg id="fig-diagram-{structure}"')
        svg = ET.fromstring(section[start: section.index("</svg>", start) + len("</svg>")])
        assert svg.get("aria-labelledby") == f"fig-diagram-{structure}-title fig-diagram-{structure}-desc"
