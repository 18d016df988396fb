"""Figures of a report: matplotlib drawings of :mod:`reports.render.content`'s figure data, as SVG strings.

Drawing only: every number comes from the content model. Each function
returns one self-contained ``<svg>`` element (no XML prolog, no external
reference) with the figure's stable id, fit for inline HTML and for Typst's
``image`` (text stays ``<text>`` in DejaVu Sans, ``svg.fonttype = "none"``:
a third of the size of glyph paths; Chromium and Typst both render it — Typst
finds DejaVu Sans among the system fonts or in matplotlib's ``mpl-data/fonts/ttf``). matplotlib runs on its Agg/SVG backends through
:class:`matplotlib.figure.Figure` — pyplot's global state is never touched.
"""

from __future__ import annotations

import io
import re

import matplotlib
import numpy as np
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .content import FrequencyFigure, ResponseFigure, ResponseGroup, ValueSetFigure

__all__ = ["responses_svg", "response_svg", "frequency_svg", "value_set_svg", "WIDTH"]

#: Figure width [inch]; heights follow from the panels.
WIDTH = 6.4

_STYLE = {
    "svg.fonttype": "none", "svg.hashsalt": "dobsmc", "font.family": "DejaVu Sans", "font.size": 8.5, "axes.titlesize": 9, "axes.labelsize": 8.5,
    "legend.fontsize": 7.5, "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "axes.grid": True, "grid.alpha": 0.3,
    "lines.linewidth": 1.1, "path.simplify": True, "path.simplify_threshold": 0.5, "savefig.dpi": 72,
}
_BAND = "#9ecae1"
_LINE = "#08519c"
_OWN = "#3182bd"
_TRUTH = "#d62728"
_REF = "#555555"


def _svg(fig: Figure, fig_id: str) -> str:
    """The figure as one inline ``<svg>`` element with ``id`` and a ``role``."""
    buf = io.StringIO()
    with matplotlib.rc_context(_STYLE):
        FigureCanvasSVG(fig)
        fig.savefig(buf, format="svg", metadata={"Date": None})
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    text = re.sub(r"<metadata>.*?</metadata>\s*", "", text, flags=re.S)
    text = _DECIMALS.sub(r"\1", text)  # 0.1 pt is finer than any screen or print needs
    text = " ".join(line.strip() for line in text.splitlines()).replace("> <", "><")
    # ids unique in a page holding many figures: drop the ids nothing refers to, prefix the others
    used = set(re.findall(r'(?:href="#|url\(#)([\w.-]+)', text))
    text = re.sub(r'\sid="([^"]+)"', lambda m: m.group(0) if m.group(1) in used else "", text)
    short = {old: f"{fig_id}-{k}" for k, old in enumerate(sorted(used))}
    text = re.sub(r'(id="|href="#|url\(#)([\w.-]+)', lambda m: m.group(1) + short.get(m.group(2), m.group(2)), text)
    return text.replace("<svg ", f'<svg id="{fig_id}" role="img" ', 1)


_DECIMALS = re.compile(r"(\d\.\d)\d+(?![^(<]*\))")  # not inside transforms: glyph scale(0.015625) must stay


def _figure(height: float, *, top: float = 0.5, bottom: float = 0.45, left: float = 0.62, right: float = 0.12,
            hspace: float = 0.12, wspace: float = 0.25) -> Figure:
    """A figure with fixed margins [inch] (no layout engine: one draw, predictable sizes)."""
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=(WIDTH, height))
        fig.subplots_adjust(left=left / WIDTH, right=1 - right / WIDTH, bottom=bottom / height, top=1 - top / height,
                            hspace=hspace, wspace=wspace)
        return fig


