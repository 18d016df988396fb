"""Diagnostics of one numerical solver call, shared by every solver adapter.

A frozen :class:`SolverInfo` records which solver ran, which versions, what
it reported and how long it took. The SDP adapter of :mod:`verify`
(:mod:`verify.lyapunov.lmi_solver`, cvxpy + Clarabel) fills it in, and so will the
NLP adapter of gain synthesis (CasADi + IPOPT). It is data only: this module
imports nothing, so :mod:`verify` may import it (``design`` never imports
``verify``). What a status *means* — candidate, failure — is each adapter's
status table, not this record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["SolverInfo", "UNAVAILABLE"]

#: The version recorded for a package that could not be imported.
UNAVAILABLE = "unavailable"


@dataclass(frozen=True, slots=True)
class SolverInfo:
    """What one solver call reported (provenance and diagnostics, not a result).

    Parameters
    ----------
    name : str
        The solver, named explicitly, e.g. ``"CLARABEL"`` or ``"ipopt"``.
    version : str
        The solver's package version; :data:`UNAVAILABLE` if not importable.
    interface : str
        The modelling layer that called it, e.g. ``"cvxpy"`` or ``"casadi"``.
    interface_version : str
        Its version; :data:`UNAVAILABLE` if not importable.
    status : str
        The raw status string, as the solver or interface reported it.
    iterations : int or None
        Iterations, when reported (``>= 0``).
    solve_time : float or None
        Wall-clock seconds of the call (``>= 0``), when measured.

    Examples
    --------
    >>> info = SolverInfo("CLARABEL", "0.9.0", "cvxpy", "1.5.0", "optimal", 12, 0.01)
    >>> info.name, info.status, info.iterations
    ('CLARABEL', 'optimal', 12)
    """

    name: str
    version: str
    interface: str
    interface_version: str
    status: str
    iterations: int | None = None
    solve_time: float | None = None

    def __post_init__(self) -> None:
        for key in ("name", "version", "interface", "interface_version", "status"):
            if not isinstance(getattr(self, key), str):
                raise TypeError(f"SolverInfo.{key}: must be a str, got {type(getattr(self, key)).__name__}")
        it = self.iterations
        if it is not None and (isinstance(it, bool) or not isinstance(it, int) or it < 0):
            raise ValueError(f"SolverInfo.iterations: must be an integer >= 0 or None, got {it!r}")
        t = self.solve_time
        if t is not None:
            if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0:
                raise ValueError(f"SolverInfo.solve_time: must be a finite number >= 0 or None, got {t!r}")
            object.__setattr__(self, "solve_time", float(t))
