"""The value set of an interval loop at ``s = jω``: a zonotope, its gauge and its distance to 0.

Scale the plant's coefficient box about its centre by ``ρ >= 0`` (every
interval ``[c − r, c + r]`` becomes ``[c − ρr, c + ρr]``; ``F1``, ``F2`` fixed).
At ``s = jω`` the members' values of ``δ = F1·D + F2·N`` fill the planar
zonotope (Tsypkin–Polyak locus; Barmish, *New Tools for Robustness of Linear
Systems*, 1994, ch. 7; Bhattacharyya, Chapellat & Keel, *Robust Control:
The Parametric Approach*, 1995, §1.3)

    ``δ(jω) = δc(jω) + ρ·Σ_i t_i·g_i(ω)``,  ``t_i ∈ [−1, 1]``,

with ``δc`` the centre plant's ``δ`` and one generator per uncertain
coefficient: ``g = r·F1(jω)·(jω)^p`` for the coefficient of ``s^p`` in ``D``
(descending index ``i`` of a degree-``m`` polynomial: ``p = m − i``),
``r·F2(jω)·(jω)^p`` for ``N``.

**Gauge.** 0 lies in the value set iff ``ρ >= ρ(ω)``, the gauge of ``−δc``
with respect to ``W(ω) = {Σ t_i g_i}``. A centrally symmetric planar
zonotope is the intersection of the strips of its edge normals (the
generators' normals), so

    ``ρ(ω) = max_j |g_j × δc| / Σ_i |g_j × g_i|``,  ``a × b = Im(conj(a)·b)``.

A collinear ``W`` (``ω = 0``, where every generator is real; a single
uncertain coefficient; generators of one phase) has a finite gauge only
where ``−δc`` lies on its line: ``|⟨u, δc⟩| / Σ_i |⟨u, g_i⟩|`` for its unit
direction ``u``; all generators zero: ``0`` if ``δc = 0``, else ``inf``.

**Distance.** The Euclidean distance from 0 to the declared (``ρ = 1``)
value set is 0 inside, else the distance to the nearest of its edges
(``face_j ± τ·g_j/|g_j|``, ``face_j = Σ_{i ∦ j} sign(g_j × g_i)·g_i``).

Floating point throughout (numpy, vectorized over ``ω``): these are the
figures' data and the locus that :mod:`verify.robust.radius` brackets
exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from design.plant.polynomial import Poly

from verify.errors import VerifyError
from .closed_loop import ClosedLoop

__all__ = ["ValueSet", "value_set", "zero_exclusion", "value_set_distance"]

_PARALLEL = 1e-12      # |g_j × g_i| <= _PARALLEL·|g_j|·|g_i|: parallel (rounding of the cross products)
_ON_LINE = 1e-9        # |u × δc| <= _ON_LINE·|δc|: −δc on a collinear zonotope's line


@dataclass(frozen=True, slots=True)
class ValueSet:
    """The value set of the ``ρ``-box at ``jω``, as a zonotope ``δc + ρ·Σ t_i g_i``.

    Build with :func:`value_set`.

    Attributes
    ----------
    where : tuple of (str, int)
        Per generator, the uncertain coefficient: ``("num" | "den", descending index)``.
    centre, radius : tuple of Fraction
        Per generator, the coefficient's interval ``[centre − radius, centre + radius]``.
    generators : numpy.ndarray, shape (K, n + 1)
        ``r·F·s^p`` per generator, ascending powers of s, up to δ's degree ``n``.
    delta_centre : numpy.ndarray, shape (n + 1,)
        The centre plant's ``δ``, ascending powers of s.
    centre_poly : Poly
        The centre plant's ``δ``, exact.
    leading : float
        ``δc``'s ``s^n`` coefficient.
    leading_generators : numpy.ndarray, shape (K,)
        Each generator's ``s^n`` coefficient.
    """

    where: tuple[tuple[str, int], ...]
    centre: tuple[Fraction, ...]
    radius: tuple[Fraction, ...]
    generators: np.ndarray
    delta_centre: np.ndarray
    centre_poly: Poly
    leading: float
    leading_generators: np.ndarray

    def evaluate(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``δc(jω)`` and ``g_i(jω)``, divided by ``max(1, ω)^n``.

        Parameters
        ----------
        omega : numpy.ndarray, shape (M,)
            Frequencies [rad/s], ``>= 0``.

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            Shapes (M,) and (K, M), complex. The common positive factor per
            ``ω`` leaves gauges and edges unchanged and keeps high powers finite.
        """
        n = self.delta_centre.size - 1
        m = np.maximum(1.0, omega)
        z = 1j * omega / m
        k = np.arange(n + 1)[:, None]
        V = z[None, :] ** k * m[None, :] ** (k - n).astype(float)      # (n + 1, M)
        return self.delta_centre @ V, self.generators @ V

    def gauge(self, omega: np.ndarray) -> np.ndarray:
        """``ρ(ω)``, the gauge of ``−δc(jω)`` with respect to ``W(ω)`` (module docstring).

        Parameters
        ----------
        omega : numpy.ndarray, shape (M,)
            Frequencies [rad/s], ``>= 0``.

        Returns
        -------
        numpy.ndarray, shape (M,)
        """
        return _gauge(*self.evaluate(omega))

    def touching(self, omega: float, rho: float) -> np.ndarray:
        """The ``t`` of the point of the ``ρ``-box's value set at ``jω`` that touches 0.

        With ``ρ = ρ(ω)``, ``−δc/ρ`` lies on the face of ``W`` with the
        largest normal ratio: ``t_i = ±1`` by the sign of ``g_j × g_i`` for the
        generators across that face, and the generators along it share the
        ``t`` that solves the linear equation along the edge (clipped to
        ``[−1, 1]``). A collinear ``W``: the endpoint towards ``−δc``.

        Parameters
        ----------
        omega : float
            Frequency [rad/s], ``>= 0``.
        rho : float
            The box scaling, ``> 0`` (normally ``ρ(ω)``).

        Returns
        -------
        numpy.ndarray, shape (K,)
        """
        dc, G = self.evaluate(np.array([float(omega)]))
        dc, G = dc[0], G[:, 0]
        z = -dc
        K = G.size
        if K == 0:
            return np.zeros(0)
        absG = np.abs(G)
        cross = (np.conj(G)[:, None] * G[None, :]).imag
        tol = _PARALLEL * absG[:, None] * absG[None, :]
        h = np.where(np.abs(cross) > tol, np.abs(cross), 0.0).sum(axis=1)
        t = np.zeros(K)
        if (h > 0).any():
            cz = (np.conj(G) * z).imag
            ratio = np.where(h > 0, np.abs(cz) / np.where(h > 0, h, 1.0), -1.0)
            j = int(np.argmax(ratio))
            sigma = np.sign(cz[j]) or 1.0
            par = np.abs(cross[j]) <= tol[j]
            t[~par] = np.sign(sigma * cross[j][~par])
            u = G[j] / absG[j]
            rest = z / rho - (t[~par] * G[~par]).sum()
            along = (np.conj(u) * G[par]).real
            total = np.abs(along).sum()
            tau = (np.conj(u) * rest).real / total if total > 0 else 0.0
            t[par] = np.clip(tau, -1.0, 1.0) * np.sign(along)
        else:
            j = int(np.argmax(absG))
            u = G[j] / absG[j] if absG[j] > 0 else 1.0
            t = np.sign((np.conj(u) * G).real) * np.sign((np.conj(u) * z).real)
        return t


