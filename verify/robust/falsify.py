"""Falsification: look for an unstable member of the closed-loop family by sampling.

Seeded sampling of the coefficient box — Kharitonov vertex plants, random
points on the Kharitonov edges, random interior points — with numerical
roots of the closed-loop polynomial, batched (one eigenvalue call for all
companion matrices). It finds counterexamples fast; it proves nothing.
A sample whose numerical roots look unstable is converted to an exact member
of the box (its float coefficients are exact rationals, clipped into the
box) and confirmed by the exact Routh test of ``δ(s − margin)`` before it is
returned. A sampled "stable" is never reported as certified.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from .closed_loop import ClosedLoop, shift
from .kharitonov import Counterexample
from .roots import max_real_root
from .routh import is_hurwitz

__all__ = ["Falsification", "falsify", "batch_max_real_part"]


@dataclass(frozen=True, slots=True)
class Falsification:
    """Outcome of :func:`falsify`.

    Attributes
    ----------
    samples : int
        Members tested (vertices + edge points + interior points).
    seed : int
        Seed of the draws.
    counterexample : Counterexample or None
        A plant member (``num``, ``den``, ``source`` the kind of sample)
        confirmed by exact Routh; None if none was found (which proves nothing).
    max_real_part : float
        Largest real part of a closed-loop root over all samples (numerical,
        informative).
    """

    samples: int
    seed: int
    counterexample: Counterexample | None
    max_real_part: float


def batch_max_real_part(coeffs: np.ndarray) -> np.ndarray:
    """Largest real part of the roots of each row (descending powers), batched.

    Parameters
    ----------
    coeffs : ndarray, shape (m, n + 1)
        Rows with nonzero leading coefficient, ``n >= 1``.

    Returns
    -------
    ndarray, shape (m,)
    """
    coeffs = np.asarray(coeffs, dtype=float)
    m, n1 = coeffs.shape
    n = n1 - 1
    companion = np.zeros((m, n, n))
    companion[:, 0, :] = -coeffs[:, 1:] / coeffs[:, :1]
    if n > 1:
        companion[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(companion).real.max(axis=1)


def _times(rows: np.ndarray, f: np.ndarray, width: int) -> np.ndarray:
    """Each row (descending) times the fixed polynomial ``f``, right-aligned to ``width``."""
    m, k = rows.shape
    out = np.zeros((m, width))
    for j, c in enumerate(f):
        shift_ = len(f) - 1 - j  # power contributed by f[j]
        start = width - k - shift_
        out[:, start:start + k] += c * rows
    return out


def _exact_member(values: np.ndarray, lower, upper) -> Poly:
    out = []
    for v, a, b in zip(values, lower, upper):
        x = Fraction(float(v))
        out.append(min(max(x, a), b))
    return Poly(out)


def falsify(loop: ClosedLoop, *, samples: int, seed: int, margin: object,
            edge_fraction: float) -> Falsification:
    """Sample the box and return an exactly confirmed unstable member, if one is found.

    Parameters
    ----------
    loop : ClosedLoop
    samples : int
        Random members (``>= 0``); the Kharitonov vertices are always added.
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    margin : number
        ``α >= 0``: a member counts as a counterexample when ``δ(s − α)`` is
        not Hurwitz (some root has ``Re >= −α``). Required, like ``samples``
        and ``seed``: it can change the verdict (the study schema's
        ``[verification]`` table holds the defaults).
    edge_fraction : float
        Share of the random samples drawn on Kharitonov edges (``0..1``).
        Required, like ``samples``: the study runner passes the schema's
        :data:`reports.study.schema.FALSIFICATION_EDGE_FRACTION`.

    Returns
    -------
    Falsification
    """
    if not isinstance(loop, ClosedLoop):
        raise VerifyError("loop", f"must be a verify.ClosedLoop (see verify.robust.closed_loop), got {type(loop).__name__}")
    for name, value in (("samples", samples), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise VerifyError(name, f"must be an integer >= 0, got {value!r}")
    if isinstance(edge_fraction, bool) or not isinstance(edge_fraction, (int, float)) \
            or not 0 <= edge_fraction <= 1:
        raise VerifyError("edge_fraction", f"must be a number in [0, 1], got {edge_fraction!r}")
    alpha = exact(margin, "margin")
    plant = loop.plant
    rng = np.random.default_rng(seed)
    # Kharitonov polynomials of a numerator whose leading interval contains 0 may
    # have a zero leading coefficient: every row is padded to the formal degree.
    num_row = lambda p: np.array([float(c) for c in plant.num.padded(p)])
    den_row = lambda p: np.array([float(c) for c in plant.den.padded(p)])
    kn, kd = plant.num.kharitonov(), plant.den.kharitonov()
    kn_rows, kd_rows = [num_row(n) for n in kn.values()], [den_row(d) for d in kd.values()]  # each row once
    en = [(num_row(a), num_row(b)) for a, b in plant.num.kharitonov_edges().values()]
    ed = [(den_row(a), den_row(b)) for a, b in plant.den.kharitonov_edges().values()]
    nums, dens, sources = [], [], []
    for nl, n in zip(kn, kn_rows):
        for dl, d in zip(kd, kd_rows):
            nums.append(n)
            dens.append(d)
            sources.append(f"vertex N:{nl}/D:{dl}")
    n_edge = int(samples * edge_fraction)
    for _ in range(n_edge):
        lam = rng.random()
        if rng.random() < 0.5:
            a, b = ed[rng.integers(4)]
            nums.append(kn_rows[rng.integers(4)])
            dens.append((1 - lam) * a + lam * b)
            sources.append("edge of D")
        else:
            a, b = en[rng.integers(4)]
            nums.append((1 - lam) * a + lam * b)
            dens.append(kd_rows[rng.integers(4)])
            sources.append("edge of N")
    inner_n, inner_d = plant.sample(rng, samples - n_edge)
    nums += list(inner_n)
    dens += list(inner_d)
    sources += ["interior"] * (samples - n_edge)
    N, D = np.array(nums, dtype=float), np.array(dens, dtype=float)
    f1, f2 = loop.F1.to_float(), loop.F2.to_float()
    width = loop.degree + 1
    delta = _times(D, f1, width) + _times(N, f2, width)
    worst = batch_max_real_part(delta)
    order = np.argsort(-worst)
    counterexample = None
    for i in order[:50]:
        if worst[i] < -float(alpha) - 1e-6 * max(1.0, abs(worst[i])):
            break
        num = _exact_member(N[i], plant.num.lower, plant.num.upper)
        den = _exact_member(D[i], plant.den.lower, plant.den.upper)
        member = loop.delta(num, den)
        if not is_hurwitz(shift(member, alpha)):
            counterexample = Counterexample(member.coeffs, max_real_root(member), sources[i], num.coeffs,
                                            den.coeffs)
            break
    return Falsification(len(N), seed, counterexample, float(worst.max()))
