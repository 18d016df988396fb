"""The robustness-margins section: worst-case margins over the box per controller, |S| and |T| bands, ρ(ω).

Part of :mod:`reports.render.content` (see its docstring for the whole
model). Everything is read from the verification rows' ``margins`` and
``frequency_response`` objects (:mod:`reports.run.robustness`), all of them
about the continuous-time loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from reports.result.study_result import StudyResult

from .formatting import format_number

__all__ = ["MarginRow", "MarginTable", "SensitivityPanel", "SensitivityFigure", "ZeroExclusionFigure",
           "RobustnessContent", "robustness_content", "dob_bands"]

#: The margin table's columns: ``(key, title, unit)``, after the controller.
MARGIN_COLUMNS = (
    ("ms", "Ms", ""), ("mt", "Mt", ""), ("gain_margin", "gain margin", ""), ("phase_margin", "phase margin", "°"),
    ("disk_margin", "disk margin α", ""), ("stability_radius", "stability radius ρ", ""),
)


@dataclass(frozen=True, slots=True)
class MarginRow:
    """One controller's worst-case margins over the box.

    Attributes
    ----------
    controller : str
    cells : tuple of str
        In :data:`MARGIN_COLUMNS` order; ``"∞"`` for an infinite margin
        (no crossover), ``"—"`` when not computed.
    tolerated : str
        The stability radius in words (``"±34.4 % (declared ±20 %)"``), or ``"—"``.
    worst : str
        Where Ms and the stability radius are attained (frequency and plant).
    note : str
        Why the margins are missing (an empty string when present).
    """

    controller: str
    cells: tuple[str, ...]
    tolerated: str
    worst: str
    note: str


@dataclass(frozen=True, slots=True)
class MarginTable:
    """Every controller's row (:class:`MarginRow`), the column titles and the table's note."""

    columns: tuple[tuple[str, str, str], ...]
    rows: tuple[MarginRow, ...]
    note: str


@dataclass(frozen=True, slots=True)
class SensitivityPanel:
    """One controller's |S(jω)| and |T(jω)| over the box [dB].

    Attributes
    ----------
    controller : str
    s_min, s_max, s_nominal, t_min, t_max, t_nominal : numpy.ndarray
        20·log10 of the magnitudes on the figure's ω.
    ms, mt : tuple of (float, float) or None
        ``(ω, dB)`` of the worst case over the box (None when it is not at a
        finite frequency inside the plotted range).
    """

    controller: str
    s_min: np.ndarray
    s_max: np.ndarray
    s_nominal: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    t_nominal: np.ndarray
    ms: tuple[float, float] | None
    mt: tuple[float, float] | None


@dataclass(frozen=True, slots=True)
class SensitivityFigure:
    """Outer-loop |S| and |T| bands, one row per controller (``id = "fig-sensitivity"``)."""

    id: str
    omega: np.ndarray
    panels: tuple[SensitivityPanel, ...]
    caption: str


@dataclass(frozen=True, slots=True)
class ZeroExclusionFigure:
    """ρ(ω) of every controller on one axis (``id = "fig-zero-exclusion"``).

    Attributes
    ----------
    omega : numpy.ndarray
    controllers : tuple of str
    curves : tuple of numpy.ndarray
        ρ(ω) per controller (``inf`` where the box does not move δ(jω)).
    minima : tuple of (float, float) or None
        ``(ω*, ρ*)`` of each controller's stability radius when ``ω*`` is
        finite and inside the plotted range.
    limit : float
        Top of the y axis; curves above it leave the axis (said in the caption).
    caption : str
    """

    id: str
    omega: np.ndarray
    controllers: tuple[str, ...]
    curves: tuple[np.ndarray, ...]
    minima: tuple[tuple[float, float] | None, ...]
    limit: float
    caption: str


@dataclass(frozen=True, slots=True)
class RobustnessContent:
    """The section's table and figures (figures None when no controller has the data)."""

    table: MarginTable
    sensitivity: SensitivityFigure | None
    zero_exclusion: ZeroExclusionFigure | None


def _value(entry: Mapping[str, Any] | None, unit: str = "") -> str:
    if entry is None:
        return "—"
    v = entry.get("value")
    if v is None:
        return "∞" if entry.get("infinite") else "—"
    return f"{format_number(v, 3)}{unit}"


