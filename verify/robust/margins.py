"""Worst-case frequency-domain robustness of a closed loop over the whole interval box, with rigorous bounds.

For one :class:`verify.robust.closed_loop.ClosedLoop` (``δ = F1·D + F2·N``,
plant family ``P = N/D`` with independent coefficient intervals) this module
computes the worst case over the box of

* ``Ms = sup |S(jω)|``, ``S = F1·D/δ`` (outer loop broken at the plant input,
  ``L = (F2/F1)·P``; ``F2/F1`` is the equivalent controller, DOB and low-pass
  filter included);
* ``Mt = sup |T(jω)|``, ``T = F2·N/δ``;
* the symmetric disk margin ``α = 1/sup |S − 1/2|`` (Seiler, Packard &
  Gahinet, "An introduction to disk margins", IEEE CSM 2020), with
  ``S − 1/2 = (F1·D − F2·N)/(2δ)``;
* the upper gain margin: the smallest ``k > 1`` with ``1 + k·L(jω) = 0`` for
  some ω and some plant of the box (``inf`` when ``L`` never meets ``(−1, 0)``);
* the phase margin ``180° − |∠L(jω)|`` at ``|L(jω)| = 1``, smallest over the
  box (``inf`` when ``|L|`` never equals 1);
* with a DOB, its inner loop alone (paper Fig. 2 without outer controller),
  as :mod:`reports.render.content.frequency` defines it:
  ``S_DOB = P·Pn·(1−Q)/(Pn + Q·(P−Pn)) = N·Nn·(DQ−NQ)/(N·NQ·Dn + D·Nn·(DQ−NQ))`` and
  ``T_DOB = P·Q/(Pn + Q·(P−Pn)) = N·NQ·Dn/(N·NQ·Dn + D·Nn·(DQ−NQ))``.

Theory
------
Each function is ``(a·N + b·D)/(c·N + d·D)`` with fixed real polynomials
``a, b, c, d``: at fixed ω a Möbius map of ``G = N(jω)/D(jω)``. The boundary
of the value set ``{G(jω)}`` over the box lies in the images of the 32
generalized Kharitonov segments (extremal property of the GKT segments:
Bhattacharyya, Chapellat & Keel, *Robust Control: The Parametric Approach*,
1995, ch. 8; Chapellat, Dahleh & Bhattacharyya, IEEE TAC 1990/1991, on
gain and phase margins of interval systems). **Hypothesis**: the denominator
``c·N + d·D`` has no zero on the imaginary axis (including ``s = ∞``, i.e.
constant degree) for any member of the box. Then the Möbius map is analytic on
the value set, its modulus is maximal on the boundary (maximum modulus
principle), so the supremum over the box equals the supremum over the
segments (where ``D(jω)`` may vanish, ``G`` is read on the Riemann sphere,
on which a Möbius map is a homeomorphism). The hypothesis is *proved* here,
not assumed: every cell's enclosure of the denominator must exclude 0 on every
segment, or the result says ``bounded=False`` and why; then no segment member
has a pole on the axis, so each segment is Hurwitz iff one of its ends is, the
exact Routh test of the segment ends decides them, and by the generalized
Kharitonov theorem the whole box is then Hurwitz (no member has a zero of the
denominator on the axis). A family with an unstable segment end is not
bounded either (its peaks are not closed-loop gains). For the margins, −1 is
not in the value set of ``L`` (robust stability), so the extreme crossing of
the real interval ``(−1, 0)`` (resp. of the unit circle) nearest to −1 is a
boundary point of the value set: moving from an interior point towards −1
stays in the value set.

Rigour between frequency points
-------------------------------
Each segment is covered by cells ``[ωc − r, ωc + r] × [λc − ρ, λc + ρ]``
(:mod:`verify.robust.enclosures`) on ``ω ∈ [0, W]`` and, for the tail, ``ν = 1/ω ∈ [0, 1/W]`` with the reversed
polynomials ``p(s) = s^n·p̃(1/s)`` (``ν = 0`` is ``ω = ∞``; the common factor
``s^n`` cancels in every ratio). A polynomial ``p = p0 + λ·p1`` is enclosed on a
cell by its exact Taylor expansion at the centre ``x0`` (``jωc`` or ``−jνc``):

    ``|p(x) − p(x0)| <= Σ_{k>=1} |c_k| r^k + ρ·Σ_{k>=0} |c1_k| r^k``,
    ``c_k = p^(k)(x0)/k!``.

Floating point: the coefficients are the correctly rounded values of the
exact rational products (python-flint), and a Taylor coefficient
``c_k = Σ_i C(i, k)·α_i·x0^(i−k)`` is computed as
``(Σ_i C(i, k)·j^(i−k)·(α_i·y^i))/y^k`` (``x0 = j·y``): each term carries at
most ``3n + 12`` roundings (coefficient, powers, products, the sum of at most
``n + 1`` terms, the division), so the computed value is within
``γ_{3n+12}·Σ_i C(i, k)·|α_i|·|y|^(i−k)`` of the exact one (``γ_k = k·u/(1 − k·u)``,
``u = 2^−53``; Higham, *Accuracy and Stability of Numerical Algorithms*,
§3.1, the standard bound for Horner-type sums ``γ_{2n}·Σ|a_i||ω|^i``
generalized to derivatives), which is added to every radius. The final
combinations of a few non-negative numbers (sums, a quotient) are covered by a
relative inflation ``η = 2^−40`` applied outwards. The peak bound on a cell is
second order in its size: ``h = num − f0·den`` (``f0`` the centre value) is
split into its linear part and a remainder, and ``|f0 + linear/den(x0)|`` is
maximized at a corner of the cell (it is convex). Cells are split (along ω
or λ, whichever term dominates) until the rigorous bound is within ``rtol`` of
the best value attained at an actual point (a cell centre, ``ω = 0`` or
``ω = ∞``). Gain and phase margins use the same cells with disk enclosures of
``L`` and ``1/L``, pruning cells whose disk misses ``(−1, 0)`` (resp. the unit
circle). A phase crossing at ``ω > 0`` needs ``Im(n·conj(d))/ω = 0`` (``L = n/d``),
a real polynomial in ω quadratic in λ, so a cell where its enclosure excludes
0 is pruned too (which decides the tail, where ``L → 0`` along the real axis
for an even relative degree); ``L`` at ``ω = 0`` and ``ω = ∞`` is real and is
taken as a crossing where it lies in ``(−1, 0)``. Gain margins above
:data:`GAIN_MARGIN_CAP` are not resolved (a reported ``inf`` has that
rigorous bound). The attained margins are exact per-ω solutions on the
segment (``Im L(λ) = 0`` and ``|L(λ)| = 1`` are quadratics in λ) and the exact
crossover frequencies of the segment ends (polynomial roots).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from design.plant.polynomial import Poly

from verify.errors import VerifyError
from .closed_loop import ClosedLoop, _leading_range
from .enclosures import (ETA, Cells, Family, cell_frequency, enclose, family, initial_cells, no_phase_crossing,
                         phase_crossing, split_cells)
from .routh import is_hurwitz
from .segments import Segment, generalized_kharitonov_segments

__all__ = ["WorstCase", "RobustMargins", "robust_margins", "Envelope", "envelopes", "GAIN_MARGIN_CAP"]

#: Gain margins above this are not resolved: a cell whose crossings all have ``k >= GAIN_MARGIN_CAP``
#: is dismissed (``|L| <= 1/cap`` there), so a reported ``inf`` gain margin has rigorous bound ``>= cap``.
GAIN_MARGIN_CAP = 1e6
_MAX_ITERATIONS = 80
_MAX_CELLS = 400_000


@dataclass(frozen=True, slots=True)
class WorstCase:
    """The worst case of one quantity over the box.

    Attributes
    ----------
    name : str
        ``"ms"``, ``"mt"``, ``"gain_margin"``, ``"phase_margin"``, ``"disk_margin"``, ``"s_dob"``, ``"t_dob"``.
    value : float
        Worst case over the box, attained at ``num/den`` (absolute: Ms as a ratio, gain margin as a ratio,
        phase margin in degrees, disk margin α); ``nan`` when not bounded.
    bound : float
        Rigorous bound: ``>= value`` for peaks (ms, mt, s_dob, t_dob), ``<= value`` for margins.
    num, den : tuple of float
        The worst plant, descending powers of s.
    segment : str
        Generalized Kharitonov segment label (``""`` for none).
    lam : float
        Position on the segment.
    frequency : float
        rad/s where it is attained (``math.inf`` allowed; ``math.nan`` when the value is inf or none).
    bounded : bool
        False: no rigorous bound (``reason`` says why).
    reason : str
        One sentence: how it was bounded, or why not.
    """

    name: str
    value: float
    bound: float
    num: tuple[float, ...]
    den: tuple[float, ...]
    segment: str
    lam: float
    frequency: float
    bounded: bool = True
    reason: str = ""


_METHOD = ("maximum modulus of a Möbius map of G = N/D on the value set of G(jω), whose boundary lies on the "
           "generalized Kharitonov segments (Bhattacharyya–Chapellat–Keel 1995, ch. 8; Chapellat–Dahleh–"
           "Bhattacharyya 1990/91 for margins), bounded between frequencies by branch and bound over "
           "(ω, λ) cells with Taylor enclosures and an explicit floating-point error term")


@dataclass(frozen=True, slots=True)
class RobustMargins:
    """Worst cases over the box of one loop (:func:`robust_margins`).

    Attributes
    ----------
    ms, mt, gain_margin, phase_margin, disk_margin : WorstCase
    s_dob, t_dob : WorstCase or None
        The DOB inner loop alone; None without a DOB.
    loop : str
    method : str
        The theorem and the bound, one sentence.
    """

    ms: WorstCase
    mt: WorstCase
    gain_margin: WorstCase
    phase_margin: WorstCase
    disk_margin: WorstCase
    s_dob: WorstCase | None
    t_dob: WorstCase | None
    loop: str = "continuous-time loop"
    method: str = _METHOD


def _plant_at(seg: Segment, lam: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    def mix(p0: Poly, p1: Poly) -> tuple[float, ...]:
        a, b = p0.to_float(), p1.to_float()
        k = max(len(a), len(b))
        a = np.concatenate([np.zeros(k - len(a)), a])
        b = np.concatenate([np.zeros(k - len(b)), b])
        out = (1 - lam) * a + lam * b
        nz = np.flatnonzero(out)
        return tuple(float(v) for v in (out[nz[0]:] if len(nz) else out[-1:]))
    return mix(seg.num0, seg.num1), mix(seg.den0, seg.den1)


def _not_bounded(name: str, seg: Segment | None, lam: float, frequency: float, reason: str) -> WorstCase:
    num, den = _plant_at(seg, lam) if seg is not None else ((), ())
    return WorstCase(name, math.nan, math.nan, num, den, seg.label if seg is not None else "", lam, frequency,
                     False, reason)


def _peaks(names: tuple[str, ...], fams: tuple[Family, ...], W: float, low: float,
           rtol: float) -> list[WorstCase]:
    """sup |f| of several functions over the segments by branch and bound: per function a rigorous upper
    bound and the value attained at an actual point; their cells are refined together (one set of array
    operations per round for all), each with its own best value, bound and stopping rule."""
    segments = fams[0].segments
    G = 2 * len(segments)
    K = max(f.alpha.shape[-1] for f in fams)
    alpha = np.concatenate([np.pad(f.alpha, ((0, 0), (0, 0), (0, K - f.alpha.shape[-1]))) for f in fams])
    joint = Family(segments, alpha, fams[0].nums_desc, fams[0].exact)   # zero-padded: the same polynomials
    one = initial_cells(len(segments), W, low)
    Q = len(fams)
    cells = Cells(np.concatenate([one.g + q * G for q in range(Q)]), np.tile(one.x, Q), np.tile(one.r, Q),
                  np.tile(one.lc, Q), np.tile(one.lr, Q))
    best = np.full(Q, -1.0)
    best_at: list[tuple | None] = [None] * Q
    dismissed = np.zeros(Q)
    evaluated = np.zeros(Q, dtype=int)
    out: list[WorstCase | None] = [None] * Q
    for round_ in range(_MAX_ITERATIONS):
        last = round_ == _MAX_ITERATIONS - 1
        q_of = cells.g // G
        enc = enclose(joint, cells)
        evaluated += np.bincount(q_of, minlength=Q)
        lo_den, rad = enc.radius()
        val = np.where(np.abs(enc.Ad) > 0, np.abs(enc.f0), np.inf)
        upper = np.minimum((val + rad) * (1 + 2 * ETA), enc.peak_upper())
        keep = np.zeros(len(val), dtype=bool)
        for q in range(Q):
            mine = np.flatnonzero(q_of == q)
            if out[q] is not None or len(mine) == 0:
                continue
            i = mine[int(np.argmax(val[mine]))]
            if val[i] > best[q]:
                best[q] = float(val[i])
                best_at[q] = (int(cells.g[i]) % G, float(cells.x[i]), float(cells.lc[i]))
            point = (cells.r[mine] == 0) & (cells.lr[mine] == 0) & np.isfinite(upper[mine])
            done = (upper[mine] <= best[q] * (1 + rtol)) | point
            if np.any(done):
                dismissed[q] = max(dismissed[q], float(np.max(upper[mine][done])))
            if np.all(done):
                g, x, lam = best_at[q]
                seg = segments[g // 2]
                num, den = _plant_at(seg, lam)
                out[q] = WorstCase(names[q], float(best[q]), float(max(dismissed[q], best[q])), num, den,
                                   seg.label, lam, cell_frequency(g, x), True,
                                   f"branch and bound on {evaluated[q]} (ω, λ) cells over {len(segments)} "
                                   "generalized Kharitonov segments; every denominator enclosure excludes 0, "
                                   f"bound within rtol = {rtol:g} of the attained value")
            elif last or not np.isfinite(best[q]) or evaluated[q] + 2 * int((~done).sum()) > _MAX_CELLS:
                out[q] = _open_peak(names[q], segments, cells, mine[~done], lo_den, upper, G, int(evaluated[q]),
                                    float(best[q]), rtol)
            else:
                keep[mine[~done]] = True
        if not np.any(keep):
            break
        cells = split_cells(cells, keep, enc.tw >= enc.tl)
    return out


def _open_peak(name, segments, cells, k, lo_den, upper, G, evaluated, best, rtol) -> WorstCase:
    """Why a peak could not be bounded: a denominator enclosure containing 0, or the cell budget."""
    zero = k[lo_den[k] <= 0]
    j = zero[np.argmin(lo_den[zero])] if len(zero) else k[np.argmax(upper[k])]
    g, x, lam = int(cells.g[j]) % G, float(cells.x[j]), float(cells.lc[j])
    seg = segments[g // 2]
    w = cell_frequency(g, x)
    where = f"near ω = {w:.6g} rad/s on segment {seg.label} (λ ≈ {lam:.4g})"
    if len(zero):
        why = (f"the denominator's enclosure still contains 0 after {evaluated} cells {where}: the loop may not be "
               "robustly stable (a box member with a closed-loop pole on or near the imaginary axis), no bound")
    else:
        why = (f"the cell budget ({_MAX_CELLS}) ran out before the bound came within rtol = {rtol:g} of the "
               f"attained value {best:.6g} ({len(k)} cells open, the worst {where}, bound {upper[j]:.6g})")
    return _not_bounded(name, seg, lam, w, why)


# --- gain and phase margins ---------------------------------------------------------------------------


def _gm_lower(c, rad, inverse: bool):
    """Lower bound of the gain margin over crossings of (−1, 0) in the disk (inf: none)."""
    with np.errstate(invalid="ignore"):
        h = np.sqrt(np.maximum(rad ** 2 - c.imag ** 2, 0))
        hit = np.abs(c.imag) <= rad
        if not inverse:     # L = −t, t ∈ (0, 1), GM = 1/t
            t_hi = np.minimum(1.0, -c.real + h)
            t_lo = -c.real - h
            empty = ~hit | (t_hi <= 0) | (t_lo >= 1)
            with np.errstate(divide="ignore"):
                lb = np.where(empty, np.inf, 1.0 / np.maximum(t_hi, 1e-300))
        else:               # 1/L = −u, u > 1, GM = u
            u_hi = -c.real + h
            u_lo = -c.real - h
            empty = ~hit | (u_hi <= 1)
            lb = np.where(empty, np.inf, np.maximum(1.0, u_lo))
    return np.where(np.isfinite(rad), lb, 1.0)


def _pm_lower(c, rad):
    """Lower bound of the phase margin [deg] over points of the unit circle in the disk (inf: none)."""
    with np.errstate(invalid="ignore"):
        absc = np.abs(c)
        hit = np.abs(absc - 1) <= rad
        dist = np.clip((np.abs(c + 1) - rad) / 2, 0, 1)
        lb = np.where(hit, np.degrees(2 * np.arcsin(dist)), np.inf)
    return np.where(np.isfinite(rad), lb, 0.0)


def _crossings(fam: Family, g: np.ndarray, omega: np.ndarray, kind: str):
    """Exact points on the segment at each ω: Im L(λ) = 0 (kind "gm") or |L(λ)| = 1 ("pm"), λ ∈ [0, 1].

    Returns arrays (index into inputs, λ, margin value).
    """
    seg = g // 2
    K = fam.nums_desc.shape[-1]
    s = (1j * omega[:, None]) ** np.arange(K - 1, -1, -1)
    vals = np.einsum("mpk,mk->mp", fam.nums_desc[seg], s)         # n0, n1, d0, d1 at jω
    n0, n1, d0, d1 = vals.T
    if kind == "gm":
        q2 = (n1 * np.conj(d1)).imag
        q1 = (n1 * np.conj(d0) + n0 * np.conj(d1)).imag
        q0 = (n0 * np.conj(d0)).imag
    else:
        q2 = np.abs(n1) ** 2 - np.abs(d1) ** 2
        q1 = 2 * ((n0 * np.conj(n1)).real - (d0 * np.conj(d1)).real)
        q0 = np.abs(n0) ** 2 - np.abs(d0) ** 2
    idx, lams = [], []
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = q1 ** 2 - 4 * q2 * q0
        sq = np.sqrt(np.maximum(disc, 0))
        small = np.abs(q2) <= 1e-14 * (np.abs(q1) + np.abs(q0))
        quad = ~small & (disc >= 0)
        lin = small & (np.abs(q1) > 0)
        for root in ((-q1 - sq) / (2 * q2), (-q1 + sq) / (2 * q2)):
            ok = quad & (root >= 0) & (root <= 1)
            idx.append(np.flatnonzero(ok))
            lams.append(root[ok])
        root = -q0 / q1
        ok = lin & (root >= 0) & (root <= 1)
        idx.append(np.flatnonzero(ok))
        lams.append(root[ok])
    idx = np.concatenate(idx)
    lam = np.concatenate(lams)
    L = (n0[idx] + lam * n1[idx]) / (d0[idx] + lam * d1[idx])
    if kind == "gm":
        good = (L.real < 0) & (L.real > -1) & (np.abs(L.imag) <= 1e-9 * np.abs(L))
        return idx[good], lam[good], -1.0 / L.real[good]
    good = np.abs(np.abs(L) - 1) <= 1e-9
    return idx[good], lam[good], 180.0 - np.degrees(np.abs(np.angle(L[good])))


def _vertex_crossings(fam: Family, kind: str):
    """Exact crossover frequencies of the segment end plants (roots of a real polynomial in ω)."""
    out = []
    seen = set()
    K = fam.nums_desc.shape[-1]
    jp = 1j ** np.arange(K - 1, -1, -1)
    for i in range(len(fam.segments)):
        n0, n1, d0, d1 = fam.nums_desc[i]
        for lam in (0.0, 1.0):
            num, den = n0 + lam * n1, d0 + lam * d1
            key = (num.tobytes(), den.tobytes())
            if key in seen:
                continue
            seen.add(key)
            nw, dw = num * jp, den * jp          # p(jω) as a polynomial in ω
            if kind == "gm":
                poly = np.polymul(nw, np.conj(dw)).imag
            else:
                poly = np.polysub(np.polymul(nw, np.conj(nw)), np.polymul(dw, np.conj(dw))).real
            nz = np.flatnonzero(np.abs(poly) > 0)
            if len(nz) == 0 or len(nz) == 1 and nz[0] == len(poly) - 1:
                continue
            roots = np.roots(poly[nz[0]:])
            w = roots.real[(np.abs(roots.imag) <= 1e-9 * (1 + np.abs(roots))) & (roots.real >= 0)]
            for om in w:
                if np.polyval(den, 1j * om) == 0:
                    continue
                L = np.polyval(num, 1j * om) / np.polyval(den, 1j * om)
                if kind == "gm":     # a root of the crossing polynomial, checked on L itself
                    if -1 < L.real < 0 and abs(L.imag) <= 1e-9 * abs(L):
                        out.append((-1.0 / L.real, i, lam, float(om)))
                elif abs(abs(L) - 1) <= 1e-9:
                    out.append((180.0 - math.degrees(abs(np.angle(L))), i, lam, float(om)))
    return out


class _MarginSearch:
    """The state of one margin's branch and bound (gain or phase margin of ``L = fam``)."""

    def __init__(self, name: str, fam: Family, rtol: float):
        self.name, self.fam, self.rtol = name, fam, rtol
        self.kind = "gm" if name == "gain_margin" else "pm"
        self.best, self.best_at = math.inf, None
        for v, i, lam, om in _vertex_crossings(fam, self.kind):
            if v < self.best:
                self.best, self.best_at = v, (i, lam, om)
        self.dismissed = math.inf
        self.evaluated = 0
        self.cap = GAIN_MARGIN_CAP if self.kind == "gm" else math.inf
        self.pc = phase_crossing(fam) if self.kind == "gm" else None
        self.result: WorstCase | None = None

    def step(self, cells: Cells, enc, last: bool) -> np.ndarray:
        """Bound, prune and look for crossings on ``cells``; the mask of cells to split (``result`` when done)."""
        fam, kind = self.fam, self.kind
        self.evaluated += len(cells.x)
        c = enc.f0
        _, rad = enc.radius()
        ci, radi = enc.inverse_radius()
        point = (cells.r == 0) & (cells.lr == 0)
        if kind == "gm":
            lb = np.maximum(_gm_lower(c, rad, False), _gm_lower(ci, radi, True))
            lb = np.where(no_phase_crossing(self.pc, cells), np.inf, lb)
            # ω = 0 and ω = ∞ (Q divides Im L by ω): L there is real, a crossing when it lies in (−1, 0)
            real = point & (c.real > -1) & (c.real < 0) & (np.abs(c.imag) <= 1e-12 * np.abs(c))
            for j in np.flatnonzero(real):
                v = -1.0 / c.real[j] * (1 + 1e-12)
                if v < self.best:
                    g = int(cells.g[j])
                    self.best, self.best_at = v, (g // 2, float(cells.lc[j]), cell_frequency(g, 0.0))
        else:
            lb = np.maximum(_pm_lower(c, rad), _pm_lower(ci, radi))
        live = np.isfinite(lb)
        if np.any(live):
            xs, dom = cells.x[live], cells.g[live] % 2
            with np.errstate(divide="ignore"):
                om = np.where(dom == 0, xs, 1.0 / xs)
            fin = np.isfinite(om)
            if np.any(fin):
                gl = cells.g[live][fin]
                idx, lam, v = _crossings(fam, gl, om[fin], kind)
                if len(v):
                    j = int(np.argmin(v))
                    if v[j] < self.best:
                        self.best = float(v[j])
                        self.best_at = (int(gl[idx[j]]) // 2, float(lam[j]), float(om[fin][idx[j]]))
        target = min(self.best, self.cap)
        done = (lb >= target / (1 + self.rtol)) | point
        if np.any(done & live & ~point):
            self.dismissed = min(self.dismissed, float(np.min(lb[done & live & ~point])))
        keep = ~done
        if not np.any(keep):
            self.result = self._bounded()
        elif last or self.evaluated + 2 * int(keep.sum()) > _MAX_CELLS:
            self.result = _not_bounded(self.name, None, math.nan, math.nan,
                                       f"the enclosures of L could not decide {int(keep.sum())} cells after "
                                       f"{self.evaluated} cells (a crossing close to −1: the loop may not be "
                                       "robustly stable)")
            keep[:] = False
        return keep

    def _bounded(self) -> WorstCase:
        bound = min(self.dismissed, self.best)
        how = (f"branch and bound on {self.evaluated} (ω, λ) cells over {len(self.fam.segments)} generalized "
               "Kharitonov segments with disk enclosures of L and 1/L")
        if self.best_at is None:
            what = "no box member's L(jω) meets (−1, 0)" if self.kind == "gm" else "no box member has |L(jω)| = 1"
            if self.kind == "gm" and math.isfinite(bound):
                what += (f" with gain margin below {bound:.6g} (crossings with L in (−1/{GAIN_MARGIN_CAP:g}, 0) "
                         "are not resolved)")
            return WorstCase(self.name, math.inf, bound, (), (), "", math.nan, math.nan, True, f"{what}: {how}")
        i, lam, om = self.best_at
        seg = self.fam.segments[i]
        num, den = _plant_at(seg, lam)
        return WorstCase(self.name, self.best, bound, num, den, seg.label, lam, om, True,
                         f"{how}; bound within rtol = {self.rtol:g} of the exact crossing attained on the segment")


def _margins(names: tuple[str, ...], fam: Family, W: float, low: float, rtol: float) -> list[WorstCase]:
    """Gain and phase margins of ``L = fam``, their cells refined together (one enclosure per round)."""
    searches = [_MarginSearch(n, fam, rtol) for n in names]
    G = 2 * len(fam.segments)
    Q = len(names)
    joint = Family(fam.segments, np.concatenate([fam.alpha] * Q), fam.nums_desc, fam.exact)
    one = initial_cells(len(fam.segments), W, low)
    cells = Cells(np.concatenate([one.g + q * G for q in range(Q)]), np.tile(one.x, Q), np.tile(one.r, Q),
                  np.tile(one.lc, Q), np.tile(one.lr, Q))
    for round_ in range(_MAX_ITERATIONS):
        enc = enclose(joint, cells)
        q_of = cells.g // G
        keep = np.zeros(len(cells.x), dtype=bool)
        for q, search in enumerate(searches):
            if search.result is not None:
                continue
            mine = np.flatnonzero(q_of == q)
            sub = Cells(cells.g[mine] % G, cells.x[mine], cells.r[mine], cells.lc[mine], cells.lr[mine])
            keep[mine[search.step(sub, enc.take(mine), round_ == _MAX_ITERATIONS - 1)]] = True
        if not np.any(keep):
            break
        cells = split_cells(cells, keep, enc.tw >= enc.tl)
    return [s.result for s in searches]


# --- the public functions -----------------------------------------------------------------------------


def _frequency_scale(loop: ClosedLoop, extra: list[Poly]) -> tuple[float, float]:
    centre = loop.plant.nominal()
    polys = [loop.delta(centre.num, centre.den), centre.num, centre.den, loop.F1, loop.F2] + extra
    mags = np.concatenate([np.abs(p.roots()) for p in polys if p.degree > 0] + [np.array([1.0])])
    mags = mags[mags > 1e-9]
    return float(max(1.0, 4 * mags.max())), float(min(1e-3, mags.min() / 100))


def _unstable_end(segments: tuple[Segment, ...], c: Poly, d: Poly) -> str | None:
    """Where ``c·num + d·den`` is not Hurwitz (exact Routh) at one segment end, or None.

    Called once the enclosures show that no segment member has a root on the imaginary axis (nor at ∞):
    the roots move continuously along a segment, so every member of a segment has the Hurwitz status of
    its ends, and the generalized Kharitonov segments form one connected chain (for a fixed Kharitonov
    polynomial of N the edges K1–K3, K1–K4, K2–K3, K2–K4 of D join all four of D's, and likewise), so one
    end decides them all; by the generalized Kharitonov theorem the whole box then has that status, and
    when it is Hurwitz the pole of every Möbius map is outside the value set of G(jω).
    """
    seg = segments[0]
    return None if is_hurwitz(c * seg.num0 + d * seg.den0) else f"segment {seg.label} at λ = 0"


def robust_margins(loop: ClosedLoop, *, rtol: float = 1e-3) -> RobustMargins:
    """Worst-case Ms, Mt, gain, phase and disk margins (and DOB peaks) over the whole box, rigorously bounded.

    Parameters
    ----------
    loop : ClosedLoop
        The loop ``δ = F1·D + F2·N``; see the module docstring for the functions.
    rtol : float
        Relative gap allowed between the attained value and the rigorous bound (``0 < rtol < 1``).

    Returns
    -------
    RobustMargins

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 2]], [[1, 1], [1, 3]])      # b/(s + a)
    >>> m = robust_margins(closed_loop(P, transfer_function([2], [1])))
    >>> round(m.mt.value, 6)                                            # 2·2/(1 + 2·2)
    0.8
    >>> m.mt.frequency, m.ms.frequency
    (0.0, inf)
    """
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop (see verify.robust.closed_loop), "
                          f"got {type(loop).__name__}")
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not 0 < rtol < 1:
        raise VerifyError("rtol", f"must be a number in (0, 1), got {rtol!r}")
    segments = generalized_kharitonov_segments(loop.plant)
    F1, F2 = loop.F1, loop.F2
    zero = Poly([0])
    extra = [] if loop.dob is None else [loop.dob.q_den]
    W, low = _frequency_scale(loop, extra)

    def unstable(name: str, what: str, where: str) -> WorstCase:
        return _not_bounded(name, None, math.nan, math.nan,
                            f"the {what} of the plant at {where} is not Hurwitz (exact Routh), and no member has a "
                            "closed-loop pole on the imaginary axis: no member is stable, and the peaks and "
                            "margins of an unstable loop are not closed-loop properties")

    names = ("ms", "mt", "gain_margin", "phase_margin", "disk_margin")
    peak_names = ["ms", "mt", "disk_margin"]
    peak_fams = [family(segments, zero, F1, F2, F1), family(segments, F2, zero, F2, F1),
                 family(segments, -F2, F1, F2 * 2, F1 * 2)]
    dob_why = None
    if loop.dob is not None:
        o = loop.dob
        c, d = o.pn_den * o.q_num, o.pn_num * (o.q_den - o.q_num)
        degree, lo, hi = _leading_range(d, loop.plant.den, c, loop.plant.num)
        inner = "DOB inner loop N·NQ·Dn + D·Nn·(DQ − NQ)"
        if lo <= 0 <= hi:
            dob_why = (f"the {inner} has an s^{degree} coefficient ranging over [{float(lo):g}, {float(hi):g}], "
                       "which contains 0: its degree drops inside the box, no bound")
        else:
            peak_names += ["s_dob", "t_dob"]
            peak_fams += [family(segments, d, zero, c, d), family(segments, c, zero, c, d)]
    peaks = dict(zip(peak_names, _peaks(tuple(peak_names), tuple(peak_fams), W, low, rtol)))
    ms = peaks["ms"]
    bad = _unstable_end(segments, F2, F1) if ms.bounded else None
    if not ms.bounded:
        ms, mt, gm, pm, dm = (_not_bounded(n, None, math.nan, math.nan, ms.reason) if n != "ms" else ms
                              for n in names)
    elif bad is not None:
        ms, mt, gm, pm, dm = (unstable(n, "closed loop δ = F1·D + F2·N", bad) for n in names)
    else:
        ms = replace(ms, reason=f"{ms.reason}; with the exact Routh test of the segment ends this proves robust "
                     "stability (zero exclusion), the hypothesis of the maximum-modulus argument")
        mt = peaks["mt"]
        dm = _disk_margin(peaks["disk_margin"])
        L = family(segments, F2, zero, zero, F1)
        gm, pm = _margins(("gain_margin", "phase_margin"), L, W, low, rtol)
    s_dob = t_dob = None
    if dob_why is not None:
        s_dob = _not_bounded("s_dob", None, math.nan, math.nan, dob_why)
        t_dob = _not_bounded("t_dob", None, math.nan, math.nan, dob_why)
    elif loop.dob is not None:
        s_dob, t_dob = peaks["s_dob"], peaks["t_dob"]
        bad_dob = _unstable_end(segments, c, d) if s_dob.bounded else None
        if not s_dob.bounded:
            t_dob = _not_bounded("t_dob", None, math.nan, math.nan, s_dob.reason)
        elif bad_dob is not None:
            s_dob, t_dob = unstable("s_dob", inner, bad_dob), unstable("t_dob", inner, bad_dob)
    return RobustMargins(ms, mt, gm, pm, dm, s_dob, t_dob)


def _disk_margin(peak: WorstCase) -> WorstCase:
    """α = 1/sup|S − 1/2|: the smallest α is at the largest peak; the rigorous lower bound is 1/(upper bound)."""
    if not peak.bounded:
        return peak
    return WorstCase("disk_margin", 1.0 / peak.value, 1.0 / peak.bound * (1 - ETA), peak.num, peak.den,
                     peak.segment, peak.lam, peak.frequency, True,
                     f"α = 1/sup|S − 1/2| with S − 1/2 = (F1·D − F2·N)/(2δ): {peak.reason}")


# --- envelopes for figures ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Envelope:
    """Bands of |S|, |T| (and |S_DOB|, |T_DOB|) over the box at display frequencies.

    Sampled, for display only (not a bound): each generalized Kharitonov
    segment at ``points_per_segment`` values of λ. The maximum over the box is
    on the segments (maximum modulus principle, see the module docstring); the
    minimum is on them only where the function has no zero in the value set
    of ``G(jω)`` (minimum modulus needs a zero-free domain), so ``*_min`` is the
    minimum over the segment plants, not always over the box.

    Attributes
    ----------
    omega : numpy.ndarray
        rad/s.
    s_min, s_max, t_min, t_max : numpy.ndarray
        |S|, |T| min/max over the sampled segment plants (absolute, not dB).
    s_nominal, t_nominal : numpy.ndarray
        At the box centre plant.
    s_dob_min, s_dob_max, t_dob_min, t_dob_max : numpy.ndarray or None
        The DOB inner loop's |S_DOB|, |T_DOB|; None without a DOB.
    """

    omega: np.ndarray
    s_min: np.ndarray
    s_max: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    s_nominal: np.ndarray
    t_nominal: np.ndarray
    s_dob_min: np.ndarray | None = None
    s_dob_max: np.ndarray | None = None
    t_dob_min: np.ndarray | None = None
    t_dob_max: np.ndarray | None = None


def envelopes(loop: ClosedLoop, omega: np.ndarray, *, points_per_segment: int = 33) -> Envelope:
    """Sampled bands of |S|, |T| (and the DOB's) over the segment plants, for figures.

    Parameters
    ----------
    loop : ClosedLoop
    omega : array_like
        Frequencies [rad/s], >= 0.
    points_per_segment : int
        λ samples per segment (>= 2).

    Returns
    -------
    Envelope

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 2]], [[1, 1], [1, 3]])
    >>> e = envelopes(closed_loop(P, transfer_function([2], [1])), [0.0])
    >>> float(e.t_min[0]), float(e.t_max[0])                            # 2/(3 + 2), 4/(1 + 4)
    (0.4, 0.8)
    """
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop, got {type(loop).__name__}")
    if isinstance(points_per_segment, bool) or not isinstance(points_per_segment, int) or points_per_segment < 2:
        raise VerifyError("points_per_segment", f"must be an integer >= 2, got {points_per_segment!r}")
    w = np.asarray(omega, dtype=float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise VerifyError("omega", "must be a non-empty array of finite frequencies >= 0 rad/s")
    s = 1j * w
    lams = np.linspace(0.0, 1.0, points_per_segment)
    nums, dens = [], []
    for seg in generalized_kharitonov_segments(loop.plant):
        for p0, p1, out in ((seg.num0, seg.num1, nums), (seg.den0, seg.den1, dens)):
            v0, v1 = np.polyval(p0.to_float(), s), np.polyval(p1.to_float(), s)
            out.append(v0[None, :] + lams[:, None] * (v1 - v0)[None, :])
    Nv, Dv = np.concatenate(nums), np.concatenate(dens)
    centre = loop.plant.nominal()
    Nc, Dc = np.polyval(centre.num.to_float(), s), np.polyval(centre.den.to_float(), s)
    f1, f2 = np.polyval(loop.F1.to_float(), s), np.polyval(loop.F2.to_float(), s)

    def mag(a, b, c, d, N, D):
        return np.abs((a * N + b * D) / (c * N + d * D))

    S, T = mag(0, f1, f2, f1, Nv, Dv), mag(f2, 0, f2, f1, Nv, Dv)
    fields = dict(s_min=S.min(0), s_max=S.max(0), t_min=T.min(0), t_max=T.max(0),
                  s_nominal=mag(0, f1, f2, f1, Nc, Dc), t_nominal=mag(f2, 0, f2, f1, Nc, Dc))
    if loop.dob is not None:
        o = loop.dob
        c = np.polyval((o.pn_den * o.q_num).to_float(), s)
        d = np.polyval((o.pn_num * (o.q_den - o.q_num)).to_float(), s)
        Sd, Td = mag(d, 0, c, d, Nv, Dv), mag(c, 0, c, d, Nv, Dv)
        fields.update(s_dob_min=Sd.min(0), s_dob_max=Sd.max(0), t_dob_min=Td.min(0), t_dob_max=Td.max(0))
    return Envelope(w, **fields)
