"""Ground truth for the digital loop, computed independently of :mod:`verify.digital`.

The loop that runs is sampled-data: at every sample ``t_k = k h`` the
controller reads ``y_k = y(t_k)``, computes ``u_k`` and holds it over
``[t_k, t_k + h)`` (zero-order hold) into the analog part — the plant
``N/D`` (descending powers of s), optionally behind a low-pass filter
``1/(τ s + 1)`` and inside a disturbance observer (DOB). The discrete PID
(parallel form) is

* ``e_k = r − y_k``,
* ``D_k = (D_{k−1} + Kd·N·(e_k − e_{k−1}))/(1 + N h)`` (backward Euler),
* ``u_k = Kp e_k + I_k + D_k``,
* ``I_{k+1} = I_k + h·Ki·e_k`` (forward Euler).

This module derives that loop a second way, from the model's description
alone, and must not import :mod:`verify.digital` (the code it checks):

1. the analog part from the held command ``u_c`` to ``y`` as one transfer
   function, by polynomial algebra: the DOB (``u = u_r − d̂``,
   ``d̂ = (Q/Pn)·y − Q·u``) closes to ``y/u_r = N·Nn·DQ / (D·Nn·(DQ − NQ) +
   N·Dn·NQ)`` (all cancellations kept, so the realization has the
   verifier's order and the same hidden modes), the LPF multiplies it by
   ``1/(τ s + 1)``;
2. its ZOH discretization ``(Φ, Γ, C)`` by :func:`scipy.linalg.expm` of the
   block matrix ``[[A, B], [0, 0]]·h`` (Van Loan), from
   :func:`scipy.signal.tf2ss`'s controllable canonical form;
3. the discrete PID as a state space over ``(I, D_{k−1}, e_{k−1})`` (the
   integrator only when ``Ki ≠ 0``, the derivative states only when
   ``Kd ≠ 0``, as the law runs), closed around ``(Φ, Γ, C)``:
   the closed-loop one-step matrix ``M_cl`` whose spectral radius is the
   digital loop's ``|z|`` (the verifier's monodromy has the same nonzero
   spectrum; its held-command state adds an eigenvalue 0).

The box helpers enumerate every corner of a coefficient box (not only the
Kharitonov ones), points along the 32 generalized Kharitonov segments
(Chapellat–Bhattacharyya: ``K(D)`` with ``E(N)`` and ``E(D)`` with
``K(N)``, Kharitonov's period-4 pattern on ascending coefficients) and
seeded uniform samples.

:func:`assert_no_certified_unstable` is the reusable soundness check: a
digital loop the verifier certifies must have ``|z| < 1`` at every sampled
member of the box.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.signal

__all__ = ["Law", "Observer", "analog_transfer", "zoh", "closed_loop_matrix", "spectral_radius",
           "simulate_output", "Box", "corners", "kharitonov_segment_points", "random_members", "box_of_study",
           "law_of_study", "observer_of_study", "radius_of_members", "assert_no_certified_unstable",
           "FIXTURES"]

#: The fixture families: study files and their JSON sidecars.
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "thin_unstable"


@dataclass(frozen=True)
class Law:
    """A discrete PID in parallel form (``Kd = 0``: PI), with an optional LPF on the held command.

    Attributes
    ----------
    kp, ki, kd : float
        Gains.
    n : float
        Derivative filter bandwidth [rad/s] (unused when ``kd = 0``).
    lpf_tau : float or None
        Time constant [s] of ``1/(τ s + 1)`` on the held command.
    """

    kp: float
    ki: float
    kd: float = 0.0
    n: float = 100.0
    lpf_tau: float | None = None


@dataclass(frozen=True)
class Observer:
    """A DOB: nominal model ``Pn = pn_num/pn_den``, filter ``Q = q_num/q_den`` (descending powers of s)."""

    pn_num: tuple
    pn_den: tuple
    q_num: tuple
    q_den: tuple


def _poly(p) -> np.ndarray:
    return np.atleast_1d(np.asarray(p, dtype=float))


def analog_transfer(num, den, law: Law, dob: Observer | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The analog part from the held command to ``y`` as ``(num, den)``, descending powers of s.

    Parameters
    ----------
    num, den : sequence of float
        The plant ``N/D``.
    law : Law
        Its ``lpf_tau`` adds ``1/(τ s + 1)`` in front.
    dob : Observer, optional

    Returns
    -------
    (ndarray, ndarray)
        Not reduced: a DOB's common factors are kept (the loop's hidden modes).
    """
    N, D = _poly(num), _poly(den)
    if dob is None:
        gn, gd = N, D
    else:
        Nn, Dn, NQ, DQ = (_poly(p) for p in (dob.pn_num, dob.pn_den, dob.q_num, dob.q_den))
        # u (1 − Q) = u_r − (Q/Pn) y,  y = (N/D) u
        gn = np.polymul(np.polymul(N, Nn), DQ)
        gd = np.polyadd(np.polymul(np.polymul(D, Nn), np.polysub(DQ, NQ)), np.polymul(np.polymul(N, Dn), NQ))
    if law.lpf_tau is not None:
        gd = np.polymul(gd, [law.lpf_tau, 1.0])
    return gn, gd


