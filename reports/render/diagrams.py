"""Block diagrams as inline SVG, written directly: boxes, summing junctions with signs, arrows, signal labels.

Drawing only: the graph (blocks, junctions, signals, grid positions) is the
content model's :class:`~reports.render.content.diagrams.BlockDiagram`;
:func:`diagram_svg` turns it into one self-contained ``<svg>`` element with
the diagram's stable id, a ``<title>`` and ``<desc>`` (its accessible name
and description), text as ``<text>`` in DejaVu Sans (Chromium and Typst both
render it), every line a ``<path>``. Each element carries its graph data as
attributes — ``<g class="node" data-id data-kind>``, ``<g class="signal"
data-source data-target data-sign data-kind>`` — so a test can read the
drawn loop back from the SVG alone.
"""

from __future__ import annotations

from html import escape

from .content.diagrams import BlockDiagram, DiagramNode, DiagramSignal

__all__ = ["diagram_svg", "diagram_svgs", "diagram_width"]

_FONT = "DejaVu Sans, Verdana, sans-serif"
_MIN_GAP = 34  # px between neighbouring columns' edges (more where a signal label goes)
_PITCH = 84  # px between rows
_JUNCTION_R = 11
_FILL = {"controller": "#e7f0fa", "lpf": "#eef7ea", "plant": "#f3f3f3", "inverse-model": "#fff3e0",
         "q-filter": "#fff3e0"}
_INK = "#1b1f23"
_STATE = "#57606a"


def _f(x: float) -> str:
    return f"{x:.1f}"


def _block_size(node: DiagramNode) -> tuple[float, float]:
    """Width and height [px] of a node (text widths estimated for DejaVu Sans)."""
    if node.kind == "block":
        w = max(len(node.label) * 8.4, max((len(t) * 6.6 for t in node.detail), default=0)) + 20
        return max(w, 60), 28 + 16 * len(node.detail)
    if node.kind == "junction":
        return 2 * _JUNCTION_R, 2 * _JUNCTION_R
    if node.kind == "branch":
        return 6, 6
    return 18, 18


class _Layout:
    """Pixel centres and sizes of the nodes from their grid positions."""

    def __init__(self, diagram: BlockDiagram):
        self.size = {n.id: _block_size(n) for n in diagram.nodes}
        self.nodes = {n.id: n for n in diagram.nodes}
        columns = sorted({n.column for n in diagram.nodes} | {c for s in diagram.signals for c, _ in s.via})
        rows = sorted({n.row for n in diagram.nodes} | {r for s in diagram.signals for _, r in s.via})
        # the gap between neighbours in a row: room for the label of a signal that runs between them
        gap: dict[tuple, float] = {}
        for s in diagram.signals:
            a, b = self.nodes[s.source], self.nodes[s.target]
            if s.label and not s.via and a.row == b.row and a.column != b.column:
                key = (a.row, min(a.column, b.column))
                gap[key] = max(gap.get(key, _MIN_GAP), len(s.label) * 7.8 + 44)  # and a sign beside it
        # left to right, each column as far left as every row allows (a wide block below a junction
        # may reach under the gap beside it, so columns are not as wide as their widest node)
        self.x, last = {}, {}
        for c in columns:
            here = [n for n in diagram.nodes if n.column == c]
            x = 20.0 + max((self.size[n.id][0] / 2 for n in here), default=3)
            for n in here:
                if n.row in last:
                    p = last[n.row]
                    x = max(x, self.x[p.column] + self.size[p.id][0] / 2 + gap.get((n.row, p.column), _MIN_GAP)
                            + self.size[n.id][0] / 2)
            self.x[c] = x
            for n in here:
                last[n.row] = n
        self.width = max(self.x[n.column] + self.size[n.id][0] / 2 for n in diagram.nodes) + 20
        top = 30.0 + (18 if rows[0] < 0 else 0)
        self.y = {r: top + (r - rows[0]) * _PITCH for r in rows}
        self.height = self.y[rows[-1]] + max(
            (self.size[n.id][1] / 2 for n in diagram.nodes if n.row == rows[-1]), default=0) + 34

    def point(self, grid: tuple[float, float]) -> tuple[float, float]:
        return self.x[grid[0]], self.y[grid[1]]

    def port(self, node_id: str, side: str) -> tuple[float, float]:
        n = self.nodes[node_id]
        x, y = self.x[n.column], self.y[n.row]
        w, h = self.size[node_id]
        if n.kind == "branch":
            return x, y
        if n.kind in ("input", "output"):
            w = h = 0  # a terminal is a point; its name is drawn beside it
        dx, dy = {"e": (w / 2, 0), "w": (-w / 2, 0), "n": (0, -h / 2), "s": (0, h / 2)}[side]
        return x + dx, y + dy


