"""The reports' tables, formulas, titles and verdict colours, checked on what a reader gets.

- every ``<table>`` of the HTML report (rendered, and every table the template
  can render) has a ``<caption>`` first and every ``<th>`` a ``scope``;
- in Chromium at 800 and 1200 px wide, no equation's note runs past the window
  and every formula either fits its box or scrolls with a cue (edge shadows);
  in a narrow window the formulas are scaled down;
- the PDF's title (metadata and cover) is the study's name, and its verdict
  words are printed in the HTML's colours.

The report comes from one run of the shipped ``paper-smc-motor`` study.
"""

from __future__ import annotations

import io
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TEMPLATE = ROOT / "reports" / "render" / "templates" / "report.html.j2"
# the HTML's colours (report.html.j2 :root): --ok, --bad, --partial
COLOURS = {"ok": (0x1A, 0x7F, 0x37), "bad": (0xCF, 0x22, 0x2E), "partial": (0x9A, 0x67, 0x00)}


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory) -> Path:
    from reports import load_study, run_study, write_study

    out = tmp_path_factory.mktemp("study")
    write_study(run_study(load_study("paper-smc-motor")), out)
    return out


class _Tables(HTMLParser):
    """Per ``<table>``: whether its first child element is a ``<caption>`` with text; every ``<th>``'s scope."""

    def __init__(self):
        super().__init__()
        self.tables: list[dict] = []
        self.scopes: list[str | None] = []
        self._open: list[dict] = []
        self._in_caption = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if self._open and self._open[-1]["first"] is None:
            self._open[-1]["first"] = tag
        if tag == "table":
            self._open.append({"id": attrs.get("id") or attrs.get("class"), "first": None, "caption": ""})
            self.tables.append(self._open[-1])
        elif tag == "caption":
            self._in_caption = True
        elif tag == "th":
            self.scopes.append(attrs.get("scope"))

    def handle_endtag(self, tag):
        if tag == "table" and self._open:
            self._open.pop()
        elif tag == "caption":
            self._in_caption = False

    def handle_data(self, data):
        if self._in_caption and self._open:
            self._open[-1]["caption"] += data


def _tables(html: str) -> _Tables:
    parser = _Tables()
    parser.feed(re.sub(r"<svg.*?</svg>", "", html, flags=re.S))  # figures hold no tables
    return parser


def test_every_rendered_table_has_a_caption_and_every_header_a_scope(study_dir):
    parsed = _tables((study_dir / "report.html").read_text(encoding="utf-8"))
    assert len(parsed.tables) >= 8
    missing = [t["id"] for t in parsed.tables if t["first"] != "caption" or not t["caption"].strip()]
    assert missing == []
    assert parsed.scopes and set(parsed.scopes) <= {"col", "row"}


def test_every_table_the_template_can_render_has_a_caption_and_scoped_headers():
    """Also the tables this study does not render (synthesis, sample times): checked in the template's source."""
    source = TEMPLATE.read_text(encoding="utf-8")
    tables = re.findall(r"<table[^>]*>(.{0,9})", source)
    assert len(tables) >= 14 and all(after.startswith("<caption") for after in tables)
    assert re.findall(r"<th(?![a-z])(?![^>]*\bscope=\"(?:col|row)\")[^>]*>", source) == []


# -- the HTML in a browser ---------------------------------------------------------------------------

_LAYOUT = """() => ({
    window: document.documentElement.clientWidth,
    page: document.documentElement.scrollWidth,
    notes: [...document.querySelectorAll('table.eq td.muted')].filter(n => n.textContent.trim())
        .map(n => { const r = n.getBoundingClientRect(), box = n.closest('.scroll').getBoundingClientRect();
                    return {text: n.textContent.trim().slice(0, 40), right: r.right, left: r.left, width: r.width,
                            box: box.right}; }),
    formulas: [...document.querySelectorAll('table.eq div.m')].filter(b => b.querySelector('math'))
        .map(b => ({label: b.closest('tr').querySelector('.label').textContent,
                    fits: b.scrollWidth <= b.clientWidth + 1,
                    marked: getComputedStyle(b).overflowX === 'auto'
                            && getComputedStyle(b).backgroundImage.includes('gradient')
                            && getComputedStyle(b).backgroundAttachment.includes('local'),
                    size: parseFloat(getComputedStyle(b.querySelector('math')).fontSize)})),
})"""


def _layout(browser, study_dir: Path, width: int) -> dict:
    context = browser.new_context(viewport={"width": width, "height": 900}, device_scale_factor=1)
    try:
        page = context.new_page()
        page.goto((study_dir / "report.html").resolve().as_uri(), wait_until="load", timeout=30_000)
        return page.evaluate(_LAYOUT)
    finally:
        context.close()


