"""The generalized Kharitonov theorem, with every segment decided exactly.

**Theorem** (Chapellat & Bhattacharyya, 1989; Bhattacharyya, Chapellat &
Keel, *Robust Control: The Parametric Approach*, 1995, Thm. 7.1). Let
``δ(s) = F1(s)·D(s) + F2(s)·N(s)`` with fixed real ``F1, F2`` and
independent interval polynomials ``D, N``, such that ``δ`` has constant
degree over the box (degree invariance of ``δ`` — its leading coefficient's
interval excludes 0; ``N`` itself may lose degree, e.g. a numerator whose
leading interval contains 0, see :meth:`verify.robust.closed_loop.ClosedLoop.degree_invariance`).
Every member is Hurwitz iff the 32 *generalized Kharitonov segments*

    ``F1·K_i(D) + F2·E_j(N)``  and  ``F1·E_j(D) + F2·K_i(N)``

are, with ``K_i`` the four Kharitonov polynomials and ``E_j`` the four
Kharitonov edges K1–K3, K1–K4, K2–K3, K2–K4. Vertices alone do not suffice
in general.

**Segment lemma**: each segment is decided exactly by
:func:`verify.robust.segment_lemma.segment_hurwitz` (importable from here too).

**Margins.** ``Re < −α`` for every root is Hurwitz stability of
``δ(s − α)``. The shift mixes the coefficients of ``D`` and ``N``, so the
shifted family is a polytope, not an interval family, and the generalized
Kharitonov theorem does not apply to it. For ``α > 0`` we use the edge
theorem (Bartlett, Hollot & Lin, 1988): a polytope of constant degree is
stable iff its exposed edges are; the edges of the image of a box under an
affine map are images of box edges, so all box edges are tested (sound and
exact, ``k·2^(k−1)`` segments for ``k`` uncertain coefficients).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import EdgeTheoremLimit, VerifyError
from verify.verdict import Verdict
from .closed_loop import ClosedLoop, shift
from .falsify import batch_max_real_part
from .kharitonov import Counterexample
from .roots import max_real_root
from .routh import is_hurwitz
from .segment_lemma import SegmentDecision, segment_hurwitz

__all__ = [
    "SegmentDecision", "segment_hurwitz", "Segment", "SegmentResult", "VertexResult",
    "SegmentAnalysis", "generalized_kharitonov_segments", "box_edges", "decide_segments",
    "MAX_EDGE_PARAMETERS",
]

#: Largest number of uncertain coefficients for the edge theorem (``k·2^(k−1)`` edges).
MAX_EDGE_PARAMETERS = 9


@dataclass(frozen=True, slots=True)
class Segment:
    """One segment of plants: ``num = (1−λ)·num0 + λ·num1``, ``den`` likewise."""

    label: str
    num0: Poly
    num1: Poly
    den0: Poly
    den1: Poly

    def member(self, lam: Fraction) -> tuple[Poly, Poly]:
        """The plant ``(num, den)`` at ``λ``."""
        return self.num0 * (1 - lam) + self.num1 * lam, self.den0 * (1 - lam) + self.den1 * lam


@dataclass(frozen=True, slots=True)
class SegmentResult:
    """A segment and its exact decision."""

    segment: Segment
    decision: SegmentDecision

    @property
    def label(self) -> str:
        """The segment's label."""
        return self.segment.label


@dataclass(frozen=True, slots=True)
class VertexResult:
    """A vertex plant and the exact Routh verdict of its closed loop."""

    label: str
    num: Poly
    den: Poly
    hurwitz: bool


@dataclass(frozen=True, slots=True)
class SegmentAnalysis:
    """Outcome of :func:`decide_segments`.

    Attributes
    ----------
    verdict : Verdict
    method : str
    reason : str
    vertices : tuple of VertexResult
        The Kharitonov vertex plants (``K_i(N)/K_j(D)``).
    vertices_alone_pass : bool
        True if every vertex closed loop is stable — what vertex checking alone
        would have concluded.
    segments : tuple of SegmentResult
    counterexample : Counterexample or None
        A plant inside the box (``num``, ``den``, on segment ``segment`` at
        ``lam``) whose closed loop has a root with ``Re >= −margin``;
        ``source`` is ``"segment <label>"``.
    sampled_max_real_root : float
        Largest real part of the closed-loop roots over sampled segment
        points (numerical, informative only).
    """

    verdict: Verdict
    method: str
    reason: str
    vertices: tuple[VertexResult, ...]
    vertices_alone_pass: bool
    segments: tuple[SegmentResult, ...]
    counterexample: Counterexample | None
    sampled_max_real_root: float


