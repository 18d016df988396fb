"""A rigorous enclosure of the digital loop's monodromy over a box of plants, and its contraction proof.

The flow of the digital loop (:mod:`verify.digital.loop`) is affine in the
plant's normalized coefficients ``p = (a_k/a_n, b_k/a_n)``: every entry of
``F`` is a constant plus a constant times one coefficient (the plant's
phase-variable or observable realization; the LPF, the DOB filter and the
controller's discrete law are fixed), and the jump ``J`` does not depend on
``p``. :class:`AffineFlow` holds that decomposition exactly,
``F(p) = F(c) + Σ_k (p_k − c_k) F_k``.

On a box ``p = c + Σ_k t_k r_k e_k``, ``t ∈ [−1, 1]^d``, the monodromy is
``M(t) = J e^{X + Σ t_k Y_k}`` with ``X = h F(c)`` and ``Y_k = h r_k F_k``.
In coordinates ``χ̃ = S χ`` (``S`` invertible, so ``M`` and ``S M S⁻¹`` have
the same eigenvalues), :func:`enclose` computes in ball arithmetic (Arb,
python-flint):

* ``Ã_c ∋ S J e^{X} S⁻¹`` (the centre);
* ``B̃_k``, which contains ``S J ∂_k e^{X + Σ t_j Y_j} S⁻¹`` for *every*
  ``t`` of the box: the derivative is the Fréchet derivative
  ``L(X_t, Y_k)``, the upper-right block of
  ``exp([[X_t, Y_k], [0, X_t]])`` (Van Loan), evaluated with ``X_t``
  replaced by the ball matrix that contains all of them.

By the integral form of the mean-value theorem,
``M(t) − M(0) = ∫_0^1 Σ_k t_k ∂_k M(σ t) dσ ∈ Σ_k t_k B̃_k`` (each ``B̃_k``
is convex), so ``S M(t) S⁻¹ = Ã_c + Σ_k t_k mid(B̃_k) + E`` with
``|E| <= rad(Ã_c) + Σ_k rad(B̃_k)`` entrywise: a first-order model whose
remainder is of second order in the box's width, measured in the
coordinates where the proof is made.

:func:`contraction_failure` proves ``‖S M(p) S⁻¹‖₂ < 1`` for every ``p`` of
the box: for a fixed ``E`` the norm is convex in ``t``, so its maximum over
the box is at a vertex ``t ∈ {−1, 1}^d``, and at each vertex the ball matrix
``A_s = Ã_c + Σ_k s_k B̃_k`` (which holds every ``E``) must satisfy
``I − A_sᵀ A_s ≻ 0``, decided by Gaussian elimination in ball arithmetic
(every pivot's ball positive: :func:`ball_positive_definite`). Then the
quadratic form ``V(χ) = ‖S χ‖²`` decreases at every sample, for every plant
of the box: the digital loop is Schur stable there (``ρ(M) <= ‖S M S⁻¹‖₂``).

Everything that decides is exact or a ball: ``h``, ``F``, ``J``, the box
and ``S`` are rationals (``S``'s entries are binary floats), ``S⁻¹`` is a
ball inverse, and every rounding is inside Arb's radii. Floating point
(:func:`numeric_model`) only proposes ``S`` and chooses where to split.
"""

from __future__ import annotations

import functools
import itertools
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator, Sequence

import numpy as np

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.lyapunov.realization import normalized_box
from verify.robust.observer import DisturbanceObserver
from .loop import DigitalLaw, expm, hybrid_loop

__all__ = ["AffineFlow", "affine_flow", "Enclosure", "enclose", "Contraction", "contraction", "contraction_failure",
           "ball_positive_definite", "numeric_model", "instability_proven", "PRECISION"]

#: Bits of the ball arithmetic (Arb's working precision) of every enclosure and proof.
PRECISION = 128

Matrix = tuple[tuple[Fraction, ...], ...]


def _flint():
    try:
        import flint
    except ImportError as e:  # pragma: no cover - python-flint is a declared dependency
        raise VerifyError("digital", "the digital loop's proof needs python-flint (pip install python-flint)") from e
    return flint


@contextmanager
def _precision(bits: int) -> Iterator:
    """Arb's working precision set to ``bits`` inside the block (and restored after it)."""
    flint = _flint()
    old = flint.ctx.prec
    flint.ctx.prec = bits
    try:
        yield flint
    finally:
        flint.ctx.prec = old


