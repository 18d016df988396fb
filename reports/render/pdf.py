"""The PDF report, typeset with Typst: :func:`render_pdf` (content model → PDF bytes).

Renders only. The data are the renderer-neutral content model of
:mod:`reports.render.content` (computed from the :class:`StudyResult` alone);
:func:`pdf_document` turns it into a plain JSON *document* — a title, and
sections of blocks (``paragraph``, ``list``, ``table``, ``equations``,
``figure``, ``code``, ``heading``, ``note``) — and :func:`compile_document`
typesets that with the template ``templates/report.typ``.

How data reach Typst, safely: the document is written as
``document.json`` into a temporary compile root, beside the template and the
figures (SVG files, the same :mod:`reports.render.figures` draws for the
HTML report); the template reads it with ``json(...)`` and inserts every text
as a Typst *string*, which Typst shows verbatim — a study name holding
``#set page(width: 1pt)``, ``]`` or ``$`` cannot change the markup. The only
values the template evaluates are the ``math`` fields, written by
:func:`reports.render.typst_math.typst_math` (numbers, operators, letters and
escaped strings only).

The compile is offline and deterministic: Typst's embedded fonts only
(system fonts ignored; Libertinus Serif, New Computer Modern Math, DejaVu
Sans Mono), no package imports, no date in the PDF — the same content gives
the same bytes.
"""

from __future__ import annotations

import json
import tempfile
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

__all__ = ["TEMPLATE", "compile_document", "render_pdf", "pdf_document", "figure_svgs"]

#: The Typst template, a resource of the ``reports`` package.
TEMPLATE = "render/templates/report.typ"

_BLOCK_KINDS = frozenset({"heading", "paragraph", "note", "list", "terms", "code", "table", "equations", "figure",
                          "figures"})


def _check_document(document: Mapping[str, Any], figures: Mapping[str, str]) -> None:
    """Fail early, naming the block, on a document the template cannot render."""
    for key in ("title", "study", "sections"):
        if key not in document:
            raise ValueError(f"document.{key}: missing; a PDF document has title, study and sections")
    for i, section in enumerate(document["sections"]):
        for j, block in enumerate(section["blocks"]):
            where = f"document.sections[{i}].blocks[{j}]"
            kind = block.get("kind")
            if kind not in _BLOCK_KINDS:
                raise ValueError(f"{where}.kind: {kind!r} is not a block kind; allowed: {sorted(_BLOCK_KINDS)}")
            files = [block["file"]] if kind == "figure" else [f["file"] for f in block.get("items", ())] \
                if kind == "figures" else []
            for name in files:
                if name not in figures:
                    raise ValueError(f"{where}.file: {name!r} is not among the figures given")


def compile_document(document: Mapping[str, Any], figures: Mapping[str, str] | None = None) -> bytes:
    """Typeset a PDF document (JSON data, see the module docstring) with the Typst template.

    Parameters
    ----------
    document : mapping
        JSON-ready: ``{"title", "study", "subtitle", "meta": [[key, value]],
        "sections": [{"title", "blocks": [...]}]}``. Texts are shown
        verbatim; ``math`` fields are Typst math from
        :func:`reports.render.typst_math.typst_math`.
    figures : mapping of str to str, optional
        File name (``"fig-01.svg"``, as the ``figure`` blocks name them) to
        SVG text.

    Returns
    -------
    bytes
        The PDF.

    Raises
    ------
    ValueError
        If a block's kind is unknown or it names a figure not given.
    RuntimeError
        If Typst fails to compile (a bug in the template or the document).
    """
    import typst

    figures = dict(figures or {})
    _check_document(document, figures)
    template = resources.files("reports").joinpath(TEMPLATE).read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory(prefix="dobsmc-typst-") as tmp:
        root = Path(tmp)
        (root / "report.typ").write_text(template, encoding="utf-8")
        (root / "document.json").write_text(json.dumps(document, allow_nan=False), encoding="utf-8")
        for name, svg in figures.items():
            if "/" in name or "\\" in name or name.startswith("."):
                raise ValueError(f"figures: {name!r} is not a plain file name")
            (root / name).write_text(svg, encoding="utf-8")
        try:
            return typst.compile(str(root / "report.typ"), root=str(root), font_paths=[], ignore_system_fonts=True)
        except typst.TypstError as e:  # pragma: no cover - a template bug
            raise RuntimeError(f"typst could not compile the report: {e}") from e


def _text(x: Any) -> str:
    return "—" if x is None else str(x)