def _text(x: float, y: float, body: str, *, size: float = 12, anchor: str = "middle", weight: str = "normal",
          cls: str = "", fill: str = _INK) -> str:
    klass = f' class="{cls}"' if cls else ""
    bold = ' font-weight="bold"' if weight == "bold" else ""
    return (f'<text{klass} x="{_f(x)}" y="{_f(y)}" font-size="{size:g}" text-anchor="{anchor}"{bold} '
            f'fill="{fill}">{escape(body)}</text>')


def _node_svg(node: DiagramNode, lay: _Layout) -> str:
    x, y = lay.x[node.column], lay.y[node.row]
    w, h = lay.size[node.id]
    head = f'<g class="node" data-id="{node.id}" data-kind="{node.kind}" data-label="{escape(node.label)}">'
    if node.kind == "block":
        fill = _FILL.get(node.id, "#f6f8fa")
        body = [f'<rect x="{_f(x - w / 2)}" y="{_f(y - h / 2)}" width="{_f(w)}" height="{_f(h)}" rx="4" '
                f'fill="{fill}" stroke="{_INK}" stroke-width="1.2"/>',
                _text(x, y - h / 2 + 19, node.label, size=14, weight="bold", cls="block-label")]
        body += [_text(x, y - h / 2 + 36 + 16 * i, line, size=11.5, cls="block-detail")
                 for i, line in enumerate(node.detail)]
    elif node.kind == "junction":
        r = _JUNCTION_R
        body = [f'<circle cx="{_f(x)}" cy="{_f(y)}" r="{r}" fill="#ffffff" stroke="{_INK}" stroke-width="1.2"/>',
                f'<path d="M {_f(x - r * 0.6)} {_f(y)} L {_f(x + r * 0.6)} {_f(y)} M {_f(x)} {_f(y - r * 0.6)} '
                f'L {_f(x)} {_f(y + r * 0.6)}" stroke="{_INK}" stroke-width="1"/>']
    elif node.kind == "branch":
        body = [f'<circle cx="{_f(x)}" cy="{_f(y)}" r="3" fill="{_INK}"/>']
    elif node.kind == "input":
        dx, dy = (-6, 4) if node.id != "d" else (0, -6)
        body = [_text(x + dx, y + dy, node.label, size=14, anchor="end" if node.id != "d" else "middle",
                      cls="terminal")]
    else:
        body = [_text(x + 6, y + 5, node.label, size=14, anchor="start", cls="terminal")]
    return head + "".join(body) + "</g>"


def _arrowhead(end: tuple[float, float], before: tuple[float, float], colour: str) -> str:
    (x1, y1), (x0, y0) = end, before
    if abs(x1 - x0) >= abs(y1 - y0):
        d = 1 if x1 > x0 else -1
        pts = [(x1, y1), (x1 - 8 * d, y1 - 4), (x1 - 8 * d, y1 + 4)]
    else:
        d = 1 if y1 > y0 else -1
        pts = [(x1, y1), (x1 - 4, y1 - 8 * d), (x1 + 4, y1 - 8 * d)]
    return (f'<path d="M {_f(pts[0][0])} {_f(pts[0][1])} L {_f(pts[1][0])} {_f(pts[1][1])} '
            f'L {_f(pts[2][0])} {_f(pts[2][1])} Z" fill="{colour}" stroke="none"/>')


