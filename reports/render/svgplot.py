"""A small SVG plot writer: axes with nice ticks, lines, bands, polygons, markers and legends, written as text.

The report's figures (:mod:`reports.render.figures`) are a few dozen panels
of a few hundred points each; writing their SVG directly takes milliseconds,
where a general plotting library spends seconds per figure on artists,
layout and font lookup. What is written is what is wanted: coordinates
rounded to 0.1 pt, no metadata, no ids but the figure's own (unique per
page), text as ``<text>`` in DejaVu Sans (Chromium and Typst both render it).

Units are points (1/72 inch): the root ``<svg>`` has ``width="…pt"`` and a
``viewBox`` in the same units, so a figure's printed size fixes its text
size. Every function returns SVG markup as a string; an :class:`Axes` is a
frozen mapping from data to the page, nothing here keeps state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence
from xml.sax.saxutils import escape, quoteattr

import numpy as np

__all__ = ["Axes", "nice_ticks", "log_ticks", "tick_label", "text_width", "text", "path", "band", "polygon",
           "hline", "vline", "frame", "marker", "legend", "document", "PALETTE", "DASHES"]

#: Font of every text element.
FONT = "DejaVu Sans, Verdana, sans-serif"

#: Distinguishable colours (Okabe–Ito, then four darker tones), in order of use.
PALETTE = ("#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#8c510a",
           "#7b3294", "#1b7837", "#a50026", "#4d4d4d")

#: Dash patterns (``stroke-dasharray``; ``""`` solid) paired with :data:`PALETTE` entries.
DASHES = ("", "5 2", "1.5 1.5", "6 2 1.5 2", "", "5 2", "1.5 1.5", "6 2 1.5 2", "", "5 2", "1.5 1.5", "6 2 1.5 2")


def _n(v: float) -> str:
    """A coordinate: one decimal, no trailing ``.0``, no ``-0`` (rounded to the tenth as the paths' points are)."""
    return _tenths(round(float(v) * 10))


@dataclass(frozen=True, slots=True)
class Axes:
    """A panel: its box on the page [pt] and the data range it shows.

    Attributes
    ----------
    x, y, width, height : float
        The plotting box, ``(x, y)`` its top-left corner [pt].
    xlim, ylim : tuple of float
        Data shown, ``(low, high)``; data outside ``ylim`` is drawn at the edge (callers mark it).
    xlog : bool
        Logarithmic x axis (``xlim`` > 0).
    """

    x: float
    y: float
    width: float
    height: float
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    xlog: bool = False

    def __post_init__(self) -> None:
        if not (self.xlim[1] > self.xlim[0] and self.ylim[1] > self.ylim[0]):
            raise ValueError(f"Axes: xlim {self.xlim} and ylim {self.ylim} must be increasing")
        if self.xlog and self.xlim[0] <= 0:
            raise ValueError(f"Axes.xlim: {self.xlim} must be positive on a logarithmic axis")

    def px(self, v) -> np.ndarray:
        """Data x → page x [pt]."""
        v = np.asarray(v, dtype=float)
        lo, hi = self.xlim
        if self.xlog:
            v, lo, hi = np.log10(v), math.log10(lo), math.log10(hi)
        return self.x + (v - lo) / (hi - lo) * self.width

    def py(self, v) -> np.ndarray:
        """Data y → page y [pt], clamped to the box."""
        lo, hi = self.ylim
        v = np.clip(np.asarray(v, dtype=float), lo, hi)  # NaN stays NaN: a gap
        return self.y + (hi - v) / (hi - lo) * self.height


def nice_ticks(lo: float, hi: float, n: int = 4) -> list[float]:
    """About ``n`` round tick values (steps 1, 2, 2.5, 5 × 10^k) inside ``[lo, hi]``.

    Examples
    --------
    >>> nice_ticks(0, 10)
    [0.0, 2.5, 5.0, 7.5, 10.0]
    >>> nice_ticks(-0.3, 1.2, 3)
    [0.0, 0.5, 1.0]
    >>> nice_ticks(-7, 8.5, 3)  # step 10 would leave one tick
    [-5.0, 0.0, 5.0]
    """
    if not hi > lo:
        return [lo]
    raw = (hi - lo) / max(n, 1)
    mag = 10 ** math.floor(math.log10(raw))
    steps = [m * mag for m in (0.5, 1, 2, 2.5, 5, 10)]
    k = next(i for i, step in enumerate(steps) if step >= raw)
    while True:  # the smallest nice step >= raw, or a smaller one when that leaves fewer than two ticks
        step = steps[k]
        first = math.ceil(lo / step - 1e-9)
        ticks = [round(j * step, 12) + 0.0 for j in range(first, int(math.floor(hi / step + 1e-9)) + 1)]
        if len(ticks) >= 2 or k == 0:
            return ticks
        k -= 1


def log_ticks(lo: float, hi: float) -> list[float]:
    """The decades ``10^k`` inside ``[lo, hi]`` (``lo > 0``)."""
    return [10.0 ** k for k in range(math.ceil(math.log10(lo) - 1e-9), math.floor(math.log10(hi) + 1e-9) + 1)]


def tick_label(v: float, ticks: Sequence[float] = ()) -> str:
    """A tick's text: the decimals its axis's step needs (the same for every tick of the axis), a true minus sign.

    Examples
    --------
    >>> [tick_label(t, [0, 2.5, 5]) for t in (0, 2.5, 5)]
    ['0.0', '2.5', '5.0']
    >>> tick_label(-0.5, [-0.5, 0, 0.5])
    '−0.5'
    """
    step = min((abs(b - a) for a, b in zip(ticks, ticks[1:])), default=abs(v) or 1.0)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step > 0 else 0
    if any(abs(round(t * 10 ** decimals) - t * 10 ** decimals) > 1e-6 for t in ticks):
        decimals += 1
    s = f"{v:.{decimals}f}"
    return s.replace("-", "−") if v < 0 and float(s) != 0 else s.lstrip("-")


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(v: float) -> str:
    """``10⁻²`` for 0.01; plain for 1, 10, 100."""
    k = round(math.log10(v))
    return f"{v:g}" if 0 <= k <= 2 else "10" + str(k).translate(_SUPERSCRIPT)


def text_width(s: str, size: float) -> float:
    """An estimate of a DejaVu Sans string's width [pt] at ``size`` [pt] (0.6 em per character)."""
    narrow = sum(ch in "iljt.,:;|!'()[] " for ch in s)
    combining = sum(0x300 <= ord(ch) < 0x370 for ch in s)
    return size * (0.62 * (len(s) - narrow - combining) + 0.33 * narrow)


def text(x: float, y: float, s: str, *, size: float, anchor: str = "start", weight: str = "", fill: str = "",
         rotate: bool = False, cls: str = "") -> str:
    """One ``<text>``; ``y`` is the baseline; ``rotate`` turns it 90° counter-clockwise about ``(x, y)``."""
    attrs = f'x="{_n(x)}" y="{_n(y)}" font-size="{size:g}"'
    if anchor != "start":
        attrs += f' text-anchor="{anchor}"'
    if weight:
        attrs += f' font-weight="{weight}"'
    if fill:
        attrs += f' fill="{fill}"'
    if rotate:
        attrs += f' transform="rotate(-90 {_n(x)} {_n(y)})"'
    if cls:
        attrs += f' class="{cls}"'
    return f"<text {attrs}>{escape(s)}</text>"


def _points(xs: np.ndarray, ys: np.ndarray) -> str:
    """``M x y L x y x y …`` at 0.1 pt; repeated points and the inner points of level runs left out.

    A NaN in ``ys`` ends the line; the next finite point starts a new one (``M``).
    """
    finite = np.isfinite(ys)
    if not finite.all():
        cuts = np.flatnonzero(np.diff(finite.astype(int)))
        parts = np.split(np.arange(ys.size), cuts + 1)
        return " ".join(_points(xs[k], ys[k]) for k in parts if finite[k[0]])
    px, py = (np.rint(np.asarray(v, dtype=float) * 10).astype(np.int64) for v in (xs, ys))  # in 0.1 pt
    keep = np.ones(px.size, dtype=bool)  # the first and the last point always
    if px.size > 2:
        inner = slice(1, -1)
        level = (py[:-2] == py[inner]) & (py[inner] == py[2:])
        repeated = (px[inner] == px[:-2]) & (py[inner] == py[:-2])
        keep[inner] = ~(level | repeated)
    kept = [f"{_tenths(a)} {_tenths(b)}" for a, b in zip(px[keep].tolist(), py[keep].tolist())]
    return "M " + kept[0] + " L " + " ".join(kept[1:] if len(kept) > 1 else kept)


def _tenths(k: int) -> str:
    """A coordinate given in tenths: ``123`` → ``12.3``, ``120`` → ``12``, ``-5`` → ``-0.5``, ``0`` → ``0``."""
    whole, tenth = divmod(abs(k), 10)
    text = f"{whole}.{tenth}" if tenth else str(whole)
    return "-" + text if k < 0 else text


def path(ax: Axes, x, y, *, color: str, width: float = 1.0, dash: str = "", opacity: float = 1.0) -> str:
    """A polyline through ``(x, y)`` (values beyond ``ax.ylim`` drawn at the edge, NaN left out)."""
    style = f'fill="none" stroke="{color}" stroke-width="{width:g}" stroke-linejoin="round"'
    if dash:
        style += f' stroke-dasharray="{dash}"'
    if opacity < 1:
        style += f' stroke-opacity="{opacity:g}"'
    return f'<path {style} d="{_points(ax.px(x), ax.py(y))}"/>'


def band(ax: Axes, x, low, high, *, color: str, opacity: float = 1.0) -> str:
    """The filled region between ``low`` and ``high`` over ``x``: one path (one closed part per run of points
    where both are defined; NaN leaves a gap)."""
    x, low, high = (np.asarray(a, dtype=float) for a in (x, low, high))
    ok = ~(np.isnan(low) | np.isnan(high))
    if not ok.any():
        return ""
    edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(np.int8), 0]))
    parts = []
    for start, stop in zip(edges[::2], edges[1::2]):
        xr, lo, hi = x[start:stop], low[start:stop], high[start:stop]
        xs = np.concatenate([ax.px(xr), ax.px(xr[::-1])])
        ys = np.concatenate([ax.py(hi), ax.py(lo[::-1])])
        parts.append(f"{_points(xs, ys)} Z")
    alpha = f' fill-opacity="{opacity:g}"' if opacity < 1 else ""
    return f'<path fill="{color}"{alpha} stroke="none" d="{" ".join(parts)}"/>'


