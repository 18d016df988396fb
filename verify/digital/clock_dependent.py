"""A sound certificate of the digital loop over the whole box: a clock-dependent Lyapunov function.

Method — and why this one
-------------------------
The digital loop (:mod:`verify.digital.loop`) is the hybrid system
``χ̇ = F(p) χ`` between samples and ``χ⁺ = J χ`` at each sample instant,
with ``F`` *affine* in the normalized plant coefficients ``p = (a_k/a_n,
b_k/a_n)`` (phase-variable or observable realization of the plant; the LPF
and the DOB filter are fixed) and ``J`` — the controller's discrete law —
the same for every plant. Its stability at one plant is Schur stability of
``J e^{F h}``, but ``e^{F(p) h}`` is not polynomial in ``p``, so no finite
set of plants decides the box exactly, and an eigenvalue test at sampled
plants proves nothing.

We use a *clock-dependent* quadratic Lyapunov function
``V(τ, χ) = χᵀ P(τ) χ``, ``τ ∈ [0, h]`` the time since the last sample,
with ``P(τ)`` piecewise linear through nodes ``P_0 … P_K``
(``τ_i = i·h/K``, ``δ = h/K``) — the convex conditions of Briat
(Automatica 49, 2013; the looped-functional family of Seuret, 2012, of
which Fridman's input-delay approach is a relative). Sufficient
conditions:

1. ``P_0 ≻ 0``;
2. jump: ``P_K − JᵀP_0J ≻ 0``;
3. flow: for each piece ``i`` and ``j ∈ {i, i+1}``,
   ``−(P_{i+1} − P_i) − δ·(F(p)ᵀP_j + P_jF(p)) ≻ 0``.

Why they prove stability: on a piece, ``P(τ)`` is affine in ``τ``, so
``Ṗ + FᵀP + PF`` is affine in ``τ`` and negative semidefinite on the piece
iff it is at both ends (3.): ``V`` does not increase along the flow, so
``χ(h)ᵀP_Kχ(h) <= χ⁺ᵀP_0χ⁺``, and 2. makes ``V`` drop strictly at the jump;
hence ``Mᵀ P_0 M ≺ P_0`` for ``M = J e^{F h}`` with ``P_0 ≻ 0``: Schur. 3. is
affine in ``F``, and ``F`` is affine in ``p``, so 3. at the corners of the
normalized box implies it for every plant of the box (convexity) — this is
what makes the method sound over the *whole* box, with a finite exact check.
The certificate is about the sampling interval ``h`` itself (the jump uses
``P_K``, the node at ``τ = h``), the study's sample time.

Assumptions, stated in every certificate: the normalized box over-bounds the
family (sound, conservative when ``a_n`` is uncertain); sliding laws inside
their boundary layer, with the switching function linearized at ``S = 0``;
no actuator saturation. The conditions are sufficient, not necessary: a
common ``P(τ)`` for the whole box may not exist although every plant's loop
is stable; then the verdict is "not certified" with that reason.

The SDP (:func:`verify.lyapunov.lmi_solver.solve_clock_lyapunov`, Clarabel) returns a
candidate; its nodes are rounded to rationals and every condition is
re-checked by exact LDLᵀ pivots (:func:`check_clock_lyapunov`), which is
what ``dobsmc check`` runs on a certificate file. The solver's status only
decides whether there is a candidate to re-check: an answer of reduced
accuracy (``optimal_inaccurate``, common here because the loops mix time
scales from ``h`` to seconds) is re-checked exactly like an optimal one, and
certifies only if the exact test passes — the proof never rests on the
solver.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.lyapunov.exact import positive_definite_pivots
from verify.lyapunov.lmi_solver import LMIStatus, solve_clock_lyapunov
from verify.lyapunov.realization import balancing_scale, normalized_box
from verify.robust.observer import DisturbanceObserver
from .loop import DigitalLaw, hybrid_loop

__all__ = ["SampledDataResult", "box_flows", "check_clock_lyapunov", "clock_lyapunov", "METHOD"]

#: The method's name in certificates.
METHOD = "clock-dependent Lyapunov function at the corners of the normalized coefficient box (exact re-check)"

Matrix = tuple[tuple[Fraction, ...], ...]


@dataclass(frozen=True, slots=True)
class SampledDataResult:
    """Outcome of :func:`clock_lyapunov`.

    Attributes
    ----------
    certified : bool
        True only when the exact re-check of the rounded nodes passed.
    reason : str
    pieces : int
        ``K``.
    nodes : tuple of Matrix or None
        ``P_0 … P_K`` (exact rationals) when certified.
    vertex_count : int
        Corners of the normalized box checked.
    margin_found : float or None
        The solver's ``t*`` (informative).
    solver_status : str
    """

    certified: bool
    reason: str
    pieces: int
    nodes: tuple | None
    vertex_count: int
    margin_found: float | None
    solver_status: str


def box_flows(law: DigitalLaw, plant: IntervalPlant, h: object, *, dob: DisturbanceObserver | None = None
              ) -> tuple[list[Matrix], Matrix]:
    """The exact flow matrices at the corners of the normalized box, and the (common) jump.

    Parameters
    ----------
    law : DigitalLaw
    plant : IntervalPlant
    h : number
        Sample time [s].
    dob : DisturbanceObserver, optional

    Returns
    -------
    (list of Matrix, Matrix)

    Raises
    ------
    VerifyError
        If the jump differs between corners (the realization would not keep the law fixed).
    """
    box = normalized_box(plant)
    den_ranges = [(lo, hi) for lo, hi in zip(box.den_lower[1:], box.den_upper[1:])]
    num_ranges = list(zip(box.num_lower, box.num_upper))
    choices = [(lo,) if lo == hi else (lo, hi) for lo, hi in den_ranges + num_ranges]
    flows, jump = [], None
    nd = len(den_ranges)
    for corner in itertools.product(*choices):
        den = Poly([1, *corner[:nd]])
        num = Poly(list(corner[nd:]))
        # one realization for every corner: a corner whose leading numerator coefficient is 0 would
        # otherwise switch to other coordinates and break the convexity argument
        loop = hybrid_loop(law, num, den, h, dob=dob, num_degree=len(num_ranges) - 1)
        if jump is None:
            jump = loop.J
        elif loop.J != jump:
            raise VerifyError("controller", "the digital law's jump depends on the plant in this realization")
        flows.append(loop.F)
    return flows, jump


def _mat(rows) -> list[list[Fraction]]:
    return [list(r) for r in rows]


def _mul(A, B):
    n, m, k = len(A), len(B), len(B[0])
    return [[sum((A[i][l] * B[l][j] for l in range(m)), Fraction(0)) for j in range(k)] for i in range(n)]


def _t(A):
    return [list(r) for r in zip(*A)]


def _lin(*terms):
    """Σ c·M over (c, M) terms."""
    n = len(terms[0][1])
    return [[sum((c * M[i][j] for c, M in terms), Fraction(0)) for j in range(n)] for i in range(n)]


def check_clock_lyapunov(flows: Sequence[Matrix], jump: Matrix, h: object, nodes: Sequence[Matrix]) -> str | None:
    """Re-check a clock-dependent Lyapunov function in exact arithmetic.

    Parameters
    ----------
    flows : sequence of Matrix
        ``F`` at the corners of the normalized box (:func:`box_flows`).
    jump : Matrix
    h : number
        Sample time [s].
    nodes : sequence of Matrix
        ``P_0 … P_K`` (``K >= 1``), exact rationals.

    Returns
    -------
    str or None
        None when every condition holds (the digital loop is Schur at every
        plant of the box); otherwise the first condition that fails.
    """
    hq = exact(h, "sample_time")
    K = len(nodes) - 1
    if K < 1:
        return "at least two nodes P_0, P_1 are needed"
    n = len(jump)
    P = [_mat(Pi) for Pi in nodes]
    for i, Pi in enumerate(P):
        if len(Pi) != n or any(len(r) != n for r in Pi):
            return f"P_{i} is not {n}×{n}"
        if any(Pi[a][b] != Pi[b][a] for a in range(n) for b in range(a)):
            return f"P_{i} is not exactly symmetric"
    if positive_definite_pivots(P[0])[1] is not None:
        return "P_0 is not positive definite"
    J = _mat(jump)
    jump_lmi = _lin((Fraction(1), P[K]), (Fraction(-1), _mul(_mul(_t(J), P[0]), J)))
    if positive_definite_pivots(jump_lmi)[1] is not None:
        return "the jump condition P_K − JᵀP_0J ≻ 0 fails"
    delta = hq / K
    for v, F in enumerate(flows):
        Fm = _mat(F)
        Ft = _t(Fm)
        for j, Pj in enumerate(P):
            lyap = _lin((Fraction(1), _mul(Ft, Pj)), (Fraction(1), _mul(Pj, Fm)))
            for i in (j - 1, j):  # the pieces that end or start at node j
                if i < 0 or i >= K:
                    continue
                lmi = _lin((Fraction(-1), P[i + 1]), (Fraction(1), P[i]), (-delta, lyap))
                if positive_definite_pivots(lmi)[1] is not None:
                    return f"the flow condition fails on piece {i} at node {j}, corner {v}"
    return None


def _rational(P: np.ndarray) -> Matrix:
    n = P.shape[0]
    S = (P + P.T) / 2
    return tuple(tuple(Fraction(float(S[min(a, b), max(a, b)])) for b in range(n)) for a in range(n))


def _unbalanced(P: Matrix, T) -> Matrix:
    """``T⁻¹ P T⁻¹`` for the diagonal ``T`` (exact)."""
    return tuple(tuple(P[a][b] / (T[a] * T[b]) for b in range(len(P))) for a in range(len(P)))


def clock_lyapunov(law: DigitalLaw, plant: IntervalPlant, h: object, *, dob: DisturbanceObserver | None = None,
                   pieces: Sequence[int] = (1, 2, 4), balancing_sweeps: int) -> SampledDataResult:
    """Search and exactly re-check a clock-dependent Lyapunov function of the digital loop over the box.

    Parameters
    ----------
    law : DigitalLaw
    plant : IntervalPlant
    h : number
        Sample time [s], > 0.
    dob : DisturbanceObserver, optional
    pieces : sequence of int
        The numbers of linear pieces of ``P(τ)`` tried, in order (more pieces:
        less conservative, a larger SDP).
    balancing_sweeps : int
        Passes of the balancing of ``F`` and ``J``
        (:func:`verify.lyapunov.realization.balancing_scale`'s ``sweeps``).

    Returns
    -------
    SampledDataResult
        ``certified`` only after the exact re-check; otherwise the reason.
    """
    hq = exact(h, "sample_time")
    flows, jump = box_flows(law, plant, hq, dob=dob)
    fl = [np.array(F, dtype=float) for F in flows]
    J = np.array(jump, dtype=float)
    # a power-of-two diagonal T balances T⁻¹FT and T⁻¹JT; the nodes are mapped back exactly, P = T⁻¹P'T⁻¹
    T = balancing_scale(fl + [J], sweeps=balancing_sweeps)
    t = np.array([float(x) for x in T])
    fl = [F * t[None, :] / t[:, None] for F in fl]
    J = J * t[None, :] / t[:, None]
    best = None  # (margin, status) of the attempt with the largest margin
    for K, normalization in [(K, nz) for K in pieces for nz in ("bounded", "unit")]:
        sol = solve_clock_lyapunov(fl, J, float(hq), K, normalization)
        if sol.margin_found is not None and (best is None or sol.margin_found > best[0]):
            best = (sol.margin_found, sol.solver.status, K)
        if sol.status not in (LMIStatus.CANDIDATE, LMIStatus.INACCURATE) or sol.margin_found is None \
                or sol.margin_found <= 0 or sol.nodes is None:
            continue
        nodes = tuple(_unbalanced(_rational(Pi), T) for Pi in sol.nodes)
        failure = check_clock_lyapunov(flows, jump, hq, nodes)
        if failure is None:
            return SampledDataResult(True, (f"a clock-dependent Lyapunov function with {K} linear piece(s) over each "
                                            f"sample, re-checked exactly at all {len(flows)} corners of the "
                                            "normalized coefficient box"), K, nodes, len(flows),
                                     sol.margin_found, sol.solver.status)
        best = (sol.margin_found, f"{sol.solver.status}, but the rounded candidate failed the exact re-check: "
                                  f"{failure}", K)
    if best is None:
        why = f"the SDP solver returned no candidate with {', '.join(map(str, pieces))} piece(s)"
    else:
        why = (f"no clock-dependent Lyapunov function found with {', '.join(map(str, pieces))} piece(s) (best margin "
               f"{best[0]:.3g} with {best[2]} piece(s), solver status {best[1]}); the condition is sufficient, "
               "not necessary")
    return SampledDataResult(False, why, pieces[-1] if pieces else 0, None, len(flows),
                             None if best is None else best[0], "none" if best is None else best[1])
