"""Kharitonov's theorem: robust stability of an interval polynomial.

The family ``{ a_n s^n + … + a_0 : a_i ∈ [l_i, u_i] }`` with independent
coefficients and a leading interval excluding 0 is Hurwitz for every member
if and only if its four Kharitonov polynomials K1…K4 are Hurwitz
(Kharitonov, 1978; Bhattacharyya, Chapellat & Keel, *Robust Control: The
Parametric Approach*, 1995, Thm. 5.1). The test is necessary and sufficient,
so the verdict is never "not certified": either every Kharitonov polynomial
passes the exact Routh test (:data:`Verdict.CERTIFIED`), or a failing one —
itself a member of the box — is a counterexample
(:data:`Verdict.COUNTEREXAMPLE`).

The theorem is about the polynomial family alone; it does **not** certify a
closed loop built from an interval plant; that needs the generalized
Kharitonov theorem and its segment polynomials.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from design.plant.interval import IntervalPoly
from design.plant.polynomial import Poly, exact, exact_tuple

from verify.errors import VerifyError
from verify.verdict import Verdict
from .roots import max_real_root
from .routh import is_hurwitz

__all__ = ["Counterexample", "KharitonovResult", "interval_hurwitz"]


@dataclass(frozen=True, slots=True)
class Counterexample:
    """A member of a family with a root in the closed right half-plane (exact).

    One type for every counterexample of :mod:`verify`: a Kharitonov
    polynomial (:func:`interval_hurwitz`: ``coeffs`` only), or a plant of an
    interval box whose closed loop fails (:mod:`verify.robust.segments`,
    :mod:`verify.robust.falsify`, :mod:`verify.certify`: ``num``, ``den`` and, from a
    segment, its label and ``λ``).

    Attributes
    ----------
    coeffs : tuple of Fraction
        The failing polynomial, exact, descending powers of s: the member
        itself, or the closed-loop polynomial ``δ = F1·den + F2·num`` of the
        plant member (not shifted by a margin).
    root : complex
        A root of ``coeffs`` with ``Re >= 0`` (``Re >= −margin`` with a margin;
        from :func:`verify.robust.roots.max_real_root`, exactly ``complex(0, ω)`` for
        a root on the imaginary axis).
    source : str
        Where the member comes from, e.g. ``"K4"``, ``"vertex N:K1/D:K2"``,
        ``"segment D:K1-K3 / N:K2"``.
    num, den : tuple of Fraction or None
        The plant member inside the box (descending powers of s); None for a
        polynomial family.
    segment : str or None
        Label of the generalized Kharitonov segment or box edge it lies on.
    lam : Fraction or None
        Its position ``λ ∈ [0, 1]`` on that segment.

    Examples
    --------
    >>> cx = Counterexample((1, 0, 1), complex(0, 1), "K1")
    >>> cx.coeffs, cx.num is None
    ((Fraction(1, 1), Fraction(0, 1), Fraction(1, 1)), True)
    """

    coeffs: tuple[Fraction, ...]
    root: complex
    source: str = ""
    num: tuple[Fraction, ...] | None = None
    den: tuple[Fraction, ...] | None = None
    segment: str | None = None
    lam: Fraction | None = None

    def __post_init__(self) -> None:
        exact_or_none = lambda v, f: None if v is None else exact_tuple(v, f)
        object.__setattr__(self, "coeffs", exact_tuple(self.coeffs, "counterexample.coeffs"))
        object.__setattr__(self, "root", complex(self.root))
        object.__setattr__(self, "num", exact_or_none(self.num, "counterexample.num"))
        object.__setattr__(self, "den", exact_or_none(self.den, "counterexample.den"))
        if (self.num is None) != (self.den is None):
            raise VerifyError("counterexample", "give both num and den of the plant member, or neither")
        if self.lam is not None:
            lam = exact(self.lam, "counterexample.lam")
            if not 0 <= lam <= 1:
                raise VerifyError("counterexample.lam", f"is {lam}; a segment position must be in [0, 1]")
            object.__setattr__(self, "lam", lam)


@dataclass(frozen=True, slots=True)
class KharitonovResult:
    """Outcome of :func:`interval_hurwitz`.

    Attributes
    ----------
    family : IntervalPoly
        The family tested.
    verdict : Verdict
        ``CERTIFIED`` or ``COUNTEREXAMPLE``.
    polynomials : dict of str to Poly
        The Kharitonov polynomials ``"K1"`` … ``"K4"``.
    verdicts : dict of str to bool
        Exact Routh verdict of each Kharitonov polynomial.
    counterexample : Counterexample or None
        The first failing Kharitonov polynomial (in the order K1…K4) and one
        of its roots with ``Re >= 0``; None when certified.
    certified : bool
        True iff all four Kharitonov polynomials are Hurwitz (derived from
        ``verdict``).
    """

    family: IntervalPoly
    verdict: Verdict
    polynomials: dict[str, Poly]
    verdicts: dict[str, bool]
    counterexample: Counterexample | None

    @property
    def certified(self) -> bool:
        """True iff every member of the family is Hurwitz."""
        return self.verdict.is_certified


def interval_hurwitz(
    lower: IntervalPoly | Sequence[object],
    upper: Sequence[object] | None = None,
    *,
    field: str = "bounds",
) -> KharitonovResult:
    """Decide whether every member of an interval polynomial is Hurwitz.

    Parameters
    ----------
    lower : IntervalPoly or sequence of numbers
        The family, or its lower bounds in descending powers of s.
    upper : sequence of numbers, optional
        Upper bounds, same length; required with bounds, not allowed with an
        :class:`~design.plant.interval.IntervalPoly`.
    field : str
        Name of the family in error messages (e.g. ``"den_bounds"``).

    Returns
    -------
    KharitonovResult

    Raises
    ------
    design.errors.IntervalError
        For inconsistent bounds (lower > upper, lengths differ, leading
        interval containing 0 — also for an IntervalPoly built with
        ``leading_may_vanish=True``: the theorem needs a constant degree),
        naming the coefficient index and bounds.
    design.errors.InvalidCoefficientError
        If bounds are not 1-d sequences of finite numbers (naming the argument).
    VerifyError
        If ``lower`` is None, or ``upper`` is missing with bounds or given with a family.

    Examples
    --------
    >>> result = interval_hurwitz([1, 7.2, 20.8, 19.2], [1, 10.8, 31.2, 28.8])
    >>> result.certified, result.verdict
    (True, <Verdict.CERTIFIED: 'certified'>)
    >>> interval_hurwitz([1, 1, 2, 1], [1, 2, 5, 4]).counterexample.source
    'K4'
    """
    if isinstance(lower, IntervalPoly):
        if upper is not None:
            raise VerifyError("upper", "must be omitted when an IntervalPoly is given")
        family = lower
        # Kharitonov's theorem needs every member to have the same degree
        family.require_degree_invariant(field)
    else:
        if lower is None:
            raise VerifyError(
                "lower", "is required: give an IntervalPoly, or lower and upper bounds "
                "(1-d sequences of numbers, descending powers of s)")
        if upper is None:
            raise VerifyError(
                "upper", "is required when lower bounds are given (a 1-d sequence of numbers, "
                "descending powers of s, as long as lower)")
        family = IntervalPoly(lower, upper, field)
    polynomials = family.kharitonov()
    verdicts = {name: is_hurwitz(poly, f"{field}.{name}") for name, poly in polynomials.items()}
    failing = [name for name, ok in verdicts.items() if not ok]
    if not failing:
        return KharitonovResult(family, Verdict.CERTIFIED, polynomials, verdicts, None)
    name = failing[0]
    poly = polynomials[name]
    witness = Counterexample(poly.coeffs, max_real_root(poly, f"{field}.{name}"), name)
    return KharitonovResult(family, Verdict.COUNTEREXAMPLE, polynomials, verdicts, witness)
