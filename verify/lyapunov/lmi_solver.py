"""The SDP adapter: a common quadratic Lyapunov function by cvxpy + Clarabel.

This is the only module of :mod:`verify` that imports cvxpy, and it does so
lazily, inside :func:`solve_common_lyapunov`. It returns a *candidate* only:
floating-point output of an interior-point solver is never a proof.
:func:`verify.lyapunov.quadratic.quadratic_stability` rationalizes the candidate and
re-checks it exactly before it issues a certificate.

The problem solved is the maximum-margin form of the common-Lyapunov LMI

.. math::

    \\max_{P = P^T,\\ t} \\; t \\quad \\text{s.t.} \\quad
    t I \\preceq P \\preceq I, \\qquad
    A_i^T P + P A_i \\preceq -t I \\quad (i = 1, …, N).

The LMI is homogeneous in ``P``, so without the normalization ``P ⪯ I`` any
strictly feasible ``P`` could be scaled to meet any margin; with it, ``t`` is
a scale-free robustness measure. The problem is always feasible (``P = 0,
t = 0``) and bounded (``t <= 1``); a common quadratic Lyapunov function with
margin ``m`` exists iff the optimum ``t* >= m``. Maximizing ``t`` also leaves
the returned ``P`` as far inside the constraints as possible, which is what
the exact re-check after rounding needs.

Solver statuses are mapped through :data:`STATUS_TABLE`; every status it
does not list is :attr:`LMIStatus.FAILED`.
"""

from __future__ import annotations

import enum
import time
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from design.solver_info import UNAVAILABLE, SolverInfo

from verify.errors import VerifyError

__all__ = ["LMIStatus", "LMISolution", "STATUS_TABLE", "SOLVER", "solve_common_lyapunov", "ClockLyapunovSolution",
           "solve_clock_lyapunov", "ContractionSolution", "solve_contraction"]

#: The solver, always named explicitly (never cvxpy's automatic choice).
SOLVER = "CLARABEL"


class LMIStatus(enum.Enum):
    """What a solver's answer may be used for.

    ``CANDIDATE``
        The solver reports ``optimal``: ``P`` is a candidate, to be rounded
        and re-checked exactly. Not a certificate.
    ``INACCURATE``
        The solver reports reduced accuracy; never certified.
    ``INFEASIBLE``
        The solver reports the LMI infeasible: no common quadratic Lyapunov
        function was found.
    ``FAILED``
        Any other outcome (solver error, unbounded, unknown status, missing
        solver); never certified.
    """

    CANDIDATE = "candidate"
    INACCURATE = "inaccurate"
    INFEASIBLE = "infeasible"
    FAILED = "failed"


#: cvxpy status string -> LMIStatus. Anything not listed maps to FAILED.
STATUS_TABLE: dict[str, LMIStatus] = {
    "optimal": LMIStatus.CANDIDATE,
    "optimal_inaccurate": LMIStatus.INACCURATE,
    "infeasible": LMIStatus.INFEASIBLE,
    "infeasible_inaccurate": LMIStatus.INACCURATE,
}


@dataclass(frozen=True, slots=True)
class LMISolution:
    """A solver's answer to the common-Lyapunov LMI (a candidate, not a proof).

    Attributes
    ----------
    status : LMIStatus
        The mapped status (:data:`STATUS_TABLE`, default ``FAILED``).
    P : tuple of tuple of float or None
        The candidate matrix (symmetric up to solver precision) when the
        solver returned one, else None.
    margin_found : float or None
        The optimal ``t*``: the largest margin with ``t I ⪯ P ⪯ I`` and
        ``A_iᵀP + P A_i ⪯ −t I`` found by the solver.
    solver : SolverInfo
        ``"CLARABEL"`` through ``"cvxpy"``: package versions
        (:data:`design.solver_info.UNAVAILABLE` when not importable), the raw
        status string, interior-point iterations when reported, and the
        wall-clock seconds of the whole call (problem build and solve).
    message : str
        One line for reports.
    """

    status: LMIStatus
    P: tuple[tuple[float, ...], ...] | None
    margin_found: float | None
    solver: SolverInfo
    message: str


@dataclass(frozen=True, slots=True)
class _RawAnswer:
    status: str
    P: np.ndarray | None
    t: float | None
    iterations: int | None
    solver_version: str
    cvxpy_version: str


