"""Figures of a report: SVG drawings of :mod:`reports.render.content`'s figure data, as strings.

Drawing only: every number, every axis range and every marked peak comes
from the content model. Each function returns one self-contained ``<svg>``
element (no XML prolog, no external reference, no metadata) with the
figure's stable id, an accessible name (``<title>`` and
``aria-labelledby``), sizes in points, fit for inline HTML and for Typst's
``image``. The SVG is written directly by :mod:`reports.render.svgplot`
(milliseconds per figure, no font lookup, no global state).

Text sizes are chosen for print: the PDF places each figure at a width
(:mod:`reports.render.pdf`) at which the smallest text, :data:`TICK` pt in
a :data:`WIDTH` pt wide figure, prints at 7 pt or more.
"""

from __future__ import annotations

import math

import numpy as np

from . import svgplot as sp
from .diagrams import diagram_svgs
from .content import (FrequencyFigure, OverlayFigure, ResponseGroup, SensitivityFigure, ValueSetFigure,
                      ZeroExclusionFigure)

__all__ = ["responses_svg", "overlay_svg", "frequency_svg", "value_set_svg", "sensitivity_svg", "zero_exclusion_svg",
           "figure_svgs", "WIDTH", "TICK"]

#: Figure width [pt] (6.4 in); heights follow from the panels.
WIDTH = 460.8
#: Tick labels and legends [pt]: the smallest text of every figure.
TICK = 7.5
#: Axis labels and row names [pt].
LABEL = 8.0
#: Panel titles [pt].
TITLE = 8.5
#: The tallest response grid [pt] (printed at the column's width it fits an A4 page with its caption).
MAX_HEIGHT = 610.0

_BAND = "#9ecae1"
_LINE = "#08519c"
_OWN = "#3182bd"
_TRUTH = "#d62728"
_REF = "#555555"
_ONSET = "#888888"
_MARK = "#a50026"

_QUANTITY_TITLES = {"output": "output y", "control": "control u", "dob": "DOB estimate d̂ and true d"}


def _time_axis(time: np.ndarray) -> tuple[float, float]:
    """The time range of the bin centres, each end moved to a round tick within 2 % of the span."""
    lo, hi = float(time[0]), float(time[-1])
    if not hi > lo:
        return lo, lo + 1.0
    ticks = sp.nice_ticks(lo, hi, n=5)
    step = ticks[1] - ticks[0] if len(ticks) > 1 else hi - lo
    below, above = math.floor(lo / step + 1e-9) * step, math.ceil(hi / step - 1e-9) * step
    return (below if lo - below <= 0.02 * (hi - lo) else lo), (above if above - hi <= 0.02 * (hi - lo) else hi)


