"""Symbolic derivations with sympy: DOB loops, characteristic polynomials, Q-filters, SMC.

* :mod:`.loops` — closed-loop transfer functions of the DOB (paper eq. 1–3),
  with and without the outer controller;
* :mod:`.characteristic` — ``δ = F1·D + F2·N`` with exact F1, F2;
* :mod:`.qfilter` — Umeno–Hori Q-filters (eq. 5/6), DC gain, bandwidth,
  sensitivity crossover;
* :mod:`.surfaces` — the conventional and PID sliding surfaces;
* :mod:`.sliding` — equivalent controls, the mismatch term Δ and the
  Lyapunov derivative S·Ṡ of a surface;
* the Laplace variable :data:`s` and :func:`poly_expr` (exact descending
  coefficients → sympy expression), for callers that build expressions
  alongside the derivations.

Rendering lives in :mod:`reports.render`. Every derivation is cached (:func:`functools.lru_cache`) on hashable exact inputs.
"""

from ._common import poly_expr, s
from .characteristic import (
    LOOP_KINDS,
    CharacteristicPolynomial,
    characteristic_polynomial,
    design_formula,
    generic_characteristic,
    pid_transfer,
)
from .loops import ClosedLoop, dob_inner_loop, dob_loop, feedback_loop, solve_block_diagram
from .qfilter import (
    QFilter,
    bandwidth,
    butterworth_coefficients,
    check_relative_degree,
    explicit_q,
    sensitivity_crossover,
    umeno_hori_q,
)
from .sliding import SlidingDerivation, Surface, conventional_surface, derive_sliding, pid_surface

__all__ = [
    "s", "poly_expr",
    "LOOP_KINDS", "CharacteristicPolynomial", "characteristic_polynomial", "design_formula",
    "generic_characteristic", "pid_transfer",
    "ClosedLoop", "dob_inner_loop", "dob_loop", "feedback_loop", "solve_block_diagram",
    "QFilter", "bandwidth", "butterworth_coefficients", "check_relative_degree", "explicit_q",
    "sensitivity_crossover", "umeno_hori_q",
    "SlidingDerivation", "Surface", "conventional_surface", "derive_sliding", "pid_surface",
]