def _distinct(polys: dict[str, Poly]) -> list[tuple[str, Poly]]:
    out: list[tuple[list[str], Poly]] = []
    for name, p in polys.items():
        for names, q in out:
            if q == p:
                names.append(name)
                break
        else:
            out.append(([name], p))
    return [("=".join(n), p) for n, p in out]


def generalized_kharitonov_segments(plant: IntervalPlant) -> tuple[Segment, ...]:
    """The 32 generalized Kharitonov segments (as plant segments), duplicates merged.

    Returns
    -------
    tuple of Segment
        ``D:Ka-Kb / N:Ki`` (D along an edge) and ``D:Ki / N:Ka-Kb``; a
        segment whose two ends coincide is still listed (it is a vertex).
        A Kharitonov polynomial of ``N`` may have a zero leading coefficient
        (a numerator whose leading interval contains 0); it is a member of
        the box all the same.

    Parameters
    ----------
    plant : IntervalPlant
        The plant family.
    """
    if not isinstance(plant, IntervalPlant):
        raise VerifyError("plant", f"must be a design.IntervalPlant, got {type(plant).__name__}")
    KN, KD = plant.num.kharitonov(), plant.den.kharitonov()
    EN, ED = plant.num.kharitonov_edges(), plant.den.kharitonov_edges()
    raw: list[Segment] = []
    for e, (a, b) in ED.items():
        for k, n in KN.items():
            raw.append(Segment(f"D:{e} / N:{k}", n, n, a, b))
    for k, d in KD.items():
        for e, (a, b) in EN.items():
            raw.append(Segment(f"D:{k} / N:{e}", a, b, d, d))
    merged: dict[tuple, list] = {}
    for seg in raw:
        key = (seg.num0, seg.num1, seg.den0, seg.den1)
        rev = (seg.num1, seg.num0, seg.den1, seg.den0)
        if rev in merged:
            key = rev
        merged.setdefault(key, [seg.num0, seg.num1, seg.den0, seg.den1, []])[4].append(seg.label)
    return tuple(Segment(", ".join(v[4]), v[0], v[1], v[2], v[3]) for v in merged.values())


def box_edges(plant: IntervalPlant) -> tuple[Segment, ...]:
    """Every edge of the coefficient box (for the edge theorem).

    Parameters
    ----------
    plant : IntervalPlant
        The plant family.

    Returns
    -------
    tuple of Segment

    Raises
    ------
    verify.errors.EdgeTheoremLimit
        If more than :data:`MAX_EDGE_PARAMETERS` coefficients are uncertain.
    """
    lows = list(plant.num.lower) + list(plant.den.lower)
    highs = list(plant.num.upper) + list(plant.den.upper)
    free = [i for i, (a, b) in enumerate(zip(lows, highs)) if a != b]
    if len(free) > MAX_EDGE_PARAMETERS:
        raise EdgeTheoremLimit("plant", f"has {len(free)} uncertain coefficients; the edge theorem is limited to "
                               f"{MAX_EDGE_PARAMETERS}")
    n_num = len(plant.num.lower)
    edges = []
    for i in free:
        others = [j for j in free if j != i]
        for bits in itertools.product((0, 1), repeat=len(others)):
            base = list(lows)
            for j, bit in zip(others, bits):
                base[j] = highs[j] if bit else lows[j]
            lo_v, hi_v = list(base), list(base)
            lo_v[i], hi_v[i] = lows[i], highs[i]
            label = f"edge c{i} | " + "".join(str(b) for b in bits)
            edges.append(Segment(label, Poly(lo_v[:n_num]), Poly(hi_v[:n_num]),
                                 Poly(lo_v[n_num:]), Poly(hi_v[n_num:])))
    return tuple(edges)