def responses_svg(group: ResponseGroup) -> str:
    """Every controller under one disturbance: rows = controllers, columns = output y, control u, DOB estimate.

    The DOB column is left out when no controller of the group has a DOB.

    Parameters
    ----------
    group : reports.render.content.ResponseGroup

    Returns
    -------
    str
        An ``<svg>`` element with ``id = group.id``.
    """
    figs = group.figures
    plants = figs[0].plants
    drawn = figs[0].line_name if len({f.line_name for f in figs}) == 1 else "drawn plant"
    panels = [p for f in figs for p in f.panels]
    has = {q: any(p.quantity == q for p in panels) for q in _QUANTITY_TITLES}
    quantities = tuple(q for q in _QUANTITY_TITLES if has[q])  # no DOB anywhere: no DOB column
    entries = [(f"min/max over {plants} plants", {"fill": _BAND, "opacity": 0.75}),
               (f"y, {drawn}", {"line": _LINE})]
    if has["control"]:
        entries.append((f"u, {drawn} (darker band: its chattering)", {"fill": _OWN, "opacity": 0.45, "line": _LINE}))
    if has["dob"]:
        entries += [(f"d̂, {drawn}", {"line": _LINE}), ("true d", {"line": _TRUTH, "dash": "3 1.5"})]
    if any(p.reference is not None for p in panels):
        entries.append(("reference r", {"line": _REF, "dash": "1 1.5"}))
    if any(f.disturbance_start is not None for f in figs):
        entries.append(("disturbance onset", {"line": _ONSET, "dash": "4 1.5 1 1.5", "width": 0.8}))
    if any(p.marks for p in panels):
        entries.append(("peak beyond the axis or between samples, its value", {"marker": _MARK}))
    body: list[str] = []
    legend, legend_h = sp.legend(entries, 8, 4, WIDTH - 16, size=TICK)
    body.append(legend)
    col_w = (WIDTH - 14) / len(quantities)
    left, row_title, row_gap = 27.0, 11.0, 5.0
    top = 4 + legend_h + 6 + TITLE + 2
    # rows share MAX_HEIGHT: up to 8 controllers at full height, more ones lower (the grid stays one printed page)
    panel_h = max(24.0, min(50.0, (MAX_HEIGHT - top - 2 * TICK - 8) / len(figs) - row_title - row_gap))
    xlim = _time_axis(figs[0].time)
    for col, q in enumerate(quantities):
        body.append(sp.text(8 + col * col_w + left + (col_w - left - 4) / 2, top - 3, _QUANTITY_TITLES[q],
                            size=TITLE, anchor="middle", weight="bold"))
    y = top
    for r, f in enumerate(figs):
        last = r == len(figs) - 1
        body.append(sp.text(8, y + LABEL, f.controller, size=LABEL, weight="bold"))
        y += row_title
        by = {p.quantity: p for p in f.panels}
        for col, q in enumerate(quantities):
            x0 = 8 + col * col_w + left
            p = by.get(q)
            if p is None:
                ax = sp.Axes(x0, y, col_w - left - 4, panel_h, xlim, (0.0, 1.0))
                body.append(sp.frame(ax, size=TICK, yticks=[], xlabels=last, grid=False))
                body.append(sp.text(ax.x + ax.width / 2, y + panel_h / 2 + 3, "no DOB" if q == "dob" else "—",
                                    size=LABEL, anchor="middle", fill="#888888"))
                continue
            ax = sp.Axes(x0, y, col_w - left - 4, panel_h, xlim, p.limits)
            body.append(sp.frame(ax, size=TICK, xlabels=last))
            b = p.band
            body.append(sp.band(ax, f.time, b.low, b.high, color=_BAND, opacity=0.75))
            if q == "control" and b.line_low is not None:
                body.append(sp.band(ax, f.time, b.line_low, b.line_high, color=_OWN, opacity=0.45))
            if b.line is not None:
                body.append(sp.path(ax, f.time, b.line, color=_LINE, width=0.9))
            if p.truth is not None:
                body.append(sp.path(ax, f.time, p.truth, color=_TRUTH, width=0.8, dash="3 1.5"))
            if p.reference is not None:
                body.append(sp.hline(ax, p.reference, color=_REF, dash="1 1.5"))
            if f.disturbance_start is not None:
                body.append(sp.vline(ax, f.disturbance_start, color=_ONSET, width=0.6, dash="4 1.5 1 1.5"))
            for m in p.marks:
                body.append(sp.marker(ax, m.time, m.value, m.label, size=TICK, color=_MARK))
        y += panel_h + row_gap
    for col in range(len(quantities)):
        body.append(sp.text(8 + col * col_w + left + (col_w - left - 4) / 2, y + 2 * TICK + 3, "time t [s]",
                            size=LABEL, anchor="middle"))
    height = y + 2 * TICK + 8
    title = (f"Time responses under the {group.disturbance} disturbance: output, control signal and DOB estimate "
             f"of {len(figs)} controllers ({', '.join(f.controller for f in figs)}), min/max over {plants} plants")
    return sp.document(group.id, WIDTH, height, title, body)