def response_svg(fig_data: ResponseFigure) -> str:
    """Output, control signal and DOB estimate of one controller under one disturbance (stacked panels).

    Parameters
    ----------
    fig_data : reports.render.content.ResponseFigure

    Returns
    -------
    str
        An ``<svg>`` element with ``id = fig_data.id``.
    """
    with matplotlib.rc_context(_STYLE):
        n = len(fig_data.panels)
        fig = _figure(1.3 * n + 1.05, top=0.62)
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        t = fig_data.time
        handles: dict[str, object] = {}
        for ax, p in zip(axes, fig_data.panels):
            b = p.band
            handles["envelope"] = ax.fill_between(t, b.low, b.high, color=_BAND, alpha=0.7, linewidth=0)
            if p.quantity == "control" and b.line_low is not None:
                handles["own"] = ax.fill_between(t, b.line_low, b.line_high, color=_OWN, alpha=0.85, linewidth=0)
            elif p.quantity == "output" and b.line is not None:
                (handles["line"],) = ax.plot(t, b.line, color=_LINE)
            if p.quantity == "dob":
                if b.line is not None:
                    (handles["dhat"],) = ax.plot(t, b.line, color=_LINE)
                if p.truth is not None:
                    (handles["truth"],) = ax.plot(t, p.truth, color=_TRUTH, linestyle="--", linewidth=1.0)
            if p.reference is not None:
                handles["ref"] = ax.axhline(p.reference, color=_REF, linestyle=":", linewidth=0.9)
            if fig_data.disturbance_start is not None:
                handles["onset"] = ax.axvline(fig_data.disturbance_start, color="#888888", linewidth=0.7,
                                              linestyle="-.")
            if p.quantity == "control":
                lo, hi = float(np.percentile(b.low, 0.5)), float(np.percentile(b.high, 99.5))
                pad = 0.12 * max(hi - lo, 1e-6)
                ax.set_ylim(lo - pad, hi + pad)
            ax.set_ylabel({"output": "output y", "control": "control u", "dob": "d and d̂"}.get(p.quantity, p.ylabel))
            ax.margins(x=0)
        axes[-1].set_xlabel("time t [s]")
        drawn = fig_data.line_name
        names = {"envelope": f"min/max over {fig_data.plants} plants", "line": f"output, {drawn}",
                 "own": f"u of the {drawn} (band: chattering)", "dhat": f"estimate d̂, {drawn}",
                 "truth": "true disturbance d", "ref": "reference r", "onset": "disturbance onset"}
        keys = [k for k in names if k in handles]
        fig.legend([handles[k] for k in keys], [names[k] for k in keys], loc="upper left",
                   bbox_to_anchor=(0.62 / WIDTH, 1 - 0.2 / fig.get_figheight()), ncols=3, frameon=False,
                   handlelength=1.6, columnspacing=1.0)
        fig.suptitle(f"{fig_data.controller}, {fig_data.disturbance} disturbance — drawn plant: "
                     f"{fig_data.line_label.split(' (')[0]}", x=0.62 / WIDTH, y=1 - 0.04 / fig.get_figheight(),
                     ha="left", va="top", fontsize=9)
        return _svg(fig, fig_data.id)


