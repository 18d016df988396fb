"""Q-filters of the disturbance observer in the Umeno–Hori form (paper eq. 5/6).

``Q(s) = (1 + Σ_{k=1}^{N−r} a_k (τs)^k) / (1 + Σ_{k=1}^{N} a_k (τs)^k)``

with order ``N``, relative degree ``r`` and time constant ``τ``. The
denominator coefficients ``a_k`` are binomial, ``a_k = C(N, k)`` (so the
denominator is ``(τs + 1)^N``), or those of the normalized Butterworth
polynomial of order N (cut-off 1 rad/s in the variable τs),
``a_k = Π_{j=1}^{k} cos((j−1)γ) / sin(jγ)``, ``γ = π/(2N)``
(Butterworth & Bessel recursion, e.g. Paarmann, *Design and Analysis of
Analog Filters*, §3.4). The numerator repeats the first ``N − r`` of them, so
that ``Q(0) = 1`` and the low-frequency error ``1 − Q`` vanishes to order
``N − r + 1`` (Umeno & Hori, 1991).

Eq. (5) is this form; eq. (6) is the general one with an arbitrary numerator
of degree L, given here by :func:`explicit_q`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from math import comb

import numpy as np
import sympy as sp

from design import limits
from design.control.qfilter import umeno_hori_q as rational_q
from design.errors import DesignError
from design.plant.polynomial import Poly, exact
from design.plant.transfer import TransferFunction
from ._common import poly_expr, s

__all__ = [
    "QFilter", "umeno_hori_q", "explicit_q", "butterworth_coefficients",
    "check_relative_degree", "bandwidth", "sensitivity_crossover",
]


@dataclass(frozen=True, slots=True)
class QFilter:
    """A Q-filter: exact rational ``tf`` plus its exact sympy form.

    Attributes
    ----------
    tf : TransferFunction
        The rational Q the simulator and the reports use
        (:func:`design.control.qfilter.umeno_hori_q`); irrational Butterworth
        coefficients (order 2, 4, 5, …) are its double-precision values.
    expr : sympy.Expr
        ``Q(s)`` exactly (with ``sqrt(2)`` etc. for Butterworth).
    order, relative_degree : int
    tau : Fraction or None
        Time constant [s]; ``None`` for an explicit Q.
    coefficients : str
        ``"binomial"``, ``"butterworth"`` or ``"explicit"``.
    """

    tf: TransferFunction
    expr: sp.Expr
    order: int
    relative_degree: int
    tau: Fraction | None
    coefficients: str

    @property
    def is_rational(self) -> bool:
        """True if every coefficient is rational, so :attr:`tf` is exactly :attr:`expr`."""
        num, den = sp.fraction(sp.together(self.expr))
        return all(c.is_Rational for c in sp.Poly(num, s).coeffs() + sp.Poly(den, s).coeffs())

    @property
    def dc_gain(self) -> Fraction | float:
        """``Q(0)``; 1 for the Umeno–Hori form."""
        return self.tf.dc_gain()

    def bandwidth(self) -> float:
        """The −3 dB frequency [rad/s], see :func:`bandwidth`."""
        return bandwidth(self.tf)

    def sensitivity_crossover(self) -> float:
        """Where ``|1 − Q(jω)| = 1`` [rad/s], see :func:`sensitivity_crossover`."""
        return sensitivity_crossover(self.tf)


@lru_cache(maxsize=64)
def butterworth_coefficients(order: int) -> tuple[sp.Expr, ...]:
    """Exact ascending coefficients ``(1, a_1, …, a_N)`` of the normalized Butterworth polynomial.

    Parameters
    ----------
    order : int
        ``N >= 1``.

    Returns
    -------
    tuple of sympy numbers
        ``a_0 = a_N = 1``.

    Examples
    --------
    >>> butterworth_coefficients(3)
    (1, 2, 2, 1)
    >>> butterworth_coefficients(2)
    (1, sqrt(2), 1)
    """
    if not isinstance(order, int) or order < 1:
        raise DesignError("q_order", f"must be an integer >= 1, got {order!r}")
    gamma = sp.pi / (2 * order)
    out = [sp.Integer(1)]
    for k in range(1, order + 1):
        out.append(sp.nsimplify(sp.radsimp(out[-1] * sp.cos((k - 1) * gamma) / sp.sin(k * gamma))))
    return tuple(out)


def _den_coefficients(order: int, kind: str) -> tuple[sp.Expr, ...]:
    if kind == "binomial":
        return tuple(sp.Integer(comb(order, k)) for k in range(order + 1))
    if kind == "butterworth":
        return butterworth_coefficients(order)
    raise DesignError("q_coefficients", f'must be "binomial" or "butterworth", got {kind!r}')


def umeno_hori_q(order: int, tau: object, relative_degree: int, coefficients: str = "binomial") -> QFilter:
    """The Q-filter of eq. (5).

    Parameters
    ----------
    order : int
        ``N >= 1``, the denominator degree.
    tau : number
        Time constant ``τ > 0`` [s]; the bandwidth scales as ``1/τ``.
    relative_degree : int
        ``0 <= r <= N``. Must be at least the nominal model's relative degree
        for ``Q/Pn`` to be proper (see :func:`check_relative_degree`).
    coefficients : {"binomial", "butterworth"}

    Returns
    -------
    QFilter

    Raises
    ------
    DesignError
        Naming ``q_order``, ``q_tau`` or ``q_relative_degree``.

    Examples
    --------
    >>> q = umeno_hori_q(3, "0.02", 3)
    >>> q.tf.num, q.tf.den
    (Poly([1]), Poly([1/125000, 3/2500, 3/50, 1]))
    >>> q.dc_gain
    Fraction(1, 1)
    """
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= limits.MAX_Q_ORDER:
        raise DesignError("q_order", f"must be an integer in [1, {limits.MAX_Q_ORDER}], got {order!r} "
                                     "(design.limits.MAX_Q_ORDER)")
    t = exact(tau, "q_tau")
    if t <= 0:
        raise DesignError("q_tau", f"must be > 0 [s], got {t}")
    if isinstance(relative_degree, bool) or not isinstance(relative_degree, int) or not 0 <= relative_degree <= order:
        raise DesignError(
            "q_relative_degree", f"must be an integer in [0, q_order = {order}], got {relative_degree!r}"
        )
    rational_q(order, tau, relative_degree, coefficients)  # refuses a τ whose powers leave float range
    return _umeno_hori_cached(order, t, relative_degree, coefficients)


@lru_cache(maxsize=256)
def _umeno_hori_cached(order: int, tau: Fraction, r: int, kind: str) -> QFilter:
    a = _den_coefficients(order, kind)
    ts = sp.Rational(tau.numerator, tau.denominator) * s
    num = sp.Add(*[a[k] * ts**k for k in range(order - r + 1)])
    den = sp.Add(*[a[k] * ts**k for k in range(order + 1)])
    # the rational Q is the one the simulator runs (design.control.qfilter); expr keeps the exact coefficients
    return QFilter(rational_q(order, tau, r, kind), num / den, order, r, tau, kind)


def explicit_q(q: TransferFunction) -> QFilter:
    """Wrap a given Q (paper eq. 6), checking it is proper; stability is the caller's concern."""
    if not q.is_proper:
        raise DesignError("q_num", f"Q = {q} must be proper (deg num <= deg den)")
    expr = poly_expr(q.num.coeffs) / poly_expr(q.den.coeffs)
    return QFilter(q, expr, q.den.degree, q.relative_degree, None, "explicit")