@dataclass(frozen=True, slots=True)
class AffineFlow:
    """The digital loop's flow as an exact affine function of the normalized coefficients.

    Attributes
    ----------
    law : DigitalLaw
    dob : DisturbanceObserver or None
    h : Fraction
        The sample time [s].
    names : tuple of str
        The normalized coefficients, ``"den[1]/den[0]"`` …, ``"num[0]/den[0]"`` …
        (descending indices of the plant's polynomials).
    lower, upper : tuple of Fraction
        The normalized box (:func:`verify.lyapunov.realization.normalized_box`),
        which contains every member of the family.
    centre : tuple of Fraction
        The box's centre ``c``.
    base : Matrix
        ``F(c)``.
    slopes : tuple of Matrix
        ``F_k = ∂F/∂p_k``, exact.
    jump : Matrix
        ``J``, the same for every plant.
    den_count : int
        How many of the coefficients are the denominator's (the rest are the numerator's).
    """

    law: DigitalLaw
    dob: DisturbanceObserver | None
    h: Fraction
    names: tuple[str, ...]
    lower: tuple[Fraction, ...]
    upper: tuple[Fraction, ...]
    centre: tuple[Fraction, ...]
    base: Matrix
    slopes: tuple[Matrix, ...]
    jump: Matrix
    den_count: int

    @property
    def size(self) -> int:
        """Dimension of the loop's state ``χ``."""
        return len(self.jump)

    def plant_at(self, p: Sequence[Fraction]) -> tuple[Poly, Poly]:
        """``(num, den)`` with ``den`` monic: the normalized plant at ``p``."""
        return Poly(list(p[self.den_count:])), Poly([Fraction(1), *p[:self.den_count]])

    def flow_at(self, p: Sequence[Fraction]) -> list[list[Fraction]]:
        """``F(p)`` from the affine decomposition, exact."""
        n = self.size
        F = [list(row) for row in self.base]
        for k, (pk, ck) in enumerate(zip(p, self.centre)):
            d = pk - ck
            if d:
                S = self.slopes[k]
                for i in range(n):
                    for j in range(n):
                        if S[i][j]:
                            F[i][j] += d * S[i][j]
        return F


def _loop_at(law, dob, h, p, den_count, num_degree):
    num, den = Poly(list(p[den_count:])), Poly([Fraction(1), *p[:den_count]])
    return hybrid_loop(law, num, den, h, dob=dob, num_degree=num_degree)


def affine_flow(law: DigitalLaw, plant: IntervalPlant, h: object, *, dob: DisturbanceObserver | None = None
                ) -> AffineFlow:
    """The exact affine decomposition of the digital loop's flow over the plant's normalized box.

    ``F_k`` is the difference of two exact flows a unit step apart; the
    decomposition is then confirmed exactly at a point where every
    coefficient moves by a different amount (a flow that is not affine in
    ``p`` is refused).

    Parameters
    ----------
    law : DigitalLaw
    plant : IntervalPlant
    h : number
        Sample time [s], > 0.
    dob : DisturbanceObserver, optional

    Returns
    -------
    AffineFlow

    Raises
    ------
    VerifyError
        If the jump depends on the plant or the flow is not affine in the coefficients.
    """
    return _affine_flow(law, plant, exact(h, "sample_time"), dob)


@functools.lru_cache(maxsize=32)
def _affine_flow(law: DigitalLaw, plant: IntervalPlant, hq: Fraction, dob: DisturbanceObserver | None) -> AffineFlow:
    """:func:`affine_flow`, built once per law, family, ``h`` and DOB (the falsification, the proof and the
    certificate file all read it; it is exact and immutable)."""
    box = normalized_box(plant)
    lower = tuple(box.den_lower[1:]) + tuple(box.num_lower)
    upper = tuple(box.den_upper[1:]) + tuple(box.num_upper)
    nd = len(box.den_lower) - 1
    num_degree = len(box.num_lower) - 1
    names = tuple(f"den[{i}]/den[0]" for i in range(1, nd + 1)) + tuple(
        f"num[{i}]/den[0]" for i in range(num_degree + 1))
    centre = tuple((a + b) / 2 for a, b in zip(lower, upper))
    base_loop = _loop_at(law, dob, hq, centre, nd, num_degree)
    base = base_loop.F
    n = len(base)
    slopes = []
    for k in range(len(centre)):
        q = list(centre)
        q[k] += 1
        Fk = _loop_at(law, dob, hq, q, nd, num_degree)
        if Fk.J != base_loop.J:
            raise VerifyError("controller", "the digital law's jump depends on the plant in this realization")
        slopes.append(tuple(tuple(Fk.F[i][j] - base[i][j] for j in range(n)) for i in range(n)))
    flow = AffineFlow(law, dob, hq, names, lower, upper, centre, base, tuple(slopes), base_loop.J, nd)
    probe = [c + Fraction(k + 2, k + 3) for k, c in enumerate(centre)]
    if [list(r) for r in _loop_at(law, dob, hq, probe, nd, num_degree).F] != flow.flow_at(probe):
        raise VerifyError("controller", "the digital loop's flow is not affine in the plant's normalized coefficients")
    return flow


