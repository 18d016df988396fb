"""The closed loop of an interval plant in state space, at the corners of its normalized box.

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

Also the diagonal power-of-two balancing of a realization
(:func:`balancing_scale`), which keeps the SDP of :mod:`verify.lyapunov.quadratic`
well conditioned and every mapping back exact. No stability is decided here.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly

from verify.errors import VerifyError

__all__ = ["Matrix", "NormalizedBox", "ClosedLoopVertices", "normalized_box", "closed_loop_vertex_matrices",
           "balancing_scale"]

Matrix = tuple[tuple[Fraction, ...], ...]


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
    >>> from design.plant.interval_plant import IntervalPlant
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
        bounds with :meth:`design.plant.interval_plant.IntervalPlant.from_bounds`.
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
    >>> from design.plant.interval_plant import IntervalPlant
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


def balancing_scale(matrices: Sequence[np.ndarray], *, sweeps: int) -> tuple[int | Fraction, ...]:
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
        Largest number of passes over the rows (``>= 0``). It decides the
        similarity the SDP solver sees, so it can change whether a
        Lyapunov function is found: the study runner passes the schema's
        :data:`reports.study.schema.BALANCING_SWEEPS`.

    Returns
    -------
    tuple of int or Fraction
        The diagonal of ``T``, powers of two.
    """
    if isinstance(sweeps, bool) or not isinstance(sweeps, (int, np.integer)) or sweeps < 0:
        raise VerifyError("sweeps", f"must be an integer >= 0, got {sweeps!r}")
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
