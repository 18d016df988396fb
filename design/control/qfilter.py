"""Q-filters of the disturbance observer (paper §III, Umeno–Hori form).

The regular form of Umeno and Hori (paper eq. 5) is

``Q(s) = (1 + Σ_{k=1}^{N−r} a_k (τs)^k) / (1 + Σ_{k=1}^{N} a_k (τs)^k)``

of order ``N`` and relative degree ``r``. With binomial coefficients
``a_k = C(N, k)`` the denominator is ``(τs + 1)^N``; with Butterworth
coefficients it is the normalized Butterworth polynomial in ``τs``. Both keep
``Q(0) = 1`` and, because the numerator repeats the low-order denominator
terms, ``1 − Q`` has a zero of order ``N − r + 1`` at ``s = 0``.

This module is numeric and self-contained; the symbolic derivations of
:mod:`design.symbolic` do not depend on it, nor it on them.
"""

from __future__ import annotations

import math
from math import comb
from typing import Sequence

import numpy as np

from design import limits
from design.errors import DesignError
from design.plant.polynomial import exact
from design.plant.transfer import TransferFunction

__all__ = ["umeno_hori_q", "check_dob_buildable"]


def _butterworth(order: int) -> list[float]:
    """Ascending coefficients ``(1, a_1, …, a_N)`` of the normalized Butterworth polynomial.

    Closed form ``a_k = a_{k−1}·cos((k−1)γ)/sin(kγ)``, ``γ = π/(2N)`` (the
    recursion :mod:`design.symbolic.qfilter` evaluates exactly); a coefficient
    within round-off of an integer is that integer.
    """
    gamma = np.pi / (2 * order)
    out = [1.0]
    for k in range(1, order + 1):
        out.append(out[-1] * np.cos((k - 1) * gamma) / np.sin(k * gamma))
    out[-1] = 1.0  # a_N = 1 exactly
    # integer coefficients (order 3: 1, 2, 2, 1) exactly, not 2.0000000000000004
    return [float(round(a)) if abs(a - round(a)) <= 1e-12 * abs(a) else float(a) for a in out]


def umeno_hori_q(order: int, tau: object, relative_degree: int,
                 coefficients: str | Sequence[object] = "binomial") -> TransferFunction:
    """Q-filter of order ``order``, time constant ``tau`` [s] and the given relative degree.

    Parameters
    ----------
    order : int
        ``N >= 1``, the degree of the denominator.
    tau : number
        Time constant ``τ > 0`` [s], read exactly (:func:`design.plant.polynomial.exact`);
        the bandwidth is about ``1/τ`` rad/s.
    relative_degree : int
        ``0 <= r <= N``; a DOB needs ``r >= 1`` and at least the nominal
        model's relative degree (:func:`check_dob_buildable`).
    coefficients : "binomial", "butterworth" or sequence of numbers
        ``a_k = C(N, k)`` (denominator ``(τs+1)^N``), Butterworth (the closed
        form in double precision, read exactly through the shortest decimal of
        each ``a_k``), or the given ``a_1 … a_N`` (``a_0 = 1``), read exactly.
        This is the one Q-filter of dobsmc: :class:`design.control.values.DOB`
        holds it, the simulator runs it and :mod:`verify` certifies its
        coefficients.

    Returns
    -------
    TransferFunction
        ``Q`` with ``Q(0) = 1``, descending powers of s.

    Examples
    --------
    >>> print(umeno_hori_q(2, 0.5, 2))
    (1) / (0.25 s^2 + s + 1)
    >>> umeno_hori_q(3, 0.1, 1).relative_degree
    1
    """
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= limits.MAX_Q_ORDER:
        raise DesignError("q_order", f"must be an integer in [1, {limits.MAX_Q_ORDER}], got {order!r} "
                                     "(beyond, the filter's multiple pole is not computable in floating "
                                     "point; design.limits.MAX_Q_ORDER)")
    t = exact(tau, "q_tau")
    if t <= 0:
        raise DesignError("q_tau", f"must be a finite number > 0 [s], got {tau!r}")
    if isinstance(relative_degree, bool) or not isinstance(relative_degree, int) or not 0 <= relative_degree <= order:
        raise DesignError("q_relative_degree", f"must be an integer in [0, q_order = {order}], got {relative_degree!r}")
    if isinstance(coefficients, str) and coefficients == "binomial":
        a = [comb(order, k) for k in range(order + 1)]
    elif isinstance(coefficients, str) and coefficients == "butterworth":
        a = _butterworth(order)
    elif isinstance(coefficients, (list, tuple)):
        if len(coefficients) != order:
            raise DesignError("q_coefficients", f"has {len(coefficients)} entries; give a_1 … a_N, "
                                                f"N = q_order = {order}")
        a = [1, *(exact(c, f"q_coefficients[{i}]") for i, c in enumerate(coefficients))]
    else:
        raise DesignError("q_coefficients", f'must be "binomial", "butterworth" or a list of a_1 … a_N, '
                                            f"got {coefficients!r}")
    den_asc = [exact(a[k], "q_coefficients") * t**k for k in range(order + 1)]
    _check_coefficient_range(den_asc, tau, order)
    num_asc = den_asc[: order - relative_degree + 1]
    return TransferFunction(num_asc[::-1], den_asc[::-1])