def _arb_matrix(flint, rows) -> "object":
    """An Arb matrix of exact rationals (or binary floats), each entry rounded into its ball."""
    def entry(x):
        if isinstance(x, Fraction):
            return flint.arb(flint.fmpq(x.numerator, x.denominator))
        return flint.arb(float(x))
    return flint.arb_mat([[entry(x) for x in row] for row in rows])


#: The flows' exact matrices as python-flint rational matrices (:func:`_rational_flow`), by the flow's identity.
_RATIONAL: dict[int, tuple] = {}


def _rational_flow(flow: AffineFlow, flint) -> tuple:
    """``(F(centre), (F_k, …), J)`` of ``flow`` as ``flint.fmpq_mat`` (exact), converted once per flow."""
    hit = _RATIONAL.get(id(flow))
    if hit is not None and hit[0] is flow:
        return hit[1]
    mat = lambda rows: flint.fmpq_mat([[flint.fmpq(x.numerator, x.denominator) for x in row] for row in rows])
    matrices = (mat(flow.base), tuple(mat(F) for F in flow.slopes), mat(flow.jump))
    if len(_RATIONAL) >= 64:  # the flows themselves are cached by at most 32 (law, family, h, DOB)
        _RATIONAL.clear()
    _RATIONAL[id(flow)] = (flow, matrices)
    return matrices


@dataclass(frozen=True, slots=True)
class Enclosure:
    """The monodromy of a box in coordinates ``S``: ``S M(t) S⁻¹ ∈ centre + Σ t_k slopes[k]`` (balls).

    Attributes
    ----------
    centre : flint.arb_mat
        ``Ã_c``.
    slopes : tuple of flint.arb_mat
        ``B̃_k``, one per coordinate that varies in the box.
    """

    centre: object
    slopes: tuple


def enclose(flow: AffineFlow, lower: Sequence[Fraction], upper: Sequence[Fraction], S: np.ndarray, *,
            precision: int = PRECISION) -> Enclosure:
    """The ball enclosure of the monodromy over the box ``[lower, upper]`` in coordinates ``S``.

    Parameters
    ----------
    flow : AffineFlow
    lower, upper : sequence of Fraction
        A sub-box of the normalized box.
    S : ndarray (n, n)
        Invertible; its float entries are taken exactly.
    precision : int
        Bits of the ball arithmetic.

    Returns
    -------
    Enclosure
    """
    n = flow.size
    c = [(a + b) / 2 for a, b in zip(lower, upper)]
    r = [(b - a) / 2 for a, b in zip(lower, upper)]
    with _precision(precision) as flint:
        q = lambda x: flint.fmpq(x.numerator, x.denominator)
        base, slopes_q, jump = _rational_flow(flow, flint)
        h = q(flow.h)
        X = base  # F(c) = F(centre) + Σ (c_k − centre_k)·F_k, exact (fmpq_mat)
        for k, (ck, mk) in enumerate(zip(c, flow.centre)):
            if ck != mk:
                X = X + q(ck - mk) * slopes_q[k]
        Sa = _arb_matrix(flint, S)
        Si = Sa.inv()
        sim = lambda exact_matrix: Sa * flint.arb_mat(exact_matrix) * Si  # each entry rounded into its ball
        Xt = sim(h * X)
        Ys = [sim((h * q(rk)) * slopes_q[k]) for k, rk in enumerate(r) if rk]
        Jt = sim(jump)
        centre = Jt * Xt.exp()
        unit = flint.arb(0, 1)
        box = Xt
        for Y in Ys:
            box = box + Y * unit
        slopes = []
        for Y in Ys:
            B = flint.arb_mat(2 * n, 2 * n)
            for i in range(n):
                for j in range(n):
                    B[i, j] = box[i, j]
                    B[n + i, n + j] = box[i, j]
                    B[i, n + j] = Y[i, j]
            E = B.exp()
            D = flint.arb_mat([[E[i, n + j] for j in range(n)] for i in range(n)])
            slopes.append(Jt * D)
    return Enclosure(centre, tuple(slopes))