def _unit(col) -> str:
    return f"{col.title} [{col.unit}]" if col.unit else col.title


def _table(header, rows, *, best=None, caption: str = "", align=None, widths=None, size: str = "normal",
           valign: str = "horizon") -> dict:
    block = {"kind": "table", "caption": caption, "header": list(header), "rows": [list(r) for r in rows],
             "size": size}
    if best is not None:
        block["best"] = [list(b) for b in best]
    if align is not None:
        block["align"] = list(align)
    if widths is not None:
        block["widths"] = list(widths)
    if valign != "horizon":
        block["valign"] = valign
    return block


#: The tone a verdict word is printed in, as the HTML colours it: green, red, amber (``tone`` in report.typ).
VERDICT_TONES = {"certified": "ok", "counterexample": "bad", "not_certified": "bad", "continuous_only": "partial"}


def _verdict(text: str, status: str) -> dict:
    """A table cell holding a verdict word, coloured by its status (an unknown status is red: never green)."""
    return {"text": text, "tone": VERDICT_TONES.get(status, "bad")}


def _verdict_blocks(content) -> list[dict]:
    v = content.verdicts
    lead = ["controller", "DOB", "LPF τ [s]", "verdict", "how", "scope"]
    rows, best = [], []
    for r in v.rows:
        verdict = r.status_text  # certified only when both loops are proven
        rows.append([r.controller + (f" ({r.mark})" if r.mark else ""), "yes" if r.dob else "no", _text(r.lpf_tau),
                     _verdict(verdict, r.status), r.how, r.scope] + [c.text for c in r.cells])
        best.append([False] * len(lead) + [c.best for c in r.cells])
    # the scope column wraps (its text names both loops); an unwrapped one made the table scale to unreadable
    blocks = [_table(lead + [_unit(c) for c in v.columns], rows, best=best, caption=v.note,
                     align=["left"] * len(lead) + ["right"] * len(v.columns),
                     widths=["auto"] * (len(lead) - 1) + ["15%"] + ["auto"] * len(v.columns), valign="top")]
    blocks[0]["grey"] = [bool(r.mark) for r in v.rows]  # not ranked: numbers greyed, the reason below
    if v.footnotes:
        blocks.append({"kind": "note", "text": " ".join(f"({mark}) {name}: not ranked (numbers greyed), {why}."
                                                        for mark, name, why in v.footnotes)})

    def scope_note(r) -> str:
        head = (r.scope_detail or "").split(";")[0].strip()  # the rest (the digital loop) is in the reason
        return f" Scope: {head}." if head and head not in r.reason else ""

    blocks.append({"kind": "terms", "items": [
        {"term": r.controller, "text": f"{r.method or r.status_text}: {r.reason}" + scope_note(r)}
        for r in v.rows]})
    if content.skipped:
        blocks.append({"kind": "note", "text": "Not simulated: " + "; ".join(f"{n} ({why})" for n, why in content.skipped)})
    st = v.sample_times
    if st is not None:
        blocks += [{"kind": "heading", "level": 2, "text": "Sample time of the digital loop"},
                   {"kind": "paragraph", "text": f"{st.note} The study runs at h = {st.sample_time} ms."},
                   _table(["controller", "largest certified h [ms]", "smallest counterexample h [ms]",
                           f"at the study's h = {st.sample_time} ms", "note"],
                          [[r.controller, r.certified_h_max, r.counterexample_h_min, r.at_study_h, r.note or "—"]
                           for r in st.rows],
                          align=["left", "right", "right", "left", "left"],
                          widths=["1fr", "0.8fr", "0.9fr", "1fr", "2.3fr"])]
        if st.footnote:
            blocks.append({"kind": "note", "text": st.footnote})
        blocks += [{"kind": "terms", "items": [{"term": r.controller, "text": r.reason} for r in st.rows]}]
    return blocks


def _robustness_blocks(content, figures: Mapping[str, str], files: dict[str, str]) -> list[dict]:
    """The margin table, then the |S|/|T| bands and ρ(ω) (:mod:`reports.render.content.robustness`)."""
    rb = content.robustness
    t = rb.table
    header = ["controller"] + [f"{title} [{unit}]" if unit else title for _, title, unit in t.columns] + ["tolerates"]
    rows = [[r.controller, *r.cells, r.tolerated] for r in t.rows]
    blocks = [_table(header, rows, caption=t.note, align=["left"] + ["right"] * (len(t.columns) + 1)),
              {"kind": "terms", "items": [{"term": r.controller, "text": r.note or r.worst} for r in t.rows]}]
    for fig in (rb.sensitivity, rb.zero_exclusion):
        if fig is not None:
            blocks.append(_figure_block(fig, figures, files, width=FIGURE_WIDTHS["robustness"]))
    return blocks