def _run(matrices: Sequence[np.ndarray]) -> _RawAnswer:
    """Build and solve the SDP with cvxpy + Clarabel; no interpretation of the answer."""
    try:
        import cvxpy as cp
    except ImportError:  # pragma: no cover - cvxpy is a declared dependency
        return _RawAnswer("cvxpy_unavailable", None, None, None, UNAVAILABLE, UNAVAILABLE)
    try:
        import clarabel

        solver_version = str(getattr(clarabel, "__version__", "unknown"))
    except ImportError:  # pragma: no cover - clarabel is a declared dependency
        solver_version = UNAVAILABLE
    n = matrices[0].shape[0]
    P = cp.Variable((n, n), symmetric=True)
    t = cp.Variable()
    eye = np.eye(n)
    constraints = [P - t * eye >> 0, eye - P >> 0]
    for A in matrices:
        lyap = A.T @ P + P @ A
        # symmetrize explicitly: cvxpy's PSD constraint requires a symmetric expression
        constraints.append(-(lyap + lyap.T) / 2 - t * eye >> 0)
    problem = cp.Problem(cp.Maximize(t), constraints)
    try:
        with warnings.catch_warnings():
            # "Solution may be inaccurate" is carried by the status ("optimal_inaccurate"), which the
            # status table maps to INACCURATE; the warning itself would only clutter stderr.
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=SOLVER)
    except cp.error.SolverError as e:
        return _RawAnswer(f"solver_error: {e}", None, None, None, solver_version, cp.__version__)
    stats = problem.solver_stats
    iterations = getattr(stats, "num_iters", None) if stats is not None else None
    iterations = None if iterations is None else int(iterations)
    P_value = None if P.value is None else np.array(P.value, dtype=float)
    t_value = None if t.value is None else float(t.value)
    return _RawAnswer(str(problem.status), P_value, t_value, iterations, solver_version, cp.__version__)


def solve_common_lyapunov(matrices: Sequence[np.ndarray]) -> LMISolution:
    """Search a common quadratic Lyapunov function for a set of matrices.

    Parameters
    ----------
    matrices : sequence of (n, n) float arrays
        The vertex matrices ``A_i``, at least one, all the same size.

    Returns
    -------
    LMISolution
        ``status`` is ``CANDIDATE`` only when Clarabel reports ``optimal``;
        whether ``margin_found`` is large enough, and whether the rounded
        ``P`` really works, is decided by the caller in exact arithmetic.

    Raises
    ------
    VerifyError
        If ``matrices`` is empty, not square, of unequal sizes or not finite.

    Examples
    --------
    >>> sol = solve_common_lyapunov([np.array([[-1.0, 0.0], [0.0, -2.0]])])
    >>> sol.status.value, round(sol.margin_found, 3) > 0
    ('candidate', True)
    """
    arrays = [np.asarray(A, dtype=float) for A in matrices]
    if not arrays:
        raise VerifyError("matrices", "is empty; give at least one square matrix")
    n = arrays[0].shape[0] if arrays[0].ndim == 2 else -1
    for i, A in enumerate(arrays):
        if A.ndim != 2 or A.shape != (n, n) or n < 1:
            raise VerifyError(f"matrices[{i}]", f"has shape {A.shape}; all must be square and of equal size")
        if not np.all(np.isfinite(A)):
            raise VerifyError(f"matrices[{i}]", "contains NaN or infinity; entries must be finite")
    start = time.perf_counter()
    raw = _run(arrays)
    elapsed = time.perf_counter() - start
    status = STATUS_TABLE.get(raw.status, LMIStatus.FAILED)
    P = None
    if raw.P is not None:
        P = tuple(tuple(float(x) for x in row) for row in raw.P)
    if status is LMIStatus.CANDIDATE and (P is None or raw.t is None):
        status = LMIStatus.FAILED
    message = {
        LMIStatus.CANDIDATE: f"solver optimal, margin t* = {raw.t:.6g} (a candidate, re-checked exactly)"
        if raw.t is not None
        else "solver optimal but returned no value",
        LMIStatus.INACCURATE: f"solver status {raw.status!r}: reduced accuracy, never certified",
        LMIStatus.INFEASIBLE: "no common quadratic Lyapunov function found "
        "(quadratic stability is sufficient, not necessary)",
        LMIStatus.FAILED: f"solver status {raw.status!r}: failed, never certified",
    }[status]
    info = SolverInfo(SOLVER, raw.solver_version, "cvxpy", raw.cvxpy_version, raw.status, raw.iterations, elapsed)
    return LMISolution(status=status, P=P, margin_found=raw.t, solver=info, message=message)


@dataclass(frozen=True, slots=True)
class ClockLyapunovSolution:
    """A solver's answer to the sampled-data LMI of :func:`solve_clock_lyapunov` (a candidate, not a proof).

    Attributes
    ----------
    status : LMIStatus
    nodes : tuple of ndarray or None
        ``P_0 … P_K``, the clock-dependent Lyapunov matrix at ``τ = i·h/K``.
    margin_found : float or None
        The optimal ``t*``.
    solver : SolverInfo
    message : str
    """

    status: LMIStatus
    nodes: tuple | None
    margin_found: float | None
    solver: SolverInfo
    message: str


