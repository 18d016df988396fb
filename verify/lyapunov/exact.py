"""The exact re-check of a common quadratic Lyapunov function, in rational arithmetic.

A claimed ``P`` proves quadratic stability of the vertex matrices ``Aᵢ``
with margin ``m > 0`` iff ``P`` is exactly symmetric, ``P − m·I ≻ 0`` and
``−(AᵢᵀP + PAᵢ) − m·I ≻ 0`` for every ``i``; positive definiteness is decided
by the pivots of an exact LDLᵀ factorization without pivoting (all
positive iff the matrix is positive definite; Golub & Van Loan, *Matrix
Computations*, §4.2). The scale-free decay rate ``γ``
(``AᵢᵀP + PAᵢ + γP ≺ 0``) is checked the same way. No solver is involved,
so this is what ``dobsmc check`` runs on a certificate file's ``P``.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Sequence

import numpy as np

from design.plant.polynomial import exact, exact_tuple

from verify.errors import VerifyError
from .realization import ClosedLoopVertices, Matrix

__all__ = ["positive_definite_pivots", "check_lyapunov", "check_decay_rate", "exact_matrices",
           "exact_check_reason", "largest_proved_decay_rate", "positive_margin"]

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


def exact_matrices(vertex_matrices) -> tuple[Matrix, ...]:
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


def exact_check_reason(mats: Sequence[Matrix], P: Matrix, margin: Fraction) -> str | None:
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
    mats = exact_matrices(vertex_matrices)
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


def largest_proved_decay_rate(mats: Sequence[Matrix], P: Matrix) -> Fraction | None:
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



def positive_margin(margin: object) -> Fraction:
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
    mats = exact_matrices(vertex_matrices)
    P_exact = tuple(exact_tuple(row, "P") for row in P)
    return exact_check_reason(mats, P_exact, positive_margin(margin)) is None