def _family_blocks(content) -> list[dict]:
    f = content.family
    blocks = [{"kind": "paragraph", "text": f"Order {f.order}, relative degree {f.relative_degree}; "
                                            "coefficients in descending powers of s (exact values in results.json)."}]
    bounds = [["numerator", p, lo, hi] for p, lo, hi in f.num_bounds] + \
             [["denominator", p, lo, hi] for p, lo, hi in f.den_bounds]
    blocks.append(_table(["polynomial", "coefficient of", "lower", "upper"], bounds, caption="coefficient bounds",
                         align=["left", "left", "right", "right"]))
    kh = dict(f.kharitonov_num)
    blocks.append(_table(["", "numerator", "denominator"],
                         [[k, kh.get(k, "—"), d] for k, d in f.kharitonov_den], caption="Kharitonov polynomials"))
    blocks.append(_table(["vertex plant", "numerator", "denominator"], f.vertices,
                         caption=f"distinct vertex plants: {f.vertex_reason}" if f.vertex_reason
                         else "distinct vertex plants"))
    blocks.append(_table(["paper", "plant as printed", "in this family"],
                         [[p.figure, p.text, p.verdict] for p in f.paper_plants],
                         caption="the plants the paper prints, checked exactly against the box",
                         widths=["auto", "auto", "1fr"]))
    blocks += [{"kind": "note", "text": n} for n in f.notes]
    return blocks


def _equation_blocks(content) -> list[dict]:
    blocks = []
    for g in content.equations:
        rows = [{"label": e.label, "note": e.note, "math": e.typst, "text": e.text} for e in g.equations]
        blocks += [{"kind": "heading", "level": 2, "text": g.title}, {"kind": "equations", "rows": rows}]
    return blocks


#: The A4 page's text width [pt] (the template's 1.8 cm side margins): what :data:`FIGURE_WIDTHS` are shares of.
TEXT_WIDTH = 595.3 - 2 * 51.0


def _figure_block(fig, figures: Mapping[str, str], files: dict[str, str], width: int = 100) -> dict:
    name = f"{fig.id}.svg"
    files[name] = figures[fig.id]
    return {"kind": "figure", "file": name, "caption": fig.caption, "width": width}


def _certificate_blocks(content) -> list[dict]:
    c = content.certificate
    rows = [[e.controller, _verdict(e.verdict.replace("_", " "), "certified" if e.certified else e.verdict),
             e.method or "—", e.segments or "—",
             _text(e.degree), e.sha256[:12] or "—"] for e in c.entries]
    blocks = [_table(["controller", "verdict", "method", "segments", "deg δ", "inputs sha256"], rows,
                     caption=f"{c.file}" + (f", sha256 {c.sha256[:16]}…" if c.sha256 else ""),
                     widths=["auto", "auto", "1fr", "1fr", "auto", "auto"])]  # both texts wrap
    blocks += [{"kind": "paragraph", "text": "Re-check the certificate from its own contents (exact arithmetic, "
                                            "no trust in this report): run, in the output folder,"},
               {"kind": "code", "text": c.command}]
    return blocks


def _difference_blocks(content) -> list[dict]:
    return [_table(["topic", "the paper", "dobsmc"], [[d.topic, d.paper, d.dobsmc] for d in content.differences],
                   widths=["auto", "1fr", "1.3fr"])]


