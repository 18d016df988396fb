"""The segment lemma: exact decision of whether a segment of polynomials is Hurwitz.

**Segment lemma** (Bhattacharyya, Chapellat & Keel, *Robust Control: The
Parametric Approach*, 1995, Ch. 2, "the Segment Lemma"; Chapellat &
Bhattacharyya 1989). Write ``p(jω) = e(ω²) + j·ω·o(ω²)``. A segment
``(1 − λ)·p0 + λ·p1``, ``λ ∈ [0, 1]``, with Hurwitz endpoints and constant
degree is Hurwitz iff no ``x = ω² > 0`` and ``λ ∈ [0, 1]`` make both parts
vanish. Both vanish for some ``λ`` at ``x`` iff ``h = e0·o1 − e1·o0`` is zero
at ``x`` and the vectors ``(e0, o0)``, ``(e1, o1)`` — both nonzero because the
endpoints are Hurwitz — point in opposite directions: ``e0·e1 <= 0`` and
``o0·o1 <= 0``.

The common case, no crossing, is proven first in ball arithmetic
(python-flint): Arb isolates every root of ``h`` (the integer polynomial
``h`` times its denominator) in disjoint balls, the real ones with an exactly
zero imaginary part, and at each real root ``x > 0`` one of the products
``e0·e1`` or ``o0·o1``, evaluated over the root's ball, must be certainly
positive. Whatever that cannot show — a possible crossing, a ball that
straddles 0 — is decided exactly: the positive real roots of ``h`` isolated
over ℚ (sympy), the signs of ``e0, e1, o0, o1`` at each root decided exactly
(exact zero via a gcd; otherwise refining the isolating interval until the
polynomial has no root in it). "Hurwitz" is never answered when a step is
not proven (``hurwitz`` is then None).

Which segments to decide, and what their stability proves for a family, is
:mod:`verify.robust.segments`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import functools
from typing import TYPE_CHECKING

import numpy as np

from design.plant.polynomial import Poly

from verify.errors import VerifyError
from .routh import is_hurwitz

__all__ = ["SegmentDecision", "segment_hurwitz", "no_crossing_in_balls"]


if TYPE_CHECKING:  # pragma: no cover
    import sympy


@functools.lru_cache(maxsize=1)
def _sympy() -> tuple:
    """``(sympy, QQ, x)``, imported on the first exact decision: a segment proven in balls needs none."""
    import sympy
    from sympy.polys.domains import QQ

    return sympy, QQ, sympy.Symbol("x")


@dataclass(frozen=True, slots=True)
class SegmentDecision:
    """Exact outcome of :func:`segment_hurwitz`.

    Attributes
    ----------
    hurwitz : bool or None
        True: every member Hurwitz (proven). False: some member is not.
        None: undecided (never reported as certified).
    reason : str
    crossing : (float, float) or None
        ``(ω, λ)`` of an imaginary-axis crossing (rounded, informative).
    unstable_lambda : Fraction or None
        A rational ``λ ∈ [0, 1]`` whose member fails the exact Routh test.
    """

    hurwitz: bool | None
    reason: str
    crossing: tuple[float, float] | None = None
    unstable_lambda: Fraction | None = None


def _qq(values) -> list:
    _, QQ, _ = _sympy()
    return [QQ(v.numerator, v.denominator) for v in values]


def _parts(p: Poly) -> tuple[list[Fraction], list[Fraction]]:
    """The ascending coefficients of ``e`` and ``o`` in ``p(jω) = e(ω²) + j·ω·o(ω²)``."""
    asc = p.ascending()
    return ([(-1) ** (k // 2) * asc[k] for k in range(0, len(asc), 2)],
            [(-1) ** (k // 2) * asc[k] for k in range(1, len(asc), 2)])


def _even_odd(p: Poly) -> tuple[sympy.Poly, sympy.Poly]:
    """``e`` and ``o`` (:func:`_parts`) as sympy polynomials in ``x = ω²``."""
    sympy, QQ, _X = _sympy()
    to_poly = lambda c: sympy.Poly.from_list(_qq(c[::-1]) if c else [QQ(0)], _X, domain=QQ)
    return tuple(to_poly(c) for c in _parts(p))


def _flint_even_odd(p: Poly, flint) -> tuple:
    """``e`` and ``o`` (:func:`_parts`) as python-flint rational polynomials in ``x = ω²``."""
    return tuple(flint.fmpq_poly([flint.fmpq(v.numerator, v.denominator) for v in c]) for c in _parts(p))


def no_crossing_in_balls(p0: Poly, p1: Poly) -> bool:
    """True when ball arithmetic proves that no member of the segment has a root on the imaginary axis ``s = jω``,
    ``ω > 0``; False when it cannot tell (a crossing, or a ball too wide), for the exact decision to settle.

    Arb's complex root isolation (``arb_fmpz_poly_complex_roots``, through
    python-flint's ``fmpz_poly.complex_roots``) encloses every root of ``h =
    e0·o1 − e1·o0`` in disjoint balls, the real roots with an exactly zero
    imaginary part; at each real root ``x > 0`` the segment's two vectors
    ``(e0, o0)``, ``(e1, o1)`` are not opposite when ``e0·e1`` or ``o0·o1``
    over the root's ball is certainly positive. Rounding only widens a ball,
    so True is proven; the endpoints' stability is not checked here.

    Parameters
    ----------
    p0, p1 : Poly
        The segment's endpoints.

    Returns
    -------
    bool

    Examples
    --------
    >>> no_crossing_in_balls(Poly([1, 2, 3, 1]), Poly([1, 2, 3, 5]))
    True
    >>> no_crossing_in_balls(Poly([1, 8, 5, 5, 1]), Poly([1, 1, 7, 4, 11]))  # it crosses
    False
    """
    import flint

    e0, o0 = _flint_even_odd(p0, flint)
    e1, o1 = _flint_even_odd(p1, flint)
    h = e0 * o1 - e1 * o0
    if h.is_zero():
        return False
    pairs = tuple((flint.arb_poly(a), flint.arb_poly(b)) for a, b in ((e0, e1), (o0, o1)))
    for root, _multiplicity in h.numer().complex_roots():
        if not root.imag.is_zero():
            continue  # not real: Arb sets a real root's imaginary part to exactly zero
        x = root.real
        if x.is_zero() or x < 0:
            continue  # ω² = x must be positive
        if not x > 0:
            return False  # a ball around 0
        if not any(a(x) * b(x) > 0 for a, b in pairs):
            return False
    return True


def _sgn(value) -> int:
    sympy, _, _ = _sympy()
    value = sympy.Rational(value)
    return 1 if value.is_positive else -1 if value.is_negative else 0


def _sign_at_root(f: sympy.Poly, a, b, q: sympy.Poly) -> int:
    """Exact sign of ``q`` at the unique root of square-free ``f`` in ``[a, b]``."""
    sympy, _, _ = _sympy()
    if q.is_zero:
        return 0
    if a == b:
        return _sgn(q.eval(a))
    common = sympy.gcd(f, q)
    if common.degree() > 0 and common.count_roots(a, b) > 0:
        return 0
    for _ in range(400):
        if q.count_roots(a, b) == 0:
            return _sgn(q.eval((a + b) / 2))
        a, b = f.refine_root(a, b, eps=(b - a) / 16)
        if a == b:
            return _sgn(q.eval(a))
    raise ArithmeticError("could not separate a root of q from a root of f")  # pragma: no cover


def _lambda_candidates(f: sympy.Poly, a, b, e0, e1, o0, o1) -> tuple[float, list[Fraction]]:
    """``ω`` of the crossing and rationals near ``λ* = e0/(e0 − e1)`` (or ``o0/(o0 − o1)``).

    Larger offsets come first, so that a found member has its root clearly
    inside the right half-plane; any candidate is re-checked by exact Routh.
    """
    sympy, _, _ = _sympy()
    if a != b:
        a, b = f.refine_root(a, b, eps=sympy.Rational(1, 10**40) * max(1, abs(b)))
    x = (a + b) / 2
    E0, E1, O0, O1 = (sympy.Rational(q.eval(x)) for q in (e0, e1, o0, o1))
    if E0 == E1 and O0 == O1:
        centre = Fraction(1, 2)
    else:
        lam = E0 / (E0 - E1) if abs(E0 - E1) >= abs(O0 - O1) else O0 / (O0 - O1)
        centre = Fraction(int(lam.p), int(lam.q))
    out = []
    for k in range(2, 130, 2):
        step = Fraction(1, 2**k)
        out += [centre.limit_denominator(2**k), (centre - step).limit_denominator(2**(k + 4)),
                (centre + step).limit_denominator(2**(k + 4))]
    out.append(centre)
    return float(np.sqrt(float(x))), [c for c in out if 0 <= c <= 1]


def segment_hurwitz(p0: Poly, p1: Poly) -> SegmentDecision:
    """Decide exactly whether every ``(1 − λ)·p0 + λ·p1``, ``λ ∈ [0, 1]``, is Hurwitz.

    Parameters
    ----------
    p0, p1 : Poly or sequence of numbers
        Endpoints, descending powers of s. The caller guarantees that every
        member has the same degree (degree invariance); it is checked again
        (same degree and leading sign at both ends, otherwise undecided).

    Returns
    -------
    SegmentDecision

    Examples
    --------
    >>> segment_hurwitz(Poly([1, 2, 3, 1]), Poly([1, 2, 3, 5])).hurwitz
    True
    >>> d = segment_hurwitz(Poly([1, 8, 5, 5, 1]), Poly([1, 1, 7, 4, 11]))
    >>> d.hurwitz, 0 < d.unstable_lambda < 1
    (False, True)
    """
    p0 = p0 if isinstance(p0, Poly) else Poly(p0, "p0")
    p1 = p1 if isinstance(p1, Poly) else Poly(p1, "p1")
    if p0.is_zero or p1.is_zero:
        raise VerifyError("p0" if p0.is_zero else "p1", "is the zero polynomial; stability is undefined for it")
    if p0.degree != p1.degree or p0.leading * p1.leading <= 0:
        return SegmentDecision(None, "endpoints differ in degree or leading sign; degree may drop")
    if not is_hurwitz(p0):
        return SegmentDecision(False, "endpoint λ=0 not Hurwitz (exact Routh)", None, Fraction(0))
    if not is_hurwitz(p1):
        return SegmentDecision(False, "endpoint λ=1 not Hurwitz (exact Routh)", None, Fraction(1))
    if p0 == p1:
        return SegmentDecision(True, "a single Hurwitz polynomial (exact Routh)")
    # constant leading sign along the segment (convex combination of equal signs): degree constant
    if p0.coeffs[-1] * p1.coeffs[-1] <= 0:  # pragma: no cover - excluded by Hurwitz endpoints
        return SegmentDecision(None, "constant terms of opposite sign")
    if no_crossing_in_balls(p0, p1):
        return SegmentDecision(True, "Hurwitz endpoints, no imaginary-axis crossing (segment lemma, proven in ball "
                                     "arithmetic)")
    return _exact(p0, p1)


def _exact(p0: Poly, p1: Poly) -> SegmentDecision:
    """The segment lemma decided over ℚ (sympy) for Hurwitz endpoints of one degree and leading sign."""
    sympy, QQ, _X = _sympy()
    e0, o0 = _even_odd(p0)
    e1, o1 = _even_odd(p1)
    h = e0 * o1 - e1 * o0
    if h.is_zero:
        # (e1, o1) = c(ω)·(e0, o0) with c continuous, nonzero, and c(0) = p1(0)/p0(0) > 0
        return SegmentDecision(True, "e0·o1 − e1·o0 ≡ 0: the endpoints' values are positively proportional")
    _, factors = h.sqf_list()
    touching = None
    for f, _mult in factors:
        while f.degree() > 0 and f.eval(0) == 0:
            f = sympy.Poly(sympy.quo(f, sympy.Poly(_X, _X, domain=QQ)), _X, domain=QQ)
        if f.degree() <= 0:
            continue
        for (a, b), _k in f.intervals(inf=0):
            if b <= 0:
                continue
            if a < 0:
                a = QQ(0)
            # a crossing needs both sign changes: the odd parts' signs are not computed when the even parts' agree
            crossing = _sign_at_root(f, a, b, e0) * _sign_at_root(f, a, b, e1) <= 0 and \
                _sign_at_root(f, a, b, o0) * _sign_at_root(f, a, b, o1) <= 0
            if crossing:
                omega, candidates = _lambda_candidates(f, a, b, e0, e1, o0, o1)
                for lam in candidates:
                    member = p0 * (1 - lam) + p1 * lam
                    if not is_hurwitz(member):
                        return SegmentDecision(False, f"imaginary-axis crossing at ω ≈ {omega:.6g}",
                                               (omega, float(lam)), lam)
                touching = touching or SegmentDecision(
                    None, f"a member touches the imaginary axis at ω ≈ {omega:.6g} but no rational "
                    "member with a root Re >= 0 was found (tangential crossing)", (omega, float("nan")))
    if touching is not None:
        return touching  # never certify a segment with a member on the imaginary axis
    return SegmentDecision(True, "Hurwitz endpoints, no imaginary-axis crossing (segment lemma, exact)")


# --------------------------------------------------------------------------- family
