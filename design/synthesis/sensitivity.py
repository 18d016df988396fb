"""Peak-sensitivity constraints of the linear loops: ``|S(jω)| <= Ms`` and ``|T(jω)| <= Mt`` on a grid.

For a PID (with or without DOB and low-pass filter) the closed-loop
polynomial of a plant ``N/D`` is ``δ = F1·D + F2·N``
(:mod:`verify.robust.closed_loop`'s docstring): unity feedback ``F1 = Dc·L``
(``L = τ s + 1`` of the low-pass filter, 1 without), ``F2 = Nc``; with the
DOB ``F1 = Nn·Dc·L·(DQ − NQ)``, ``F2 = Dn·NQ·Dc·L + Nc·Nn·DQ``. The loop gain
broken at the plant input is ``L(s) = F2·N/(F1·D)``, the sensitivity
``S = F1·D/δ = 1/(1 + L)`` and the complementary sensitivity ``T = L/(1 + L)``.
``F1`` and ``F2`` are read off the same block-diagram derivation the Routh
constraints use (:func:`design.synthesis.stability.characteristic`), as
``δ`` at ``(D, N) = (1, 0)`` and ``(0, 1)``: ``δ`` is linear in ``(D, N)``.

:func:`loop_gain_function` evaluates ``Re L(jω)`` and ``Im L(jω)`` at every
(plant, ω) pair as one CasADi SX function of the decision vector ``θ``
(real and imaginary parts of the polynomials at ``jω``, a complex division
by ``F1(jω)·D(jω)``). The constraints of :func:`design.synthesis.synthesize` are

- ``|1 + L|² >= 1/Ms²`` (``|S| <= Ms``),
- ``Mt²·|1 + L|² − |L|² >= 0`` (``|T| <= Mt``),

both polynomial in the gains for a PID (``F1`` does not depend on them).
They hold on a grid only: the worst cases over the frequency axis and the
whole box are re-checked after each solve by the certifier (rigorous
bounds), and a violated one returns a plant and frequency that join
:func:`segment_plants`'s plants and the grid. The plants are those of the
generalized Kharitonov segments (Chapellat–Bhattacharyya; the extremes of
``|S|`` and ``|T|`` over the box lie on them, since S and T are Möbius maps
of ``G = N/D``) at a few positions ``λ`` each; the grid is log-spaced over
the loop's characteristic frequencies (:func:`frequency_grid`).

Examples
--------
>>> from design.plant.interval_plant import IntervalPlant
>>> plants = segment_plants(IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2))
>>> len(plants)  # 8 vertices and 12 edge mid-points
20
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.control.linear import PID
from design.plant.polynomial import Poly as ExactPoly
from design.plant.transfer import TransferFunction
from .laws_of import gain_values
from .stability import Poly, _delta, _poly, pid_polynomials

__all__ = ["SEGMENT_POSITIONS", "PER_DECADE", "segment_plants", "frequency_grid", "loop_factors",
           "loop_gain_function"]

#: The positions ``λ`` on every generalized Kharitonov segment whose plants are constrained.
SEGMENT_POSITIONS = (Fraction(0), Fraction(1, 2), Fraction(1))
#: Grid points per decade of :func:`frequency_grid`.
PER_DECADE = 10


def _along(a: ExactPoly, b: ExactPoly, lam: Fraction) -> ExactPoly:
    n = max(len(a.coeffs), len(b.coeffs))
    ca = [Fraction(0)] * (n - len(a.coeffs)) + list(a.coeffs)
    cb = [Fraction(0)] * (n - len(b.coeffs)) + list(b.coeffs)
    return ExactPoly([(1 - lam) * x + lam * y for x, y in zip(ca, cb)])


def segment_plants(plant, positions: Sequence[Fraction] = SEGMENT_POSITIONS
                   ) -> tuple[tuple[str, TransferFunction], ...]:
    """The plants at ``positions`` along the 32 generalized Kharitonov segments, duplicates merged.

    The segments are ``D:Ka-Kb / N:Ki`` (the denominator along a Kharitonov
    edge, the numerator a Kharitonov polynomial) and ``D:Ki / N:Ka-Kb``, as
    :func:`verify.robust.segments.generalized_kharitonov_segments` lists them;
    the member at ``λ`` is ``(1 − λ)·start + λ·end``, in exact arithmetic.

    Parameters
    ----------
    plant : design.plant.interval_plant.IntervalPlant
    positions : sequence of Fraction
        In ``[0, 1]``.

    Returns
    -------
    tuple of (label, TransferFunction)
        Labelled ``D:K1-K3@1/2 / N:K2`` (the first segment a plant was found on).
    """
    KN, KD = plant.num.kharitonov(), plant.den.kharitonov()
    EN, ED = plant.num.kharitonov_edges(), plant.den.kharitonov_edges()
    out: dict[tuple, tuple[str, TransferFunction]] = {}
    for lam in positions:
        for e, (a, b) in ED.items():
            for k, n in KN.items():
                d = _along(a, b, lam)
                out.setdefault((n.coeffs, d.coeffs), (f"D:{e}@{lam} / N:{k}", TransferFunction(n, d)))
        for k, d in KD.items():
            for e, (a, b) in EN.items():
                n = _along(a, b, lam)
                out.setdefault((n.coeffs, d.coeffs), (f"D:{k} / N:{e}@{lam}", TransferFunction(n, d)))
    return tuple(out.values())


def _magnitudes(coeffs) -> list[float]:
    c = np.trim_zeros(np.asarray([float(v) for v in coeffs]), "f")
    if c.size < 2:
        return []
    return [abs(r) for r in np.roots(c) if abs(r) > 1e-12]


def frequency_grid(problem, per_decade: int | None = None) -> np.ndarray:
    """The log-spaced grid [rad/s] of the peak constraints, covering the loop's bandwidth.

    From a tenth of the smallest to ten times the largest characteristic
    frequency of the loop: the magnitudes of the nominal plant's poles and
    zeros, the PID's derivative filter ``N``, ``1/τ`` of the low-pass filter
    and the DOB's ``Q`` poles and nominal model's poles and zeros;
    ``per_decade`` points per decade, both ends included.

    Parameters
    ----------
    problem : SynthesisProblem
    per_decade : int, optional
        Default :data:`PER_DECADE`.

    Returns
    -------
    ndarray
    """
    nominal = problem.plant.nominal()
    freqs = _magnitudes(nominal.den.coeffs) + _magnitudes(nominal.num.coeffs)
    if isinstance(problem.controller, PID):
        freqs.append(float(problem.controller.n))
    if problem.lpf is not None:
        freqs.append(1.0 / float(problem.lpf.tau))
    if problem.dob is not None:
        for part in (problem.dob.q.den, problem.dob.pn.den, problem.dob.pn.num):
            freqs += _magnitudes(part.coeffs)
    freqs = freqs or [1.0]
    per_decade = PER_DECADE if per_decade is None else per_decade
    lo, hi = math.log10(min(freqs) / 10), math.log10(max(freqs) * 10)
    return np.logspace(lo, hi, max(2, int(math.ceil((hi - lo) * per_decade)) + 1))


def loop_factors(problem, nc: Poly, dc: Poly) -> tuple[Poly, Poly]:
    """``F1, F2`` of ``δ = F1·D + F2·N`` for the loop of ``problem`` with the controller ``Nc/Dc``.

    ``δ`` (:func:`design.synthesis.stability.characteristic`'s derivation)
    evaluated at ``(D, N) = (1, 0)`` and ``(0, 1)``.
    """
    dob, lpf = problem.dob, problem.lpf
    kind = ("dob+" if dob else "") + "controller" + ("+lpf" if lpf else "")
    names, fn = _delta(kind)
    blocks = {"N_c": nc, "D_c": dc, "L": Poly([float(lpf.tau), 1.0]) if lpf else Poly([1.0])}
    if dob:
        blocks.update({"N_n": _poly(dob.pn.num), "D_n": _poly(dob.pn.den), "N_Q": _poly(dob.q.num),
                       "D_Q": _poly(dob.q.den)})
    out = []
    for d, n in ((Poly([1.0]), Poly([0.0])), (Poly([0.0]), Poly([1.0]))):
        value = fn(*[{**blocks, "D": d, "N": n}.get(name, Poly([1.0])) for name in names])
        out.append(value if isinstance(value, Poly) else Poly([value]))
    return out[0], out[1]


def loop_gain_function(problem, entries, plants: Sequence[TransferFunction], omegas: Sequence[float]):
    """``θ -> (Re L, Im L)`` at every (plant, ω) pair, plant-major, as one CasADi SX function.

    Parameters
    ----------
    problem : SynthesisProblem
        A PID problem.
    entries : sequence of design.synthesis.laws_of.Entry
        The decision vector ``θ``.
    plants : sequence of TransferFunction
    omegas : sequence of float
        [rad/s], > 0.

    Returns
    -------
    casadi.Function
        Two outputs of ``len(plants)·len(omegas)`` entries each.
    """
    import casadi as ca

    th = ca.SX.sym("theta", len(entries))
    values = gain_values(problem.controller, entries, [th[i] for i in range(len(entries))])
    nc, dc = pid_polynomials(values, problem.controller)
    F1, F2 = loop_factors(problem, nc, dc)
    w = np.asarray([float(v) for v in omegas], dtype=float)
    P, W = len(plants), w.size

    def powers(n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(Re, Im)`` of ``(jω)^k`` for descending ``k = n … 0``: ``p(jω) = powers @ coefficients``."""
        k = np.arange(n, -1, -1)
        wk = w[:, None] ** k[None, :]
        return wk * np.array([1.0, 0.0, -1.0, 0.0])[k % 4], wk * np.array([0.0, 1.0, 0.0, -1.0])[k % 4]

    def symbolic(poly: Poly):
        """``(Re, Im)`` of ``poly(jω)`` at every ω (SX, W x 1), repeated for every plant (plant-major)."""
        c = ca.vertcat(*poly.c)
        re, im = powers(len(poly.c) - 1)
        return ca.repmat(ca.mtimes(ca.DM(re), c), P, 1), ca.repmat(ca.mtimes(ca.DM(im), c), P, 1)

    def numeric(coeffs: list) -> tuple[np.ndarray, np.ndarray]:
        """``(Re, Im)`` of every plant's polynomial at every ω, plant-major (P·W,)."""
        out = [[pw @ np.asarray(c, dtype=float) for pw in powers(len(c) - 1)] for c in coeffs]
        return (np.concatenate([o[0] for o in out]) if out else np.zeros(0),
                np.concatenate([o[1] for o in out]) if out else np.zeros(0))

    f1r, f1i = symbolic(F1)
    f2r, f2i = symbolic(F2)
    nr, ni = (ca.DM(v) for v in numeric([tf.num.to_float() for tf in plants]))
    dr, di = (ca.DM(v) for v in numeric([tf.den.to_float() for tf in plants]))
    ar, ai = f1r * dr - f1i * di, f1r * di + f1i * dr  # A = F1·D
    br, bi = f2r * nr - f2i * ni, f2r * ni + f2i * nr  # B = F2·N
    mag = ar * ar + ai * ai
    res = (br * ar + bi * ai) / mag  # L = B/A = B·conj(A)/|A|²
    ims = (bi * ar - br * ai) / mag
    if P * W == 0:
        res = ims = ca.SX(0, 1)
    return ca.Function("loop_gain", [th], [res, ims])
