"""Common quadratic Lyapunov functions: an LMI solved by cvxpy + Clarabel, re-checked in rationals.

- :mod:`.realization` — the closed loop in state space, affine in the plant's normalized
  coefficients, and the vertices of that box;
- :mod:`.lmi_solver` — the SDP adapter, the only module of :mod:`verify` that imports cvxpy (lazily);
- :mod:`.exact` — the exact re-check of a candidate ``P`` (LDLᵀ in rationals);
- :mod:`.quadratic` — :func:`~verify.lyapunov.quadratic.quadratic_stability`: solve, rationalize,
  re-check, certify or say why not.

May import: numpy, sympy, cvxpy and clarabel (in :mod:`.lmi_solver` only), the
standard library, :mod:`verify.errors`, :mod:`verify.verdict`,
:mod:`design.plant` and :mod:`design.solver_info`. A solver's "optimal" is a
candidate; only the exact re-check certifies.
"""