def _frequency_text(f) -> str:
    if f is None:
        return ""
    return "ω → ∞" if f == "inf" else f"ω = {format_number(f, 3)} rad/s"


def _row(name: str, margins: Mapping[str, Any] | None) -> MarginRow:
    if margins is None:
        return MarginRow(name, tuple("—" for _ in MARGIN_COLUMNS), "—", "—", "no linear loop: no margins")
    cells = tuple(_value(margins.get(key), unit) for key, _, unit in MARGIN_COLUMNS)
    r = margins["stability_radius"]
    tolerated = "—"
    if r.get("tolerated") is not None:
        tolerated = (f"±{format_number(100 * r['tolerated'], 3)} % "
                     f"(declared ±{format_number(100 * r['declared_tolerance'], 3)} %)")
    elif r.get("value") is None:
        tolerated = "any scaling"
    ms = margins["ms"]
    parts = []
    if ms.get("value") is not None:
        parts.append(f"Ms at {_frequency_text(ms.get('frequency'))}" + (f" on {ms['segment'].split(',')[0]}"
                                                                          if ms.get("segment") else ""))
    if r.get("value") is not None:
        parts.append(f"ρ at {_frequency_text(r.get('frequency'))}")
    note = "" if ms.get("value") is not None else ms.get("reason", "")
    return MarginRow(name, cells, tolerated, "; ".join(parts) or "—", note)


def _db(values) -> np.ndarray:
    v = np.asarray([np.nan if x is None else x for x in values], dtype=float)
    with np.errstate(divide="ignore"):
        return (20 * np.log10(np.maximum(v, 1e-12))).astype(np.float32)


def _point(entry: Mapping[str, Any], omega: np.ndarray, *, db: bool = True) -> tuple[float, float] | None:
    """``(ω, value)`` of a worst case to mark (the value in dB when ``db``); None when it is not at a finite
    frequency inside the plotted range."""
    f, v = entry.get("frequency"), entry.get("value")
    if v is None or f is None or f == "inf" or not omega[0] <= f <= omega[-1]:
        return None
    return float(f), float(20 * math.log10(max(v, 1e-12))) if db else float(v)