def polygon(ax: Axes, x, y, *, fill: str, opacity: float, stroke: str, width: float = 1.0) -> str:
    """A closed polygon, filled and outlined."""
    return (f'<path fill="{fill}" fill-opacity="{opacity:g}" stroke="{stroke}" stroke-width="{width:g}" '
            f'd="{_points(ax.px(x), ax.py(y))} Z"/>')


def hline(ax: Axes, v: float, *, color: str, width: float = 0.8, dash: str = "") -> str:
    """A horizontal line across the panel at data ``y = v`` (nothing when outside ``ylim``)."""
    if not ax.ylim[0] <= v <= ax.ylim[1]:
        return ""
    y = float(ax.py(v))
    d = f' stroke-dasharray="{dash}"' if dash else ""
    return f'<path stroke="{color}" stroke-width="{width:g}"{d} d="M {_n(ax.x)} {_n(y)} H {_n(ax.x + ax.width)}"/>'


def vline(ax: Axes, v: float, *, color: str, width: float = 0.8, dash: str = "") -> str:
    """A vertical line across the panel at data ``x = v`` (nothing when outside ``xlim``)."""
    if not ax.xlim[0] <= v <= ax.xlim[1]:
        return ""
    x = float(ax.px(v))
    d = f' stroke-dasharray="{dash}"' if dash else ""
    return f'<path stroke="{color}" stroke-width="{width:g}"{d} d="M {_n(x)} {_n(ax.y)} V {_n(ax.y + ax.height)}"/>'


