"""The block diagrams of the loops a study runs (the paper's Figs 1–10), as graphs: blocks, junctions, signals.

Part of :mod:`reports.render.content` (see its docstring for the whole model).
:func:`_diagrams` gives one :class:`BlockDiagram` per loop *structure* the
study contains — the outer law (PID, a transfer function, SMC, M-SMC,
PID-surface SMC), with or without the DOB, with or without the low-pass
filter — and :func:`reports.render.diagrams.diagram_svg` draws it.

The graph is the loop as the simulator runs it
(:mod:`design.simulation.discretize`, :mod:`design.simulation.law_blocks`)
and as :mod:`design.symbolic.loops` solves it:

* error ``e = r − y`` (one sensor, unity negative feedback);
* the law's command ``u_c``; with a low-pass filter ``u_r = u_c/(τs + 1)``
  (the filter sits between the law and the DOB: d̂ is subtracted *after* it);
* with the DOB ``u = u_r − d̂`` and ``d̂ = Q (Pn⁻¹ y − u)`` (realized as
  ``Q/Pn·y − Q·u``, proper because Q's relative degree is at least Pn's);
* the disturbance adds at the plant input: ``y = P (u + d)``.

A sliding law reads, besides ``e``, the plant state (ė, …, e^(r−1) and the
drift of its model Pn for ``u_eq``): a signal of kind ``"state"``. Grid
positions (``column``, ``row``) are figure data for the renderer, like a
plot's coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from reports.result.study_result import StudyResult

from .formatting import format_number

#: The paper's figure of each outer law: alone, with the DOB, with the low-pass filter (paper.md, §V, §VIII–XV).
PAPER_FIGURES = {
    "pid": ("Fig. 4 (PID)", "Fig. 2 (PID with the DOB)", "Fig. 8 (PID with low-pass filter)"),
    "smc": ("Fig. 5 (conventional SMC)",) * 2 + ("Fig. 9 (conventional SMC with low-pass filter)",),
    "msmc": ("Fig. 6 (modified SMC)",) * 2 + ("Fig. 10 (modified SMC with low-pass filter)",),
    "pidsmc": ("Fig. 7 (PID-surface SMC)",) * 2 + ("§XV (PID-surface SMC with low-pass filter)",),
    "tf": ("—", "—", "—"),
}

_TYPE_NAMES = {"pid": "PID", "tf": "transfer function C(s)", "smc": "SMC", "msmc": "M-SMC",
               "pidsmc": "PID-surface SMC"}


@dataclass(frozen=True, slots=True)
class DiagramNode:
    """One element of a block diagram.

    Attributes
    ----------
    id : str
        Stable within the diagram: ``"sum-e"``, ``"controller"``, ``"lpf"``,
        ``"sum-u"``, ``"sum-d"``, ``"plant"``, ``"inverse-model"``,
        ``"q-filter"``, ``"sum-dob"``, branch points ``"*-branch"``, the
        terminals ``"r"``, ``"d"``, ``"y"``.
    kind : {"input", "output", "junction", "block", "branch"}
    label : str
        A block's name (``"P(s)"``, ``"Q(s)"``) or a terminal's signal.
    detail : tuple of str
        A block's further lines (its formula, its constants).
    column, row : float
        Grid position (columns left to right, rows top to bottom; row 0 is
        the forward path).
    """

    id: str
    kind: str
    label: str
    detail: tuple[str, ...]
    column: float
    row: float


@dataclass(frozen=True, slots=True)
class DiagramSignal:
    """A signal line from one node to another.

    Attributes
    ----------
    source, target : str
        Node ids.
    source_side, target_side : {"e", "w", "n", "s"}
        Where the line leaves and enters (east, west, north, south).
    label : str
        The signal's name (``"e"``, ``"u_c"``, ``"d̂"``), or ``""``.
    sign : str
        ``"+"`` or ``"−"`` when the target is a junction, else ``""``.
    via : tuple of (float, float)
        Grid points the line passes through (orthogonal routing).
    kind : {"signal", "state"}
        ``"state"``: the plant state a sliding law measures (not a
        transfer-function input).
    """

    source: str
    target: str
    source_side: str
    target_side: str
    label: str = ""
    sign: str = ""
    via: tuple[tuple[float, float], ...] = ()
    kind: str = "signal"


@dataclass(frozen=True, slots=True)
class BlockDiagram:
    """The block diagram of one loop structure.

    Attributes
    ----------
    id : str
        ``"fig-diagram-<structure>"``, e.g. ``fig-diagram-pid-dob-lpf``.
    structure : str
        ``"<type>-dob|nodob[-lpf]"``.
    type : str
        The outer law: pid, tf, smc, msmc, pidsmc.
    dob, lpf : bool
    title : str
        ``"M-SMC + DOB + LPF"``.
    caption : str
        What it shows, the paper's figure, the controllers that use it.
    controllers : tuple of str
        The study's controllers with this structure.
    nodes : tuple of DiagramNode
    signals : tuple of DiagramSignal
    """

    id: str
    structure: str
    type: str
    dob: bool
    lpf: bool
    title: str
    caption: str
    controllers: tuple[str, ...]
    nodes: tuple[DiagramNode, ...]
    signals: tuple[DiagramSignal, ...]


def _surface(type_: str, params: Mapping[str, Any], r: int) -> tuple[str, ...]:
    """The surface as drawn, one or two lines (the PID surface generalized beyond relative degree 2)."""
    if type_ == "pidsmc":
        base = "λ1 e + λ2 ∫e + λ3 ė"
        power = "" if r == 3 else str(r - 2).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
        return (f"S = {base}",) if r == 2 else (f"S = (d/dt + ω){power}·", f"({base})")
    derivs = ["e", "ė", "ë"] + [f"e^({i})" for i in range(3, max(r, 3))]
    if r <= 1:
        return ("S = e",)
    terms = [derivs[r - 1]] + [f"c{i} {derivs[r - 2 - i]}" for i in range(r - 1)]
    return ("S = " + " + ".join(terms),)


def _switching(type_: str, params: Mapping[str, Any]) -> str:
    if type_ == "smc":
        return "u_c = u_eq + K·sgn(S)"
    if type_ == "pidsmc":
        return "u_c = u_eq + K_sw·sat(S/φ)"
    if params.get("switching", "sigmoid") == "tanh":
        return "u_c = u_eq + K·tanh(S/φ)"
    return "u_c = u_eq + K·S/(|S| + ε)"


def _pid_formula(params: Mapping[str, Any]) -> str:
    derivative = "Kd s" if params.get("n") is None else "Kd·N s/(s + N)"
    if params.get("form") == "ideal":
        return "Kp (1 + 1/(Ti s) + Td s)" if params.get("n") is None else "Kp (1 + 1/(Ti s) + Td·N s/(s + N))"
    return f"Kp + Ki/s + {derivative}"


def _q_text(dob: Mapping[str, Any]) -> tuple[str, ...]:
    order, tau = dob.get("q_order"), dob.get("q_tau")
    rel = dob.get("q_relative_degree")
    if dob.get("q_coefficients") == "binomial" and order is not None and tau is not None and rel == order:
        power = "" if order == 1 else str(order).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
        return (f"1/({format_number(tau)} s + 1){power}",)
    if order is not None and tau is not None:
        return (f"order {order}, τ = {format_number(tau)} s",)
    return ("Q-filter",)


def _controller_node(type_: str, params: Mapping[str, Any], r: int) -> DiagramNode:
    if type_ == "pid":
        return DiagramNode("controller", "block", "PID C(s)", (_pid_formula(params),), 2, 0)
    if type_ == "tf":
        return DiagramNode("controller", "block", "C(s)", ("fixed transfer function",), 2, 0)
    short = {"smc": "SMC", "msmc": "M-SMC", "pidsmc": "PID-SMC"}[type_]
    return DiagramNode("controller", "block", f"{short} sliding law",
                       (*_surface(type_, params, r), _switching(type_, params)), 2, 0)


def diagram_of(type_: str, dob: bool, lpf_tau: float | None, *, params: Mapping[str, Any] | None = None,
               relative_degree: int = 2, dob_settings: Mapping[str, Any] | None = None,
               controllers: tuple[str, ...] = ()) -> BlockDiagram:
    """The block diagram of one loop structure.

    Parameters
    ----------
    type_ : {"pid", "tf", "smc", "msmc", "pidsmc"}
        The outer law.
    dob : bool
        With the disturbance observer.
    lpf_tau : float or None
        The low-pass filter's time constant [s], None without one.
    params : mapping, optional
        The controller's parameters as in ``results.json`` (the PID's form,
        the M-SMC's switching function).
    relative_degree : int
        The plant's, for the sliding surface (``S = ë + c0 ė + c1 e`` at 3).
    dob_settings : mapping, optional
        The study's ``dob`` summary (Q's order and time constant).
    controllers : tuple of str
        The controllers with this structure, for the caption.

    Returns
    -------
    BlockDiagram

    Examples
    --------
    >>> d = diagram_of("pid", True, 0.01)
    >>> d.id, [n.id for n in d.nodes if n.kind == "junction"]
    ('fig-diagram-pid-dob-lpf', ['sum-e', 'sum-u', 'sum-d', 'sum-dob'])
    """
    if type_ not in _TYPE_NAMES:
        raise ValueError(f"type_: {type_!r} is not a controller type; allowed: {', '.join(_TYPE_NAMES)}")
    params = dict(params or {})
    lpf = lpf_tau is not None
    sliding = type_ in ("smc", "msmc", "pidsmc")
    nodes = [DiagramNode("r", "input", "r", (), 0, 0), DiagramNode("sum-e", "junction", "", (), 1, 0),
             _controller_node(type_, params, relative_degree)]
    signals = [DiagramSignal("r", "sum-e", "e", "w", "", "+"), DiagramSignal("sum-e", "controller", "e", "w", "e")]
    last, last_label = "controller", "u_c"
    if lpf:
        nodes.append(DiagramNode("lpf", "block", "LPF", ("1/(τ s + 1)", f"τ = {format_number(lpf_tau)} s"), 3, 0))
        signals.append(DiagramSignal("controller", "lpf", "e", "w", "u_c"))
        last, last_label = "lpf", "u_r"
    if dob:
        nodes += [DiagramNode("sum-u", "junction", "", (), 4, 0), DiagramNode("u-branch", "branch", "", (), 5, 0)]
        signals += [DiagramSignal(last, "sum-u", "e", "w", last_label, "+"),
                    DiagramSignal("sum-u", "u-branch", "e", "w", "u"),
                    DiagramSignal("u-branch", "sum-d", "e", "w", "", "+")]
    else:
        signals.append(DiagramSignal(last, "sum-d", "e", "w", "u", "+"))
    nodes += [DiagramNode("d", "input", "d", (), 6, -0.8), DiagramNode("sum-d", "junction", "", (), 6, 0),
              DiagramNode("plant", "block", "P(s)", ("interval plant",), 7, 0),
              DiagramNode("y-branch", "branch", "", (), 8, 0), DiagramNode("y", "output", "y", (), 9, 0)]
    signals += [DiagramSignal("d", "sum-d", "s", "n", "", "+"),
                DiagramSignal("sum-d", "plant", "e", "w", "u + d"),
                DiagramSignal("plant", "y-branch", "e", "w"),
                DiagramSignal("y-branch", "y", "e", "w")]
    lane = 2 if dob else 1
    if dob:
        nodes += [DiagramNode("y-branch-dob", "branch", "", (), 8, 1),
                  DiagramNode("inverse-model", "block", "Pn(s)⁻¹", ("nominal model",), 7, 1),
                  DiagramNode("sum-dob", "junction", "", (), 5, 1),
                  DiagramNode("q-filter", "block", "Q(s)", _q_text(dob_settings or {}), 4, 1)]
        signals += [DiagramSignal("y-branch", "y-branch-dob", "s", "n"),
                    DiagramSignal("y-branch-dob", "inverse-model", "w", "e", "y"),
                    DiagramSignal("inverse-model", "sum-dob", "w", "e", "", "+"),
                    DiagramSignal("u-branch", "sum-dob", "s", "n", "", "−"),
                    DiagramSignal("sum-dob", "q-filter", "w", "e"),
                    DiagramSignal("q-filter", "sum-u", "n", "s", "d̂", "−"),
                    DiagramSignal("y-branch-dob", "sum-e", "s", "s", "", "−", ((8, lane), (1, lane)))]
    else:
        signals.append(DiagramSignal("y-branch", "sum-e", "s", "s", "", "−", ((8, lane), (1, lane))))
    if sliding:
        signals.append(DiagramSignal("plant", "controller", "n", "n",
                                     "plant state x: ė, …, e^(r−1) and the drift of Pn", "",
                                     ((7, -1.45), (2, -1.45)), kind="state"))
    structure = f"{type_}-{'dob' if dob else 'nodob'}" + ("-lpf" if lpf else "")
    title = _TYPE_NAMES[type_] + (" + DOB" if dob else ", no DOB") + (" + LPF" if lpf else "")
    paper = PAPER_FIGURES[type_][2 if lpf else (1 if dob else 0)]
    with_dob = ", with the DOB of its Fig. 1" if dob and not (type_ == "pid" and not lpf) else ""
    parts = [title + (f" — the paper's {paper}{with_dob}" if paper != "—" else "") + "."]
    if controllers:
        parts.append("Used by: " + ", ".join(controllers) + ".")
    return BlockDiagram(f"fig-diagram-{structure}", structure, type_, dob, lpf, title, " ".join(parts),
                        tuple(controllers), tuple(nodes), tuple(signals))


def _diagrams(result: StudyResult) -> tuple[BlockDiagram, ...]:
    """One diagram per loop structure among the study's controllers, in the study's order."""
    summary = result.study.summary
    specs = {c.get("name"): c for c in summary.get("controllers", [])}
    fam = result.family
    r = int(summary.get("plant", {}).get("relative_degree", len(fam.den_bounds) - len(fam.num_bounds)))
    groups: dict[tuple, list[str]] = {}
    first: dict[tuple, Mapping[str, Any]] = {}
    for c in result.controllers:
        spec = specs.get(c.name, {})
        params = spec.get("params", {}) or {}
        switching = params.get("switching") if c.type == "msmc" else None
        key = (c.type, bool(c.row.get("dob")), c.row.get("lpf_tau"), switching)
        groups.setdefault(key, []).append(c.name)
        first.setdefault(key, params)
    out, seen = [], set()
    for key, names in groups.items():
        type_, dob, tau, switching = key
        d = diagram_of(type_, dob, tau, params=first[key], relative_degree=r, dob_settings=summary.get("dob") or {},
                       controllers=tuple(names))
        if d.id in seen:  # the same structure with another τ or switching function: its own figure
            suffix = 2
            while f"{d.id}-{suffix}" in seen:
                suffix += 1
            d = BlockDiagram(f"{d.id}-{suffix}", f"{d.structure}-{suffix}", *(getattr(d, f) for f in (
                "type", "dob", "lpf", "title", "caption", "controllers", "nodes", "signals")))
        seen.add(d.id)
        out.append(d)
    return tuple(out)


def diagrams_note(diagrams: tuple[BlockDiagram, ...]) -> str:
    """What the diagrams share, said once above them (the captions name only the structure).

    Parameters
    ----------
    diagrams : tuple of BlockDiagram

    Returns
    -------
    str
        Empty without diagrams.
    """
    if not diagrams:
        return ""
    parts = ["One diagram per loop structure of this study, drawn from the loop as it is simulated and certified, "
             "with the sign of every input at each summing junction. Signals: r reference, e = r − y error, u_c "
             "the law's command" + (", u_r the command after the low-pass filter (LPF)" if any(d.lpf and d.dob
                                                                                                for d in diagrams)
                                    else "") +
             ", u the plant input, d the disturbance (added at the plant input), y the output."]
    if any(d.dob for d in diagrams):
        parts.append("The DOB's estimate d̂ = Q(Pn⁻¹ y − u) is the lumped disturbance at the plant input — d plus "
                     "the model mismatch P − Pn — so it differs from d on every plant but the nominal one; it is "
                     "subtracted from the command"
                     + (", after the LPF where there is one" if any(d.lpf for d in diagrams) else "") + ".")
    if any(d.type in ("smc", "msmc", "pidsmc") for d in diagrams):
        parts.append("A sliding law also measures the plant state (dashed): the derivatives of e and, for u_eq, "
                     "the drift its model Pn predicts.")
    return " ".join(parts)
