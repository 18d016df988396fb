"""Rigorous enclosures over (ω, λ) cells of a Möbius function of an interval plant on its segments.

The building block of :mod:`verify.robust.margins`. A function
``f = (a·N + b·D)/(c·N + d·D)`` (fixed real polynomials ``a, b, c, d``) on a
plant segment ``N = N0 + λ·(N1 − N0)``, ``D`` likewise, is
``num/den = (n0 + λ·n1)/(d0 + λ·d1)`` (:func:`family`, exact products in
python-flint, then correctly rounded floats). A cell is
``[ωc − r, ωc + r] × [λc − ρ, λc + ρ]`` on ``ω ∈ [0, W]`` (domain 0) or, for the
tail, on ``ν = 1/ω ∈ [0, 1/W]`` (domain 1, polynomials reversed to a common
degree: ``p(s) = s^n·p̃(1/s)``). :func:`enclose` gives per cell the centre
values, rigorous radii from the exact Taylor expansion at the centre plus a
floating-point error term (see :mod:`verify.robust.margins`), a centred form
for ``f − f0`` and a second-order bound of ``|f|``.
:func:`no_phase_crossing` encloses ``Im(n·conj(d))/ω``, which must vanish
where ``L = n/d`` is real at ``ω > 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from math import comb

import flint
import numpy as np

from design.plant.polynomial import Poly

from .segments import Segment

__all__ = ["Family", "family", "Cells", "initial_cells", "split_cells", "Enclosure", "enclose", "cell_frequency",
           "PhaseCrossing", "phase_crossing", "no_phase_crossing", "U", "ETA"]

#: Unit roundoff of IEEE double precision.
U = 2.0 ** -53
#: Relative outward inflation covering the rounding of the few final operations on non-negative bounds.
ETA = 2.0 ** -40
#: λ values of the point cells at ω = 0 and ω = ∞.
POINT_LAMBDAS = 3


# --- polynomial data of one function on the segments -------------------------------------------------


@dataclass(frozen=True, slots=True)
class Family:
    """``(a·N + b·D)/(c·N + d·D)`` on every segment: ``num = n0 + λ·n1``, ``den = d0 + λ·d1``.

    ``alpha[g, p]`` (g = 2·segment + domain, p ∈ n0, n1, d0, d1): float
    coefficients, ascending in s (domain 0) or in z = 1/s (domain 1).
    """

    segments: tuple[Segment, ...]
    alpha: np.ndarray                     # (2·segments, 4, K) ascending coefficients (in s, or in z = 1/s)
    nums_desc: np.ndarray                 # (segments, 4, K) float, descending powers, padded
    exact: tuple[tuple[flint.fmpq_poly, ...], ...]   # n0, n1, d0, d1 per segment, exact


def _taylor(alpha: np.ndarray, y: np.ndarray, *, imaginary: bool) -> tuple[np.ndarray, np.ndarray]:
    """Taylor coefficients ``c_k = p^(k)(x0)/k! = Σ_i C(i, k)·α_i·x0^(i−k)`` at ``x0 = j·y`` (or ``y``) and their
    rounding bounds ``γ·Σ_i C(i, k)·|α_i|·|y|^(i−k)``, ``γ = γ_{3n+12}`` (module docstring).

    Computed as ``c_k = (Σ_i C(i, k)·j^(i−k)·(α_i·y^i)) / y^k``: one matrix product for all cells (the
    powers, products, the sum and the division take at most ``3n + 12`` roundings per term).
    ``alpha``: (M, P, K) ascending coefficients per cell; returns two arrays (M, P, K).
    """
    M, P, K = alpha.shape
    ay = np.abs(y)
    scaled = ay >= 1e-20
    safe = np.where(scaled, y, 1.0)
    powers = np.ones((M, K))
    for m in range(1, K):
        powers[:, m] = powers[:, m - 1] * safe
    beta = (alpha * powers[:, None, :]).reshape(M * P, K)
    if imaginary:                                                  # G[k, i] = C(i, k)·j^(i−k), real matmuls
        G = _BINOMIAL[K] * _JPOW[K]
        C = (beta @ G.real.T + 1j * (beta @ G.imag.T)).reshape(M, P, K) / powers[:, None, :]
    else:
        C = (beta @ _BINOMIAL[K].T).reshape(M, P, K) / powers[:, None, :]
    E = (np.abs(beta) @ _BINOMIAL[K].T).reshape(M, P, K) / np.abs(powers)[:, None, :]
    small = np.flatnonzero(~scaled)
    if len(small):                                                 # y = 0 or tiny: the direct sum
        shift = _SHIFT[K]
        pw = np.ones((len(small), K))
        for m in range(1, K):
            pw[:, m] = pw[:, m - 1] * y[small]
        T = np.where(shift >= 0, pw[:, np.clip(shift, 0, None)], 0.0) * _BINOMIAL[K]
        Tabs = np.abs(T)
        if imaginary:
            T = T * _JPOW[K]
        C[small] = np.matmul(alpha[small], np.swapaxes(T, 1, 2))
        E[small] = np.matmul(np.abs(alpha[small]), np.swapaxes(Tabs, 1, 2))
    n = K - 1
    gamma = (3 * n + 12) * U / (1 - (3 * n + 12) * U)
    return C, gamma * E


class _Tables(dict):
    """Constant tables per size ``K``, made on first use."""

    def __init__(self, make):
        super().__init__()
        self.make = make

    def __missing__(self, K):
        value = self[K] = self.make(K)
        return value


_SHIFT = _Tables(lambda K: np.arange(K)[None, :] - np.arange(K)[:, None])
_BINOMIAL = _Tables(lambda K: np.array([[comb(i, k) if i >= k else 0 for i in range(K)] for k in range(K)], float))
_JPOW = _Tables(lambda K: np.array([1, 1j, -1, -1j])[np.clip(_SHIFT[K], 0, None) % 4])


def _flint(p: Poly) -> flint.fmpq_poly:
    return flint.fmpq_poly([flint.fmpq(c.numerator, c.denominator) for c in p.ascending()])


def _floats(p: flint.fmpq_poly) -> np.ndarray:
    """Descending float coefficients, each the correctly rounded value of the exact rational."""
    coeffs = [int(c.p) / int(c.q) for c in p.coeffs()] or [0.0]
    return np.array(coeffs[::-1], dtype=float)


def family(segments: tuple[Segment, ...], a: Poly, b: Poly, c: Poly, d: Poly) -> Family:
    """The function ``(a·N + b·D)/(c·N + d·D)`` on every segment (exact products, then rounded once)."""
    a, b, c, d = (_flint(p) for p in (a, b, c, d))
    polys = []
    for seg in segments:
        N0, N1, D0, D1 = (_flint(p) for p in (seg.num0, seg.num1, seg.den0, seg.den1))
        dN, dD = N1 - N0, D1 - D0
        polys.append((a * N0 + b * D0, a * dN + b * dD, c * N0 + d * D0, c * dN + d * dD))
    floats = [[_floats(p) for p in quad] for quad in polys]
    K = max(len(f) for quad in floats for f in quad)
    desc = np.zeros((len(segments), 4, K))
    for i, quad in enumerate(floats):
        for p, f in enumerate(quad):
            desc[i, p, K - len(f):] = f
    finite = desc[..., ::-1]           # ascending powers of s
    tail = desc                        # ascending powers of z = 1/s (p(s) = s^n p̃(z))
    alpha = np.stack([finite, tail], axis=1).reshape(len(segments) * 2, 4, K)
    return Family(segments, alpha, desc, tuple(polys))


@dataclass(frozen=True, slots=True)
class Cells:
    """Cells ``[x − r, x + r] × [lc − lr, lc + lr]`` of group ``g = 2·segment + domain`` (arrays, one per cell)."""

    g: np.ndarray       # 2·segment + domain
    x: np.ndarray       # ω (domain 0) or ν (domain 1) at the centre
    r: np.ndarray       # half-width in ω or ν
    lc: np.ndarray      # λ centre
    lr: np.ndarray      # λ half-width


@dataclass(frozen=True, slots=True)
class Enclosure:
    """Per cell: centre values ``An``, ``Ad`` of numerator and denominator, ``f0 = An/Ad``; rigorous radii
    ``Rn``, ``Rd`` (``|num(x) − An| <= Rn``) and ``Rh`` of the centred form ``|num(x) − f0·den(x)| <= Rh``, so that
    ``|f(x) − f0| <= Rh/(|Ad| − Rd)``; ``tw``, ``tl`` the ω- and λ-parts of ``Rh`` (for splitting)."""

    An: np.ndarray
    Ad: np.ndarray
    f0: np.ndarray
    Rn: np.ndarray
    Rd: np.ndarray
    Rh: np.ndarray
    tw: np.ndarray
    tl: np.ndarray
    H1: np.ndarray
    Hl: np.ndarray
    Rq: np.ndarray
    r: np.ndarray
    lr: np.ndarray

    def take(self, idx: np.ndarray) -> "Enclosure":
        """The enclosures of the cells ``idx`` only."""
        return Enclosure(*(getattr(self, f.name)[idx] for f in fields(self)))

    def peak_upper(self) -> np.ndarray:
        """Rigorous upper bound of ``|f|`` on each cell, second order in the cell size.

        ``h = num − f0·den = H1·(jt) + Hl·δλ + q`` with ``|q| <= Rq``, ``|t| <= r``, ``|δλ| <= lr``; with
        ``den = Ad + e``, ``|e| <= Rd``: ``|f − f0 − (H1·jt + Hl·δλ)/Ad| <= (|H1|·r + |Hl|·lr)·Rd/(|Ad|·lo) + Rq/lo``
        (``lo = |Ad| − Rd``), and ``|f0 + a·t + b·δλ|`` is convex, so its maximum is at a corner.
        """
        absd = np.abs(self.Ad)
        lo = absd - self.Rd - ETA * (absd + self.Rd)
        with np.errstate(divide="ignore", invalid="ignore"):
            a = 1j * self.H1 * self.r / self.Ad
            b = self.Hl * self.lr / self.Ad
            corner = np.maximum(np.maximum(np.abs(self.f0 + a + b), np.abs(self.f0 + a - b)),
                                np.maximum(np.abs(self.f0 - a + b), np.abs(self.f0 - a - b)))
            eps = ((np.abs(self.H1) * self.r + np.abs(self.Hl) * self.lr) * self.Rd / (absd * lo)
                   + self.Rq / lo)
            up = (corner * (1 + 4 * ETA) + eps * (1 + 4 * ETA))
        return np.where(lo > 0, up, np.inf)

    def radius(self) -> tuple[np.ndarray, np.ndarray]:
        """``|Ad| − Rd`` rounded down, and the rigorous radius of ``f`` around ``f0`` (inf where den may vanish)."""
        absd = np.abs(self.Ad)
        lo = absd - self.Rd - ETA * (absd + self.Rd)
        with np.errstate(divide="ignore", invalid="ignore"):
            rad = np.where(lo > 0, self.Rh / lo * (1 + 4 * ETA) + 4 * ETA * np.abs(self.f0), np.inf)
        return lo, rad

    def inverse_radius(self) -> tuple[np.ndarray, np.ndarray]:
        """Centre and rigorous radius of ``1/f`` (``|1/f − 1/f0| = |h|/(|f0|·|num|)``; inf where ``num`` may vanish)."""
        absn = np.abs(self.An)
        lo = absn - self.Rn - ETA * (absn + self.Rn)
        af = np.abs(self.f0)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(af > 0, 1 / np.where(af > 0, self.f0, 1), 0)
            rad = np.where((lo > 0) & (af > 0), self.Rh / (lo * af) * (1 + 8 * ETA) + 4 * ETA * np.abs(c),
                           np.inf)
        return c, rad


def initial_cells(nseg: int, W: float, low: float) -> Cells:
    """Per segment: 24 log-spaced ω cells on ``[0, W]``, 6 ν cells on ``[0, 1/W]``, and point cells at ω = 0 and
    ω = ∞ (ν = 0) for a few λ (exact values where a supremum is often a limit)."""
    edges = np.concatenate([[0.0], np.geomspace(low, W, 24)])
    tail = np.concatenate([[0.0], np.geomspace(1e-4 / W, 1.0 / W, 6)])
    pts = np.linspace(0.0, 1.0, POINT_LAMBDAS)
    g, x, r, lc, lr = [], [], [], [], []
    for s in range(nseg):
        for dom, e in ((0, edges), (1, tail)):
            m = len(e) - 1
            g.append(np.full(m, 2 * s + dom))
            x.append((e[1:] + e[:-1]) / 2)
            r.append((e[1:] - e[:-1]) / 2)
            lc.append(np.full(m, 0.5))
            lr.append(np.full(m, 0.5))
            # point cells: ω = 0 (dom 0) and ω = ∞ (dom 1) at a λ grid
            g.append(np.full(len(pts), 2 * s + dom))
            x.append(np.zeros(len(pts)))
            r.append(np.zeros(len(pts)))
            lc.append(pts)
            lr.append(np.zeros(len(pts)))
    return Cells(*(np.concatenate(v) for v in (g, x, r, lc, lr)))


def enclose(fam: Family, cells: Cells) -> Enclosure:
    """Centre values and rigorous enclosures on every cell (see :class:`Enclosure`)."""
    dom = cells.g % 2
    y = np.where(dom == 0, cells.x, -cells.x)                # x0 = j·y
    C, E = _taylor(fam.alpha[cells.g], y, imaginary=True)
    K = C.shape[-1]
    M = len(cells.x)
    rp = cells.r[:, None] ** np.arange(K)                     # r^k, r^0 = 1
    lc, lr = cells.lc[:, None], cells.lr
    n0, n1, d0, d1 = C[:, 0], C[:, 1], C[:, 2], C[:, 3]
    num, den = n0 + lc * n1, d0 + lc * d1
    err_num = E[:, 0] + lc * E[:, 1] + 2 * U * (np.abs(n0) + lc * np.abs(n1))
    err_den = E[:, 2] + lc * E[:, 3] + 2 * U * (np.abs(d0) + lc * np.abs(d1))
    An, Ad = num[:, 0], den[:, 0]

    def radius(c, c1, err, err1):
        return ((np.abs(c[:, 1:]) * rp[:, 1:]).sum(axis=1) + lr * ((np.abs(c1) + err1) * rp).sum(axis=1)
                + (err * rp).sum(axis=1)) * (1 + ETA)

    Rn = radius(num, n1, err_num, E[:, 1])
    Rd = radius(den, d1, err_den, E[:, 3])
    absd = np.abs(Ad)
    with np.errstate(divide="ignore", invalid="ignore"):
        f0 = np.where(absd > 0, An / np.where(absd > 0, Ad, 1), 0)
    af = np.abs(f0)[:, None]
    h = num - f0[:, None] * den                               # h(x0) = 0 up to rounding
    h1 = n1 - f0[:, None] * d1
    err_h = err_num + af * err_den + 4 * U * (np.abs(num) + af * np.abs(den))
    err_h1 = E[:, 1] + af * E[:, 3] + 4 * U * (np.abs(n1) + af * np.abs(d1))
    tw = (np.abs(h[:, 1:]) * rp[:, 1:]).sum(axis=1)
    tl = lr * (np.abs(h1) * rp).sum(axis=1)
    rest = np.abs(h[:, 0]) + (err_h * rp).sum(axis=1) + lr * (err_h1 * rp).sum(axis=1)
    Rh = (tw + tl + rest) * (1 + ETA)
    # the linear part h1·(jt) + hl·δλ and what is left: |h − linear| <= Rq
    H1 = h[:, 1] if K > 1 else np.zeros(M, dtype=complex)
    Hl = h1[:, 0]
    Rq = (rest + (np.abs(h[:, 2:]) * rp[:, 2:]).sum(axis=1) + lr * (np.abs(h1[:, 1:]) * rp[:, 1:]).sum(axis=1)) \
        * (1 + ETA)
    return Enclosure(An, Ad, f0, Rn, Rd, Rh, tw, tl, H1, Hl, Rq, cells.r, cells.lr)


def split_cells(cells: Cells, sel: np.ndarray, along_omega: np.ndarray) -> Cells:
    """The cells ``sel`` halved, along ω (or ν) where ``along_omega``, else along λ."""
    g, x, r, lc, lr = (v[sel] for v in (cells.g, cells.x, cells.r, cells.lc, cells.lr))
    w = along_omega[sel]
    h = r / 2
    hl = lr / 2
    x1 = np.where(w, x - h, x)
    x2 = np.where(w, x + h, x)
    r2 = np.where(w, h, r)
    l1 = np.where(w, lc, lc - hl)
    l2 = np.where(w, lc, lc + hl)
    lr2 = np.where(w, lr, hl)
    return Cells(np.concatenate([g, g]), np.concatenate([x1, x2]), np.concatenate([r2, r2]),
                  np.concatenate([l1, l2]), np.concatenate([lr2, lr2]))


def cell_frequency(g: int, x: float) -> float:
    """Frequency [rad/s] of a cell centre ``x`` in group ``g`` (ν = 1/ω in the tail; ν = 0 is ω = ∞)."""
    if g % 2 == 0:
        return float(x)
    return math.inf if x == 0 else 1.0 / float(x)


@dataclass(frozen=True, slots=True)
class PhaseCrossing:
    """``Q(ω, λ) = Im(n(jω)·conj(d(jω)))/ω = Q0 + λ·Q1 + λ²·Q2``, real polynomials in ω (ν = 1/ω in the tail,
    reversed: ``Q(ω) = ω^q·Q̃(ν)``); a phase crossing of ``L = n/d`` at ω > 0 needs ``Q = 0``."""

    alpha: np.ndarray    # (2·segments, 3, K) ascending coefficients of Q0, Q1, Q2 (in ω, or in ν)


def _mirror(p: flint.fmpq_poly) -> flint.fmpq_poly:
    """``p(−s)``."""
    return flint.fmpq_poly([c if i % 2 == 0 else -c for i, c in enumerate(p.coeffs())])


def phase_crossing(fam: Family) -> PhaseCrossing:
    """The crossing polynomials ``Q0, Q1, Q2`` of every segment of ``fam`` (``fam`` being ``L = n/d``)."""
    rows = []
    for n0, n1, d0, d1 in fam.exact:
        m0, m1 = _mirror(d0), _mirror(d1)
        quad = []
        for X in (n0 * m0, n1 * m0 + n0 * m1, n1 * m1):      # X(s) = n(s)·d(−s), X(jω) = n·conj(d)
            asc = _floats(X)[::-1]
            # Im X(jω) = Σ_{i odd} c_i (−1)^((i−1)/2) ω^i; divided by ω: ascending coefficients in ω
            q = [asc[i] * (-1) ** ((i - 1) // 2) if i % 2 == 1 else 0.0 for i in range(1, len(asc))]
            quad.append(q or [0.0])
        rows.append(quad)
    K = max(len(q) for quad in rows for q in quad)
    asc = np.zeros((len(rows), 3, K))
    for i, quad in enumerate(rows):
        for k, q in enumerate(quad):
            asc[i, k, :len(q)] = q
    tail = asc[..., ::-1]                                   # ascending in ν
    return PhaseCrossing(np.stack([asc, tail], axis=1).reshape(len(rows) * 2, 3, K))


def no_phase_crossing(pc: PhaseCrossing, cells: Cells) -> np.ndarray:
    """True where the enclosure of ``Q`` on the cell excludes 0 (no phase crossing of L at ω > 0 there)."""
    C, E = _taylor(pc.alpha[cells.g], cells.x, imaginary=False)
    K = C.shape[-1]
    rp = cells.r[:, None] ** np.arange(K)
    lc, lr = cells.lc[:, None], cells.lr
    q0, q1, q2 = C[:, 0], C[:, 1], C[:, 2]
    centre = q0 + lc * q1 + lc * lc * q2                    # Q(·, λc), Taylor coefficients
    slope = q1 + 2 * lc * q2                                 # ∂Q/∂λ at λc
    err = E[:, 0] + lc * E[:, 1] + lc * lc * E[:, 2] + 4 * U * (np.abs(q0) + lc * np.abs(q1) + lc * lc * np.abs(q2))
    err_s = E[:, 1] + 2 * lc * E[:, 2] + 2 * U * (np.abs(q1) + 2 * lc * np.abs(q2))
    radius = ((np.abs(centre[:, 1:]) * rp[:, 1:]).sum(axis=1) + (err * rp).sum(axis=1)
              + lr * ((np.abs(slope) + err_s) * rp).sum(axis=1)
              + lr * lr * ((np.abs(q2) + E[:, 2]) * rp).sum(axis=1)) * (1 + ETA)
    value = np.abs(centre[:, 0])
    return value - ETA * value > radius