def frame(ax: Axes, *, size: float, xticks: Iterable[float] | None = None, yticks: Iterable[float] | None = None,
          xlabels: bool = True, ylabels: bool = True, grid: bool = True) -> str:
    """The panel's box, ticks, tick labels (class ``tick``) and light grid lines."""
    out = [f'<rect x="{_n(ax.x)}" y="{_n(ax.y)}" width="{_n(ax.width)}" height="{_n(ax.height)}" fill="none" '
           f'stroke="#555" stroke-width="0.6"/>']
    lines = []
    if xticks is None:
        xticks = log_ticks(*ax.xlim) if ax.xlog else nice_ticks(*ax.xlim, n=5)
    if yticks is None:
        yticks = nice_ticks(*ax.ylim, n=3)
    xticks, yticks = list(xticks), list(yticks)
    bottom = ax.y + ax.height
    for t in xticks:
        x = float(ax.px(t))
        lines.append(f"M {_n(x)} {_n(bottom)} v 2.5")
        if grid and ax.xlim[0] < t < ax.xlim[1]:
            out.append(f'<path stroke="#000" stroke-opacity="0.09" stroke-width="0.5" d="M {_n(x)} {_n(ax.y)} '
                       f'V {_n(bottom)}"/>')
        if xlabels:
            label = decade_label(t) if ax.xlog else tick_label(t, xticks)
            out.append(text(x, bottom + 3 + size, label, size=size, anchor="middle", cls="tick"))
    for t in yticks:
        y = float(ax.py(t))
        lines.append(f"M {_n(ax.x)} {_n(y)} h -2.5")
        if grid and ax.ylim[0] < t < ax.ylim[1]:
            out.append(f'<path stroke="#000" stroke-opacity="0.09" stroke-width="0.5" d="M {_n(ax.x)} {_n(y)} '
                       f'H {_n(ax.x + ax.width)}"/>')
        if ylabels:
            out.append(text(ax.x - 3.5, y + 0.35 * size, tick_label(t, yticks), size=size, anchor="end", cls="tick"))
    if lines:
        out.append(f'<path stroke="#555" stroke-width="0.6" d="{" ".join(lines)}"/>')
    return "".join(out)