def decide_segments(loop: ClosedLoop, *, margin: object, samples_per_segment: int = 9) -> SegmentAnalysis:
    """Decide robust stability of the closed-loop family exactly.

    Parameters
    ----------
    loop : ClosedLoop
        The degree-invariant family ``F1·D + F2·N``.
    margin : number
        ``α >= 0``: require every root to have ``Re < −α``. ``α = 0`` uses the
        generalized Kharitonov theorem (32 segments); ``α > 0`` the edge
        theorem on every box edge (see module docstring). Required: it can
        change the verdict, so it has no default here (the study schema's
        ``[verification] margin`` is the one default).
    samples_per_segment : int
        Points per segment for the *informative* numerical margin.

    Returns
    -------
    SegmentAnalysis

    Raises
    ------
    verify.errors.EdgeTheoremLimit
        With ``margin > 0``, if the box has more than
        :data:`MAX_EDGE_PARAMETERS` uncertain coefficients.
    """
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop (see verify.robust.closed_loop), got {type(loop).__name__}")
    if isinstance(samples_per_segment, bool) or not isinstance(samples_per_segment, int) or samples_per_segment < 2:
        raise VerifyError("samples_per_segment", f"must be an integer >= 2, got {samples_per_segment!r}")
    alpha = exact(margin, "margin")
    if alpha < 0:
        raise VerifyError("margin", f"must be >= 0, got {margin!r}")
    plant = loop.plant
    if alpha == 0:
        segments = generalized_kharitonov_segments(plant)
        method = "generalized Kharitonov theorem (Chapellat–Bhattacharyya), 32 segments, exact segment lemma"
    else:
        segments = box_edges(plant)
        method = (f"edge theorem on all {len(segments)} box edges of δ(s − {alpha}), exact segment lemma "
                  "(margin > 0: the shifted family is not an interval family)")
    closed = {}  # δ of each endpoint plant once: the 32 segments share their endpoints

    def unshifted(num: Poly, den: Poly) -> Poly:
        key = (num.coeffs, den.coeffs)
        if key not in closed:
            closed[key] = loop.delta(num, den)
        return closed[key]

    delta = lambda num, den: shift(unshifted(num, den), alpha)

    vertices = []
    for nl, n in _distinct(plant.num.kharitonov()):
        for dl, d in _distinct(plant.den.kharitonov()):
            vertices.append(VertexResult(f"N:{nl}/D:{dl}", n, d, is_hurwitz(delta(n, d))))
    vertices_pass = all(v.hurwitz for v in vertices)

    results = []
    worst = -np.inf
    counterexample = None
    undecided = []
    lams = np.linspace(0, 1, samples_per_segment)
    members = []
    for seg in segments:
        p0, p1 = delta(seg.num0, seg.den0), delta(seg.num1, seg.den1)
        decision = segment_hurwitz(p0, p1)
        results.append(SegmentResult(seg, decision))
        f0 = unshifted(seg.num0, seg.den0).to_float()
        f1 = unshifted(seg.num1, seg.den1).to_float()
        members += [(1 - lam) * f0 + lam * f1 for lam in lams]
        if decision.hurwitz is None:
            undecided.append(seg.label)
        elif decision.hurwitz is False and counterexample is None:
            lam = decision.unstable_lambda
            num, den = seg.member(lam)
            member = loop.delta(num, den)
            counterexample = Counterexample(member.coeffs, max_real_root(member), f"segment {seg.label}",
                                            num.coeffs, den.coeffs, seg.label, lam)
    if members:  # the informative numerical margin: every sampled member's roots in one batch
        worst = max(worst, float(batch_max_real_part(np.array(members)).max()))
    if counterexample is not None:
        verdict, reason = Verdict.COUNTEREXAMPLE, f"segment {counterexample.segment} is not Hurwitz"
    elif undecided:
        verdict, reason = Verdict.NOT_CERTIFIED, f"undecided segments: {'; '.join(undecided)}"
    else:
        theorem = ("generalized Kharitonov theorem" if alpha == 0 else "edge theorem (δ(s − α) keeps δ's "
                   "leading coefficient)")
        verdict, reason = Verdict.CERTIFIED, (
            f"all {len(results)} distinct segments Hurwitz; the {theorem} applies (F1, F2 fixed; D, N "
            f"independent interval polynomials): {loop.degree_invariance()}")
    return SegmentAnalysis(verdict, method, reason, tuple(vertices), vertices_pass, tuple(results),
                           counterexample, worst)