def _signal_svg(sig: DiagramSignal, lay: _Layout) -> str:
    pts = [lay.port(sig.source, sig.source_side)] + [lay.point(v) for v in sig.via] + \
          [lay.port(sig.target, sig.target_side)]
    state = sig.kind == "state"
    colour = _STATE if state else _INK
    dash = ' stroke-dasharray="5 3"' if state else ""
    d = "M " + " L ".join(f"{_f(x)} {_f(y)}" for x, y in pts)
    parts = [f'<path d="{d}" fill="none" stroke="{colour}" stroke-width="1.3"{dash}/>']
    if lay.nodes[sig.target].kind != "branch":
        parts.append(_arrowhead(pts[-1], pts[-2], colour))
    if sig.label:
        seg = max(range(len(pts) - 1), key=lambda i: abs(pts[i + 1][0] - pts[i][0]) + abs(pts[i + 1][1] - pts[i][1]))
        (xa, ya), (xb, yb) = pts[seg], pts[seg + 1]
        if abs(ya - yb) < 0.5:  # horizontal: above the line
            parts.append(_text((xa + xb) / 2, ya - 6, sig.label, size=13, cls="signal-label", fill=colour))
        else:  # vertical: to its left (a junction's sign goes to the right)
            parts.append(_text(xa - 7, (ya + yb) / 2 + 4, sig.label, size=13, anchor="end", cls="signal-label",
                               fill=colour))
    if sig.sign:
        x, y = pts[-1]
        # entering from the left: upper left; from above: upper right; from the right or below: lower right
        off = {"w": (-10, -8), "e": (10, 16), "n": (10, -4), "s": (10, 14)}[sig.target_side]
        parts.append(_text(x + off[0], y + off[1], sig.sign, size=14, weight="bold", cls="sign"))
    return (f'<g class="signal" data-source="{sig.source}" data-target="{sig.target}" data-sign="{sig.sign}" '
            f'data-kind="{sig.kind}" data-label="{escape(sig.label)}">' + "".join(parts) + "</g>")


def _dob_frame(diagram: BlockDiagram, lay: _Layout) -> str:
    ids = ("q-filter", "sum-dob", "inverse-model")
    if not all(i in lay.nodes for i in ids):
        return ""
    left = lay.x[lay.nodes["q-filter"].column] - lay.size["q-filter"][0] / 2 - 12
    right = lay.x[lay.nodes["inverse-model"].column] + lay.size["inverse-model"][0] / 2 + 12
    y = lay.y[lay.nodes["q-filter"].row]
    h = max(lay.size[i][1] for i in ids) / 2 + 14
    return (f'<g class="frame" data-id="dob"><path d="M {_f(left)} {_f(y - h)} L {_f(right)} {_f(y - h)} '
            f'L {_f(right)} {_f(y + h)} L {_f(left)} {_f(y + h)} Z" fill="none" stroke="#c98a2b" '
            f'stroke-width="1" stroke-dasharray="4 3"/>'
            + _text(left + 6, y + h - 5, "disturbance observer", size=10, anchor="start", fill="#9a6516")
            + "</g>")


def diagram_svg(diagram: BlockDiagram) -> str:
    """One block diagram as an inline ``<svg>`` element.

    Parameters
    ----------
    diagram : BlockDiagram
        From :func:`reports.render.content.diagrams.diagram_of`.

    Returns
    -------
    str
        An ``<svg>`` element with ``id = diagram.id``, ``role="img"`` and
        ``aria-labelledby`` its ``<title>`` and ``<desc>``.

    Examples
    --------
    >>> from reports.render.content.diagrams import diagram_of
    >>> diagram_svg(diagram_of("pid", False, None)).startswith('<svg id="fig-diagram-pid-nodob"')
    True
    """
    lay = _Layout(diagram)
    fid = diagram.id
    head = (f'<svg id="{fid}" xmlns="http://www.w3.org/2000/svg" role="img" aria-labelledby="{fid}-title {fid}-desc" '
            f'viewBox="0 0 {_f(lay.width)} {_f(lay.height)}" width="{_f(lay.width)}" height="{_f(lay.height)}" '
            f'style="max-width: {lay.width:.0f}px" '
            f'font-family="{_FONT}">'
            f'<title id="{fid}-title">Block diagram: {escape(diagram.title)}</title>'
            f'<desc id="{fid}-desc">{escape(diagram.caption)}</desc>'
            f'<rect x="0" y="0" width="{_f(lay.width)}" height="{_f(lay.height)}" fill="#ffffff"/>')
    body = [_dob_frame(diagram, lay)]
    body += [_signal_svg(s, lay) for s in diagram.signals]
    body += [_node_svg(n, lay) for n in diagram.nodes]
    return head + "".join(body) + "</svg>"


def diagram_width(diagram: BlockDiagram) -> float:
    """The width of :func:`diagram_svg`'s drawing [px, the SVG's user units]: for a printed size.

    Examples
    --------
    >>> from reports.render.content.diagrams import diagram_of
    >>> d = diagram_of("pid", False, None)
    >>> f'width="{_f(diagram_width(d))}"' in diagram_svg(d)
    True
    """
    return _Layout(diagram).width


def diagram_svgs(diagrams) -> dict[str, str]:
    """:func:`diagram_svg` of each diagram, keyed by its id.

    Parameters
    ----------
    diagrams : sequence of BlockDiagram
    """
    return {d.id: diagram_svg(d) for d in diagrams}