def overlay_svg(fig: OverlayFigure) -> str:
    """The output of every controller on one axis, one panel per plant (nominal, worst vertex), side by side.

    Parameters
    ----------
    fig : reports.render.content.OverlayFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig.id``.
    """
    n = len(fig.panels)
    left, gap, panel_h = 30.0, 14.0, 170.0
    width = (WIDTH - 8 - 8 - left - (n - 1) * (gap + left)) / n
    xlim = _time_axis(fig.time)
    top = 6 + TITLE + 3
    body: list[str] = []
    for k, p in enumerate(fig.panels):
        x0 = 8 + left + k * (width + gap + left)
        ax = sp.Axes(x0, top, width, panel_h, xlim, fig.limits)
        body.append(sp.text(x0, top - 4, p.title, size=TITLE, weight="bold"))
        body.append(sp.frame(ax, size=TICK, yticks=sp.nice_ticks(*fig.limits, n=5)))
        if fig.reference is not None:
            body.append(sp.hline(ax, fig.reference, color=_REF, dash="1 1.5"))
        if fig.disturbance_start is not None:
            body.append(sp.vline(ax, fig.disturbance_start, color=_ONSET, width=0.6, dash="4 1.5 1 1.5"))
        for j, line in enumerate(p.lines):
            body.append(sp.path(ax, fig.time, line, color=sp.PALETTE[j % len(sp.PALETTE)],
                                dash=sp.DASHES[j % len(sp.DASHES)], width=1.1 if j < 8 else 1.3))
        body.append(sp.text(x0 + width / 2, top + panel_h + 2 * TICK + 4, "time t [s]", size=LABEL, anchor="middle"))
        if k == 0:
            body.append(sp.text(x0 - 22, top + panel_h / 2, "output y", size=LABEL, anchor="middle", rotate=True))
    entries = [(c, {"line": sp.PALETTE[j % len(sp.PALETTE)], "dash": sp.DASHES[j % len(sp.DASHES)],
                    "width": 1.4}) for j, c in enumerate(fig.controllers)]
    if fig.reference is not None:
        entries.append(("reference r", {"line": _REF, "dash": "1 1.5"}))
    if fig.disturbance_start is not None:
        entries.append(("disturbance onset", {"line": _ONSET, "dash": "4 1.5 1 1.5", "width": 0.8}))
    legend_y = top + panel_h + 2 * TICK + 12
    legend, legend_h = sp.legend(entries, 8 + left, legend_y, WIDTH - 16 - left, size=TICK, swatch=20)
    body.append(legend)
    title = (f"Output y of every controller under the {fig.disturbance} disturbance, on "
             + " and on ".join(p.title for p in fig.panels))
    return sp.document(fig.id, WIDTH, legend_y + legend_h + 4, title, body)


def _cut_below(row: np.ndarray, floor: float) -> np.ndarray:
    """A line below the panel's floor stops at the edge where it crosses it (not drawn along the edge)."""
    below = row < floor
    return np.where(below & ~np.r_[True, below[:-1]], floor, np.where(below, np.nan, row))


def frequency_svg(fig_data: FrequencyFigure) -> str:
    """|S_DOB(jω)| and |T_DOB(jω)| [dB] over ω for every vertex plant (two panels side by side).

    Parameters
    ----------
    fig_data : reports.render.content.FrequencyFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig_data.id``.
    """
    left, gap, panel_h = 34.0, 12.0, 150.0
    width = (WIDTH - 8 - 12 - 2 * left - gap) / 2  # 12 pt right margin: the last decade's label
    omega = np.asarray(fig_data.omega, dtype=float)
    xlim = (float(omega[0]), float(omega[-1]))
    top = 6 + TITLE + 3
    body: list[str] = []
    n = len(fig_data.labels)
    for k, (data, title) in enumerate(((fig_data.s_db, "|S_DOB(jω)|: d → y"),
                                       (fig_data.t_db, "|T_DOB(jω)|: noise → y"))):
        data = np.asarray(data, dtype=float)
        lo, hi = max(float(np.min(data)), -120.0), float(np.max(data)) + 5
        x0 = 8 + left + k * (width + gap + left)
        ax = sp.Axes(x0, top, width, panel_h, xlim, (lo, hi), xlog=True)
        body.append(sp.text(x0, top - 4, title, size=TITLE, weight="bold"))
        body.append(sp.frame(ax, size=TICK, yticks=sp.nice_ticks(lo, hi, n=5)))
        body.append(sp.text(x0 + width / 2, top + panel_h + 2 * TICK + 4, "frequency ω [rad/s]", size=LABEL,
                            anchor="middle"))
        body.append(sp.text(x0 - 26, top + panel_h / 2, "magnitude [dB]", size=LABEL, anchor="middle", rotate=True))
        if fig_data.banded:  # below the floor the band ends (not drawn along the edge)
            high = np.where(data[1] < lo, np.nan, data[1])
            body.append(sp.band(ax, omega, np.maximum(data[0], lo), high, color=_BAND, opacity=0.85))
            body.append(sp.path(ax, omega, _cut_below(data[1], lo), color=_LINE, width=0.8))
            body.append(sp.path(ax, omega, _cut_below(data[0], lo), color=_LINE, width=0.8))
            continue
        for j, row in enumerate(data):
            body.append(sp.path(ax, omega, _cut_below(row, lo), color=sp.PALETTE[j % len(sp.PALETTE)], width=0.9,
                                dash=sp.DASHES[j % len(sp.DASHES)]))
    legend_y = top + panel_h + 2 * TICK + 10
    if fig_data.banded:
        legend, legend_h = sp.legend([("min/max over the whole plant box", {"fill": _BAND, "opacity": 0.85,
                                                                             "line": _LINE})],
                                     8 + left, legend_y, WIDTH - 16 - left, size=TICK)
        body.append(legend)
        title = (f"DOB sensitivity over frequency: |S_DOB(jω)| and |T_DOB(jω)| in dB, the band over the whole plant "
                 f"box, Q = {fig_data.q_text}")
        return sp.document(fig_data.id, WIDTH, legend_y + legend_h + 4, title, body)
    body.append(sp.text(8 + left, legend_y + TICK, "vertex plant (numerator / denominator Kharitonov polynomials)",
                        size=TICK, weight="bold"))
    entries = [(lab, {"line": sp.PALETTE[j % len(sp.PALETTE)], "dash": sp.DASHES[j % len(sp.DASHES)]})
               for j, lab in enumerate(fig_data.labels)]
    legend, legend_h = sp.legend(entries, 8 + left, legend_y + TICK + 3, WIDTH - 16 - left, size=TICK, swatch=18)
    body.append(legend)
    title = (f"DOB sensitivity over frequency: |S_DOB(jω)| and |T_DOB(jω)| in dB for the {n} vertex plants, "
             f"Q = {fig_data.q_text}")
    return sp.document(fig_data.id, WIDTH, legend_y + TICK + 3 + legend_h + 4, title, body)