@pytest.mark.parametrize("width", [800, 1200])
def test_equation_notes_stay_in_the_window_and_wide_formulas_are_scaled_or_marked(browser, study_dir, width):
    layout = _layout(browser, study_dir, width)
    assert layout["notes"], "no equation notes rendered"
    # every note is laid out inside the window and inside its table's box, wide enough to read
    cut = [n for n in layout["notes"] if n["right"] > min(layout["window"], n["box"]) + 1 or n["width"] < 100]
    assert cut == []
    assert layout["page"] <= layout["window"]
    # a formula that does not fit scrolls with a cue (edge shadows), never silently cut
    assert [f for f in layout["formulas"] if not f["fits"] and not f["marked"]] == []


def test_a_formula_too_wide_for_a_narrow_window_is_scaled_down_to_fit_or_marked(browser, study_dir):
    wide, narrow = _layout(browser, study_dir, 1200), _layout(browser, study_dir, 480)
    base = max(f["size"] for f in wide["formulas"])
    assert all(f["size"] == base for f in wide["formulas"])  # at 1200 px this study's formulas fit unscaled
    scaled = [f for f in narrow["formulas"] if f["size"] < base]
    assert scaled, "no formula scaled at 480 px"
    assert all(f["size"] >= 0.6 * base - 0.05 for f in narrow["formulas"])  # never below 60 %
    assert [f for f in narrow["formulas"] if not f["fits"] and not f["marked"]] == []


# -- the PDF ----------------------------------------------------------------------------------------

def test_the_pdf_is_titled_with_the_study_name(study_dir):
    pypdf = pytest.importorskip("pypdf")
    name = json.loads((study_dir / "results.json").read_text(encoding="utf-8"))["study"]["name"]
    reader = pypdf.PdfReader(str(study_dir / "report.pdf"))
    assert reader.metadata.title == name
    cover = reader.pages[0].extract_text()
    assert cover.lstrip().startswith(name) and "paper-smc-motor" in cover


def _fill_colours(pdf: bytes) -> set[tuple[int, int, int]]:
    """The RGB fill colours (0–255) a PDF's pages set (``r g b sc`` / ``rg``)."""
    pypdf = pytest.importorskip("pypdf")
    found = set()
    for page in pypdf.PdfReader(io.BytesIO(pdf)).pages:
        data = page.get_contents().get_data().decode("latin-1")
        for r, g, b in re.findall(r"([\d.]+) ([\d.]+) ([\d.]+) (?:sc|scn|rg)\b", data):
            found.add(tuple(round(float(x) * 255) for x in (r, g, b)))
    return found


def test_verdict_words_are_printed_in_the_html_colours():
    pytest.importorskip("typst")
    from reports.render.pdf import compile_document

    rows = [["A", {"text": "certified", "tone": "ok"}], ["B", {"text": "counterexample", "tone": "bad"}],
            ["C", {"text": "continuous-time loop only", "tone": "partial"}]]
    document = {"title": "t", "study": "s", "sections": [
        {"title": "one", "blocks": [{"kind": "table", "header": ["controller", "verdict"], "rows": rows}]}]}
    assert set(COLOURS.values()) <= _fill_colours(compile_document(document, {}))
    plain = {**document, "sections": [{"title": "one", "blocks": [
        {"kind": "table", "header": ["controller", "verdict"], "rows": [["A", "certified"]]}]}]}
    assert not set(COLOURS.values()) & _fill_colours(compile_document(plain, {}))


def test_each_verdict_cell_takes_its_tone_from_the_status_in_results_json(study_dir):
    from reports.render.content import read_trajectories, report_content
    from reports.render.pdf import pdf_document
    from reports.result.study_result import StudyResult

    data = json.loads((study_dir / "results.json").read_text(encoding="utf-8"))
    content = report_content(StudyResult.from_json(data),
                             trajectories=read_trajectories(study_dir / "trajectories.npz"),
                             certificate=json.loads((study_dir / "certificate.json").read_text(encoding="utf-8")))
    document, _ = pdf_document(content, figures={f: "<svg xmlns='http://www.w3.org/2000/svg'/>"
                                                 for f in _figure_ids(content)})
    table = next(b for b in document["sections"][0]["blocks"] if b["kind"] == "table")
    tones = [next(c["tone"] for c in row if isinstance(c, dict) and "tone" in c) for row in table["rows"]]
    expected = [{"certified": "ok", "continuous_only": "partial"}.get(c["status"], "bad")
                for c in data["verification"]["controllers"]]
    assert expected and tones == expected


def _figure_ids(content) -> list[str]:
    ids = [g.id for g in content.response_groups] + [f.id for f in content.value_sets] + [f.id for f in content.overlays]
    ids += [d.id for d in content.diagrams]
    return ids + ([content.frequency.id] if content.frequency is not None else [])
