"""The stability radius of a closed loop over its interval box, by zero exclusion.

Scale the plant's coefficient box about its centre by ``ρ >= 0``: every
interval ``[c − r, c + r]`` becomes ``[c − ρr, c + ρr]`` (fixed coefficients
stay fixed; ``F1``, ``F2`` — the controller and a DOB's nominal model — do
not change). The *stability radius* is

    ``ρ* = sup{ρ : every member of the ρ-box gives a Hurwitz δ = F1·D + F2·N}``,

``ρ = 1`` being the declared box; for a relative box ``c·(1 ± Y)`` the loop
tolerates ``±ρ*·Y``.

**Value set.** At ``s = jω`` the members' values form the zonotope
``δc(jω) + ρ·Σ t_i g_i(ω)``, and 0 lies in it iff ``ρ >= ρ(ω)``, its gauge
(:mod:`verify.robust.value_set`, where the formulas and degenerate cases
are; :func:`zero_exclusion` and :func:`value_set_distance` are re-exported
here).

**Zero exclusion** (Barmish 1994, ch. 7; Bhattacharyya, Chapellat & Keel
1995, §1.3): a family of constant degree with
one Hurwitz member is robustly stable iff its value set excludes 0 at every
``ω >= 0``. Hence

    ``ρ* = min(ρ_lead, inf_{ω >= 0} ρ(ω))``, or 0 if the centre is not Hurwitz,

with ``ρ_lead`` the scaling at which δ's leading coefficient interval first
reaches 0 (the degree drops; beyond it members of both leading signs exist),
capped by the scaling at which the denominator's leading interval reaches 0
(an :class:`~design.plant.interval_plant.IntervalPlant` keeps its order).

**Numerics, and what is proven.** The infimum over ``ω`` is searched on a
dense logarithmic grid (120 points per decade from 10⁻³ times the smallest
to 10³ times the largest root modulus of ``δc`` and the generators; ``ω = 0``
and ``ω → ∞`` analytically: ``ρ(0)`` and ``ρ_lead``; ``ρ`` is lower
semicontinuous, so these bound the limits from below). Every local minimum
of the grid below those two and within 25 % of the grid's smallest value
is refined (bounded Brent on ``log ω``, the 16 lowest; a plateau by its
ends); where the value set is collinear at every ``ω`` (one uncertain
coefficient, or generators of one phase), the crossings of its line are
found by Brent's root finder. That value is floating point and could miss a
dip narrower than the grid. Two exact claims make it sound:

- *upper*: the zonotope point touching 0 at ``ω*`` fixes ``t`` (signs from
  the touching edge, the edge's own ``t`` from the linear equation along
  it); the member with these ``t`` in the ``ρ*·(1 + 10⁻³)`` box is shown not
  Hurwitz by exact Routh in rational arithmetic — a refutation (for a degree
  drop: the member whose leading coefficient changes sign);
- *lower* (``certify=True``): the ``ρ*·(1 − 10⁻³)`` box, built with exact
  rational bounds, is certified by the 32 generalized Kharitonov segments
  (:func:`verify.robust.segments.decide_segments`, exact segment lemma).

Both scalings are rounded outward to 9 significant decimal digits, so the
boxes the exact tests see are the ones reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from design.errors import DobsmcError
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.verdict import Verdict
from .closed_loop import ClosedLoop, closed_loop
from .routh import is_hurwitz
from .roots import max_real_root
from .segments import decide_segments
from .value_set import ValueSet, value_set, value_set_distance, zero_exclusion

__all__ = ["StabilityRadius", "stability_radius", "zero_exclusion", "value_set_distance", "scaled_plant",
           "relative_tolerance", "REFUTE_STEP", "CERTIFY_STEP"]   # zero_exclusion, value_set_distance: .value_set

#: Relative step above ρ* at which the exact unstable member is sought.
REFUTE_STEP = 1e-3
#: Relative step below ρ* at which the box is certified exactly.
CERTIFY_STEP = 1e-3

_GRID_PER_DECADE = 120
_TIE = 1e-9            # relative: a grid value this close to ρ(0) or ρ_lead is the analytic one
_REFINE_BAND = 1.25    # refine the grid's local minima up to this factor above its smallest value
_MAX_REFINED = 16


@dataclass(frozen=True, slots=True)
class StabilityRadius:
    """How far the plant box can be scaled about its centre before the loop loses stability.

    Attributes
    ----------
    value : float
        ``ρ*``, the box scaling about its centre (1 = the declared box;
        ``math.inf`` if no scaling destabilizes the loop). Floating point.
    lower : float
        A scaling proven robustly stable by an exact certificate when
        ``certified_lower``; otherwise the locus value itself.
    upper : float
        A scaling refuted by an exact unstable member (``math.inf`` if none).
    certified_lower : bool
        Whether ``lower`` carries an exact certificate.
    num, den : tuple of float
        The destabilizing plant at ``ρ*`` (descending powers of s): a member of
        the ``ρ*``-box whose ``δ`` vanishes at ``jω*`` (or whose leading
        coefficient vanishes); ``()`` if none.
    frequency : float
        ``ω*`` [rad/s] where the value set reaches 0: ``0.0`` for a real root,
        ``math.inf`` for a degree drop; for an unstable centre, the ``|Im|`` of
        its rightmost root.
    reason : str
        One sentence: how it was found and proven.
    """

    value: float
    lower: float
    upper: float
    certified_lower: bool
    num: tuple[float, ...]
    den: tuple[float, ...]
    frequency: float
    reason: str


def relative_tolerance(plant: IntervalPlant) -> Fraction | None:
    """The common relative tolerance ``Y`` of a box ``c·(1 ± Y)``, or None if it is not one.

    Parameters
    ----------
    plant : IntervalPlant

    Returns
    -------
    Fraction or None
        ``r/|c|``, the same for every uncertain coefficient (fixed ones are
        ignored); None if the coefficients differ, one has centre 0, or none
        is uncertain.

    Examples
    --------
    >>> relative_tolerance(IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2))
    Fraction(1, 5)
    """
    ratios = set()
    for fam in (plant.num, plant.den):
        for lo, hi in zip(fam.lower, fam.upper):
            if lo == hi:
                continue
            c = (lo + hi) / 2
            if c == 0:
                return None
            ratios.add((hi - lo) / 2 / abs(c))
    return ratios.pop() if len(ratios) == 1 else None


def scaled_plant(plant: IntervalPlant, rho: object) -> IntervalPlant:
    """The box scaled about its centre by ``ρ``, with exact rational bounds.

    Parameters
    ----------
    plant : IntervalPlant
    rho : number
        ``ρ >= 0`` (read exactly, :func:`design.plant.polynomial.exact`).

    Returns
    -------
    IntervalPlant
        Bounds ``c ± ρ·r`` for every coefficient ``[c − r, c + r]``.

    Raises
    ------
    design.errors.IntervalError
        If the scaled denominator's leading interval contains 0.

    Examples
    --------
    >>> scaled_plant(IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2), "1/2").num.lower
    (Fraction(108, 5),)
    """
    rho_ = exact(rho, "rho")
    if rho_ < 0:
        raise VerifyError("rho", f"must be >= 0, got {rho!r}")

    def bounds(fam):
        out = []
        for lo, hi in zip(fam.lower, fam.upper):
            c, r = (lo + hi) / 2, (hi - lo) / 2
            out.append([c - rho_ * r, c + rho_ * r])
        return out

    return IntervalPlant.from_bounds(bounds(plant.num), bounds(plant.den))


def _round(x: float, up: bool) -> Fraction:
    """``x`` rounded outward (up or down) to 9 significant decimal digits, exact."""
    if x == 0:
        return Fraction(0)
    e = 8 - math.floor(math.log10(abs(x)))
    q = Fraction(10) ** e
    v = Fraction(x) * q
    return Fraction(math.ceil(v) if up else math.floor(v)) / q


def _member(loop: ClosedLoop, box: ValueSet, t: np.ndarray, rho: Fraction) -> tuple[Poly, Poly]:
    """The plant ``c + ρ·t·r`` (exact: ``t`` read through its float's decimal, clipped to [−1, 1])."""
    num = list(loop.plant.num.centre().coeffs)
    num = [Fraction(0)] * (loop.plant.num.degree + 1 - len(num)) + num
    den = list(loop.plant.den.centre().coeffs)
    for (name, i), c, r, ti in zip(box.where, box.centre, box.radius, t):
        tf = min(Fraction(1), max(Fraction(-1), exact(float(ti), "t")))
        (num if name == "num" else den)[i] = c + rho * tf * r
    return Poly(num), Poly(den)


def _member_float(loop: ClosedLoop, box: ValueSet, t: np.ndarray, rho: float) -> tuple[tuple[float, ...], ...]:
    """The plant ``c + ρ·t·r`` in floats (the reported destabilizing plant), ``(num, den)``."""
    num = [float((a + b) / 2) for a, b in zip(loop.plant.num.lower, loop.plant.num.upper)]
    den = [float((a + b) / 2) for a, b in zip(loop.plant.den.lower, loop.plant.den.upper)]
    for (name, i), c, r, ti in zip(box.where, box.centre, box.radius, t):
        (num if name == "num" else den)[i] = float(c) + rho * float(np.clip(ti, -1, 1)) * float(r)
    return tuple(num), tuple(den)


def _locus_minimum(box: ValueSet, ceiling: float) -> tuple[float, float]:
    """``(min ρ(ω), ω*)`` over ``ω ∈ [0, ∞)``: ω = 0, a dense log grid, refined local minima, and the
    crossings of a collinear value set's line. Values within a relative ``10⁻⁹`` of ``ceiling`` (the
    degree-drop scaling) or of ``ρ(0)`` count as ties and keep the analytic candidate."""
    polys = [box.delta_centre] + [g for g in box.generators if np.any(g)]
    mags = []
    for p in polys:
        nz = np.flatnonzero(p)
        if nz.size and nz[-1] > nz[0]:
            trimmed = p[nz[0]:nz[-1] + 1]
            r = np.abs(np.roots(trimmed[::-1]))
            mags.extend(r[r > 0])
    lo = 1e-3 * min(mags) if mags else 1e-3
    hi = 1e3 * max(mags) if mags else 1e3
    decades = max(1.0, math.log10(hi / lo))
    grid = np.logspace(math.log10(lo), math.log10(hi), int(decades * _GRID_PER_DECADE) + 1)
    dc, G = box.evaluate(grid)
    rho = box.gauge(grid)
    best_rho = float(box.gauge(np.array([0.0]))[0])
    best_w = 0.0
    tie = (1 - _TIE) * min(best_rho, ceiling)

    def at(logw: np.ndarray) -> np.ndarray:
        v = box.gauge(np.exp(logw))
        return np.where(np.isfinite(v), v, 1e300)

    finite = np.isfinite(rho)
    if finite.any():
        left = np.concatenate([[np.inf], rho[:-1]])
        right = np.concatenate([rho[1:], [np.inf]])
        # local minima below the analytic candidates; of a plateau, its ends only
        minima = np.flatnonzero(finite & (rho <= left) & (rho <= right) & ((rho < left) | (rho < right))
                                & (rho < tie) & (rho <= _REFINE_BAND * np.min(rho)))
        minima = minima[np.argsort(rho[minima])][:_MAX_REFINED]
        logs = np.log(grid)
        lows, highs = logs[np.maximum(minima - 1, 0)], logs[np.minimum(minima + 1, grid.size - 1)]
        zoom_x, zoom_v = _zoom(at, lows, highs)
        for i, x, fx in zip(minima, zoom_x, zoom_v):
            for v, w in ((float(rho[i]), float(grid[i])), (float(fx), float(math.exp(x)))):
                if v < min(best_rho, tie):
                    best_rho, best_w = v, w
    # a collinear value set: 0 enters only where −δc crosses its line
    absG = np.abs(G)
    if absG.size:
        j0 = int(np.argmax(absG.max(axis=1)))
        perp = (np.conj(G[j0]) * dc).imag
        scale = np.abs(G[j0]) * np.abs(dc)
        usable = scale > 0
        s = np.sign(perp)
        change = np.flatnonzero(usable[:-1] & usable[1:] & (s[:-1] * s[1:] < 0) & ~finite[:-1] & ~finite[1:])

        def perp_at(w: np.ndarray) -> np.ndarray:
            d, g = box.evaluate(w)
            return (np.conj(g[j0]) * d).imag

        for w in _bisect(perp_at, grid[change], grid[change + 1]):
            d, g = box.evaluate(np.array([w]))
            u = g[j0, 0] / abs(g[j0, 0])
            half = float(np.abs((np.conj(u) * g[:, 0]).real).sum())
            if half > 0:
                v = abs(float((np.conj(u) * d[0]).real)) / half
                if v < min(best_rho, tie):
                    best_rho, best_w = v, float(w)
    return best_rho, best_w


def _zoom(f, lows: np.ndarray, highs: np.ndarray, *, rounds: int = 10, points: int = 17
          ) -> tuple[np.ndarray, np.ndarray]:
    """Local minima of ``f`` (vectorized over its argument) in each ``[low, high]`` at once: ``points``
    evaluations per interval and round, each round narrowing the interval to the best point's neighbours
    (width ÷ 8 per round: 2·8⁻¹⁰ of the first width after 10 rounds). Returns ``(x, f(x))`` per interval."""
    lows, highs = np.asarray(lows, dtype=float), np.asarray(highs, dtype=float)
    if lows.size == 0:
        return lows, lows
    rows = np.arange(lows.size)
    frac = np.linspace(0.0, 1.0, points)
    a, b = lows.copy(), highs.copy()
    for _ in range(rounds):
        x = a[:, None] + (b - a)[:, None] * frac
        k = np.argmin(f(x.ravel()).reshape(x.shape), axis=1)
        step = (b - a) / (points - 1)
        best = x[rows, k]
        a, b = np.maximum(best - step, lows), np.minimum(best + step, highs)
    x = a[:, None] + (b - a)[:, None] * frac
    v = f(x.ravel()).reshape(x.shape)
    k = np.argmin(v, axis=1)
    return x[rows, k], v[rows, k]


def _bisect(f, lows: np.ndarray, highs: np.ndarray, *, iterations: int = 60) -> np.ndarray:
    """Sign changes of ``f`` (vectorized) in each ``[low, high]`` with ``f(low)·f(high) < 0``, by bisection:
    ``2⁻⁶⁰`` of the first width after 60 halvings, below the float spacing of any ω here."""
    a, b = np.asarray(lows, dtype=float).copy(), np.asarray(highs, dtype=float).copy()
    if a.size == 0:
        return a
    fa = np.sign(f(a))
    for _ in range(iterations):
        m = (a + b) / 2
        fm = np.sign(f(m))
        left = fm == fa
        a, b = np.where(left, m, a), np.where(left, b, m)
        fa = np.where(left, fm, fa)
    return (a + b) / 2


def _leading_limits(loop: ClosedLoop, box: ValueSet) -> tuple[float, str]:
    """``(ρ_lead, what)``: the smallest scaling at which δ's (or the denominator's) leading coefficient
    interval reaches 0."""
    total = float(np.abs(box.leading_generators).sum())
    rho_delta = abs(box.leading) / total if total > 0 else math.inf
    D = loop.plant.den
    rD = (D.upper[0] - D.lower[0]) / 2
    rho_den = float(abs(D.upper[0] + D.lower[0]) / 2 / rD) if rD > 0 else math.inf
    if rho_den < rho_delta:
        return rho_den, "den"
    return rho_delta, "delta"


def stability_radius(loop: ClosedLoop, *, certify: bool = False) -> StabilityRadius:
    """The stability radius ``ρ*`` of the box scaling about its centre, exactly bracketed.

    Parameters
    ----------
    loop : ClosedLoop
        The family ``δ = F1·D + F2·N``; its box is the declared one (``ρ = 1``).
    certify : bool
        Certify the ``ρ*·(1 − 10⁻³)`` box exactly with the generalized
        Kharitonov segments (``lower``, ``certified_lower``). Without it
        ``lower`` is the locus value, not proven. Off by default: the exact
        segment lemma costs about 0.05–0.35 s per loop (the locus 5–30 ms)
        on the shipped third-order study's loops.

    Returns
    -------
    StabilityRadius

    Notes
    -----
    ``value`` is the floating-point locus minimum (module docstring);
    ``upper`` is always backed by an exact unstable member, ``lower`` by an
    exact certificate when ``certified_lower``. If the exact checks contradict
    the locus (a counterexample below it), ``value`` is moved into
    ``[lower, upper]`` and the reason says so.

    Examples
    --------
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 3]], [[1, 1], [2, 4]])     # b/(s + a), k = 1
    >>> R = stability_radius(closed_loop(P, transfer_function([1], [1])), certify=True)
    >>> round(R.value, 9), R.frequency, R.certified_lower               # (a0 + b0)/(ra + rb) = 5/2
    (2.5, 0.0, True)
    """
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop (see verify.robust.closed_loop), "
                          f"got {type(loop).__name__}")
    if not isinstance(certify, bool):
        raise VerifyError("certify", f"must be True or False, got {certify!r}")
    box = value_set(loop)
    declared = relative_tolerance(loop.plant)
    if not is_hurwitz(box.centre_poly):
        root = max_real_root(box.centre_poly)
        num, den = _member_float(loop, box, np.zeros(len(box.where)), 0.0)
        return StabilityRadius(0.0, 0.0, 0.0, False, num, den, abs(root.imag),
                               f"the centre plant's closed loop is not Hurwitz (exact Routh; root {root:.6g}), "
                               "so no scaling of the box is robustly stable")
    if not box.where:
        return StabilityRadius(math.inf, math.inf, math.inf, True, (), (), math.inf,
                               "the plant is fixed and its closed loop is Hurwitz (exact Routh); nothing to scale")
    rho_lead, lead_kind = _leading_limits(loop, box)
    rho_w, w_star = _locus_minimum(box, rho_lead)
    if rho_lead <= rho_w:
        rho_star, frequency = rho_lead, math.inf
        t = np.zeros(len(box.where))
        if lead_kind == "delta":
            t = -np.sign(box.leading) * np.sign(box.leading_generators)
        else:
            t = np.array([-np.sign(float(c)) if w == ("den", 0) else 0.0 for w, c in zip(box.where, box.centre)])
        how = ("δ's leading coefficient interval reaches 0 (degree drop)" if lead_kind == "delta" else
               "the denominator's leading coefficient interval reaches 0 (the plant's order drops)")
    else:
        rho_star, frequency = rho_w, w_star
        how = (f"the value set first reaches 0 at ω* = {w_star:.6g} rad/s" if w_star > 0 else
               "the value set first reaches 0 at ω = 0 (a real root at s = 0)")
        t = box.touching(w_star, rho_star) if math.isfinite(rho_star) else np.zeros(len(box.where))
    if not math.isfinite(rho_star):
        return StabilityRadius(math.inf, math.inf, math.inf, False, (), (), math.inf,
                               "the value set excludes 0 at every ω ≥ 0 and δ's leading coefficient keeps its "
                               "sign for every scaling (zero-exclusion locus, floating point; not certified)")
    num, den = _member_float(loop, box, t, rho_star)

    upper, refuted = math.inf, ""
    for step in (REFUTE_STEP, 10 * REFUTE_STEP):
        rho_up = _round(rho_star * (1 + step), up=True)
        n_up, d_up = _member(loop, box, t, rho_up)
        if d_up.degree != loop.plant.den.degree:
            continue
        delta = loop.delta(n_up, d_up)
        if delta.degree == loop.degree and not is_hurwitz(delta):
            upper = float(rho_up)
            which = ("the t's flipping δ's leading coefficient" if frequency == math.inf else
                     "the touching point's t's")
            refuted = f"the member of the {_show(rho_up)}-box at {which} is not Hurwitz (exact Routh)"
            break
    if not refuted:
        refuted = "no exact unstable member was found just above it"

    lower, certified, proof = rho_star, False, "lower side not certified (certify=False)"
    if certify:
        proof = ""
        for step in (CERTIFY_STEP, 1e-2, 1e-1, 0.5):
            rho_lo = _round(rho_star * (1 - step), up=False)
            try:
                analysis = decide_segments(closed_loop(scaled_plant(loop.plant, rho_lo), loop.controller,
                                                       dob=loop.dob), margin=0)
            except DobsmcError as e:
                proof = f"the {_show(rho_lo)}-box could not be certified ({e})"
                break
            if analysis.verdict is Verdict.CERTIFIED:
                lower, certified = float(rho_lo), True
                proof = (f"the {_show(rho_lo)}-box is certified by the generalized Kharitonov segments "
                         "(exact segment lemma)") + (proof and f" ({proof})")
                break
            if analysis.verdict is Verdict.COUNTEREXAMPLE:
                upper = min(upper, float(rho_lo))
                proof = f"the segments refute the {_show(rho_lo)}-box below the locus value"
            else:
                proof = f"the segments did not decide the {_show(rho_lo)}-box ({analysis.reason})"
                break
        if not certified:
            lower = 0.0 if upper < rho_star else rho_star
    value = rho_star
    if upper < value:
        value = max(lower if certified else 0.0, upper)
    tolerance = ""
    if declared is not None:
        tolerance = (f"tolerates ±{float(declared) * value * 100:.4g} % where ±{float(declared) * 100:.4g} % "
                     "is declared; ")
    reason = (f"{tolerance}box scaling ρ* = {value:.6g}: {how} (zero-exclusion locus: dense log grid, refined "
              f"local minima, ω = 0 and ω → ∞ analytically); {refuted}; {proof}")
    return StabilityRadius(float(value), float(lower), float(upper), certified, num, den, float(frequency), reason)


def _show(x: Fraction) -> str:
    return f"{float(x):.9g}"