def check_relative_degree(q: QFilter | TransferFunction, pn: TransferFunction) -> None:
    """Raise unless Q's relative degree is at least Pn's (so ``Q/Pn`` is proper).

    Raises
    ------
    DesignError
        Field ``q_relative_degree``, naming both degrees.

    Examples
    --------
    >>> check_relative_degree(umeno_hori_q(3, 0.02, 1), TransferFunction([24], [1, 9, 26, 24]))
    Traceback (most recent call last):
    ...
    design.errors.DesignError: q_relative_degree: Q has relative degree 1 but Pn has relative degree 3; Q/Pn is improper, Q's relative degree must be >= 3
    """
    rq = q.relative_degree
    rp = pn.relative_degree
    if rq < rp:
        raise DesignError(
            "q_relative_degree",
            f"Q has relative degree {rq} but Pn has relative degree {rp}; "
            f"Q/Pn is improper, Q's relative degree must be >= {rp}",
        )


def _smallest_positive_root(even_poly: np.ndarray) -> float:
    """Smallest ω > 0 with ``even_poly(ω²) = 0`` (coefficients in ω², descending)."""
    roots = np.roots(np.trim_zeros(even_poly, "f"))
    cands = sorted(r.real for r in roots if abs(r.imag) <= 1e-9 * max(1.0, abs(r)) and r.real > 0)
    if not cands:
        return float("inf")
    return float(np.sqrt(cands[0]))


def _mag2_poly(p: Poly) -> Poly:
    """``|p(jω)|²`` as an exact polynomial in ``w = ω²`` (descending)."""
    asc = p.ascending()
    even = [c * (-1) ** (k // 2) for k, c in enumerate(asc) if k % 2 == 0]  # Re p(jω) in ω^2
    odd = [c * (-1) ** (k // 2) for k, c in enumerate(asc) if k % 2 == 1]  # Im p(jω)/ω in ω^2
    re = Poly(even[::-1] or [0])
    im = Poly(odd[::-1] or [0])
    return re * re + Poly([1, 0]) * im * im


def bandwidth(q: TransferFunction) -> float:
    """The −3 dB frequency of Q [rad/s]: smallest ω > 0 with ``|Q(jω)|² = |Q(0)|²/2``.

    Solved as the smallest positive root of the exact polynomial
    ``2|N_Q(jω)|² D_Q(0)² − |D_Q(jω)|² N_Q(0)²`` in ω². For the binomial
    ``1/(τs+1)^N`` this is ``sqrt(2^{1/N} − 1)/τ``; for Butterworth with ``r = N``
    it is ``1/τ``.
    ``inf`` if |Q| never drops by 3 dB.
    """
    n0, d0 = q.num.coeffs[-1], q.den.coeffs[-1]
    f = _mag2_poly(q.num) * (2 * d0 * d0) - _mag2_poly(q.den) * (n0 * n0)
    return _smallest_positive_root(f.to_float())


def sensitivity_crossover(q: TransferFunction) -> float:
    """Smallest ω > 0 [rad/s] where ``|1 − Q(jω)| = 1``.

    ``1 − Q`` is the DOB sensitivity normalized by the nominal model,
    ``S_DOB / Pn`` at ``P = Pn`` (eq. 2): below this frequency an input
    disturbance is attenuated, above it amplified (at most by ``max|1 − Q|``).
    Solved exactly as the smallest positive root of ``|D_Q − N_Q|² − |D_Q|²`` in ω².
    ``inf`` if ``|1 − Q|`` stays below 1 — e.g. for relative degree 1, where
    ``1 − Q = a_N (τs)^N / D_Q`` and ``|D_Q(jω)| > a_N (τω)^N`` for binomial and
    Butterworth coefficients.
    """
    f = _mag2_poly(q.den - q.num) - _mag2_poly(q.den)
    return _smallest_positive_root(f.to_float())