def marker(ax: Axes, x: float, y: float, label: str, *, size: float, color: str = "#a50026") -> str:
    """A clipped or off-sample extreme: a triangle at the panel's edge pointing out, and its value.

    ``y`` above ``ax.ylim`` points up at the top edge, below it down at the
    bottom edge; inside, the triangle sits on the point.
    """
    px = float(ax.px(x))
    up = y >= ax.ylim[1] or (y > ax.ylim[0] and y >= (ax.ylim[0] + ax.ylim[1]) / 2)
    py = float(ax.py(y))
    h = 4.2
    tri = (f"M {_n(px - 2.6)} {_n(py + h)} L {_n(px + 2.6)} {_n(py + h)} L {_n(px)} {_n(py)} Z" if up else
           f"M {_n(px - 2.6)} {_n(py - h)} L {_n(px + 2.6)} {_n(py - h)} L {_n(px)} {_n(py)} Z")
    left = px + 4 + text_width(label, size) <= ax.x + ax.width
    tx = px + 4 if left else px - 4
    ty = py + h + 0.2 * size if up else py - h + 0.8 * size
    ty = min(max(ty, ax.y + size), ax.y + ax.height - 1)
    return (f'<path class="clip-mark" fill="{color}" stroke="none" d="{tri}"/>'
            + text(tx, ty, label, size=size, anchor="start" if left else "end", fill=color, cls="clip-label"))


def legend(entries: Sequence[tuple[str, dict]], x: float, y: float, width: float, *, size: float,
           swatch: float = 16.0, gap: float = 10.0) -> tuple[str, float]:
    """Legend entries laid out in rows from ``(x, y)`` within ``width``; returns the markup and its height [pt].

    Each entry is ``(label, style)``, the style one of ``{"line": colour,
    "dash": …, "width": …}``, ``{"fill": colour, "opacity": …}`` (with an
    optional ``"line"`` through it), ``{"marker": colour}`` (a triangle) or
    ``{"cross": colour}``.
    """
    out, cx, row = [], x, 0
    line_h = size * 1.45
    for label, style in entries:
        w = swatch + 3 + text_width(label, size)
        if cx > x and cx + w > x + width:
            cx, row = x, row + 1
        cy = y + row * line_h + line_h / 2
        if "fill" in style:
            op = style.get("opacity", 1.0)
            out.append(f'<rect x="{_n(cx)}" y="{_n(cy - 3.5)}" width="{_n(swatch)}" height="7" fill="{style["fill"]}"'
                       + (f' fill-opacity="{op:g}"' if op < 1 else "") + "/>")
            if "line" in style:
                out.append(f'<path stroke="{style["line"]}" stroke-width="{style.get("width", 1.0):g}" '
                           f'd="M {_n(cx)} {_n(cy)} h {_n(swatch)}"/>')
        elif "cross" in style:
            out.append(f'<path stroke="{style["cross"]}" stroke-width="1.5" d="M {_n(cx + swatch / 2 - 3)} '
                       f'{_n(cy - 3)} l 6 6 M {_n(cx + swatch / 2 - 3)} {_n(cy + 3)} l 6 -6"/>')
        elif "marker" in style:
            out.append(f'<path fill="{style["marker"]}" d="M {_n(cx + swatch / 2 - 2.6)} {_n(cy + 2.1)} '
                       f'l 5.2 0 l -2.6 -4.2 Z"/>')
        else:
            dash = f' stroke-dasharray="{style["dash"]}"' if style.get("dash") else ""
            out.append(f'<path stroke="{style["line"]}" stroke-width="{style.get("width", 1.2):g}"{dash} '
                       f'd="M {_n(cx)} {_n(cy)} h {_n(swatch)}"/>')
        out.append(text(cx + swatch + 3, cy + 0.35 * size, label, size=size))
        cx += w + gap
    return "".join(out), (row + 1) * line_h if entries else 0.0


def document(fig_id: str, width: float, height: float, title: str, body: Sequence[str]) -> str:
    """The root ``<svg>``: id, size [pt], an accessible name (``<title>``, ``aria-labelledby``), the body."""
    return (f'<svg id="{fig_id}" xmlns="http://www.w3.org/2000/svg" role="img" aria-labelledby="{fig_id}-title" '
            f'width="{_n(width)}pt" height="{_n(height)}pt" viewBox="0 0 {_n(width)} {_n(height)}" '
            f'font-family={quoteattr(FONT)} fill="#1b1f23">'
            f'<title id="{fig_id}-title">{escape(title)}</title>'
            f'<rect width="100%" height="100%" fill="#fff"/>' + "".join(body) + "</svg>")