def solve_clock_lyapunov(flows: Sequence[np.ndarray], jump: np.ndarray, h: float, pieces: int,
                         normalization: str = "bounded") -> ClockLyapunovSolution:
    """Search a clock-dependent quadratic Lyapunov function of a sampled-data loop (cvxpy + Clarabel).

    With ``δ = h/K`` and ``P(τ)`` linear on each ``[iδ, (i+1)δ]`` through the
    nodes ``P_i``, the problem is

    ``max t`` s.t. ``P_0 ⪰ t I``, ``P_i ⪯ I`` (``normalization = "bounded"``; or
    ``P_0 ⪰ I``, ``P_i ⪯ s I``, ``t <= 1``, maximizing ``t − 10⁻⁶ s``: ``"unit"``),
    ``P_K − JᵀP_0J ⪰ t I`` and, for
    every piece ``i``, node ``j ∈ {i, i+1}`` and flow ``F_v``:
    ``−(P_{i+1} − P_i)/δ − (F_vᵀP_j + P_jF_v) ⪰ t I``.

    Parameters
    ----------
    flows : sequence of (n, n) arrays
        The flow matrices at the vertices of the parameter box.
    jump : (n, n) array
    h : float
        The sample time [s].
    pieces : int
        ``K >= 1``.
    normalization : {"bounded", "unit"}
        How the homogeneous LMI is normalized (see above).

    Returns
    -------
    ClockLyapunovSolution
        A candidate only: :mod:`verify.digital.clock_dependent` rounds it and re-checks it exactly.
    """
    flows = [np.asarray(F, dtype=float) for F in flows]
    J = np.asarray(jump, dtype=float)
    n = J.shape[0]
    if not flows or any(F.shape != (n, n) for F in flows) or not all(np.all(np.isfinite(F)) for F in flows + [J]):
        raise VerifyError("flows", "must be finite square matrices of the jump's size")
    if not isinstance(pieces, int) or pieces < 1:
        raise VerifyError("pieces", f"must be an integer >= 1, got {pieces!r}")
    if normalization not in ("bounded", "unit"):
        raise VerifyError("normalization", f'must be "bounded" or "unit", got {normalization!r}')
    start = time.perf_counter()
    try:
        import cvxpy as cp
    except ImportError:  # pragma: no cover - cvxpy is a declared dependency
        info = SolverInfo(SOLVER, UNAVAILABLE, "cvxpy", UNAVAILABLE, "cvxpy_unavailable", None, 0.0)
        return ClockLyapunovSolution(LMIStatus.FAILED, None, None, info, "cvxpy unavailable")
    try:
        import clarabel
        solver_version = str(getattr(clarabel, "__version__", "unknown"))
    except ImportError:  # pragma: no cover
        solver_version = UNAVAILABLE
    delta = h / pieces
    eye = np.eye(n)
    P = [cp.Variable((n, n), symmetric=True) for _ in range(pieces + 1)]
    t = cp.Variable()
    sym = lambda X: (X + X.T) / 2
    if normalization == "bounded":  # t I ⪯ P_0, P_i ⪯ I: t is a scale-free margin
        cons = [P[0] - t * eye >> 0, P[pieces] - sym(J.T @ P[0] @ J) - t * eye >> 0]
        cons += [eye - Pi >> 0 for Pi in P]
        objective = t
    else:  # "unit": P_0 ⪰ I, P_i ⪯ s I, t <= 1; a small weight on s keeps P well scaled
        s = cp.Variable()
        cons = [P[0] - eye >> 0, P[pieces] - sym(J.T @ P[0] @ J) - t * eye >> 0, t <= 1]
        cons += [s * eye - Pi >> 0 for Pi in P]
        objective = t - 1e-6 * s
    for i in range(pieces):
        dP = P[i + 1] - P[i]
        for j in (i, i + 1):
            for F in flows:
                cons.append(-sym(dP / delta + F.T @ P[j] + P[j] @ F) - t * eye >> 0)
    problem = cp.Problem(cp.Maximize(objective), cons)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=SOLVER)
        raw = str(problem.status)
    except cp.error.SolverError as e:
        raw = f"solver_error: {e}"
    elapsed = time.perf_counter() - start
    status = STATUS_TABLE.get(raw, LMIStatus.FAILED)
    nodes = None
    if all(Pi.value is not None for Pi in P):
        nodes = tuple(np.array(Pi.value, dtype=float) for Pi in P)
    t_value = None if t.value is None else float(t.value)
    if status is LMIStatus.CANDIDATE and (nodes is None or t_value is None):
        status = LMIStatus.FAILED
    stats = problem.solver_stats
    iterations = getattr(stats, "num_iters", None) if stats is not None else None
    info = SolverInfo(SOLVER, solver_version, "cvxpy", cp.__version__, raw,
                      None if iterations is None else int(iterations), elapsed)
    message = (f"solver {raw}, margin t* = {t_value:.3g}" if t_value is not None else f"solver {raw}")
    return ClockLyapunovSolution(status, nodes, t_value, info, message)


