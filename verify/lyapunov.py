"""Quadratic stability of an interval plant's closed loop: a common Lyapunov function.

The closed loop of a strictly proper interval plant ``N/D`` and a fixed proper
controller ``C = Nc/Dc`` (unity negative feedback, ``u = C (r − y)``) is
written in state space with the plant in controllable canonical form with
**normalized** coefficients ``α_k = a_k / a_n`` and ``β_k = b_k / a_n``
(``a_n`` the denominator's leading coefficient). The closed-loop matrix

.. math::

    A(α, β) = \\begin{bmatrix} A_p(α) − B_p D_c C_p(β) & B_p C_c \\\\
                              −B_c C_p(β) & A_c \\end{bmatrix}

is affine in ``(α, β)``. The normalized coefficients are bounded by a box
computed exactly: ``c / a_n`` with ``c ∈ [l, u]`` and ``a_n ∈ [l_n, u_n]`` (one
sign) takes its extremes at the four corners. Every plant of the family maps
into the box (the box over-bounds the family, because the ratios share
``a_n``; sound but possibly conservative when ``a_n`` is uncertain).

Because ``A`` is affine and ``P ↦ AᵀP + PA`` is linear, one ``P ≻ 0`` with
``A_iᵀP + PA_i ≺ 0`` at the ``2^k`` vertices of the box (``k`` uncertain
normalized coefficients) proves ``AᵀP + PA ≺ 0`` on the whole box
(*quadratic stability*; Boyd, El Ghaoui, Feron & Balakrishnan, *Linear Matrix
Inequalities in System and Control Theory*, SIAM 1994, §5.1). This is
**sufficient, not necessary** for robust stability: when no such ``P`` is
found, the family may still be stable, and the verdict is
``NOT_CERTIFIED``, never "unstable".

The candidate ``P`` comes from the SDP adapter :mod:`verify.lmi_solver`; it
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
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.plant import IntervalPlant
from design.polynomial import Poly, exact, exact_tuple
from design.solver_info import SolverInfo

from . import lmi_solver
from .errors import VerifyError
from .verdict import Verdict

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

Matrix = tuple[tuple[Fraction, ...], ...]

#: Denominators tried, coarse to fine, when rounding the solver's ``P`` to rationals.
ROUNDING_DENOMINATORS: tuple[int, ...] = (10**3, 10**6, 10**9, 10**12)


@dataclass(frozen=True, slots=True)
class NormalizedBox:
    """The exact box of a plant's normalized coefficients.

    Attributes
    ----------
    den_lower, den_upper : tuple of Fraction
        Bounds of ``a_k / a_n`` in descending powers (``den[0]`` is 1).
    num_lower, num_upper : tuple of Fraction
        Bounds of ``b_k / a_n`` in descending powers of the numerator.
    """

    den_lower: tuple[Fraction, ...]
    den_upper: tuple[Fraction, ...]
    num_lower: tuple[Fraction, ...]
    num_upper: tuple[Fraction, ...]


def _ratio_interval(lo: Fraction, hi: Fraction, lead_lo: Fraction, lead_hi: Fraction) -> tuple[Fraction, Fraction]:
    corners = (lo / lead_lo, lo / lead_hi, hi / lead_lo, hi / lead_hi)
    return min(corners), max(corners)


def normalized_box(plant: IntervalPlant) -> NormalizedBox:
    """Exact bounds of the plant's coefficients divided by the leading denominator coefficient.

    For ``c ∈ [l, u]`` and ``a_n ∈ [l_n, u_n]`` with ``0 ∉ [l_n, u_n]``, the ratio
    ``c / a_n`` is monotone in each argument, so its range is spanned by the
    four corner ratios. The result contains the normalized coefficients of
    every member of the family.

    Parameters
    ----------
    plant : IntervalPlant

    Returns
    -------
    NormalizedBox

    Examples
    --------
    >>> from design.plant import IntervalPlant
    >>> box = normalized_box(IntervalPlant.from_bounds([[2, 4]], [[1, 2], [3, 4], [5, 6]]))
    >>> [str(x) for x in box.den_lower], [str(x) for x in box.den_upper]
    (['1', '3/2', '5/2'], ['1', '4', '6'])
    >>> [str(x) for x in box.num_lower + box.num_upper]
    ['1', '4']
    """
    ln, un = plant.den.lower[0], plant.den.upper[0]
    den = [_ratio_interval(lo, hi, ln, un) for lo, hi in zip(plant.den.lower, plant.den.upper)]
    den[0] = (Fraction(1), Fraction(1))
    num = [_ratio_interval(lo, hi, ln, un) for lo, hi in zip(plant.num.lower, plant.num.upper)]
    return NormalizedBox(
        tuple(d[0] for d in den), tuple(d[1] for d in den),
        tuple(b[0] for b in num), tuple(b[1] for b in num),
    )


@dataclass(frozen=True, slots=True)
class ClosedLoopVertices:
    """The closed-loop matrices at the vertices of the normalized-coefficient box.

    Attributes
    ----------
    matrices : tuple of Matrix
        Exact closed-loop matrices ``A_i`` (rows of Fractions), one per vertex.
        States: the plant's ``(z, ż, …, z^(n−1))`` then the controller's.
    parameters : tuple of str
        Names of the uncertain normalized coefficients, e.g. ``"den[1]/den[0]"``
        (descending indices of the plant's polynomials).
    vertices : tuple of tuple of Fraction
        The values of ``parameters`` at each vertex, aligned with ``matrices``.
    box : NormalizedBox
        The normalized-coefficient box the vertices span.
    plant_states, controller_states : int
        State dimensions.
    """

    matrices: tuple[Matrix, ...]
    parameters: tuple[str, ...]
    vertices: tuple[tuple[Fraction, ...], ...]
    box: NormalizedBox
    plant_states: int
    controller_states: int


def _controller(controller_num: Sequence[object], controller_den: Sequence[object]):
    num = Poly(controller_num, "controller.num")
    den = Poly(controller_den, "controller.den")
    if den.is_zero:
        raise VerifyError("controller.den", "is the zero polynomial; give a nonzero denominator")
    if num.degree > den.degree:
        raise VerifyError(
            "controller.num",
            f"has degree {num.degree} but controller.den has degree {den.degree}; the controller "
            "must be proper (a PID needs its derivative filter, Kd s / (tau s + 1))",
        )
    lead = den.leading
    m = den.degree
    a = [c / lead for c in den.ascending()]  # a_0 … a_m (a_m = 1)
    b = [c / lead for c in num.ascending()] + [Fraction(0)] * (m + 1 - len(num.coeffs))
    Ac = [[Fraction(0)] * m for _ in range(m)]
    for i in range(m - 1):
        Ac[i][i + 1] = Fraction(1)
    if m:
        Ac[m - 1] = [-a[k] for k in range(m)]
    Bc = [Fraction(0)] * m
    if m:
        Bc[m - 1] = Fraction(1)
    Cc = [b[k] - b[m] * a[k] for k in range(m)]
    return Ac, Bc, Cc, b[m]


def closed_loop_vertex_matrices(
    plant: IntervalPlant,
    controller_num: Sequence[object],
    controller_den: Sequence[object],
    *,
    max_vertices: int = 4096,
) -> ClosedLoopVertices:
    """Exact closed-loop state matrices at the vertices of the normalized box.

    Parameters
    ----------
    plant : IntervalPlant
        A strictly proper interval plant (``deg N < deg D``); build one from
        bounds with :meth:`design.plant.IntervalPlant.from_bounds`.
    controller_num, controller_den : sequence of numbers
        The controller ``C = Nc/Dc``, descending powers of s, proper
        (``deg Nc <= deg Dc``), exact (floats are read as typed decimals).
        Unity negative feedback ``u = C (r − y)``.
    max_vertices : int
        Refuse boxes with more than this many vertices (``2^k``).

    Returns
    -------
    ClosedLoopVertices

    Raises
    ------
    VerifyError
        ``controller.num`` if the controller is improper, ``plant.num`` if the
        plant is not strictly proper (then the loop is not affine in the
        coefficients), ``max_vertices`` if the box has too many vertices.

    Examples
    --------
    >>> from design.plant import IntervalPlant
    >>> P = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [2, 3]])   # 1/(s + a), a ∈ [2, 3]
    >>> cl = closed_loop_vertex_matrices(P, [5], [1])
    >>> [[str(x) for x in A[0]] for A in cl.matrices]
    [['-7'], ['-8']]
    """
    if not isinstance(plant, IntervalPlant):
        raise VerifyError("plant", f"must be an IntervalPlant, got {type(plant).__name__}")
    if plant.num.degree >= plant.den.degree:
        raise VerifyError(
            "plant.num",
            f"has degree {plant.num.degree} and plant.den degree {plant.den.degree}; the Lyapunov "
            "certificate needs a strictly proper plant (deg num < deg den)",
        )
    Ac, Bc, Cc, Dc = _controller(controller_num, controller_den)
    box = normalized_box(plant)
    n = plant.den.degree
    nc = len(Ac)
    # parameters: den[1..n]/den[0], num[j]/den[0]
    names, lows, highs = [], [], []
    for i in range(1, n + 1):
        names.append(f"den[{i}]/den[0]")
        lows.append(box.den_lower[i])
        highs.append(box.den_upper[i])
    for j in range(len(box.num_lower)):
        names.append(f"num[{j}]/den[0]")
        lows.append(box.num_lower[j])
        highs.append(box.num_upper[j])
    uncertain = [k for k in range(len(names)) if lows[k] != highs[k]]
    if 2 ** len(uncertain) > max_vertices:
        raise VerifyError(
            "max_vertices",
            f"the box has {len(uncertain)} uncertain normalized coefficients, 2^{len(uncertain)} "
            f"vertices; at most {max_vertices} allowed",
        )
    matrices, vertices = [], []
    for choice in itertools.product((0, 1), repeat=len(uncertain)):
        values = list(lows)
        for k, c in zip(uncertain, choice):
            values[k] = highs[k] if c else lows[k]
        den_desc = [Fraction(1)] + values[:n]
        num_desc = values[n:]
        alpha = den_desc[::-1][:n]  # α_0 … α_{n−1}
        beta = list(num_desc[::-1]) + [Fraction(0)] * (n - len(num_desc))  # β_0 … β_{n−1}
        size = n + nc
        A = [[Fraction(0)] * size for _ in range(size)]
        for i in range(n - 1):
            A[i][i + 1] = Fraction(1)
        for k in range(n):
            A[n - 1][k] = -alpha[k] - Dc * beta[k]  # A_p − B_p D_c C_p
        for k in range(nc):
            A[n - 1][n + k] = Cc[k]  # B_p C_c
            for j in range(nc):
                A[n + k][n + j] = Ac[k][j]
            for j in range(n):
                A[n + k][j] = -Bc[k] * beta[j]  # −B_c C_p
        matrices.append(tuple(tuple(row) for row in A))
        vertices.append(tuple(values))
    return ClosedLoopVertices(
        matrices=tuple(matrices),
        parameters=tuple(names),
        vertices=tuple(vertices),
        box=box,
        plant_states=n,
        controller_states=nc,
    )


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


def positive_definite_pivots(M: Sequence[Sequence[Fraction]]) -> tuple[tuple[Fraction, ...], int | None]:
    """Exact LDLᵀ pivots of a symmetric matrix, stopping at the first one ``<= 0``.

    A symmetric matrix is positive definite iff every pivot of its LDLᵀ
    factorization without pivoting is positive (equivalently, all leading
    principal minors are positive — Sylvester's criterion; the k-th pivot is
    the ratio of the k-th to the (k−1)-th leading minor).

    Parameters
    ----------
    M : square matrix of Fraction
        Assumed symmetric (the caller checks).

    Returns
    -------
    pivots : tuple of Fraction
        The pivots computed, up to and including the first non-positive one.
    failed_at : int or None
        Index of the first non-positive pivot, or None if ``M ≻ 0``.

    Examples
    --------
    >>> F = Fraction
    >>> positive_definite_pivots([[F(2), F(1)], [F(1), F(2)]])
    ((Fraction(2, 1), Fraction(3, 2)), None)
    >>> positive_definite_pivots([[F(1), F(2)], [F(2), F(1)]])[1]
    1
    """
    work = [list(row) for row in M]
    n = len(work)
    pivots = []
    for k in range(n):
        d = work[k][k]
        pivots.append(d)
        if d <= 0:
            return tuple(pivots), k
        for i in range(k + 1, n):
            f = work[i][k] / d
            if f:
                row_i, row_k = work[i], work[k]
                for j in range(k + 1, n):
                    row_i[j] -= f * row_k[j]
    return tuple(pivots), None


def _as_matrices(vertex_matrices) -> tuple[Matrix, ...]:
    source = vertex_matrices.matrices if isinstance(vertex_matrices, ClosedLoopVertices) else vertex_matrices
    mats = []
    for i, A in enumerate(source):
        rows = tuple(exact_tuple(row, f"vertex_matrices[{i}]") for row in A)
        n = len(rows)
        if n == 0 or any(len(r) != n for r in rows):
            raise VerifyError(f"vertex_matrices[{i}]", "must be a nonempty square matrix")
        mats.append(rows)
    if not mats:
        raise VerifyError("vertex_matrices", "is empty; give at least one matrix")
    if len({len(A) for A in mats}) != 1:
        raise VerifyError("vertex_matrices", "matrices have different sizes; all must be equal")
    return tuple(mats)


def _exact_check(mats: Sequence[Matrix], P: Matrix, margin: Fraction) -> str | None:
    """None if P certifies every matrix with the margin, else the reason."""
    n = len(mats[0])
    if len(P) != n or any(len(r) != n for r in P):
        return f"P is not {n}×{n}"
    for i in range(n):
        for j in range(i + 1, n):
            if P[i][j] != P[j][i]:
                return f"P is not symmetric at ({i}, {j})"
    shifted = [[P[i][j] - (margin if i == j else 0) for j in range(n)] for i in range(n)]
    pivots, failed = positive_definite_pivots(shifted)
    if failed is not None:
        return f"P − margin·I is not positive definite: LDLᵀ pivot {failed} is {pivots[failed]}"
    for v, A in enumerate(mats):
        # Q = −(AᵀP + PA) − margin·I
        PA = [[sum(P[i][k] * A[k][j] for k in range(n)) for j in range(n)] for i in range(n)]
        Q = [
            [-(PA[j][i] + PA[i][j]) - (margin if i == j else 0) for j in range(n)]
            for i in range(n)
        ]
        pivots, failed = positive_definite_pivots(Q)
        if failed is not None:
            return (
                f"vertex {v}: −(AᵀP + PA) − margin·I is not positive definite: "
                f"LDLᵀ pivot {failed} is {float(pivots[failed]):.6g}"
            )
    return None


def _decrease_minus(A: Matrix, P: Matrix, gamma: Fraction) -> list[list[Fraction]]:
    """``−(AᵀP + PA) − γP``."""
    n = len(P)
    PA = [[sum(P[i][k] * A[k][j] for k in range(n)) for j in range(n)] for i in range(n)]
    return [[-(PA[j][i] + PA[i][j]) - gamma * P[i][j] for j in range(n)] for i in range(n)]


def check_decay_rate(vertex_matrices, P: Sequence[Sequence[object]], decay_rate: object) -> bool:
    """Exactly check the scale-free margin: ``AᵢᵀP + PAᵢ + γP ≺ 0`` at every vertex, ``P ≻ 0``, ``γ > 0``.

    Then ``V = xᵀPx`` satisfies ``V̇ <= −γ V`` on the whole (convex hull of the)
    vertex set; ``γ`` is unchanged when ``P`` is scaled.

    Parameters
    ----------
    vertex_matrices : ClosedLoopVertices or sequence of square matrices
    P : square matrix of numbers
        Exactly symmetric.
    decay_rate : number
        ``γ``.

    Returns
    -------
    bool

    Examples
    --------
    >>> check_decay_rate([[[-1, 0], [0, -2]]], [[1, 0], [0, 1]], 2)
    False
    >>> check_decay_rate([[[-1, 0], [0, -2]]], [[1, 0], [0, 7]], "19/10")
    True
    """
    mats = _as_matrices(vertex_matrices)
    Pe = tuple(exact_tuple(row, "P") for row in P)
    gamma = exact(decay_rate, "decay_rate")
    n = len(mats[0])
    if gamma <= 0 or len(Pe) != n or any(len(r) != n for r in Pe):
        return False
    if any(Pe[i][j] != Pe[j][i] for i in range(n) for j in range(n)):
        return False
    if positive_definite_pivots(Pe)[1] is not None:
        return False
    return all(positive_definite_pivots(_decrease_minus(A, Pe, gamma))[1] is None for A in mats)


def _decay_rate(mats: Sequence[Matrix], P: Matrix) -> Fraction | None:
    """The largest ``γ`` (3 significant digits, rounded down) that :func:`check_decay_rate` proves."""
    Pf = np.array([[float(x) for x in row] for row in P])
    try:
        L = np.linalg.cholesky(Pf)
    except np.linalg.LinAlgError:
        return None
    Linv = np.linalg.inv(L)
    estimate = np.inf
    for A in mats:
        Af = np.array([[float(x) for x in row] for row in A])
        M = Linv @ (-(Af.T @ Pf + Pf @ Af)) @ Linv.T
        estimate = min(estimate, float(np.linalg.eigvalsh((M + M.T) / 2).min()))
    if not np.isfinite(estimate) or estimate <= 0:
        return None
    exponent = int(np.floor(np.log10(estimate))) - 2
    gamma = Fraction(int(np.floor(estimate * 0.999 / 10.0**exponent))) * Fraction(10) ** exponent
    for _ in range(12):
        if gamma > 0 and check_decay_rate(mats, P, gamma):
            return gamma
        gamma /= 2
    return None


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


def _margin(margin: object) -> Fraction:
    value = exact(margin, "margin")
    if value <= 0:
        raise VerifyError("margin", f"is {value}; the margin must be > 0")
    return value


def check_lyapunov(vertex_matrices, P: Sequence[Sequence[object]], margin: object) -> bool:
    """Exactly re-check a Lyapunov certificate: ``P ≻ margin·I`` and ``−(AᵢᵀP + PAᵢ) ≻ margin·I``.

    Usable from a certificate file: everything is exact rational arithmetic,
    no solver is involved.

    Parameters
    ----------
    vertex_matrices : ClosedLoopVertices or sequence of square matrices
        Exact matrices (entries int, Fraction or rational strings).
    P : square matrix of numbers
        The claimed Lyapunov matrix; must be exactly symmetric.
    margin : number
        ``> 0``.

    Returns
    -------
    bool
        True iff ``P`` is symmetric, ``P − margin·I`` is positive definite and
        so is ``−(AᵢᵀP + PAᵢ) − margin·I`` for every ``Aᵢ``.

    Examples
    --------
    >>> check_lyapunov([[[-1, 0], [0, -2]]], [[1, 0], [0, 1]], "1/10")
    True
    >>> check_lyapunov([[[1, 0], [0, -2]]], [[1, 0], [0, 1]], "1/10")
    False
    """
    mats = _as_matrices(vertex_matrices)
    P_exact = tuple(exact_tuple(row, "P") for row in P)
    return _exact_check(mats, P_exact, _margin(margin)) is None


def _rationalize(P: Sequence[Sequence[float]], denominator: int) -> Matrix:
    n = len(P)
    out = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            value = Fraction((P[i][j] + P[j][i]) / 2).limit_denominator(denominator)
            out[i][j] = out[j][i] = value
    return tuple(tuple(row) for row in out)


def quadratic_stability(vertex_matrices, *, margin: object) -> LyapunovCertificate:
    """Certify quadratic stability: one ``P`` for every vertex matrix, re-checked exactly.

    The realization is first balanced by a diagonal power-of-two similarity
    ``T`` (:func:`balancing_scale`; DOB loops span six orders of magnitude).
    The SDP (:func:`verify.lmi_solver.solve_common_lyapunov`, Clarabel) on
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

    Returns
    -------
    LyapunovCertificate

    Examples
    --------
    >>> cert = quadratic_stability([[[-1, 3], [0, -1]]], margin="1/1000")
    >>> cert.verdict.value
    'certified'
    >>> cert = quadratic_stability([[[-1, 10], [0, -1]], [[-1, 0], [10, -1]]], margin="1/1000")
    >>> cert.verdict.value, "sufficient, not necessary" in cert.reason
    ('not_certified', True)
    """
    given = _as_matrices(vertex_matrices)
    normalized = isinstance(vertex_matrices, ClosedLoopVertices)
    # vertices that give the same matrix (e.g. den[n]/den[0] and num[0]/den[0] enter only as a sum) once
    mats = tuple(dict.fromkeys(given))
    m = _margin(margin)
    floats = [np.array([[float(x) for x in row] for row in A]) for A in mats]
    scale = balancing_scale(floats)
    attempts = [scale] if all(t == 1 for t in scale) else [scale, (1,) * len(scale)]
    first = None
    for t in attempts:
        outcome = _attempt(mats, floats, t, m, len(given), normalized)
        if outcome.verdict is Verdict.CERTIFIED:
            return outcome
        first = first or outcome
    return first


def balancing_scale(matrices: Sequence[np.ndarray], sweeps: int = 20) -> tuple[int | Fraction, ...]:
    """Diagonal power-of-two scaling ``T`` that balances ``T⁻¹ A T`` (Osborne's iteration).

    Closed loops with a DOB have entries from 1 to 10⁶ in their companion
    realizations; the SDP solver then finds only margins near its tolerance.
    The search is done for ``T⁻¹AᵢT`` and mapped back exactly:
    ``P = T⁻ᵀ P' T⁻¹``. Powers of two keep every step exact.

    Parameters
    ----------
    matrices : sequence of (n, n) float arrays
        Balanced on their entrywise mean magnitude.
    sweeps : int
        Largest number of passes over the rows.

    Returns
    -------
    tuple of int or Fraction
        The diagonal of ``T``, powers of two.
    """
    M = np.mean([np.abs(A) for A in matrices], axis=0)
    n = M.shape[0]
    exponents = np.zeros(n, dtype=int)
    for _ in range(sweeps):
        changed = False
        for i in range(n):
            scaled = M * np.exp2(exponents[None, :] - exponents[:, None])  # (T⁻¹ M T)_ij
            col = np.sum(scaled[:, i]) - scaled[i, i]
            row = np.sum(scaled[i, :]) - scaled[i, i]
            if col == 0 or row == 0:
                continue
            # T_ii *= 2^k multiplies column i by 2^k and row i by 2^-k
            k = int(np.round(np.log2(row / col) / 2))
            if k != 0:
                exponents[i] += k
                changed = True
        if not changed:
            break
    return tuple(Fraction(2) ** int(e) for e in exponents)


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
        reason = _exact_check(mats, P, m)
        if reason is None:
            decay = _decay_rate(mats, P)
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
