"""The NLP adapter: IPOPT through CasADi's ``nlpsol``.

This is the only module of :mod:`design.synthesis` that creates a solver,
and it imports casadi lazily. The solver and every option are named
explicitly (:data:`SOLVER`, :func:`ipopt_options`); the answer is mapped
through :data:`STATUS_TABLE`, and every status the table does not list is
:attr:`NLPStatus.FAILED` — a solve is never reported optimal unless IPOPT
says so. What it returns is the point, the objective and constraints there,
and a :class:`~design.solver_info.SolverInfo` (status, iterations, time,
versions).
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from design import stop
from design.solver_info import UNAVAILABLE, SolverInfo

__all__ = ["NLPStatus", "STATUS_TABLE", "SOLVER", "NLPSolution", "ipopt_options", "solve"]

#: The solver, always named explicitly.
SOLVER = "ipopt"


class NLPStatus(enum.Enum):
    """What an IPOPT answer may be used for.

    ``CONVERGED``
        IPOPT reports ``Solve_Succeeded``: a local optimum to the tolerance.
    ``ACCEPTABLE``
        ``Solved_To_Acceptable_Level``: converged to IPOPT's looser acceptable tolerances.
    ``ITERATION_LIMIT``
        The iteration or time limit was reached; the point is the last iterate.
    ``INFEASIBLE``
        IPOPT reports the constraints locally infeasible.
    ``FAILED``
        Anything else (restoration failure, invalid numbers, an unknown status).
    """

    CONVERGED = "converged"
    ACCEPTABLE = "acceptable"
    ITERATION_LIMIT = "iteration limit"
    INFEASIBLE = "infeasible"
    FAILED = "failed"

    @property
    def converged(self) -> bool:
        """True for ``CONVERGED`` and ``ACCEPTABLE``."""
        return self in (NLPStatus.CONVERGED, NLPStatus.ACCEPTABLE)


#: IPOPT's return statuses (as CasADi reports them) and what they mean; any other is FAILED.
STATUS_TABLE = {
    "Solve_Succeeded": NLPStatus.CONVERGED,
    "Solved_To_Acceptable_Level": NLPStatus.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": NLPStatus.ITERATION_LIMIT,
    "Maximum_CpuTime_Exceeded": NLPStatus.ITERATION_LIMIT,
    "Maximum_WallTime_Exceeded": NLPStatus.ITERATION_LIMIT,
    "Infeasible_Problem_Detected": NLPStatus.INFEASIBLE,
}


def ipopt_options(max_iter: int, tol: float) -> dict[str, Any]:
    """The options passed to ``nlpsol("ipopt")``: quasi-Newton Hessian, quiet, explicit tolerances.

    Parameters
    ----------
    max_iter : int
    tol : float
        IPOPT's ``tol``; ``acceptable_tol`` is ``100·tol``.

    Returns
    -------
    dict
    """
    return {
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.max_iter": int(max_iter),
        "ipopt.tol": float(tol),
        "ipopt.acceptable_tol": float(tol) * 100,
        "ipopt.acceptable_iter": 5,
        "ipopt.constr_viol_tol": min(1e-8, float(tol)),  # limits and gain constraints met, not within 1e-4
        "ipopt.mu_strategy": "adaptive",
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "error_on_fail": False,
        # an unstable iterate's costs are not finite: IPOPT steps back from it, and the decision is the
        # synthesis's (its one-line verdict), not CasADi's warnings on the terminal
        "show_eval_warnings": False,
        "calc_lam_p": False,  # the parameters' multipliers are not used
    }


@dataclass(frozen=True, slots=True)
class NLPSolution:
    """One IPOPT solve.

    Attributes
    ----------
    x : ndarray
        The last iterate (the solution when ``status.converged``).
    f : float
        The objective there.
    g : ndarray
        The constraint values there.
    status : NLPStatus
    info : SolverInfo
    """

    x: np.ndarray
    f: float
    g: np.ndarray
    status: NLPStatus
    info: SolverInfo


def _versions() -> tuple[str, str]:
    try:
        import casadi
    except ImportError:  # pragma: no cover
        return UNAVAILABLE, UNAVAILABLE
    # IPOPT ships compiled into CasADi's wheel, which does not report IPOPT's own version
    return f"bundled with casadi {casadi.__version__}", casadi.__version__


def solve(solver, x0, lbx, ubx, lbg, ubg, p=None) -> NLPSolution:
    """Call a built ``nlpsol`` and read what IPOPT reported.

    Parameters
    ----------
    solver : casadi.Function
        From ``casadi.nlpsol(name, "ipopt", nlp, ipopt_options(...))``.
    x0, lbx, ubx, lbg, ubg : array-like
        Start and bounds.
    p : array-like, optional
        The NLP's parameters.

    Returns
    -------
    NLPSolution
    """
    start = time.perf_counter()
    args = {} if p is None else {"p": p}
    with stop.deferred():  # a termination signal is raised when IPOPT has returned (design.stop)
        out = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    raw = str(stats.get("return_status", "unknown"))
    status = STATUS_TABLE.get(raw, NLPStatus.FAILED)
    x = np.asarray(out["x"], dtype=float).ravel()
    f = float(out["f"])
    g = np.asarray(out["g"], dtype=float).ravel()
    if not (np.all(np.isfinite(x)) and np.isfinite(f) and np.all(np.isfinite(g))):
        status = NLPStatus.FAILED
    version, interface = _versions()
    iters = stats.get("iter_count")
    info = SolverInfo(SOLVER, version, "casadi", interface, raw,
                      int(iters) if isinstance(iters, (int, np.integer)) else None, elapsed)
    return NLPSolution(x, f, g, status, info)