def _metrics_blocks(content) -> list[dict]:
    m = content.metrics
    split = [c.key for c in m.columns].index("peak_u")  # two tables: the error's metrics, then u's and after d
    parts = (("the output's error", range(split)),
             ("the control signal and the disturbance", range(split, len(m.columns))))
    # one table per disturbance: a table of every disturbance's rows fills a page, so that the section's heading
    # would stand alone at the foot of the page before it
    disturbances = list(dict.fromkeys(r.disturbance for r in m.rows))
    blocks = []
    for title, cols in parts:
        cols = list(cols)
        for k, disturbance in enumerate(disturbances):
            group = [r for r in m.rows if r.disturbance == disturbance]
            rows = [[r.controller + (f" ({r.mark})" if r.mark else "")] + [r.cells[j].text for j in cols]
                    for r in group]
            best = [[False] + [r.cells[j].best for j in cols] for r in group]
            caption = (f"{title}, disturbance {disturbance}: worst case over the vertex plants; best per column "
                       "marked, among the controllers neither refuted nor chattering (greyed: not ranked, see the "
                       "verdict table's notes); TV rate, HF share and DOB lag are not ranked") if k == 0 else \
                f"{title}, disturbance {disturbance}: as above"
            table = _table(["controller"] + [_unit(m.columns[j]) for j in cols], rows, best=best, size="small",
                           caption=caption, align=["left"] + ["right"] * len(cols))
            table["grey"] = [bool(r.mark) for r in group]
            blocks.append(table)
    se = content.search
    if se is not None:
        blocks += [{"kind": "heading", "level": 2,
                    "text": "Beyond the vertices: the worst plants a search of the box found"},
                   {"kind": "paragraph", "text": se.note}]
        if se.rows:
            blocks.append(_table(["controller", "disturbance", "metric", se.labels[0], se.labels[1], "increase",
                                  "plant found"],
                                 [[r.controller, r.disturbance, r.metric, r.vertex, r.search, r.increase, r.plant]
                                  for r in se.rows], size="small",
                                 align=["left", "left", "left", "right", "right", "right", "left"],
                                 widths=["auto"] * 6 + ["1fr"]))
    return blocks


def _synthesis_blocks(content) -> list[dict]:
    sy = content.synthesis
    rows = [[s.controller, "yes" if s.dob else "no", "\n".join(f"{k} = {v}" for k, v in s.gains),
             s.worst_cost, s.warm_start_cost, s.worst_itae, str(len(s.rounds)), s.status,
             _verdict("certified", "certified") if s.certified else _verdict("not certified", "not_certified")]
            for s in sy.controllers]
    blocks = [{"kind": "paragraph", "text": sy.note},
              _table(["controller", "DOB", "gains", "objective", "warm start",
                      f"worst ITAE (h = {sy.controllers[0].sample_time})", "rounds", "IPOPT", "verdict"], rows,
                     align=["left", "left", "left", "right", "right", "right", "right", "left", "left"],
                     widths=["auto", "auto", "auto", "auto", "auto", "1fr", "auto", "auto", "auto"])]
    for s in sy.controllers:
        blocks.append({"kind": "heading", "level": 2, "text": f"{s.controller} ({s.type}{', with DOB' if s.dob else ''})"})
        blocks.append({"kind": "paragraph", "text": f"{'Certified' if s.certified else 'Not certified'}: {s.reason}"})
        blocks.append({"kind": "note", "text": f"Objective: {s.objective}. Bounds: "
                       + ", ".join(f"{k} {v}" for k, v in s.bounds) + f". Solver: {s.solver}; {s.timings}."
                       + (f" {s.surrogate}." if s.surrogate else "")})
        blocks.append(_table(["vertex plant", *s.disturbances], [[r.plant, *r.cells] for r in s.scenarios],
                             best=[[False, *r.worst] for r in s.scenarios],
                             caption=f"ITAE per scenario, simulated at h = {s.sample_time}; the worst marked",
                             align=["left"] + ["right"] * len(s.disturbances)))
        blocks.append(_table(["round", "scenario runs", "worst cost", "IPOPT", "iterations", "verdict",
                              "counterexample added"],
                             [[str(r.index), str(r.scenarios), r.worst_cost, r.status, r.iterations, r.verdict,
                               r.counterexample] for r in s.rounds],
                             caption="counterexample-guided refinement rounds",
                             widths=["auto", "auto", "auto", "auto", "auto", "auto", "1fr"]))
    return blocks


def _legend_blocks(content) -> list[dict]:
    return [_table(["metric", "unit", "definition", "window"],
                   [[x.symbol, x.unit, x.definition, x.window] for x in content.legend],
                   widths=["auto", "auto", "1.4fr", "1fr"])]


def figure_svgs(content: Any) -> dict[str, str]:
    """Every figure of a content model drawn as SVG (:func:`reports.render.figures.figure_svgs`), keyed by figure id.

    Parameters
    ----------
    content : reports.render.content.ReportContent
    """
    from .figures import figure_svgs as draw

    return draw(content)


#: Printed width of each kind of figure [% of the text column]: at these widths the figures' smallest text
#: (:data:`reports.render.figures.TICK` pt in a :data:`reports.render.figures.WIDTH` pt figure) prints at >= 7 pt;
#: a grid of responses at 90 % fits on one page below its section's heading.
FIGURE_WIDTHS = {"responses": 90, "overlay": 100, "frequency": 100, "value-set": 88, "robustness": 100}

