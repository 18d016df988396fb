"""The content of a study's report, as frozen, renderer-neutral data: what the HTML and the PDF both show.

:func:`report_content` turns a :class:`~reports.result.study_result.StudyResult`
(``results.json``), optionally the certificate document (``certificate.json``),
the trajectories (``trajectories.npz``, read by :func:`read_trajectories`) and
the derivation (:class:`~reports.run.derivation.Derivation` sections, or the
saved equations of :func:`equations_from_json`) into a :class:`ReportContent`:
numbers, strings and figure data (numpy arrays, decimated to plot
resolution) — nothing in it knows HTML or Typst. Renderers only render
(:mod:`reports.render.html`, :mod:`reports.render.pdf`); every number a
renderer prints is a string or float of this model.

The model, section by section (each :class:`ReportContent` attribute):

``verdicts`` : :class:`VerdictTable`
    One row per controller: certified or not, by which method (segments,
    Lyapunov, reaching), scope (global / local), and the worst case over
    every disturbance and vertex plant of ITAE, IAE, overshoot, settling,
    recovery, TV(u), peak |u|; ``Cell.best`` marks the best value per column.
``metrics`` : :class:`MetricsTable`
    The worst case per controller × disturbance (the full table).
``family`` : :class:`FamilyContent`
    Bounds, Kharitonov polynomials, distinct vertex plants, and the paper's
    printed plants checked exactly against the box (:class:`PaperPlant`).
``synthesis`` : :class:`SynthesisContent` or None
    The gains synthesized for controllers the study left free: gains and
    bounds, objective, re-simulated ITAE per vertex plant and disturbance,
    refinement rounds (None when every gain was given).
``equations`` : tuple of :class:`EquationGroup`
    The derivation (eq. 1–3, Q, δ = F1·D + F2·N, the equivalent controls),
    each equation as text, LaTeX and presentation MathML.
``responses`` : tuple of :class:`ResponseFigure`
    Per disturbance, per controller: output envelope (min/max over every
    simulated plant), control-signal envelope, DOB estimate against the true
    disturbance; each panel's y range and the peaks it marks (:class:`PeakMark`).
``overlays`` : tuple of :class:`OverlayFigure`
    Per disturbance, the output of every controller on one axis, on the
    nominal plant and on the worst vertex plant (the paper's Figs 18–21).
``robustness`` : :class:`RobustnessContent` or None
    Worst-case margins over the box per controller (Ms, Mt, gain, phase and
    disk margins, stability radius), outer-loop |S| and |T| bands and the
    zero-exclusion distance ρ(ω), all of the continuous-time loop (None when
    no controller has a linear loop).
``frequency`` : :class:`FrequencyFigure` or None
    |S_DOB(jω)| and |T_DOB(jω)| in dB: the band over the box (or, without
    the bands' data, one line per vertex plant); None without DOB.
``value_sets`` : tuple of :class:`ValueSetFigure`
    Per certified-linear controller, the value set of δ(jω) over the family at
    a few frequencies, and its distance from the origin.
``certificate`` : :class:`CertificateSummary`
``differences`` : tuple of :class:`Difference`
    Where the paper differs from what dobsmc computes.
``legend`` : tuple of :class:`MetricLegend`
``variants`` : tuple of :class:`VariantGroup`
    Controllers of one type that differ only in DOB / low-pass filter.
``diagrams`` : tuple of :class:`BlockDiagram`
    One block diagram per loop structure the study contains (law, DOB, LPF).

Section and figure ids (``SECTIONS``, ``ResponseFigure.id`` …) are stable:
the HTML uses them as element ids, tests and the browser test locate by them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from reports.result.study_result import StudyResult

from .sections import PLOT_POINTS, SECTIONS  # noqa: F401  (PLOT_POINTS: the plot resolution, public)
from .formatting import format_number, format_poly
from .verdicts import (Cell, Column, MetricsRow, MetricsTable, SampleTimeRow, SampleTimeTable, VerdictRow, VerdictTable,
                       _metrics, _verdicts)
from .family import FamilyContent, PAPER_PLANTS, PaperPlant, _family
from .equations import Equation, EquationGroup, _slug, equations_from_json, equations_of, equations_to_json  # noqa: F401  (_slug: the renderers' ids)
from .responses import (Band, PeakMark, ResponseFigure, ResponseGroup, ResponsePanel, Trajectories, _response_groups,
                        _responses, read_trajectories)
from .overlays import OverlayFigure, OverlayPanel, _overlays
from .frequency import FrequencyFigure, ValueSetFigure, _frequency, _value_sets
from .search import SearchRow, SearchTable, search_table
from .robustness import (MarginRow, MarginTable, RobustnessContent, SensitivityFigure, SensitivityPanel,
                         ZeroExclusionFigure, robustness_content)
from .notes import CertificateEntry, CertificateSummary, Difference, MetricLegend, _certificate, _differences, _legend
from .synthesis import ScenarioRow, SynthesisContent, SynthesisRound, SynthesizedController, synthesis_content
from .diagrams import BlockDiagram, DiagramNode, DiagramSignal, _diagrams, diagrams_note

__all__ = [
    "SECTIONS", "Cell", "Column", "VerdictRow", "VerdictTable", "SampleTimeRow", "SampleTimeTable", "MetricsRow", "MetricsTable", "PaperPlant",
    "FamilyContent", "Equation", "EquationGroup", "Band", "ResponsePanel", "ResponseFigure", "FrequencyFigure",
    "ValueSetFigure", "ResponseGroup", "CertificateEntry", "CertificateSummary", "Difference", "MetricLegend", "VariantGroup",
    "Trajectories", "ReportContent", "report_content", "read_trajectories", "equations_of", "equations_to_json",
    "equations_from_json", "PAPER_PLANTS", "format_number", "format_poly",
    "SynthesisContent", "SynthesizedController", "SynthesisRound", "ScenarioRow", "synthesis_content",
    "OverlayFigure", "OverlayPanel", "PeakMark",
    "SearchTable", "SearchRow", "RobustnessContent", "MarginTable", "MarginRow", "SensitivityFigure", "SensitivityPanel", "ZeroExclusionFigure",
    "BlockDiagram", "DiagramNode", "DiagramSignal",
]


@dataclass(frozen=True, slots=True)
class VariantGroup:
    """Controllers of one type that the study runs as variants (with/without DOB, low-pass filter).

    Attributes
    ----------
    type : str
    controllers : tuple of str
        Names, in the study's order.
    labels : tuple of str
        Per controller: ``"DOB, LPF τ = 0.01 s"``, ``"no DOB"`` …
    """

    type: str
    controllers: tuple[str, ...]
    labels: tuple[str, ...]


def _variants(result: StudyResult) -> tuple[VariantGroup, ...]:
    by_type: dict[str, list] = {}
    for c in result.controllers:
        by_type.setdefault(c.type, []).append(c)
    out = []
    for t, cs in by_type.items():
        keys = {(bool(c.row.get("dob")), c.row.get("lpf_tau")) for c in cs}
        if len(cs) > 1 and len(keys) > 1:
            lab = lambda c: ("DOB" if c.row.get("dob") else "no DOB") + (  # noqa: E731
                "" if c.row.get("lpf_tau") is None else f", LPF τ = {format_number(c.row['lpf_tau'])} s")
            out.append(VariantGroup(t, tuple(c.name for c in cs), tuple(lab(c) for c in cs)))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class ReportContent:
    """Everything a report shows (see the module docstring); renderer-neutral.

    Attributes
    ----------
    title : str
    study_name, source : str
    sections : tuple of (str, str)
        ``(id, title)`` of the sections present, in order.
    verdicts : VerdictTable
    metrics : MetricsTable
    family : FamilyContent
    equations : tuple of EquationGroup
        Empty when no derivation was given.
    synthesis : SynthesisContent or None
        The gains synthesized and the refinement rounds; None when nothing
        was synthesized (renderers omit the section).
    responses : tuple of ResponseFigure
    response_groups : tuple of ResponseGroup
        The same figures grouped per disturbance (one drawn figure each).
    frequency : FrequencyFigure or None
    value_sets : tuple of ValueSetFigure
    certificate : CertificateSummary
    differences : tuple of Difference
    legend : tuple of MetricLegend
    variants : tuple of VariantGroup
    skipped : tuple of (str, str)
        ``(controller, reason)`` not simulated.
    settings : tuple of (str, str)
        Study settings for the header (horizon, sample time, reference …).
    timings : tuple of (str, str)
    overlays : tuple of OverlayFigure
        Per disturbance, the output of every controller on one axis per plant
        (nominal, worst vertex).
    diagrams : tuple of BlockDiagram
        One per loop structure (outer law, with/without DOB and LPF).
    diagram_note : str
        What the diagrams share (signals, signs, the DOB's estimate), said once.
    robustness : RobustnessContent or None
        The robustness-margins section (None: no controller has margins).
    search : SearchTable or None
        The worst plants the search of the box interior found beyond the
        vertices (in the per-disturbance section; None without a search).
    """

    title: str
    study_name: str
    source: str
    sections: tuple[tuple[str, str], ...]
    verdicts: VerdictTable
    metrics: MetricsTable
    family: FamilyContent
    equations: tuple[EquationGroup, ...]
    synthesis: SynthesisContent | None
    responses: tuple[ResponseFigure, ...]
    response_groups: tuple[ResponseGroup, ...]
    frequency: FrequencyFigure | None
    value_sets: tuple[ValueSetFigure, ...]
    certificate: CertificateSummary
    differences: tuple[Difference, ...]
    legend: tuple[MetricLegend, ...]
    variants: tuple[VariantGroup, ...]
    skipped: tuple[tuple[str, str], ...]
    settings: tuple[tuple[str, str], ...]
    timings: tuple[tuple[str, str], ...] = field(default=())
    overlays: tuple[OverlayFigure, ...] = field(default=())
    diagrams: tuple[BlockDiagram, ...] = field(default=())
    diagram_note: str = ""
    robustness: RobustnessContent | None = None
    search: SearchTable | None = None


def report_content(result: StudyResult, *, trajectories: Trajectories | None = None,
                   certificate: Mapping[str, Any] | None = None,
                   equations: Sequence[EquationGroup] = ()) -> ReportContent:
    """The report's content from a study result and its saved files; pure.

    Parameters
    ----------
    result : StudyResult
        From :func:`reports.run.study.run_study` or ``StudyResult.from_json``.
    trajectories : Trajectories or None
        :func:`read_trajectories` of ``trajectories.npz``; None: no response figures.
    certificate : mapping or None
        The parsed ``certificate.json``: F1, F2 for the value sets, the
        certificate section's digests; None: those parts from ``result`` alone.
    equations : sequence of EquationGroup
        :func:`equations_of` the derivation, or :func:`equations_from_json`
        of ``derivation.json``; empty: no equations section.

    Returns
    -------
    ReportContent
    """
    summary = result.study.summary
    sim = summary.get("simulation", {})
    responses = _responses(result, trajectories) if trajectories is not None else ()
    frequency = _frequency(result, certificate)
    value_sets = _value_sets(result, certificate)
    synthesis = synthesis_content(result)
    diagrams = _diagrams(result)
    robustness = robustness_content(result)
    present = {"verdicts", "family", "certificate", "paper-differences", "legend"}
    if robustness is not None:
        present.add("robustness")
    if diagrams:
        present.add("diagrams")
    if synthesis is not None:
        present.add("synthesis")
    if equations:
        present.add("equations")
    if responses:
        present.add("responses")
    if frequency is not None:
        present.add("frequency")
    if value_sets:
        present.add("value-sets")
    if result.simulation is not None:
        present.add("metrics")
    settings = (
        ("study file", result.study.source),
        ("horizon", f"{sim.get('horizon', float('nan')):g} s"),
        ("sample time h", f"{sim.get('sample_time', float('nan')):g} s"),
        ("reference r", f"{sim.get('reference', float('nan')):g}"),
        ("vertex plants", str(len(result.family.vertices))),
        ("controllers", str(len(result.controllers))),
        ("disturbances", ", ".join(d["name"] for d in summary.get("disturbances", [])) or "none"),
    )
    t = result.timings
    synthesized = () if t.synthesize is None else (("synthesize", f"{t.synthesize:.2f} s"),)
    timings = synthesized + (("verify", f"{t.verify:.2f} s"),
                             ("simulate", "—" if t.simulate is None else f"{t.simulate:.2f} s"),
                             *((("derive", f"{t.derive:.2f} s"),) if t.derive is not None else ()),
                             ("run before the reports", f"{t.total if t.run is None else t.run:.2f} s"),
                             ("reports and files", "in results.json (timings: write, total)"))
    return ReportContent(
        title=f"dobsmc study: {result.study.name}", study_name=result.study.name, source=result.study.source,
        sections=tuple(s for s in SECTIONS if s[0] in present), verdicts=_verdicts(result), metrics=_metrics(result),
        family=_family(result), equations=tuple(equations), synthesis=synthesis, responses=responses,
        response_groups=_response_groups(responses), frequency=frequency,
        value_sets=value_sets, certificate=_certificate(result, certificate), differences=_differences(result),
        legend=_legend(result), variants=_variants(result),
        skipped=tuple((s.name, s.reason) for s in result.skipped), settings=settings, timings=timings,
        overlays=_overlays(result, trajectories) if trajectories is not None else (),
        diagrams=diagrams, diagram_note=diagrams_note(diagrams), robustness=robustness,
        search=search_table(result))
