"""The HTML report in a real browser: headless Chromium, driven by Playwright.

The report must open offline and look right, which no parser can tell. Each
page is loaded once in Debian's ``chromium`` (Playwright's driver with
``executable_path``; ``playwright install`` is never needed) and inspected:

- **console**: no console message of type ``error`` and no uncaught page error;
- **network**: no request of any kind besides the report file itself (``data:``
  URLs are part of the file); every other request is recorded and aborted,
  and the host resolver maps every name to nothing, so a test run never
  reaches the network;
- **figures**: every inline ``<svg>`` outside another one is displayed and its
  screenshot is not a single colour; figure ids are unique;
- **equations**: every ``<math>`` is a MathML element laid out as math with a
  non-zero box;
- **links**: every in-page link ``href="#id"`` names an element of the page;
- **overflow**: nothing makes the page wider than the 1280 px window (a
  table or equation running off the side).

The harness is proved on small self-made pages first: one clean page passes
every check, and for every check a page with the fault it is there to catch
fails it. The real report comes from one run of ``dobsmc study`` on the
shipped third-order study per test session.

Under CI (``CI=true``) a missing Chromium or Playwright is a failure, never a
skip: ``.ci/run`` installs Chromium.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "examples" / "paper-third-order.toml"
WIDTH = 1280
CHECKS = ("console", "network", "figures", "equations", "links", "overflow")


@dataclass(frozen=True)
class Figure:
    """One top-level inline SVG as displayed: its id, box (CSS px) and screenshot colours."""

    id: str | None
    width: float
    height: float
    colours: int      # distinct colours in its screenshot (0: not displayed)
    ink: float        # share of pixels not of the most frequent colour


@dataclass(frozen=True)
class Loaded:
    """What one page load showed: messages, requests, figures, equations, links."""

    url: str
    console_errors: tuple[str, ...]
    page_errors: tuple[str, ...]
    requests: tuple[str, ...]
    figures: tuple[Figure, ...]
    equations: tuple[dict, ...]
    broken_links: tuple[str, ...]
    sections: tuple[str, ...]     # ids of the <section> elements, in page order
    page_width: float             # the document's scroll width; the window is 1280 px wide

    def problems(self) -> dict[str, list[str]]:
        """Per check (:data:`CHECKS`), what is wrong; empty lists when the page passes."""
        ids = [f.id for f in self.figures if f.id]
        figures = [f"<svg id={f.id!r}> {f.width:.0f}x{f.height:.0f} px, {f.colours} colour(s): "
                   + ("not displayed" if f.colours == 0 else "blank")
                   for f in self.figures if f.colours < 2]
        figures += [f"figure id {i!r} used {ids.count(i)} times" for i in sorted(set(ids)) if ids.count(i) > 1]
        equations = [f"<math> #{e['index']} ({e['text'][:40]!r}): "
                     + (f"not a MathML element (display {e['display']!r})" if not e["mathml"]
                        else f"box {e['width']:.1f}x{e['height']:.1f} px")
                     for e in self.equations
                     if not e["mathml"] or "math" not in e["display"] or e["width"] <= 0 or e["height"] <= 0]
        return {
            "console": [f"console error: {m}" for m in self.console_errors]
                       + [f"page error: {m}" for m in self.page_errors],
            "network": [f"request: {u}" for u in self.requests],
            "figures": figures,
            "equations": equations,
            "links": [f"link to missing id: {h}" for h in self.broken_links],
            "overflow": [f"page {self.page_width:.0f} px wide in a {WIDTH} px window"]
                        if self.page_width > WIDTH else [],
        }


_FIGURES = """() => [...document.querySelectorAll('svg:not(svg svg)')].map(svg => {
    const r = svg.getBoundingClientRect();
    return {id: svg.getAttribute('id'), x: r.left + window.scrollX, y: r.top + window.scrollY,
            width: r.width, height: r.height};
})"""

_EQUATIONS = """() => [...document.querySelectorAll('math')].map((m, index) => {
    const r = m.getBoundingClientRect();
    return {index, mathml: m instanceof MathMLElement, display: getComputedStyle(m).display,
            width: r.width, height: r.height, text: m.textContent.trim()};
})"""

_BROKEN_LINKS = """() => [...document.querySelectorAll('a[href^="#"]')]
    .map(a => a.getAttribute('href'))
    .filter(h => h.length > 1 && !document.getElementById(decodeURIComponent(h.slice(1))))"""


def _image(png: bytes):
    from PIL import Image

    with Image.open(io.BytesIO(png)) as image:
        return image.convert("RGB")


def _colours(image, box: dict) -> tuple[int, float]:
    """Distinct colours in ``box`` (page CSS px) of a full-page screenshot, and the share not of the commonest."""
    if box["width"] < 1 or box["height"] < 1:
        return 0, 0.0
    region = image.crop((round(box["x"]), round(box["y"]),
                         round(box["x"] + box["width"]), round(box["y"] + box["height"])))
    counts = region.getcolors(region.width * region.height) or []
    total = sum(n for n, _ in counts)
    top = max((n for n, _ in counts), default=0)
    return len(counts), (1 - top / total) if total else 0.0


def load(browser, path: Path) -> Loaded:
    """Open ``path`` in a fresh browser context and record everything :meth:`Loaded.problems` checks."""
    url = path.resolve().as_uri()
    console, page_errors, requests = [], [], []
    context = browser.new_context(viewport={"width": WIDTH, "height": 900}, device_scale_factor=1,
                                  service_workers="block")
    try:
        # Abort whatever is not the file itself (file: URLs are not routed; they are recorded below).
        context.route("**/*", lambda route: route.abort() if route.request.url != url else route.continue_())
        page = context.new_page()
        page.on("console", lambda m: console.append(f"{m.text} ({m.location.get('url', '')}"
                                                    f":{m.location.get('lineNumber', '')})")
                if m.type == "error" else None)
        page.on("pageerror", lambda e: page_errors.append(str(e)))
        page.on("request", lambda r: requests.append(r.url)
                if r.url != url and not r.url.startswith("data:") else None)
        page.on("websocket", lambda ws: requests.append(ws.url))
        page.goto(url, wait_until="load", timeout=30_000)
        page.wait_for_load_state("networkidle", timeout=10_000)
        page.evaluate("() => document.fonts.ready.then(() => null)")
        boxes = page.evaluate(_FIGURES)
        # One full-page screenshot, cropped per figure (one screenshot per figure is ten times slower).
        shot = _image(page.screenshot(full_page=True, animations="disabled", timeout=30_000)) if boxes else None
        figures = [Figure(b["id"], b["width"], b["height"], *_colours(shot, b)) for b in boxes]
        equations = page.evaluate(_EQUATIONS)
        broken = page.evaluate(_BROKEN_LINKS)
        sections = page.evaluate("() => [...document.querySelectorAll('section')].map(s => s.id)")
        page_width = page.evaluate("() => document.documentElement.scrollWidth")
    finally:
        context.close()
    return Loaded(url, tuple(console), tuple(page_errors), tuple(requests), tuple(figures),
                  tuple(equations), tuple(broken), tuple(sections), page_width)


# -- the harness, on self-made pages -------------------------------------------------------------

_FIGURE = ('<svg id="{id}" xmlns="http://www.w3.org/2000/svg" width="240" height="120" viewBox="0 0 240 120">'
           '<rect width="240" height="120" fill="#fff"/>'
           '<polyline points="0,110 60,40 120,70 240,10" fill="none" stroke="#1f77b4" stroke-width="2"/></svg>')
_EQUATION = ('<math display="block"><mi>T</mi><mo>=</mo><mfrac><mrow><mi>P</mi><mi>C</mi></mrow>'
             '<mrow><mn>1</mn><mo>+</mo><mi>P</mi><mi>C</mi></mrow></mfrac></math>')
_CLEAN = ('<section id="plant"><h2>Plant</h2>' + _FIGURE.format(id="fig-envelope") + _EQUATION
          + '<p><a href="#plant">plant</a></p></section>')

# check -> fault -> (HTML added to the clean page, a fragment of the problem it must report)
FAULTS = {
    "console": {
        "console.error": ('<script>console.error("deliberate console error")</script>',
                          "console error: deliberate console error"),
        "uncaught exception": ('<script>throw new Error("deliberate page error")</script>',
                               "page error: deliberate page error"),
    },
    "network": {
        "external image": ('<img src="http://example.com/logo.png" alt="">', "http://example.com/logo.png"),
        "relative stylesheet": ('<link rel="stylesheet" href="style.css">', "/style.css"),
        "font in CSS": ('<style>@font-face{font-family:x;src:url(https://fonts.example.com/x.woff2)}'
                        'body{font-family:x}</style>', "https://fonts.example.com/x.woff2"),
        "fetch from a script": ('<script>fetch("https://example.com/data.json").catch(() => {})</script>',
                                "https://example.com/data.json"),
    },
    "figures": {
        "blank figure": ('<svg id="fig-blank" width="240" height="120"><rect width="240" height="120" '
                         'fill="#fff"/></svg>', "<svg id='fig-blank'> 240x120 px, 1 colour(s): blank"),
        "hidden figure": ('<div style="display:none">' + _FIGURE.format(id="fig-hidden") + '</div>',
                          "<svg id='fig-hidden'> 0x0 px, 0 colour(s): not displayed"),
        "duplicate id": (_FIGURE.format(id="fig-envelope"), "figure id 'fig-envelope' used 2 times"),
    },
    "equations": {
        "hidden equation": ('<div style="display:none"><math><mi>x</mi></math></div>', "box 0.0x0.0 px"),
    },
    "links": {
        "link to a missing section": ('<a href="#synthesis">synthesis</a>', "link to missing id: #synthesis"),
    },
    "overflow": {
        "wide table": ('<table><tr><td style="min-width:3000px">wide</td></tr></table>', "px wide in a 1280 px window"),
    },
}


def _page(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "page.html"
    path.write_text(f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>t</title></head>'
                    f'<body>{body}</body></html>', encoding="utf-8")
    return path


def test_a_clean_page_passes_every_check(browser, tmp_path):
    loaded = load(browser, _page(tmp_path, _CLEAN))
    assert loaded.problems() == {check: [] for check in CHECKS}
    assert [f.id for f in loaded.figures] == ["fig-envelope"] and loaded.figures[0].ink > 0.005
    assert len(loaded.equations) == 1


@pytest.mark.parametrize(("check", "fault"), [(c, name) for c, faults in FAULTS.items() for name in faults])
def test_each_check_catches_its_fault(browser, tmp_path, check, fault):
    html, expected = FAULTS[check][fault]
    problems = load(browser, _page(tmp_path, _CLEAN + html)).problems()
    assert any(expected in p for p in problems[check]), f"the {check} check missed {fault}: {problems}"


# -- the real report -----------------------------------------------------------------------------

@pytest.fixture(scope="session")
def report(browser, tmp_path_factory) -> Loaded:
    """The third-order study's ``report.html`` from ``dobsmc study`` (in-process), written and loaded once."""
    from typer.testing import CliRunner

    from reports.cli import app

    out = tmp_path_factory.mktemp("study")
    result = CliRunner().invoke(app, ["study", str(STUDY), "--no-digital-proof", "--out", str(out)])
    assert result.exit_code in (0, 1), result.output    # 1: a controller not certified
    path = out / "report.html"
    assert path.is_file(), f"dobsmc study wrote no report.html; it wrote {sorted(p.name for p in out.iterdir())}"
    return load(browser, path)


@pytest.mark.parametrize("check", CHECKS)
def test_report(report, check):
    assert report.problems()[check] == []


def test_report_has_figures_and_equations(report):
    assert len(report.figures) >= 3, [f.id for f in report.figures]
    assert all(f.id for f in report.figures), "every figure has a stable id"
    assert report.equations, "the derived equations are MathML"


def test_report_sections_have_the_stable_ids_verdicts_first(report):
    from reports.render.content import SECTIONS

    ids = [i for i, _ in SECTIONS]
    assert report.sections and report.sections[0] == "verdicts"
    assert set(report.sections) <= set(ids), "every section has an id of reports.render.content.SECTIONS"
    assert list(report.sections) == sorted(report.sections, key=ids.index), "in the order of SECTIONS"