def value_set_svg(fig_data: ValueSetFigure) -> str:
    """The value set of δ(jω) at a few frequencies, normalized, with the origin marked.

    Parameters
    ----------
    fig_data : reports.render.content.ValueSetFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig_data.id``.
    """
    size, left, top = 180.0, 38.0, 6 + TITLE + 5
    pts = np.vstack([np.asarray(p, dtype=float) for p in fig_data.polygons] + [np.zeros((1, 2))])
    (x_lo, y_lo), (x_hi, y_hi) = pts.min(axis=0), pts.max(axis=0)
    half = 0.55 * max(x_hi - x_lo, y_hi - y_lo, 1e-9)  # equal aspect: one scale for both axes
    cx, cy = (x_lo + x_hi) / 2, (y_lo + y_hi) / 2
    ax = sp.Axes(8 + left, top, size, size, (cx - half, cx + half), (cy - half, cy + half))
    colors = [sp.PALETTE[(j + 1) % len(sp.PALETTE)] for j in range(len(fig_data.omegas))]
    body = [sp.text(8 + left, top - 5, f"{fig_data.controller}: value set of δ(jω) over the box", size=TITLE,
                    weight="bold"),
            sp.frame(ax, size=TICK), sp.hline(ax, 0.0, color=_ONSET, width=0.6), sp.vline(ax, 0.0, color=_ONSET,
                                                                                          width=0.6)]
    for poly, color in zip(fig_data.polygons, colors):
        poly = np.asarray(poly, dtype=float)
        body.append(sp.polygon(ax, poly[:, 0], poly[:, 1], fill=color, opacity=0.3, stroke=color))
    ox, oy = float(ax.px(0.0)), float(ax.py(0.0))
    body.append(f'<path stroke="#000" stroke-width="1.8" d="M {ox - 4:.1f} {oy - 4:.1f} l 8 8 M {ox - 4:.1f} '
                f'{oy + 4:.1f} l 8 -8"/>')
    body.append(sp.text(ax.x + size / 2, top + size + 2 * TICK + 4, "Re δ(jω) / |centre|", size=LABEL,
                        anchor="middle"))
    body.append(sp.text(ax.x - 30, top + size / 2, "Im δ(jω) / |centre|", size=LABEL, anchor="middle", rotate=True))
    entries = [(f"ω = {w:g} rad/s (distance {d:.2f})", {"fill": c, "opacity": 0.5, "line": c})
               for w, d, c in zip(fig_data.omegas, fig_data.distances, colors)]
    lx = ax.x + size + 14
    legend_rows = []
    for k, e in enumerate(entries + [("origin", {"cross": "#000"})]):
        markup, _ = sp.legend([e], lx, top + 20 + k * TICK * 1.6, WIDTH - lx - 4, size=TICK)
        legend_rows.append(markup)
    body += legend_rows
    title = (f"Value set of δ(jω) of {fig_data.controller} over the plant box at "
             f"{len(fig_data.omegas)} frequencies, scaled, with the origin marked")
    return sp.document(fig_data.id, WIDTH, top + size + 2 * TICK + 10, title, body)


