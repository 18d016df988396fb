"""The certificate summary, where the paper differs, and the metric legend.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from reports.result.study_result import StudyResult

from design.simulation.metrics import UNITS
from reports.result.legend import metric_legend

from .formatting import format_poly
from .verdicts import METRICS_COLUMNS, VERDICT_COLUMNS


@dataclass(frozen=True, slots=True)
class CertificateEntry:
    """One controller's entry of ``certificate.json``.

    Attributes
    ----------
    controller, verdict, method, reason : str
    certified : bool
    degree : int or None
        Degree of δ.
    segments : str
        ``"20 of 20 distinct segments Hurwitz"``, with how many of the
        theorem's segments they stand for when some coincide; ``""``.
    sha256 : str
        The entry's ``inputs_sha256`` (``""`` if absent).
    """

    controller: str
    verdict: str
    method: str
    reason: str
    certified: bool
    degree: int | None
    segments: str
    sha256: str


@dataclass(frozen=True, slots=True)
class CertificateSummary:
    """The certificate section.

    Attributes
    ----------
    file : str
        ``"certificate.json"``.
    command : str
        How to re-check it (``dobsmc check certificate.json``).
    sha256 : str
        The document's digest (``""`` without a certificate).
    entries : tuple of CertificateEntry
    """

    file: str
    command: str
    sha256: str
    entries: tuple[CertificateEntry, ...]


def _segments_text(segs: list) -> str:
    """``"20 of 20 distinct segments Hurwitz (the theorem's 32: …)"``; ``""`` without segments.

    A segment entry of ``certificate.json`` lists, comma-separated in its
    ``label``, every segment of the theorem it stands for (``"D:K1 / N:K1-K4,
    D:K1 / N:K2-K3"``: the two coincide and are checked once).
    """
    if not segs:
        return ""
    text = f"{sum(1 for s in segs if s.get('hurwitz'))} of {len(segs)} distinct segments Hurwitz"
    covered = sum(len(str(s.get("label", "")).split(", ")) for s in segs)
    if covered > len(segs):
        text += f" (the theorem's {covered}: segments of coinciding Kharitonov polynomials checked once)"
    return text


def _certificate(result: StudyResult, certificate: Mapping[str, Any] | None) -> CertificateSummary:
    entries = []
    if certificate:
        for c in certificate.get("certificates", []):
            seg_text = _segments_text(c.get("segments") or [])
            entries.append(CertificateEntry(c.get("name", ""), c.get("verdict", ""), c.get("method") or "",
                                            c.get("reason") or "", bool(c.get("certified")),
                                            (c.get("closed_loop") or {}).get("degree"), seg_text,
                                            c.get("inputs_sha256", "")))
    else:
        for c in result.controllers:
            entries.append(CertificateEntry(c.name, c.verdict, c.method or "", c.reason or "", bool(c.certified),
                                            None, "", ""))
    sha = (certificate or {}).get("sha256", "")
    return CertificateSummary("certificate.json", "dobsmc check certificate.json", sha, tuple(entries))


@dataclass(frozen=True, slots=True)
class Difference:
    """One point where the paper and dobsmc differ.

    Attributes
    ----------
    topic : str
    paper : str
        What the paper does.
    dobsmc : str
        What dobsmc does instead, and why.
    """

    topic: str
    paper: str
    dobsmc: str


def _differences(result: StudyResult) -> tuple[Difference, ...]:
    fam = result.family
    up = format_poly([hi for _, hi in fam.den_bounds])
    low = format_poly([lo for lo, _ in fam.den_bounds])
    kh = "; ".join(f"{k} = {format_poly(c)}" for k, c in fam.kharitonov_den)
    summary = result.study.summary
    r = int(summary.get("plant", {}).get("relative_degree", 0))
    dob = summary.get("dob") or {}
    out = [
        Difference("Kharitonov polynomials",
                   f"N1/D1 take every upper bound and N2/D2 every lower bound (eq. 8): here D1 = {up}, D2 = {low}.",
                   f"Those are not Kharitonov polynomials. dobsmc uses the period-4 pattern: {kh}."),
        Difference("vertices versus segments",
                   "Stability is checked on the vertex plants.",
                   "With a fixed controller, δ = F1·D + F2·N; vertex stability does not prove the family stable. "
                   "dobsmc checks the 32 generalized-Kharitonov segments (Chapellat–Bhattacharyya) exactly."),
        Difference("PID-surface u_eq",
                   "The PID-surface equivalent control is printed for relative degree 2 only.",
                   "dobsmc derives u_eq symbolically for the plant's relative degree (see the equations) and "
                   "checks it reproduces the paper's formula for 88.76/(s² + 24 s + 53.25)."),
        Difference("relative degree ≥ 3",
                   "The SMC formulas assume relative degree 2 (u appears in dS/dt with a surface in e, ė).",
                   f"This family has relative degree {r}: the surfaces use e, …, e^({max(r - 1, 0)}) "
                   "(plus ∫e for the PID surface) so that u appears in dS/dt."),
        Difference("gains, Q, disturbances",
                   "The paper prints no controller gains, no Q time constant and no disturbance amplitudes.",
                   "Every gain, the Q-filter" + (f" (order {dob.get('q_order')}, τ = {dob.get('q_tau')} s)" if dob else "")
                   + " and every disturbance amplitude in this report are dobsmc's choices, given in the study file."),
    ]
    return tuple(out)


@dataclass(frozen=True, slots=True)
class MetricLegend:
    """One metric: symbol, unit, definition and the time window it covers.

    Attributes
    ----------
    key, symbol, unit, definition, window : str
    """

    key: str
    symbol: str
    unit: str
    definition: str
    window: str


def _legend(result: StudyResult) -> tuple[MetricLegend, ...]:
    summary = result.study.summary
    sim = summary.get("simulation", {})
    horizon = sim.get("horizon")
    settings = result.simulation.settings if result.simulation is not None else {}
    rows = metric_legend(summary.get("disturbances", []), horizon, settings)
    shown = {c.key for c in VERDICT_COLUMNS + METRICS_COLUMNS}  # the legend defines what a table shows, no more
    symbols = {c.key: c.title for c in METRICS_COLUMNS}
    return tuple(MetricLegend(key, symbols.get(key, key), UNITS[key] or "—", definition, window)
                 for key, definition, window in rows if key in shown)
