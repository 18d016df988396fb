"""Quadratic stability of an interval plant's closed loop: a common Lyapunov function.

The closed loop of a strictly proper interval plant and a fixed proper
controller is written in state space with the plant's coefficients
normalized by the leading denominator coefficient; its matrix ``A(α, β)`` is
affine in the normalized coefficients, whose exact box contains every plant
of the family (:mod:`verify.lyapunov.realization`).

Because ``A`` is affine and ``P ↦ AᵀP + PA`` is linear, one ``P ≻ 0`` with
``A_iᵀP + PA_i ≺ 0`` at the ``2^k`` vertices of the box (``k`` uncertain
normalized coefficients) proves ``AᵀP + PA ≺ 0`` on the whole box
(*quadratic stability*; Boyd, El Ghaoui, Feron & Balakrishnan, *Linear Matrix
Inequalities in System and Control Theory*, SIAM 1994, §5.1). This is
**sufficient, not necessary** for robust stability: when no such ``P`` is
found, the family may still be stable, and the verdict is
``NOT_CERTIFIED``, never "unstable".

The candidate ``P`` comes from the SDP adapter :mod:`verify.lyapunov.lmi_solver`; it
is rounded to rationals, symmetrized exactly, and re-checked in exact
arithmetic (:func:`check_lyapunov`) before a certificate is issued.

What a certificate states
-------------------------
The vertices counted are those of the *normalized* box (``k`` uncertain
normalized coefficients, ``2^k`` corners), not of the plant's own box: the
normalized box contains every plant of the family, ``AᵀP + PA`` is affine on
it, so the decrease proved at its corners holds for every plant.
The LMI is homogeneous in ``P``, so ``P ≽ margin·I`` is met by rescaling
``P`` and says nothing; the certificate reports the scale-free **decay rate**
``γ`` instead: ``AᵢᵀP + PAᵢ + γP ≺ 0`` at every vertex, proved exactly, so
``V̇ <= −γ V`` for ``V = xᵀPx`` and every plant of the family
(``‖x(t)‖ <= √cond(P)·e^{−γt/2}‖x(0)‖``). Unchanged by ``P ↦ cP``.

Modules
-------
This module is the search and its result types; the realization at the
corners of the normalized box and its balancing are
:mod:`verify.lyapunov.realization`, the exact rational re-check of ``P`` is
:mod:`verify.lyapunov.exact`, the solver adapter is :mod:`verify.lyapunov.lmi_solver`.
Their public names are importable from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.solver_info import SolverInfo

from verify.errors import VerifyError
from verify.verdict import Verdict
from . import lmi_solver
from .exact import (
    check_decay_rate, check_lyapunov, exact_check_reason, exact_matrices, largest_proved_decay_rate,
    positive_definite_pivots, positive_margin,
)
from .realization import (
    ClosedLoopVertices, Matrix, NormalizedBox, balancing_scale, closed_loop_vertex_matrices, normalized_box,
)

__all__ = [
    "NormalizedBox",
    "ClosedLoopVertices",
    "LyapunovCertificate",
    "LyapunovOutcome",
    "normalized_box",
    "closed_loop_vertex_matrices",
    "quadratic_stability",
    "balancing_scale",
    "check_lyapunov",
    "check_decay_rate",
    "certified_reason",
    "positive_definite_pivots",
]

#: Denominators tried, coarse to fine, when rounding the solver's ``P`` to rationals.
ROUNDING_DENOMINATORS: tuple[int, ...] = (10**3, 10**6, 10**9, 10**12)

@dataclass(frozen=True, slots=True)
class LyapunovCertificate:
    """Outcome of the quadratic-stability test.

    Attributes
    ----------
    verdict : Verdict
        ``CERTIFIED`` only after the exact re-check passed; otherwise
        ``NOT_CERTIFIED`` (never ``COUNTEREXAMPLE``: quadratic stability is
        sufficient, not necessary).
    P : Matrix or None
        The exact symmetric ``P`` that passed (or, when the re-check failed,
        the rounded candidate that was rejected); None when the solver gave none.
    margin : Fraction
        The margin checked: ``P − margin·I ≻ 0`` and
        ``−(A_iᵀP + PA_i) − margin·I ≻ 0`` for every vertex.
    reason : str
        Why, in one sentence.
    margin_found : float or None
        The solver's optimal margin ``t*`` (with ``P ⪯ I``).
    solver : design.solver_info.SolverInfo
        The adapter's diagnostics: solver, versions, raw status, iterations,
        seconds.
    vertex_count : int
        Number of vertex matrices given (identical ones are solved and
        checked once).
    decay_rate : Fraction or None
        Scale-free margin, proved exactly when certified: ``γ > 0`` with
        ``AᵢᵀP + PAᵢ + γP ≺ 0`` at every vertex (so ``V̇ <= −γV``); None when
        not certified.
    normalized_box : bool
        True when the vertices are those of a plant's normalized coefficient
        box (:func:`closed_loop_vertex_matrices`).
    """

    verdict: Verdict
    P: Matrix | None
    margin: Fraction
    reason: str
    margin_found: float | None
    solver: SolverInfo
    vertex_count: int
    decay_rate: Fraction | None = None
    normalized_box: bool = False


@dataclass(frozen=True, slots=True)
class LyapunovOutcome:
    """What a certificate records about the Lyapunov search: its result, or why there is none.

    Parameters
    ----------
    verdict : Verdict
        The result's verdict; ``NOT_CERTIFIED`` when no search was run.
    reason : str
        The result's reason, or ``"not applicable: …"``.
    result : LyapunovCertificate or None
        The search's result; None when the search does not apply to the loop
        (e.g. an improper plant or controller).

    Examples
    --------
    >>> LyapunovOutcome.not_applicable("the plant is not strictly proper").reason
    'not applicable: the plant is not strictly proper'
    """

    verdict: Verdict
    reason: str
    result: LyapunovCertificate | None = None

    def __post_init__(self) -> None:
        if self.result is not None and (self.verdict is not self.result.verdict or self.reason != self.result.reason):
            raise VerifyError("lyapunov", "an outcome's verdict and reason are those of its result")
        if self.result is None and self.verdict is not Verdict.NOT_CERTIFIED:
            raise VerifyError("lyapunov", f"is {self.verdict.value} without a result; only not_certified is")

    @classmethod
    def of(cls, result: LyapunovCertificate) -> "LyapunovOutcome":
        """The outcome of a search that ran.

        Parameters
        ----------
        result : LyapunovCertificate

        Returns
        -------
        LyapunovOutcome
        """
        return cls(result.verdict, result.reason, result)

    @classmethod
    def not_applicable(cls, why: str) -> "LyapunovOutcome":
        """The outcome when the search does not apply to the loop.

        Parameters
        ----------
        why : str
            The reason, e.g. the :class:`VerifyError` of
            :func:`closed_loop_vertex_matrices`.

        Returns
        -------
        LyapunovOutcome
        """
        return cls(Verdict.NOT_CERTIFIED, f"not applicable: {why}")

    @property
    def applicable(self) -> bool:
        """True iff a search ran (``result`` is given)."""
        return self.result is not None

    @property
    def is_certified(self) -> bool:
        """True iff the search ran and its exact re-check passed."""
        return self.verdict.is_certified



def certified_reason(vertex_count: int, decay_rate: Fraction | None, normalized_box: bool) -> str:
    """What a Lyapunov certificate proves, in one sentence (recomputed by ``dobsmc check``).

    Parameters
    ----------
    vertex_count : int
        Number of vertex matrices.
    decay_rate : Fraction or None
        The proved ``γ``.
    normalized_box : bool
        Whether the vertices are the corners of the normalized coefficient box.

    Returns
    -------
    str
    """
    where = (f"at all {vertex_count} corners of the normalized coefficient box (the plant's coefficients "
             "divided by the leading denominator coefficient; the box contains every plant of the family "
             "and AᵀP + PA is affine on it, so V = xᵀPx decreases for every plant of the family)"
             if normalized_box else f"at all {vertex_count} vertex matrices (hence on their convex hull)")
    rate = "" if decay_rate is None else (f"; scale-free decay rate γ = {float(decay_rate):.3g}: "
                                          "AᵀP + PA + γP ≺ 0, so dV/dt <= −γ·V")
    return f"common quadratic Lyapunov function verified exactly {where}{rate}"


def _rationalize(P: Sequence[Sequence[float]], denominator: int) -> Matrix:
    n = len(P)
    out = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            value = Fraction((P[i][j] + P[j][i]) / 2).limit_denominator(denominator)
            out[i][j] = out[j][i] = value
    return tuple(tuple(row) for row in out)


def quadratic_stability(vertex_matrices, *, margin: object, balancing_sweeps: int) -> LyapunovCertificate:
    """Certify quadratic stability: one ``P`` for every vertex matrix, re-checked exactly.

    The realization is first balanced by a diagonal power-of-two similarity
    ``T`` (:func:`balancing_scale`; DOB loops span six orders of magnitude).
    The SDP (:func:`verify.lyapunov.lmi_solver.solve_common_lyapunov`, Clarabel) on
    ``T⁻¹AᵢT`` gives a candidate ``P'`` with the largest margin ``t*`` under
    ``P' ⪯ I``; it is mapped back exactly, ``P = c·T⁻ᵀP'T⁻¹`` with a power of
    two ``c`` chosen for the margin (the LMI is homogeneous), and the
    unbalanced search is tried too if that fails. If the
    solver's status is not ``optimal`` the verdict is ``NOT_CERTIFIED``. If
    ``t* < margin`` no common quadratic Lyapunov function with that margin
    exists (up to solver accuracy): ``NOT_CERTIFIED``. Otherwise ``P`` is
    rounded to rationals with denominators up to ``10^3, 10^6, 10^9, 10^12``
    in turn, symmetrized exactly, and :func:`check_lyapunov` decides; only a
    passing exact check gives ``CERTIFIED``.

    Parameters
    ----------
    vertex_matrices : ClosedLoopVertices or sequence of square matrices
        Exact vertex matrices (e.g. from :func:`closed_loop_vertex_matrices`).
    margin : number
        ``> 0``; the certificate proves ``P ≻ margin·I`` and
        ``AᵢᵀP + PAᵢ ≺ −margin·I``. Recorded in the result. The LMI is
        homogeneous in ``P``, so the margin is meaningful relative to the
        search's normalization ``P ⪯ I`` (then ``t*`` bounds the decay rate
        of ``xᵀPx`` from below); the exact re-check itself needs no
        normalization and is a proof for any margin ``> 0``.
    balancing_sweeps : int
        Passes of the balancing (:func:`balancing_scale`'s ``sweeps``).

    Returns
    -------
    LyapunovCertificate

    Examples
    --------
    >>> cert = quadratic_stability([[[-1, 3], [0, -1]]], margin="1/1000", balancing_sweeps=20)
    >>> cert.verdict.value
    'certified'
    >>> cert = quadratic_stability([[[-1, 10], [0, -1]], [[-1, 0], [10, -1]]], margin="1/1000", balancing_sweeps=20)
    >>> cert.verdict.value, "sufficient, not necessary" in cert.reason
    ('not_certified', True)
    """
    given = exact_matrices(vertex_matrices)
    normalized = isinstance(vertex_matrices, ClosedLoopVertices)
    # vertices that give the same matrix (e.g. den[n]/den[0] and num[0]/den[0] enter only as a sum) once
    mats = tuple(dict.fromkeys(given))
    m = positive_margin(margin)
    floats = [np.array([[float(x) for x in row] for row in A]) for A in mats]
    scale = balancing_scale(floats, sweeps=balancing_sweeps)
    attempts = [scale] if all(t == 1 for t in scale) else [scale, (1,) * len(scale)]
    first = None
    for t in attempts:
        outcome = _attempt(mats, floats, t, m, len(given), normalized)
        if outcome.verdict is Verdict.CERTIFIED:
            return outcome
        first = first or outcome
    return first



def _attempt(mats: Sequence[Matrix], floats: Sequence[np.ndarray], scale: Sequence[Fraction], m: Fraction,
             vertex_count: int, normalized: bool) -> LyapunovCertificate:
    """One SDP on ``T⁻¹AT`` and the exact re-check of ``c·T⁻ᵀP'T⁻¹`` on the original matrices."""
    t = np.array([float(x) for x in scale])
    scaled = [A * t[None, :] / t[:, None] for A in floats]
    sol = lmi_solver.solve_common_lyapunov(scaled)

    def result(verdict: Verdict, P: Matrix | None, reason: str, decay: Fraction | None = None) -> LyapunovCertificate:
        return LyapunovCertificate(
            verdict=verdict, P=P, margin=m, reason=reason, margin_found=sol.margin_found,
            solver=sol.solver, vertex_count=vertex_count, decay_rate=decay, normalized_box=normalized,
        )

    no_cqlf = (
        "no common quadratic Lyapunov function found (quadratic stability is sufficient, "
        "not necessary; the family may still be robustly stable)"
    )
    if sol.status is lmi_solver.LMIStatus.INFEASIBLE:
        return result(Verdict.NOT_CERTIFIED, None, no_cqlf)
    if sol.status is not lmi_solver.LMIStatus.CANDIDATE:
        return result(Verdict.NOT_CERTIFIED, None, f"not certified: {sol.message}")
    if sol.P is None or sol.margin_found is None:  # CANDIDATE guarantees both; stay safe
        return result(Verdict.NOT_CERTIFIED, None, "not certified: the solver returned no P")
    if sol.margin_found < float(m):
        return result(
            Verdict.NOT_CERTIFIED, None,
            f"{no_cqlf}: best margin {sol.margin_found:.3g} < required {float(m):.3g}",
        )
    last_reason, last_P = "", None
    n = len(scale)
    for denominator in ROUNDING_DENOMINATORS:
        Ps = _rationalize(sol.P, denominator)
        P = tuple(tuple(Ps[i][j] / (scale[i] * scale[j]) for j in range(n)) for i in range(n))
        P = _scaled_to_margin(mats, P, m)
        reason = exact_check_reason(mats, P, m)
        if reason is None:
            decay = largest_proved_decay_rate(mats, P)
            return result(Verdict.CERTIFIED, P, certified_reason(vertex_count, decay, normalized), decay)
        last_reason, last_P = reason, P
    return result(
        Verdict.NOT_CERTIFIED, last_P,
        f"the solver's P failed the exact re-check after rounding: {last_reason}",
    )


def _scaled_to_margin(mats: Sequence[Matrix], P: Matrix, m: Fraction) -> Matrix:
    """``c·P`` with a power of two ``c`` large enough for both margins (the LMI is homogeneous).

    Only a candidate: the exact re-check decides. A ``P`` that is not
    strictly feasible is returned unchanged (and fails the re-check).
    """
    Pf = np.array([[float(x) for x in row] for row in P])
    smallest = np.linalg.eigvalsh(Pf).min()
    for A in mats:
        Af = np.array([[float(x) for x in row] for row in A])
        smallest = min(smallest, np.linalg.eigvalsh(-(Af.T @ Pf + Pf @ Af)).min())
    if not np.isfinite(smallest) or smallest <= 0:
        return P
    need = 2 * float(m) / smallest
    if need <= 1:
        return P
    c = Fraction(2) ** int(np.ceil(np.log2(need)))
    return tuple(tuple(c * x for x in row) for row in P)