def sensitivity_svg(fig: SensitivityFigure) -> str:
    """Outer-loop |S(jω)| and |T(jω)| [dB] of every controller: rows = controllers, columns = |S|, |T|.

    Each panel: the band over the box, the nominal plant's line, the worst
    case over the box marked with its value.

    Parameters
    ----------
    fig : reports.render.content.SensitivityFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig.id``.
    """
    omega = np.asarray(fig.omega, dtype=float)
    xlim = (float(omega[0]), float(omega[-1]))
    entries = [("min/max over the plant box", {"fill": _BAND, "opacity": 0.85}), ("nominal plant", {"line": _LINE}),
               ("worst case over the box (Ms, Mt), its value", {"marker": _MARK})]
    body: list[str] = []
    legend, legend_h = sp.legend(entries, 8, 4, WIDTH - 16, size=TICK)
    body.append(legend)
    left, row_title, row_gap, gap = 30.0, 11.0, 5.0, 14.0
    col_w = (WIDTH - 8 - 12 - gap) / 2
    top = 4 + legend_h + 6 + TITLE + 2
    panel_h = max(28.0, min(60.0, (MAX_HEIGHT - top - 2 * TICK - 8) / len(fig.panels) - row_title - row_gap))
    for col, name in enumerate(("|S(jω)| [dB]", "|T(jω)| [dB]")):
        body.append(sp.text(8 + col * (col_w + gap) + left + (col_w - left) / 2, top - 3, name, size=TITLE,
                            anchor="middle", weight="bold"))
    y = top
    for r, p in enumerate(fig.panels):
        last = r == len(fig.panels) - 1
        body.append(sp.text(8, y + LABEL, p.controller, size=LABEL, weight="bold"))
        y += row_title
        for col, (low, high, line, worst) in enumerate(((p.s_min, p.s_max, p.s_nominal, p.ms),
                                                        (p.t_min, p.t_max, p.t_nominal, p.mt))):
            low, high, line = (np.asarray(a, dtype=float) for a in (low, high, line))
            finite = np.concatenate([low[np.isfinite(low)], high[np.isfinite(high)]])
            top_db = float(np.max(finite)) if finite.size else 0.0
            lo = max(float(np.min(finite)) if finite.size else -40.0, top_db - 80.0)
            hi = top_db + 0.15 * max(top_db - lo, 6.0)
            if worst is not None:
                hi = max(hi, worst[1] + 0.15 * max(hi - lo, 6.0))
            ax = sp.Axes(8 + col * (col_w + gap) + left, y, col_w - left, panel_h, xlim, (lo, hi), xlog=True)
            body.append(sp.frame(ax, size=TICK, yticks=sp.nice_ticks(lo, hi, n=3), xlabels=last))
            body.append(sp.band(ax, omega, np.maximum(low, lo), high, color=_BAND, opacity=0.85))
            body.append(sp.path(ax, omega, _cut_below(line, lo), color=_LINE, width=0.9))
            body.append(sp.hline(ax, 0.0, color=_REF, width=0.5, dash="1 1.5"))
            if worst is not None:
                w, db = worst
                body.append(sp.marker(ax, w, db, f"{10 ** (db / 20):.3g} ({db:.1f} dB)", size=TICK, color=_MARK))
        y += panel_h + row_gap
    for col in range(2):
        body.append(sp.text(8 + col * (col_w + gap) + left + (col_w - left) / 2, y + 2 * TICK + 3,
                            "frequency ω [rad/s]", size=LABEL, anchor="middle"))
    title = (f"Outer-loop sensitivity |S(jω)| and complementary sensitivity |T(jω)| in dB of {len(fig.panels)} "
             "controllers over the plant box, with the nominal plant and the worst case")
    return sp.document(fig.id, WIDTH, y + 2 * TICK + 8, title, body)