def value_set(loop: ClosedLoop) -> ValueSet:
    """The zonotope data of a loop's value set.

    Parameters
    ----------
    loop : ClosedLoop
        The family ``δ = F1·D + F2·N``.

    Returns
    -------
    ValueSet

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 3]], [[1, 1], [2, 4]])     # b/(s + a): δ = s + a + b
    >>> V = value_set(closed_loop(P, transfer_function([1], [1])))
    >>> V.where, V.delta_centre, V.generators
    ((('num', 0), ('den', 1)), array([5., 1.]), array([[1., 0.],
           [1., 0.]]))
    """
    loop = _require_loop(loop)
    plant = loop.plant
    n = loop.degree
    where, centre, radius, rows = [], [], [], []
    for name, fam, F in (("num", plant.num, loop.F2), ("den", plant.den, loop.F1)):
        m = fam.degree
        for i, (lo, hi) in enumerate(zip(fam.lower, fam.upper)):
            if lo == hi:
                continue
            r = (hi - lo) / 2
            where.append((name, i))
            centre.append((lo + hi) / 2)
            radius.append(r)
            row = np.zeros(n + 1)
            if not F.is_zero:
                p = m - i
                asc = np.array([float(c) for c in F.ascending()], dtype=float) * float(r)
                row[p:p + asc.size] = asc
            rows.append(row)
    centre_poly = loop.delta(plant.num.centre(), plant.den.centre())
    dc = np.zeros(n + 1)
    asc = [float(c) for c in centre_poly.ascending()]
    dc[:len(asc)] = asc
    G = np.array(rows, dtype=float).reshape(len(rows), n + 1)
    return ValueSet(tuple(where), tuple(centre), tuple(radius), G, dc, centre_poly, float(dc[n]), G[:, n].copy())