def robustness_content(result: StudyResult) -> RobustnessContent | None:
    """The section's content from the verification rows; None when no controller has a ``margins`` object.

    Parameters
    ----------
    result : StudyResult

    Returns
    -------
    RobustnessContent or None
    """
    rows = [c.row for c in result.controllers]
    if not any(r.get("margins") for r in rows):
        return None
    table = MarginTable(MARGIN_COLUMNS, tuple(_row(r["name"], r.get("margins")) for r in rows), (
        "Worst case over the whole plant box of the continuous-time loop (the loop broken at the plant input, "
        "controller, DOB and low-pass filter in it): peak sensitivity Ms = max|S(jω)|, S = 1/(1 + L), "
        "Mt = max|T(jω)|, the gain margin (the factor the loop gain can grow by before the loop fails; ∞: it "
        "never fails by growing, though a conditionally stable loop may fail when its gain shrinks), the phase "
        "margin, and the symmetric disk margin α "
        "(1/max|S − 1/2|; α = 2 is the ideal). The extremes over the box lie on the generalized Kharitonov "
        "segment plants; between frequency points each is bounded rigorously (interval enclosures), and the "
        "value shown is attained at the plant named in results.json. The stability radius ρ is the largest "
        "scaling of the box about its centre for which the loop stays robustly stable (ρ > 1: stable beyond the "
        "declared box). The digital loop at h is not an interval family; its margins are not computed."
        + "".join(f" Note: {n}." for n in result.notes)))
    with_curves = [(r["name"], r["margins"], r["frequency_response"]) for r in rows
                   if r.get("margins") and r.get("frequency_response")]
    if not with_curves:
        return RobustnessContent(table, None, None)
    omega = _common_grid([f["omega"] for _, _, f in with_curves])
    sensitivity = zero = None
    banded = [(n, m, f) for n, m, f in with_curves if f.get("s")]
    if banded:
        panels = []
        for name, m, f in banded:
            s, t = ({k: _on(omega, f["omega"], f[q][k]) for k in ("min", "max", "nominal")} for q in ("s", "t"))
            panels.append(SensitivityPanel(name, _db(s["min"]), _db(s["max"]), _db(s["nominal"]), _db(t["min"]),
                                           _db(t["max"]), _db(t["nominal"]), _point(m["ms"], omega),
                                           _point(m["mt"], omega)))
        sensitivity = SensitivityFigure("fig-sensitivity", omega.astype(np.float32), tuple(panels), (
            "|S(jω)| (reference to error, output disturbance to output) and |T(jω)| (reference to output, sensor "
            "noise to output) of each controller's continuous-time loop in dB: the band is the min and max over "
            "the generalized Kharitonov segment plants (sampled along each segment; the box's extremes lie on "
            "them), the line the nominal plant, the marker the worst case over the box (Ms, Mt) with its value, "
            "at the plant results.json names. A curve below the panel's floor (80 dB under its top) is cut."))
    rho_omega = _common_grid([f.get("zero_exclusion_omega", f["omega"]) for _, _, f in with_curves])
    radius_frequencies = [m["stability_radius"].get("frequency") for _, m, _ in with_curves]
    rho_omega = np.unique(np.r_[rho_omega, [w for w in radius_frequencies
                                            if isinstance(w, float) and rho_omega[0] <= w <= rho_omega[-1]]])
    names, curves, minima = [], [], []
    for name, m, f in with_curves:
        names.append(name)
        curves.append(_on(rho_omega, f.get("zero_exclusion_omega", f["omega"]), f["zero_exclusion"]).astype(np.float32))
        minima.append(_point(m["stability_radius"], rho_omega, db=False))
    finite = np.concatenate([c[np.isfinite(c)] for c in curves])
    low = float(finite.min()) if finite.size else 1.0
    limit = max(1.2, min(max(2.0, 4 * low), float(finite.max()) * 1.05 if finite.size else 4.0))
    zero = ZeroExclusionFigure("fig-zero-exclusion", rho_omega.astype(np.float32), tuple(names), tuple(curves),
                               tuple(minima), float(limit), (
        "Zero-exclusion distance ρ(ω) of each controller's continuous-time loop: the scaling of the plant box "
        "about its centre at which the value set of δ(jω) = F1·D + F2·N first reaches 0 (exact at each of "
        "the plotted frequencies: the value set is a zonotope). ρ(ω) > 1 at every ω (above the dashed line, "
        "the declared box) is robust stability; its minimum over ω (the dot) is the stability radius. Curves "
        f"above {format_number(limit, 3)} leave the axis."))
    return RobustnessContent(table, sensitivity, zero)


def _common_grid(grids) -> np.ndarray:
    """One log-spaced grid over the span of every controller's own grid (as many points as the longest)."""
    lo = min(float(g[0]) for g in grids)
    hi = max(float(g[-1]) for g in grids)
    return np.logspace(np.log10(lo), np.log10(hi), max(len(g) for g in grids))


def _on(omega: np.ndarray, own, values) -> np.ndarray:
    """A curve on ``omega``, interpolated in log ω from its own grid; NaN outside it (not extended flat)."""
    own = np.log(np.asarray(own, dtype=float))
    v = np.asarray([np.inf if x is None else x for x in values], dtype=float)
    finite = np.isfinite(v)
    out = np.interp(np.log(omega), own, np.where(finite, v, 0.0), left=np.nan, right=np.nan)
    # an infinite point (ρ where the box does not move δ(jω)) stays infinite where it is the nearer neighbour
    nearest = np.clip(np.searchsorted(own, np.log(omega)), 0, len(own) - 1)
    out[~finite[nearest]] = np.inf
    return out


def dob_bands(result: StudyResult) -> tuple[np.ndarray, Mapping[str, Any], Mapping[str, Any]] | None:
    """The DOB loop's |S_DOB| and |T_DOB| bands over the box from any DOB controller's curves (the DOB loop alone:
    the same for every controller), as ``(omega, s_dob, t_dob)``; None when no row has them.

    Parameters
    ----------
    result : StudyResult
    """
    for c in result.controllers:
        f = c.row.get("frequency_response")
        if f and f.get("s_dob"):
            return np.asarray(f["omega"], dtype=float), f["s_dob"], f["t_dob"]
    return None