def zero_exclusion_svg(fig: ZeroExclusionFigure) -> str:
    """ρ(ω) of every controller on one axis, the declared box (ρ = 1) dashed, each minimum marked.

    Parameters
    ----------
    fig : reports.render.content.ZeroExclusionFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig.id``.
    """
    omega = np.asarray(fig.omega, dtype=float)
    left, top, panel_h = 34.0, 6 + TITLE + 3, 170.0
    width = WIDTH - 8 - 12 - left
    ax = sp.Axes(8 + left, top, width, panel_h, (float(omega[0]), float(omega[-1])), (0.0, fig.limit), xlog=True)
    body = [sp.text(8 + left, top - 4, "zero-exclusion distance ρ(ω)", size=TITLE, weight="bold"),
            sp.frame(ax, size=TICK, yticks=sp.nice_ticks(0.0, fig.limit, n=5)),
            sp.hline(ax, 1.0, color=_REF, width=0.9, dash="4 2")]
    for j, (curve, minimum) in enumerate(zip(fig.curves, fig.minima)):
        c = np.asarray(curve, dtype=float)
        c = np.where(np.isfinite(c), c, np.nan)
        above = c > fig.limit  # a curve leaves the axis at its top edge (not drawn along it)
        c = np.where(above & ~np.r_[True, above[:-1]], fig.limit, np.where(above, np.nan, c))
        color = sp.PALETTE[j % len(sp.PALETTE)]
        body.append(sp.path(ax, omega, c, color=color, width=1.1, dash=sp.DASHES[j % len(sp.DASHES)]))
        if minimum is not None and minimum[1] <= fig.limit:
            px, py = float(ax.px(minimum[0])), float(ax.py(minimum[1]))
            body.append(f'<circle cx="{px:.1f}" cy="{py:.1f}" r="2.2" fill="{color}" stroke="#fff" '
                        'stroke-width="0.6"/>')
    body.append(sp.text(ax.x + width / 2, top + panel_h + 2 * TICK + 4, "frequency ω [rad/s]", size=LABEL,
                        anchor="middle"))
    body.append(sp.text(ax.x - 24, top + panel_h / 2, "box scaling ρ", size=LABEL, anchor="middle", rotate=True))
    entries = [(name, {"line": sp.PALETTE[j % len(sp.PALETTE)], "dash": sp.DASHES[j % len(sp.DASHES)],
                       "width": 1.4}) for j, name in enumerate(fig.controllers)]
    entries.append(("declared box, ρ = 1", {"line": _REF, "dash": "4 2"}))
    legend_y = top + panel_h + 2 * TICK + 12
    legend, legend_h = sp.legend(entries, 8 + left, legend_y, WIDTH - 16 - left, size=TICK, swatch=20)
    body.append(legend)
    title = (f"Zero-exclusion distance rho(omega) of {len(fig.controllers)} controllers: the box scaling at which "
             "the value set of the closed-loop polynomial reaches 0, with the declared box at 1")
    return sp.document(fig.id, WIDTH, legend_y + legend_h + 4, title, body)


def figure_svgs(content) -> dict[str, str]:
    """Every figure of a content model as an ``<svg>`` string, keyed by figure id (the HTML's and the PDF's).

    Parameters
    ----------
    content : reports.render.content.ReportContent

    Returns
    -------
    dict of str to str
    """
    svgs = {g.id: responses_svg(g) for g in content.response_groups}
    svgs.update({f.id: overlay_svg(f) for f in content.overlays})
    if content.frequency is not None:
        svgs[content.frequency.id] = frequency_svg(content.frequency)
    svgs.update({f.id: value_set_svg(f) for f in content.value_sets})
    svgs.update(diagram_svgs(content.diagrams))
    rob = content.robustness
    if rob is not None and rob.sensitivity is not None:
        svgs[rob.sensitivity.id] = sensitivity_svg(rob.sensitivity)
    if rob is not None and rob.zero_exclusion is not None:
        svgs[rob.zero_exclusion.id] = zero_exclusion_svg(rob.zero_exclusion)
    return svgs