def _scientific(x) -> str:
    """An exact positive rational as ``1e+300``-style text, without converting it to float."""
    exponent = math.log10(x.numerator) - math.log10(x.denominator)
    mantissa = 10 ** (exponent - math.floor(exponent))
    return f"{mantissa:.3g}e{math.floor(exponent):+d}"


def _check_coefficient_range(den_asc: list, tau: object, order: int) -> None:
    """Refuse a τ whose powers ``a_k τ^k`` leave :data:`design.limits.Q_COEFFICIENT_RANGE`."""
    low, high = limits.Q_COEFFICIENT_RANGE
    for k, c in enumerate(den_asc):
        if not low <= abs(c) <= high:
            # the admissible τ for this order: a_k τ^k within range for every k (bounded by k = N)
            raise DesignError(
                "q_tau",
                f"{tau!r} s gives Q's denominator coefficient of s^{k} = {_scientific(c)} (q_order = {order}); "
                f"every coefficient must lie within [{low:g}, {high:g}] so that the closed-loop "
                f"polynomials stay within floating-point range (design.limits.Q_COEFFICIENT_RANGE)",
            )


def check_dob_buildable(pn: TransferFunction, q: TransferFunction) -> None:
    """Raise :class:`DesignError` unless a DOB with nominal model ``pn`` and filter ``q`` can be built.

    The DOB evaluates ``Q/Pn`` on the measured output and ``Q`` on the plant
    input, so ``Q/Pn`` must be proper (``reldeg Q >= reldeg Pn``), ``Q`` strictly
    proper (no algebraic loop through ``u = u_r − d̂``), ``Pn`` minimum phase
    (its zeros become poles of ``Q/Pn``) and ``Q`` stable. Errors name the
    study key that decides each property (``dob.q_relative_degree``,
    ``dob.pn_num``, ``dob.q_den``).
    """
    if pn.relative_degree < 0:
        raise DesignError("dob.pn_num", f"Pn = {pn} must be proper")
    if q.relative_degree < pn.relative_degree:
        raise DesignError(
            "dob.q_relative_degree",
            f"Q = {q} has relative degree {q.relative_degree} but Pn = {pn} has relative degree "
            f"{pn.relative_degree}; Q/Pn must be proper, so Q's relative degree must be at least Pn's",
        )
    if q.relative_degree < 1:
        raise DesignError("dob.q_relative_degree", f"Q = {q} must be strictly proper (relative degree >= 1)")
    zeros = pn.num.roots()
    if zeros.size and np.any(np.real(zeros) >= 0):
        worst = zeros[np.argmax(np.real(zeros))]
        raise DesignError(
            "dob.pn_num",
            f"Pn = {pn} has a zero at {complex(worst):.4g} with Re >= 0; the DOB inverts Pn, "
            "so it must be minimum phase",
        )
    if q.den.degree > 0 and np.any(np.real(q.den.roots()) >= 0):
        raise DesignError("dob.q_den", f"Q = {q} has a pole with Re >= 0; Q must be stable")