def ball_positive_definite(Q) -> int | None:
    """Whether every symmetric matrix in the ball matrix ``Q`` is positive definite.

    Elimination on wide balls loses everything on an ill-conditioned matrix
    (each small pivot multiplies the radii), so the test is split: with
    ``C`` the exact symmetric part of ``Q``'s midpoints and ``σ`` an upper
    bound of the Frobenius norm of every deviation ``Q' − C`` (the radii plus
    the midpoints' asymmetry), Weyl's inequality gives
    ``λ_min(Q') >= λ_min(C) − σ``; so ``C − σI ≻ 0`` suffices, and it is
    decided by Gaussian elimination on a *point* matrix in ball arithmetic
    (only rounding in the radii; a symmetric matrix is positive definite iff
    all its pivots are positive).

    Parameters
    ----------
    Q : flint.arb_mat (n, n)

    Returns
    -------
    int or None
        None when proven; otherwise the index of the first pivot whose ball is not positive.
    """
    n = Q.nrows()
    mids = [[Q[i, j].mid() for j in range(n)] for i in range(n)]
    square = 0
    A = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            c = (mids[i][j] + mids[j][i]) / 2
            A[i][j] = c
            deviation = Q[i, j].rad() + (mids[i][j] - c).abs_upper()
            square = square + deviation * deviation
    sigma = (square ** 0.5 if n else square)
    sigma = sigma.abs_upper() if hasattr(sigma, "abs_upper") else sigma
    for i in range(n):
        A[i][i] = A[i][i] - sigma
    for k in range(n):
        pivot = A[k][k]
        if not pivot > 0:
            return k
        row_k = A[k]
        for i in range(k + 1, n):
            f = A[i][k] / pivot
            row_i = A[i]
            for j in range(k + 1, n):
                row_i[j] = row_i[j] - f * row_k[j]
    return None


@dataclass(frozen=True, slots=True)
class Contraction:
    """Outcome of :func:`contraction`: the proof's verdict on one box, and figures that guide the search.

    Attributes
    ----------
    failure : str or None
        None when ``‖S M(p) S⁻¹‖₂ < 1`` is proven for every plant of the box.
    gap : float
        ``1 − max_s ‖mid(A_s)‖₂`` over the vertices (floating point, informative).
    remainder : float
        Frobenius norm of the enclosure's total radius (floating point, informative).
    shares : tuple of float
        Frobenius norm of each ``rad(B̃_k)``: how much of the remainder each varying coordinate carries.
    effects : tuple of float
        ``‖mid(B̃_k)‖₂``: each varying coordinate's first-order effect on the monodromy, in the form's norm.
    """

    failure: str | None
    gap: float
    remainder: float
    shares: tuple[float, ...]
    effects: tuple[float, ...]


def _floats(A, part: str) -> np.ndarray:
    return np.array([[float(getattr(A[i, j], part)()) for j in range(A.ncols())] for i in range(A.nrows())])