def responses_svg(group: ResponseGroup) -> str:
    """Every controller under one disturbance: rows = controllers, columns = output y, control u, DOB estimate.

    Parameters
    ----------
    group : reports.render.content.ResponseGroup

    Returns
    -------
    str
        An ``<svg>`` element with ``id = group.id``.
    """
    quantities = ("output", "control", "dob")
    with matplotlib.rc_context(_STYLE):
        rows = len(group.figures)
        fig = _figure(1.05 * rows + 0.95, top=0.55, left=0.78, right=0.1, hspace=0.16, wspace=0.3)
        axes = fig.subplots(rows, 3, sharex=True, squeeze=False)
        handles: dict[str, object] = {}
        for r, f in enumerate(group.figures):
            panels = {p.quantity: p for p in f.panels}
            for col, q in enumerate(quantities):
                ax = axes[r, col]
                ax.margins(x=0)
                ax.grid(False)
                ax.tick_params(length=2, pad=1.5)
                ax.yaxis.set_major_locator(MaxNLocator(3))
                if r == 0:
                    ax.set_title({"output": "output y", "control": "control u",
                                  "dob": "DOB estimate d̂ and true d"}[q], fontsize=8.5)
                if col == 0:
                    ax.set_ylabel(f.controller, fontsize=8.5, fontweight="bold")
                p = panels.get(q)
                if p is None:
                    ax.text(0.5, 0.5, "no DOB", transform=ax.transAxes, ha="center", va="center", color="#888888")
                    ax.set_yticks([])
                    continue
                b = p.band
                handles["envelope"] = ax.fill_between(f.time, b.low, b.high, color=_BAND, alpha=0.75, linewidth=0)
                if q == "control" and b.line_low is not None:
                    handles["own"] = ax.fill_between(f.time, b.line_low, b.line_high, color=_OWN, alpha=0.9,
                                                     linewidth=0)
                    lo, hi = float(np.percentile(b.low, 0.5)), float(np.percentile(b.high, 99.5))
                    pad = 0.12 * max(hi - lo, 1e-6)
                    ax.set_ylim(lo - pad, hi + pad)
                elif b.line is not None:
                    (handles["line" if q == "output" else "dhat"],) = ax.plot(f.time, b.line, color=_LINE,
                                                                            linewidth=0.9)
                if p.truth is not None:
                    (handles["truth"],) = ax.plot(f.time, p.truth, color=_TRUTH, linestyle="--", linewidth=0.8)
                if p.reference is not None:
                    handles["ref"] = ax.axhline(p.reference, color=_REF, linestyle=":", linewidth=0.8)
                if f.disturbance_start is not None:
                    handles["onset"] = ax.axvline(f.disturbance_start, color="#888888", linewidth=0.6,
                                                  linestyle="-.")
        for ax in axes[-1]:
            ax.set_xlabel("time t [s]")
        plants = group.figures[0].plants
        drawn = group.figures[0].line_name if len({f.line_name for f in group.figures}) == 1 else "drawn plant"
        names = {"envelope": f"min/max over {plants} plants", "line": f"y, {drawn}",
                 "own": f"u, {drawn} (band = chattering)", "dhat": f"d̂, {drawn}", "truth": "true d",
                 "ref": "reference r", "onset": "disturbance onset"}
        keys = [k for k in names if k in handles]
        fig.legend([handles[k] for k in keys], [names[k] for k in keys], loc="upper left", ncols=4, frameon=False,
                   bbox_to_anchor=(0.5 / WIDTH, 1 - 0.02 / fig.get_figheight()), handlelength=1.5, columnspacing=0.9,
                   fontsize=7.2)
        return _svg(fig, group.id)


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
    with matplotlib.rc_context(_STYLE):
        fig = _figure(3.4, top=0.3, bottom=1.05, wspace=0.3)
        axes = fig.subplots(1, 2, sharex=True)
        colors = matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(fig_data.labels)))
        for ax, data, title in ((axes[0], fig_data.s_db, "|S_DOB(jω)|: d → y"),
                                (axes[1], fig_data.t_db, "|T_DOB(jω)|: noise → y")):
            for row, label, color in zip(data, fig_data.labels, colors):
                ax.semilogx(fig_data.omega, row, color=color, linewidth=0.9, label=label)
            ax.set_title(title, loc="left")
            ax.set_xlabel("frequency ω [rad/s]")
            ax.set_ylabel("magnitude [dB]")
            ax.margins(x=0)
        axes[1].set_ylim(max(float(np.min(fig_data.t_db)), -120.0), float(np.max(fig_data.t_db)) + 5)
        axes[0].set_ylim(max(float(np.min(fig_data.s_db)), -120.0), float(np.max(fig_data.s_db)) + 5)
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncols=4, fontsize=7, frameon=False,
                   title="vertex plant (numerator / denominator Kharitonov polynomials)", title_fontsize=7.5)
        return _svg(fig, fig_data.id)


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
    with matplotlib.rc_context(_STYLE):
        fig = _figure(3.0, top=0.3, right=2.45)
        ax = fig.subplots()
        colors = matplotlib.colormaps["plasma"](np.linspace(0, 0.85, len(fig_data.omegas)))
        for poly, w, d, color in zip(fig_data.polygons, fig_data.omegas, fig_data.distances, colors):
            ax.fill(poly[:, 0], poly[:, 1], color=color, alpha=0.35, linewidth=0)
            ax.plot(poly[:, 0], poly[:, 1], color=color, linewidth=1.0, label=f"ω = {w:g} rad/s (distance {d:.2f})")
        ax.plot([0], [0], marker="x", color="black", markersize=8, markeredgewidth=1.8, linestyle="none",
                label="origin")
        ax.axhline(0, color="#888888", linewidth=0.6)
        ax.axvline(0, color="#888888", linewidth=0.6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("Re δ(jω) / |centre|")
        ax.set_ylabel("Im δ(jω) / |centre|")
        ax.set_title(f"{fig_data.controller}: value set of δ(jω) over the box", loc="left")
        ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=7)
        return _svg(fig, fig_data.id)