#: Sections printed on landscape pages, and those pages' side margin [cm] (``report.typ``): the widest block
#: diagram is about 1,060 px with 10-px labels, which a portrait column (17.4 cm, 493 pt) would print at 4.6 pt.
LANDSCAPE = {"diagrams"}
LANDSCAPE_MARGIN_CM = 1.2
#: The landscape text column [pt]: A4's long side less both margins.
LANDSCAPE_COLUMN_PT = (29.7 - 2 * LANDSCAPE_MARGIN_CM) / 2.54 * 72
#: A diagram prints at 0.75 pt per SVG px (its 10-px labels at 7.5 pt), or narrower when the column is full.
DIAGRAM_PT_PER_PX = 0.75


def _diagram_block(diagram, figures: Mapping[str, str], files: dict[str, str]) -> dict:
    """A block diagram at :data:`DIAGRAM_PT_PER_PX` of its own width, as a share of the landscape column."""
    from .diagrams import diagram_width

    share = min(100.0, 100.0 * DIAGRAM_PT_PER_PX * diagram_width(diagram) / LANDSCAPE_COLUMN_PT)
    return {**_figure_block(diagram, figures, files), "width": round(share, 1)}


def _response_blocks(content: Any, figures: Mapping[str, str], files: dict[str, str]) -> list[dict]:
    """Per disturbance: the response grid, then the overlay of every controller's output (when drawn)."""
    overlays = {f.disturbance: f for f in content.overlays}
    out = []
    for g in content.response_groups:
        out.append(_figure_block(g, figures, files, width=FIGURE_WIDTHS["responses"]))
        if g.disturbance in overlays:
            out.append(_figure_block(overlays[g.disturbance], figures, files, width=FIGURE_WIDTHS["overlay"]))
    return out


def pdf_document(content: Any, figures: Mapping[str, str] | None = None) -> tuple[dict, dict[str, str]]:
    """The PDF document (JSON data) and its figure files (file name → SVG) of a content model.

    Parameters
    ----------
    content : reports.render.content.ReportContent
        The renderer-neutral content model.
    figures : mapping of str to str, optional
        SVG text per figure id (``ResponseGroup.id``, ``OverlayFigure.id``,
        ``FrequencyFigure.id``, ``ValueSetFigure.id``); None draws them with
        :mod:`reports.render.figures`.

    Returns
    -------
    (dict, dict of str to str)
        The document for :func:`compile_document` and its figures.
    """
    if figures is None:
        figures = figure_svgs(content)
    files: dict[str, str] = {}
    builders = {
        "verdicts": _verdict_blocks,
        "robustness": lambda c: _robustness_blocks(c, figures, files),
        "synthesis": _synthesis_blocks,
        "family": _family_blocks,
        "diagrams": lambda c: [{"kind": "paragraph", "text": c.diagram_note}]
                              + [_diagram_block(d, figures, files) for d in c.diagrams],
        "equations": _equation_blocks,
        "responses": lambda c: _response_blocks(c, figures, files),  # per disturbance: grid, overlay
        "frequency": lambda c: [_figure_block(c.frequency, figures, files, width=FIGURE_WIDTHS["frequency"])],
        "value-sets": lambda c: [_figure_block(f, figures, files, width=FIGURE_WIDTHS["value-set"])
                                 for f in c.value_sets],
        "certificate": _certificate_blocks,
        "paper-differences": _difference_blocks,
        "metrics": _metrics_blocks,
        "legend": _legend_blocks,
    }
    sections = [{"id": sid, "title": title, "blocks": builders[sid](content), "landscape": sid in LANDSCAPE}
                for sid, title in content.sections]
    # the study's name is the document's title (PDF metadata, cover, running header); the source names its file
    document = {"title": content.study_name, "study": "dobsmc study report", "subtitle": content.source,
                "meta": [list(kv) for kv in content.settings] + [[f"time: {k}", v] for k, v in content.timings],
                "sections": sections}
    return document, files


def render_pdf(content: Any, figures: Mapping[str, str] | None = None) -> bytes:
    """The PDF report of a content model.

    Parameters
    ----------
    content : reports.render.content.ReportContent
        From :func:`reports.render.content.report_content`.
    figures : mapping of str to str, optional
        SVG text per figure id, e.g. the same SVGs the HTML report inlines;
        None draws them with :mod:`reports.render.figures`.

    Returns
    -------
    bytes
        The PDF.
    """
    document, files = pdf_document(content, figures)
    return compile_document(document, files)
