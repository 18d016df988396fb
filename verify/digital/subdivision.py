"""The digital loop proven over the whole box: a branch and bound with one quadratic form per sub-box.

One quadratic Lyapunov function for the whole box rarely exists at small
``h`` (the loop mixes time scales from ``h`` to seconds, and ``±20 %`` of
every coefficient moves the fast modes a lot). :func:`prove_subdivision`
does not need one: it splits the normalized coefficient box (a bisection
of one coordinate at a time) until every sub-box has its own form
``V(χ) = ‖S χ‖²`` that decreases at every sample for every plant of the
sub-box, proven by :func:`verify.digital.enclosure.contraction_failure`
(ball arithmetic over the whole sub-box, not samples).

Per sub-box, in order:

1. a sub-box that holds no member of the family is *excluded* (the
   normalized box over-bounds the family when the leading coefficient is
   uncertain; :func:`member_scale` decides it exactly);
2. the floating-point model of its monodromy proposes; a centre or corner
   whose loop is unstable, and which is an exact member of the family, ends
   the search with that plant as the counterexample (re-computed on the
   exact loop of :mod:`verify.digital.loop`); one that is not a member only
   forces a split;
3. the parent's form is tried first, then a new one from a small SDP
   (:func:`verify.lyapunov.lmi_solver.solve_contraction`, a candidate);
4. otherwise the sub-box is split along the coordinate whose first-order
   effect on the monodromy, in the candidate's norm, is largest.

The leaves are named by their bisection paths (``"3-.0+"``: the lower half
of coordinate 3, then the upper half of coordinate 0), so
:func:`covering_failure` checks exactly that they tile the box. A budget
(sub-boxes visited and seconds) ends the search with "not certified", the
volume left uncovered, and the sub-boxes already proven.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator, Sequence

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly

from verify.errors import VerifyError
from verify.lyapunov.lmi_solver import solve_contraction
from verify.lyapunov.realization import balancing_scale
from .enclosure import AffineFlow, Contraction, contraction, instability_proven, numeric_model
from .falsify import SCHUR_TOLERANCE, DigitalCounterexample
from .loop import hybrid_loop, spectral_radius

__all__ = ["SubBox", "Subdivision", "prove_subdivision", "proof_summary", "box_of_path", "covering_failure",
           "member_scale",
           "METHOD"]

#: The method's name in certificates.
METHOD = ("branch and bound over the normalized coefficient box: one quadratic form per sub-box, proven on a "
          "ball-arithmetic enclosure of the monodromy J·e^{F(p)h}")


@dataclass(frozen=True, slots=True)
class SubBox:
    """A leaf of the subdivision.

    Attributes
    ----------
    path : str
        The bisections that lead to it from the whole box, ``"k-"`` (lower
        half of coordinate ``k``) or ``"k+"``, joined by ``"."``; ``""`` is the box.
    lower, upper : tuple of Fraction
        Its bounds (normalized coefficients).
    form : tuple of tuple of float, or None
        ``S``: ``V(χ) = ‖S χ‖²`` decreases at every sample for every plant
        of the sub-box. None for an excluded or an open sub-box.
    excluded : bool
        True when the sub-box holds no member of the family.
    """

    path: str
    lower: tuple[Fraction, ...]
    upper: tuple[Fraction, ...]
    form: tuple[tuple[float, ...], ...] | None = None
    excluded: bool = False


@dataclass(frozen=True, slots=True)
class Subdivision:
    """Outcome of :func:`prove_subdivision`.

    Attributes
    ----------
    certified : bool
        Every leaf is proven or excluded, and they tile the box.
    leaves : tuple of SubBox
        The proven and the excluded sub-boxes.
    open : tuple of SubBox
        Sub-boxes left unproven when the budget ran out (or a counterexample ended the search).
    counterexample : DigitalCounterexample or None
    reason : str
    visited : int
        Sub-boxes examined.
    uncovered : float
        Share of the normalized box's volume that is neither proven nor excluded.
    seconds : float
    sdp_seconds : float
        Time in the SDP that proposes the forms.
    """

    certified: bool
    leaves: tuple[SubBox, ...]
    open: tuple[SubBox, ...]
    counterexample: DigitalCounterexample | None
    reason: str
    visited: int
    uncovered: float
    seconds: float = 0.0
    sdp_seconds: float = 0.0

    @property
    def proven(self) -> int:
        """Number of proven sub-boxes."""
        return sum(1 for b in self.leaves if not b.excluded)


def _tokens(path: str) -> list[tuple[int, bool]]:
    if path == "":
        return []
    out = []
    for tok in path.split("."):
        if len(tok) < 2 or tok[-1] not in "+-" or not tok[:-1].isdigit():
            raise VerifyError("path", f"each bisection is a coordinate index then + or -, got {tok!r}")
        out.append((int(tok[:-1]), tok[-1] == "+"))
    return out


def box_of_path(lower: Sequence[Fraction], upper: Sequence[Fraction], path: str
                ) -> tuple[tuple[Fraction, ...], tuple[Fraction, ...]]:
    """The exact bounds of the sub-box a bisection path names.

    Parameters
    ----------
    lower, upper : sequence of Fraction
        The whole box.
    path : str

    Returns
    -------
    (tuple of Fraction, tuple of Fraction)

    Examples
    --------
    >>> lo, hi = box_of_path([Fraction(0), Fraction(0)], [Fraction(1), Fraction(4)], "1+.0-")
    >>> [str(x) for x in lo + hi]
    ['0', '2', '1/2', '4']
    """
    lo, hi = list(lower), list(upper)
    for k, up in _tokens(path):
        if not 0 <= k < len(lo) or lo[k] == hi[k]:
            raise VerifyError("path", f"coordinate {k} cannot be bisected")
        mid = (lo[k] + hi[k]) / 2
        if up:
            lo[k] = mid
        else:
            hi[k] = mid
    return tuple(lo), tuple(hi)


def covering_failure(paths: Sequence[str]) -> str | None:
    """Whether the bisection paths are the leaves of one complete bisection tree (they tile the box).

    Parameters
    ----------
    paths : sequence of str

    Returns
    -------
    str or None
        None when they tile the box exactly once; otherwise why not.

    Examples
    --------
    >>> covering_failure(["0-", "0+.1-", "0+.1+"]) is None, covering_failure(["0-", "0+.1-"])
    (True, 'the sub-boxes do not cover the box: 0+.1+ is missing')
    """
    seqs = [tuple(_tokens(p)) for p in paths]
    if len(set(seqs)) != len(seqs):
        return "a sub-box is listed twice"

    def walk(prefix: tuple, group: list) -> str | None:
        if not group:
            missing = ".".join(f"{k}{'+' if u else '-'}" for k, u in prefix) or "the box"
            return f"the sub-boxes do not cover the box: {missing} is missing"
        if any(len(s) == len(prefix) for s in group):
            return None if len(group) == 1 else "the sub-boxes overlap: a sub-box contains others"
        axes = {s[len(prefix)][0] for s in group}
        if len(axes) != 1:
            return "the sub-boxes overlap: one box is split along two coordinates"
        k = axes.pop()
        for up in (False, True):
            why = walk(prefix + ((k, up),), [s for s in group if s[len(prefix)] == (k, up)])
            if why is not None:
                return why
        return None

    return walk((), seqs)


def member_scale(plant: IntervalPlant, den_count: int, lower: Sequence[Fraction], upper: Sequence[Fraction]
                 ) -> tuple[Fraction, Fraction] | None:
    """The leading coefficients ``a_n`` for which some member's normalized coefficients lie in the sub-box.

    A member with leading coefficient ``a_n`` has normalized coefficients
    ``c_k / a_n`` with ``c_k ∈ [l_k, u_k]``; one lies in ``[lo_k, hi_k]`` iff
    the intervals ``a_n·[lo_k, hi_k]`` and ``[l_k, u_k]`` meet — two linear
    inequalities in ``a_n`` per coefficient, intersected exactly.

    Parameters
    ----------
    plant : IntervalPlant
    den_count : int
        The first ``den_count`` coordinates are ``den[1:]``, the rest ``num``.
    lower, upper : sequence of Fraction

    Returns
    -------
    (Fraction, Fraction) or None
        The interval of such ``a_n`` (within the leading coefficient's bounds), or None: no member.
    """
    a_lo, a_hi = plant.den.lower[0], plant.den.upper[0]
    sign = 1 if a_lo > 0 else -1
    bounds = list(zip(plant.den.lower[1:], plant.den.upper[1:])) + list(zip(plant.num.lower, plant.num.upper))
    # in t = sign·a_n > 0: a_n·[lo, hi] meets [l, u]  ⇔  min(a_n lo, a_n hi) <= u and max(a_n lo, a_n hi) >= l
    t_lo, t_hi = (a_lo, a_hi) if sign > 0 else (-a_hi, -a_lo)
    for (lo, hi), (l, u) in zip(zip(lower, upper), bounds):
        small, large = (lo, hi) if sign > 0 else (-hi, -lo)  # a_n·x = t·(sign·x)
        for coeff, rhs, upper_bound in ((small, u, True), (large, l, False)):
            # t·coeff <= rhs (upper_bound) or t·coeff >= rhs
            if coeff == 0:
                if (upper_bound and rhs < 0) or (not upper_bound and rhs > 0):
                    return None
                continue
            limit = rhs / coeff
            if (coeff > 0) == upper_bound:
                t_hi = min(t_hi, limit)
            else:
                t_lo = max(t_lo, limit)
    if t_lo > t_hi:
        return None
    return (t_lo, t_hi) if sign > 0 else (-t_hi, -t_lo)


def _member(plant: IntervalPlant, flow: AffineFlow, p: Sequence[Fraction]) -> tuple[Poly, Poly] | None:
    """An exact member of the family whose normalized coefficients are ``p``, or None."""
    scale = member_scale(plant, flow.den_count, p, p)
    if scale is None:
        return None
    a = (scale[0] + scale[1]) / 2
    den = Poly([a, *(a * x for x in p[:flow.den_count])])
    num = Poly([a * x for x in p[flow.den_count:]])
    if not (plant.num.contains(num) and plant.den.contains(den)):  # pragma: no cover - exact by construction
        return None
    return num, den


def _counterexample(plant, flow, p, source) -> DigitalCounterexample | None:
    member = _member(plant, flow, p)
    if member is None:
        return None
    num, den = member
    loop = hybrid_loop(flow.law, num, den, flow.h, dob=flow.dob)
    rho, z = spectral_radius(loop)
    if not rho >= 1 + SCHUR_TOLERANCE or not instability_proven(loop):
        return None
    return DigitalCounterexample(num.coeffs, den.coeffs, source, rho, z, flow.h)


def proof_summary(proven: int, excluded: int, open_count: int, uncovered: float) -> str:
    """The sentence that says what a subdivision proved (the search's reason and the certificate's, alike).

    Parameters
    ----------
    proven, excluded, open_count : int
        Sub-boxes proven, holding no member, and left open.
    uncovered : float
        Share of the normalized box's volume in the open sub-boxes.

    Returns
    -------
    str

    Examples
    --------
    >>> proof_summary(2, 0, 1, 0.25)
    "2 sub-box(es) proven, 1 left, 25 % of the normalized box's volume not covered"
    """
    tail = f" ({excluded} sub-box(es) hold no member of the family)" if excluded else ""
    if not open_count:
        return (f"every plant of the box: {proven} sub-box(es), each with its own quadratic form that decreases at "
                f"every sample, proven in ball arithmetic{tail}")
    return (f"{proven} sub-box(es) proven{tail}, {open_count} left, {100 * uncovered:.3g} % of the normalized box's "
            "volume not covered")


def _volume(lo, hi, full_lo, full_hi) -> float:
    v = 1.0
    for a, b, A, B in zip(lo, hi, full_lo, full_hi):
        if B > A:
            v *= float((b - a) / (B - A))
    return v


def _form(P: np.ndarray, D: np.ndarray) -> np.ndarray | None:
    """``S = Lᵀ·diag(D)`` for ``P = L Lᵀ`` in the scaled coordinates; None if ``P`` is not positive definite."""
    try:
        L = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        return None
    S = L.T * D[None, :]
    return S if np.all(np.isfinite(S)) else None


def prove_subdivision(flow: AffineFlow, plant: IntervalPlant, *, max_boxes: int, time_limit: float,
                      balancing_sweeps: int, hints: Sequence[SubBox] = ()) -> Subdivision:
    """Prove the digital loop Schur stable for every member of the family, one sub-box at a time.

    Parameters
    ----------
    flow : AffineFlow
        The loop (:func:`verify.digital.enclosure.affine_flow`).
    plant : IntervalPlant
        The family (to decide which sub-boxes hold members, and to build counterexamples).
    max_boxes : int
        Largest number of sub-boxes examined.
    time_limit : float
        Seconds; the search stops at the first sub-box after it.
    balancing_sweeps : int
        Passes of the power-of-two balancing of the coordinates the forms are searched in.
    hints : sequence of SubBox
        The leaves of an earlier search of the same family (another ``h``,
        or a cached run): when their paths tile the box, the search starts
        from them, each sub-box trying its recorded form first. They only
        propose; every sub-box is proven again.

    Returns
    -------
    Subdivision
    """
    with _single_threaded_blas():
        return _search(flow, plant, max_boxes=max_boxes, time_limit=time_limit, balancing_sweeps=balancing_sweeps,
                       hints=hints)


@contextmanager
def _single_threaded_blas() -> Iterator[None]:
    """BLAS limited to one thread inside the block (when threadpoolctl is installed).

    The search's floating-point work is on matrices of order 10: a threaded
    BLAS only pays the threads' start and, on a loaded machine, their
    contention (measured: ``expm_frechet`` of an 8×8 matrix 20 ms threaded
    against 0.4 ms on one thread).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a declared dependency; speed only, never a verdict
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def _better(a: Contraction | None, b: Contraction | None) -> bool:
    """Whether the proof attempt ``a`` has the better form than ``b``: the larger gap on the first-order model.

    The gap is what a form keeps on the sub-boxes of a split, while the
    remainder shrinks with them (quadratically in the width).
    """
    if a is None:
        return False
    return b is None or a.gap > b.gap


def _search(flow: AffineFlow, plant: IntervalPlant, *, max_boxes: int, time_limit: float, balancing_sweeps: int,
            hints: Sequence[SubBox]) -> Subdivision:
    start = time.perf_counter()
    n = flow.size
    h = float(flow.h)
    full_lo, full_hi = flow.lower, flow.upper
    varying = [k for k in range(len(full_lo)) if full_hi[k] > full_lo[k]]
    mats = [np.array(flow.base, dtype=float), np.array(flow.jump, dtype=float)]
    mats += [np.array(flow.slopes[k], dtype=float) for k in varying]
    T = np.array([float(t) for t in balancing_scale(mats, sweeps=balancing_sweeps)])
    D = 1.0 / T  # χ̃ = diag(D) χ is the balanced state
    stack: list[tuple[str, tuple, tuple, np.ndarray | None]] = [("", tuple(full_lo), tuple(full_hi), None)]
    try:  # hints only propose: paths that do not tile this box, or name a coordinate it cannot split, are ignored
        if hints and covering_failure([b.path for b in hints]) is None:
            stack = [(b.path, *box_of_path(full_lo, full_hi, b.path), None if b.form is None else
                      np.array(b.form, dtype=float)) for b in reversed(hints)]
    except VerifyError:
        pass
    leaves: list[SubBox] = []
    visited = 0
    sdp_seconds = 0.0
    stop = None
    cx = None
    recent = None  # the form of the latest proven sub-box: its neighbour often takes it as well
    while stack:
        if visited >= max_boxes:
            stop = f"the budget of {max_boxes} sub-boxes ran out"
            break
        if time.perf_counter() - start > time_limit:
            stop = f"the time budget of {time_limit:g} s ran out"
            break
        path, lo, hi, inherited = stack.pop()
        visited += 1
        if member_scale(plant, flow.den_count, lo, hi) is None:
            leaves.append(SubBox(path, lo, hi, None, True))
            continue
        Mc, G = numeric_model(flow, lo, hi, D)
        ks = [k for k in range(len(lo)) if hi[k] > lo[k]]
        c = [(a + b) / 2 for a, b in zip(lo, hi)]
        if max(abs(np.linalg.eigvals(Mc))) >= 1:
            cx = _counterexample(plant, flow, c, f"interior: centre of sub-box {path or 'the box'}")
            if cx is not None:
                stack.append((path, lo, hi, None))
                break
        verts = []
        for bits in range(2 ** len(G)):
            signs = [1 if bits >> i & 1 else -1 for i in range(len(G))]
            verts.append((signs, Mc + sum((s * g for s, g in zip(signs, G)), np.zeros_like(Mc))))
        radii = [max(abs(np.linalg.eigvals(A))) for _, A in verts]
        worst = int(np.argmax(radii))
        if radii[worst] >= 1:
            signs = verts[worst][0]
            corner = list(c)
            for s, k in zip(signs, ks):
                corner[k] = hi[k] if s > 0 else lo[k]
            cx = _counterexample(plant, flow, corner, f"corner of sub-box {path or 'the box'}")
            if cx is not None:
                stack.append((path, lo, hi, None))
                break
        proven = None
        info = None  # the closest proof attempt: its form goes to the children, its figures choose the split
        candidate = None
        tried = []
        for S in (inherited, recent):
            if S is None or any(S is T_ for T_ in tried):
                continue
            tried.append(S)
            attempt = contraction(flow, lo, hi, S)
            if attempt.failure is None:
                proven = S
                break
            if _better(attempt, info):
                info, candidate = attempt, S
        slowest = min(-math.log(r) for r in radii) / h if radii[worst] < 1 else 0.0
        # the SDP's forms leave a gap of about h·slowest/2 (the decay asked): a remainder beyond the gap an
        # earlier form already reaches needs a smaller box, not a new form
        hopeless = info is not None and (info.remainder > 2 * h * slowest or
                                         (info.remainder > info.gap >= 0.4 * h * slowest))
        if proven is None and slowest > 0 and not hopeless:
            for rate in (slowest, slowest / 4):
                t0 = time.perf_counter()
                sol = solve_contraction([(A - np.eye(n)) / h for _, A in verts], h, rate)
                sdp_seconds += time.perf_counter() - t0
                if sol.P is None or sol.margin_found is None or sol.margin_found <= 0:
                    continue
                S = _form(sol.P, D)
                if S is None:
                    continue
                attempt = contraction(flow, lo, hi, S)
                if attempt.failure is None:
                    proven = S
                    break
                if _better(attempt, info):
                    info, candidate = attempt, S
        if proven is not None:
            recent = proven
            leaves.append(SubBox(path, lo, hi, tuple(tuple(float(x) for x in row) for row in proven)))
            continue
        # split where the remainder is carried when it is what fails, else where the first-order change is largest
        if info is not None and info.shares and info.gap > 0:  # a form that contracts the first-order model
            figures = info.shares if info.remainder > max(info.gap, 0.0) else info.effects
        else:
            figures = [np.abs(g).max() for g in G] or [float(b - a) for a, b in zip(lo, hi)]
        k = ks[int(np.argmax(figures))]
        mid = (lo[k] + hi[k]) / 2
        parent = candidate
        stack.append((f"{path}.{k}+" if path else f"{k}+", lo[:k] + (mid,) + lo[k + 1:], hi, parent))
        stack.append((f"{path}.{k}-" if path else f"{k}-", lo, hi[:k] + (mid,) + hi[k + 1:], parent))
    open_boxes = tuple(SubBox(p, lo, hi) for p, lo, hi, _ in stack)
    uncovered = sum(_volume(b.lower, b.upper, full_lo, full_hi) for b in open_boxes)
    seconds = time.perf_counter() - start
    proven_count = sum(1 for b in leaves if not b.excluded)
    summary = proof_summary(proven_count, len(leaves) - proven_count, len(open_boxes), uncovered)
    reason = cx.message if cx is not None else summary if not open_boxes else f"{stop}: {summary}"
    return Subdivision(cx is None and not open_boxes, tuple(leaves), open_boxes, cx, reason, visited, uncovered,
                       seconds, sdp_seconds)