def zoh(num, den, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ZOH discretization ``x_{k+1} = Φ x_k + Γ u_k``, ``y_k = C x_k`` of a strictly proper ``num/den``.

    Parameters
    ----------
    num, den : sequence of float
    h : float
        Sample time [s].

    Returns
    -------
    (Φ, Γ, C) : ndarrays
    """
    A, B, C, Dd = scipy.signal.tf2ss(num, den)
    if np.any(np.abs(Dd) > 1e-12 * max(1.0, np.abs(C).max())):
        raise ValueError("the analog part must be strictly proper to be sampled")
    n = A.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = A, B
    E = scipy.linalg.expm(block * h)
    return E[:n, :n], E[:n, n:], C


def _controller(law: Law, h: float):
    """The discrete PID as ``c_{k+1} = Ac c_k + Bc e_k``, ``u_k = Cc c_k + Dc e_k``."""
    rows = []  # state names in order
    if law.ki != 0:
        rows.append("I")
    if law.kd != 0:
        rows += ["D", "e"]
    m = len(rows)
    Ac, Bc, Cc = np.zeros((m, m)), np.zeros((m, 1)), np.zeros((1, m))
    Dc = law.kp
    a, b = 1.0 / (1.0 + law.n * h), law.kd * law.n / (1.0 + law.n * h)
    ix = {s: i for i, s in enumerate(rows)}
    if "I" in ix:
        i = ix["I"]
        Ac[i, i], Bc[i, 0], Cc[0, i] = 1.0, h * law.ki, 1.0
    if "D" in ix:
        d, e = ix["D"], ix["e"]
        # D_k = a D_{k-1} + b e_k − b e_{k-1}; the state D holds D_{k-1}, e holds e_{k-1}
        Ac[d, d], Ac[d, e], Bc[d, 0] = a, -b, b
        Bc[e, 0] = 1.0
        Cc[0, d], Cc[0, e] = a, -b
        Dc = Dc + b
    return Ac, Bc, Cc, Dc


def closed_loop_matrix(num, den, h: float, law: Law, dob: Observer | None = None) -> np.ndarray:
    """One sample of the closed digital loop (``r = 0``) over ``(x, c)``.

    Parameters
    ----------
    num, den : sequence of float
    h : float
    law : Law
    dob : Observer, optional

    Returns
    -------
    ndarray
    """
    Phi, Gam, C = zoh(*analog_transfer(num, den, law, dob), h)
    Ac, Bc, Cc, Dc = _controller(law, h)
    n, m = Phi.shape[0], Ac.shape[0]
    # e_k = −C x_k; u_k = Cc c_k + Dc e_k
    M = np.zeros((n + m, n + m))
    M[:n, :n] = Phi - Dc * Gam @ C
    M[:n, n:] = Gam @ Cc
    M[n:, :n] = -Bc @ C
    M[n:, n:] = Ac
    return M


def spectral_radius(num, den, h: float, law: Law, dob: Observer | None = None) -> float:
    """The digital loop's largest pole modulus ``|z|`` (``< 1``: Schur stable).

    Examples
    --------
    >>> round(spectral_radius([1.0], [1.0, 1.0], 0.1, Law(kp=0.0, ki=0.0)), 12)  # e^{−h}
    0.904837418036
    """
    return float(np.abs(np.linalg.eigvals(closed_loop_matrix(num, den, h, law, dob))).max())


def simulate_output(num, den, h: float, law: Law, dob: Observer | None = None, *, samples: int,
                    reference: float = 1.0) -> np.ndarray:
    """``y_0 … y_{samples−1}`` of the digital loop from rest under a step reference, sample by sample.

    The plant is advanced by its ZOH discretization, the PID law runs as
    written in the module docstring (no closed-loop matrix is used).

    Returns
    -------
    ndarray
    """
    Phi, Gam, C = zoh(*analog_transfer(num, den, law, dob), h)
    a, b = 1.0 / (1.0 + law.n * h), law.kd * law.n / (1.0 + law.n * h)
    x = np.zeros(Phi.shape[0])
    g, c = Gam[:, 0], C[0]
    integ, d_prev, e_prev = 0.0, 0.0, 0.0
    ys = np.empty(samples)
    for k in range(samples):
        y = float(c @ x)
        ys[k] = y
        e = reference - y
        d = a * d_prev + b * (e - e_prev) if law.kd != 0 else 0.0
        u = law.kp * e + integ + d
        integ += h * law.ki * e
        d_prev, e_prev = d, e
        x = Phi @ x + g * u
        if not np.isfinite(y) or abs(y) > 1e150:
            ys[k + 1:] = np.inf
            break
    return ys


# --------------------------------------------------------------------------- the coefficient box


@dataclass(frozen=True)
class Box:
    """A coefficient box: ``num_bounds``, ``den_bounds`` as float ``(lower, upper)`` pairs, descending."""

    num_bounds: tuple
    den_bounds: tuple

    @property
    def lower(self) -> np.ndarray:
        return np.array([lo for lo, _ in self.num_bounds + self.den_bounds])

    @property
    def upper(self) -> np.ndarray:
        return np.array([hi for _, hi in self.num_bounds + self.den_bounds])

    def split(self, p) -> tuple[np.ndarray, np.ndarray]:
        """A flat point ``(num…, den…)`` as ``(num, den)``."""
        p = np.asarray(p, dtype=float)
        k = len(self.num_bounds)
        return p[:k], p[k:]

    def centre(self) -> tuple[np.ndarray, np.ndarray]:
        return self.split((self.lower + self.upper) / 2)


def corners(box: Box) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every corner of the box (``2^k`` for ``k`` non-degenerate intervals)."""
    choices = [(lo,) if lo == hi else (lo, hi) for lo, hi in box.num_bounds + box.den_bounds]
    return [box.split(c) for c in itertools.product(*choices)]


def _kharitonov(bounds) -> list[np.ndarray]:
    """The 4 Kharitonov polynomials (descending) of intervals given in descending order."""
    asc = list(reversed(bounds))
    patterns = ("lluu", "uull", "luul", "ullu")
    out = []
    for pat in patterns:
        coeffs = [lo if pat[i % 4] == "l" else hi for i, (lo, hi) in enumerate(asc)]
        out.append(np.array(list(reversed(coeffs)), dtype=float))
    return out  # K1, K2, K3, K4


def _edges(K) -> list[tuple[np.ndarray, np.ndarray]]:
    """The 4 Kharitonov edges K1–K3, K1–K4, K2–K3, K2–K4."""
    return [(K[0], K[2]), (K[0], K[3]), (K[1], K[2]), (K[1], K[3])]


def kharitonov_segment_points(box: Box, points: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``points`` equally spaced members (ends included) on each of the 32 generalized Kharitonov segments."""
    KN, KD = _kharitonov(box.num_bounds), _kharitonov(box.den_bounds)
    lam = np.linspace(0.0, 1.0, points)
    out = []
    for d in KD:
        for a, b in _edges(KN):
            out += [((1 - t) * a + t * b, d) for t in lam]
    for n in KN:
        for a, b in _edges(KD):
            out += [(n, (1 - t) * a + t * b) for t in lam]
    return out


def random_members(box: Box, count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``count`` uniform members of the box (``numpy.random.default_rng(seed)``)."""
    rng = np.random.default_rng(seed)
    lo, hi = box.lower, box.upper
    return [box.split(lo + (hi - lo) * rng.random(lo.size)) for _ in range(count)]


def radius_of_members(members, h: float, law: Law, dob: Observer | None = None) -> np.ndarray:
    """``|z|`` at every member ``(num, den)``."""
    return np.array([spectral_radius(n, d, h, law, dob) for n, d in members])


# --------------------------------------------------------------------------- from a study


def box_of_study(study) -> Box:
    """The study's plant box as floats (read from the loaded study, nothing else of it)."""
    fam = study.plant.family
    return Box(tuple((float(lo), float(hi)) for lo, hi in zip(fam.num.lower, fam.num.upper)),
               tuple((float(lo), float(hi)) for lo, hi in zip(fam.den.lower, fam.den.upper)))


def law_of_study(study, index: int = 0) -> Law:
    """The discrete PID of the study's controller ``index`` (type ``pid``, parallel form)."""
    spec = study.controllers[index]
    p = dict(spec.params)
    if spec.type != "pid" or p.get("form", "parallel") != "parallel":
        raise ValueError(f"controller[{index}]: only parallel-form PID is modelled here, got {spec.type}")
    return Law(float(p.get("kp", 0.0)), float(p.get("ki", 0.0)), float(p.get("kd", 0.0)),
               float(p.get("n", 100.0)), None if spec.lpf_tau is None else float(spec.lpf_tau))


def observer_of_study(study, index: int = 0) -> Observer | None:
    """The DOB the study's controller ``index`` runs with, from the study's built DOB value, or None."""
    from reports.study.builder import build_dob
    spec = study.controllers[index]
    dob = build_dob(study)
    if dob is None or not spec.dob:
        return None
    f = lambda p: tuple(float(c) for c in p.coeffs)
    return Observer(f(dob.pn.num), f(dob.pn.den), f(dob.q.num), f(dob.q.den))


def assert_no_certified_unstable(study, *, samples: int = 200, seed: int = 0, digital=None) -> int:
    """Soundness: if the study's digital verdict is certified, no sampled member may have ``|z| >= 1``.

    Parameters
    ----------
    study : reports.study.specs.Study
        With one ``pid`` controller (the one checked is the first).
    samples, seed : int
        Random members checked (besides every corner).
    digital : verify.digital.certify.DigitalCertificate, optional
        The verdict to check; computed with ``verify_study(study, digital="certify")`` when omitted.

    Returns
    -------
    int
        The number of members checked (0 when the verdict is not certified).

    Raises
    ------
    AssertionError
        Naming the member, its ``|z|`` and the verdict's reason.
    """
    if digital is None:
        from reports.run.verify import verify_study
        digital = verify_study(study, digital="certify")[0].digital
    if digital is None or not digital.verdict.is_certified:
        return 0
    box = box_of_study(study)
    law, dob = law_of_study(study), observer_of_study(study)
    h = float(study.simulation.sample_time)
    members = corners(box) + random_members(box, samples, seed)
    for num, den in members:
        z = spectral_radius(num, den, h, law, dob)
        assert z < 1.0, (f"certified digital loop ({digital.reason}) is unstable at num={list(num)}, "
                         f"den={list(den)}: |z| = {z!r}")
    return len(members)