@dataclass(frozen=True, slots=True)
class ContractionSolution:
    """A candidate quadratic form for one box of the digital loop's proof (:func:`solve_contraction`).

    Attributes
    ----------
    P : ndarray or None
        Symmetric ``n × n``; None when the solver returned no point.
    margin_found : float or None
        The solver's ``t*``.
    status : str
        Clarabel's status.
    seconds : float
    """

    P: np.ndarray | None
    margin_found: float | None
    status: str
    seconds: float


def _svec_maps(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(U, W, svec(I))``: ``vec(P) = U x`` and ``svec(S) = W vec(S)`` in Clarabel's scaled upper-triangle order."""
    index = [(i, j) for j in range(n) for i in range(j + 1)]
    U = np.zeros((n * n, len(index)))
    W = np.zeros((len(index), n * n))
    for k, (i, j) in enumerate(index):
        U[i + j * n, k] = U[j + i * n, k] = 1.0
        if i == j:
            W[k, i + j * n] = 1.0
        else:
            W[k, i + j * n] = W[k, j + i * n] = np.sqrt(2) / 2
    return U, W, np.array([1.0 if i == j else 0.0 for i, j in index])


def solve_contraction(deltas: Sequence[np.ndarray], h: float, decay: float, *, floor: float = 1e-7
                      ) -> ContractionSolution:
    """A quadratic form that contracts every vertex monodromy of a box, from Clarabel directly.

    The vertex monodromies ``A_v = I + h Δ_v`` are given in the δ-operator
    form ``Δ_v = (A_v − I)/h``, so that margins of order ``h`` stay visible:
    ``P − A_vᵀPA_v = −h (Δ_vᵀP + PΔ_v + h Δ_vᵀPΔ_v)``. The problem is

    ``max t`` s.t. ``−(Δ_vᵀP + PΔ_v + h Δ_vᵀPΔ_v) − decay·P ⪰ t I`` for every
    ``v``, ``floor·I ⪯ P ⪯ I``,

    which asks ``V = χᵀPχ`` to drop by at least the factor ``1 − h·decay`` per
    sample at every vertex. Linear in ``P`` for the fixed ``decay``; built as
    a conic problem for Clarabel without a modelling layer (the proof calls
    it once per box). A candidate only: the proof is
    :func:`verify.digital.enclosure.contraction_failure`.

    Parameters
    ----------
    deltas : sequence of (n, n) arrays
    h : float
    decay : float
        ``>= 0``.
    floor : float
        Smallest eigenvalue allowed to ``P`` (``> 0``).

    Returns
    -------
    ContractionSolution
    """
    start = time.perf_counter()
    try:
        import clarabel
        from scipy.sparse import csc_matrix  # clarabel's input format
    except ImportError:  # pragma: no cover - clarabel is a declared dependency
        return ContractionSolution(None, None, "clarabel_unavailable", 0.0)
    n = deltas[0].shape[0]
    U, W, s_eye = _svec_maps(n)
    m = len(s_eye)
    eye = np.eye(n)
    rows = []
    for D in deltas:
        L = -(np.kron(eye, D.T) + np.kron(D.T, eye) + h * np.kron(D.T, D.T)) - decay * np.eye(n * n)
        rows.append(np.hstack([-(W @ L @ U), s_eye[:, None]]))  # s = svec(L(P)) − t svec(I) ⪰ 0
    rows.append(np.hstack([W @ U, np.zeros((m, 1))]))  # s = svec(I) − svec(P) ⪰ 0
    rows.append(np.hstack([-(W @ U), np.zeros((m, 1))]))  # s = svec(P) − floor svec(I) ⪰ 0
    A = csc_matrix(np.vstack(rows))
    b = np.concatenate([np.zeros(m * len(deltas)), s_eye, -floor * s_eye])
    q = np.zeros(m + 1)
    q[-1] = -1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    cones = [clarabel.PSDTriangleConeT(n)] * (len(deltas) + 2)
    try:
        sol = clarabel.DefaultSolver(csc_matrix((m + 1, m + 1)), q, A, b, cones, settings).solve()
    except Exception as e:  # noqa: BLE001 - a solver failure is a missing candidate, never a verdict
        return ContractionSolution(None, None, f"solver_error: {e}", time.perf_counter() - start)
    x = np.array(sol.x, dtype=float)
    if x.shape != (m + 1,) or not np.all(np.isfinite(x)):
        return ContractionSolution(None, None, str(sol.status), time.perf_counter() - start)
    P = (U @ x[:m]).reshape(n, n, order="F")
    return ContractionSolution((P + P.T) / 2, float(x[m]), str(sol.status), time.perf_counter() - start)