def contraction(flow: AffineFlow, lower: Sequence[Fraction], upper: Sequence[Fraction], S: np.ndarray, *,
                precision: int = PRECISION) -> Contraction:
    """Prove ``‖S M(p) S⁻¹‖₂ < 1`` for every plant ``p`` of the box, or say where the proof fails.

    Parameters
    ----------
    flow : AffineFlow
    lower, upper : sequence of Fraction
    S : ndarray (n, n)
        The coordinates of the quadratic form ``V(χ) = ‖S χ‖²`` (``P = SᵀS``).
    precision : int

    Returns
    -------
    Contraction
    """
    enc = enclose(flow, lower, upper, S, precision=precision)
    n = flow.size
    centre = _floats(enc.centre, "mid")
    mids = [_floats(B, "mid") for B in enc.slopes]
    rads = [_floats(B, "rad") for B in enc.slopes]
    total = _floats(enc.centre, "rad") + sum(rads, np.zeros((n, n)))
    failure = None
    largest = 0.0
    with _precision(precision) as flint:
        I = flint.arb_mat(n, n)
        for i in range(n):
            I[i, i] = 1
        for signs in itertools.product((-1, 1), repeat=len(enc.slopes)):
            largest = max(largest, float(np.linalg.norm(centre + sum((s * G for s, G in zip(signs, mids)),
                                                                         np.zeros((n, n))), 2)))
            if failure is not None:
                continue
            A = enc.centre
            for s, B in zip(signs, enc.slopes):
                A = A + B if s > 0 else A - B
            k = ball_positive_definite(I - A.transpose() * A)
            if k is not None:
                failure = (f"the contraction test fails at vertex {''.join('+' if s > 0 else '-' for s in signs)} "
                           f"(pivot {k})")
    return Contraction(failure, 1.0 - largest, float(np.linalg.norm(total)),
                       tuple(float(np.linalg.norm(R)) for R in rads), tuple(float(np.linalg.norm(G, 2)) for G in mids))


def contraction_failure(flow: AffineFlow, lower: Sequence[Fraction], upper: Sequence[Fraction], S: np.ndarray, *,
                        precision: int = PRECISION) -> str | None:
    """:func:`contraction`'s verdict alone: None when proven, else where the proof fails.

    Parameters
    ----------
    flow : AffineFlow
    lower, upper : sequence of Fraction
    S : ndarray (n, n)
    precision : int

    Returns
    -------
    str or None
    """
    return contraction(flow, lower, upper, S, precision=precision).failure


def numeric_model(flow: AffineFlow, lower: Sequence[Fraction], upper: Sequence[Fraction], T: np.ndarray
                  ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Floating-point first-order model of the box's monodromy in the diagonal coordinates ``T``.

    Only proposes: ``(M_c, [G_k])`` with ``T M(t) T⁻¹ ≈ M_c + Σ t_k G_k``,
    the Fréchet derivatives at the centre from the exponential of
    ``[[X, Y_k], [0, X]]`` (:func:`verify.digital.loop.expm`).

    Parameters
    ----------
    flow : AffineFlow
    lower, upper : sequence of Fraction
    T : ndarray (n,)
        Positive diagonal scaling.

    Returns
    -------
    (ndarray, list of ndarray)
    """
    h = float(flow.h)
    c = [(a + b) / 2 for a, b in zip(lower, upper)]
    r = [(b - a) / 2 for a, b in zip(lower, upper)]
    scale = lambda A: np.array(A, dtype=float) * T[:, None] / T[None, :]
    X = scale(flow.flow_at(c)) * h
    J = scale(flow.jump)
    Ys = [scale(flow.slopes[k]) * h * float(rk) for k, rk in enumerate(r) if rk]
    if not Ys:
        return J @ expm(X), []
    n = X.shape[0]
    G = []
    E = None
    for Y in Ys:
        block = expm(np.block([[X, Y], [np.zeros_like(X), X]]))
        E = block[:n, :n]
        G.append(J @ block[:n, n:])
    return J @ E, G


def instability_proven(loop, *, precision: int = PRECISION) -> bool:
    """Whether the digital loop of one plant is *proven* unstable: an eigenvalue of ``J·e^{Fh}`` off the unit disc.

    The monodromy is evaluated in ball arithmetic from the loop's exact
    ``F``, ``J`` and ``h``, and its eigenvalues are enclosed by Arb's
    certified eigenvalue solver (which isolates simple eigenvalues, and
    returns indeterminate enclosures when it cannot); the loop is proven
    unstable when some enclosure lies entirely outside the unit circle.

    Parameters
    ----------
    loop : verify.digital.loop.HybridLoop
    precision : int

    Returns
    -------
    bool
        False when instability is not proven (the loop may still be unstable).
    """
    with _precision(precision) as flint:
        F = _arb_matrix(flint, loop.F)
        J = _arb_matrix(flint, loop.J)
        h = flint.arb(flint.fmpq(loop.h.numerator, loop.h.denominator))
        M = J * (F * h).exp()
        eigenvalues = flint.acb_mat(M).eig(nonstop=True)
        return any(abs(z) > 1 for z in eigenvalues)