def _gauge(dc: np.ndarray, G: np.ndarray) -> np.ndarray:
    """The gauge of ``−dc`` with respect to the zonotope of the columns of ``G``, per column."""
    M = dc.size
    if G.shape[0] == 0:
        return np.where(dc == 0, 0.0, np.inf)
    absG = np.abs(G)
    cross = (np.conj(G)[:, None, :] * G[None, :, :]).imag            # (K, K, M): g_j × g_i
    tol = _PARALLEL * absG[:, None, :] * absG[None, :, :]
    h = np.where(np.abs(cross) > tol, np.abs(cross), 0.0).sum(axis=1)   # (K, M): support along normal j
    cz = np.abs((np.conj(G) * dc[None, :]).imag)                      # (K, M): |g_j × δc|
    ratio = np.where(h > 0, cz / np.where(h > 0, h, 1.0), 0.0)
    full = (h > 0).any(axis=0)
    rho_full = ratio.max(axis=0)
    # collinear: along the largest generator
    g0 = G[np.argmax(absG, axis=0), np.arange(M)]
    a0 = np.abs(g0)
    u = np.where(a0 > 0, g0 / np.where(a0 > 0, a0, 1.0), 1.0)
    along = np.abs((np.conj(u) * dc).real)
    perp = np.abs((np.conj(u) * dc).imag)
    half = np.abs((np.conj(u)[None, :] * G).real).sum(axis=0)
    on_line = perp <= _ON_LINE * np.abs(dc)
    rho_col = np.where(on_line, np.where(half > 0, along / np.where(half > 0, half, 1.0),
                                         np.where(along == 0, 0.0, np.inf)), np.inf)
    return np.where(full, rho_full, rho_col)


def _omega(omega: object) -> np.ndarray:
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError) as e:
        raise VerifyError("omega", f"must be an array of frequencies [rad/s], got {type(omega).__name__}") from e
    if w.ndim != 1:
        raise VerifyError("omega", f"must be a 1-D array of frequencies, got shape {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise VerifyError("omega", "must hold finite frequencies >= 0 [rad/s]")
    return w


def _require_loop(loop: object) -> ClosedLoop:
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop (see verify.robust.closed_loop), "
                          f"got {type(loop).__name__}")
    return loop


def zero_exclusion(loop: ClosedLoop, omega: np.ndarray) -> np.ndarray:
    """``ρ(ω)``: the box scaling at which the value set at ``jω`` first contains 0.

    Parameters
    ----------
    loop : ClosedLoop
        The family ``δ = F1·D + F2·N``.
    omega : array_like, shape (M,)
        Frequencies [rad/s], finite, ``>= 0``.

    Returns
    -------
    numpy.ndarray, shape (M,)
        ``ρ(ω) >= 0`` (``inf`` where no scaling brings 0 into the value set).
        ``ρ(ω) > 1`` at every ``ω`` ⇔ the declared value sets exclude 0. It
        does not include the degree drop at ``ω → ∞`` (see
        :func:`verify.robust.radius.stability_radius`). Floating point.

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 3]], [[1, 1], [2, 4]])     # b/(s + a)
    >>> zero_exclusion(closed_loop(P, transfer_function([1], [1])), [0.0])   # (3 + 2)/(1 + 1)
    array([2.5])
    """
    return value_set(loop).gauge(_omega(omega))


def value_set_distance(loop: ClosedLoop, omega: np.ndarray) -> np.ndarray:
    """Euclidean distance from 0 to the declared box's value set ``{δ(jω)}``, per frequency.

    Parameters
    ----------
    loop : ClosedLoop
        The family ``δ = F1·D + F2·N``.
    omega : array_like, shape (M,)
        Frequencies [rad/s], finite, ``>= 0``.

    Returns
    -------
    numpy.ndarray, shape (M,)
        ``min |δ(jω)|`` over the members of the declared box (0 where the value
        set contains 0). In δ's own units, so it grows like ``ω^deg δ``;
        :func:`zero_exclusion` is the scale-free measure.

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> P = IntervalPlant.from_bounds([[1, 3]], [[1, 1], [2, 4]])     # δ(0) = a + b ∈ [3, 7]
    >>> value_set_distance(closed_loop(P, transfer_function([1], [1])), [0.0])
    array([3.])
    """
    V = value_set(loop)
    w = _omega(omega)
    dc = np.polyval(V.delta_centre[::-1], 1j * w)
    G = np.array([np.polyval(g[::-1], 1j * w) for g in V.generators]).reshape(len(V.generators), w.size)
    if G.shape[0] == 0:
        return np.abs(dc)
    inside = _gauge(dc, G) <= 1.0
    z = -dc
    absG = np.abs(G)
    best = np.full(w.size, np.inf)
    for j in range(G.shape[0]):
        gj = G[j]
        cross = (np.conj(gj)[None, :] * G).imag                        # (K, M)
        parallel = np.abs(cross) <= _PARALLEL * absG[j][None, :] * absG
        uj = np.where(absG[j] > 0, gj / np.where(absG[j] > 0, absG[j], 1.0), 1.0)
        half = np.where(parallel, np.abs((np.conj(uj)[None, :] * G).real), 0.0).sum(axis=0)
        for sigma in (1.0, -1.0):
            signs = np.where(parallel, 0.0, np.sign(sigma * cross))
            face = (signs * G).sum(axis=0)
            # distance from z to the edge face + τ·uj, |τ| <= half (a zero g_j has no edge)
            d = z - face
            tau = np.clip((np.conj(uj) * d).real, -half, half)
            best = np.where(absG[j] > 0, np.minimum(best, np.abs(d - tau * uj)), best)
    best = np.where(np.isinf(best), np.abs(dc), best)          # every generator zero: the value set is δc
    return np.where(inside, 0.0, best)
