"""Gain synthesis against peers: worst-case ITAE over the vertex plants and wall time, side by side.

Run by hand (never in the test suite)::

    .venv/bin/python benchmarks/synthesis.py [--maxfev 3000] [--lsim] [--vm] [--msmc] [--write-readme]

The benchmark objective (issue 10): the worst case over the 8 distinct
Kharitonov vertex plants of ``24/(s³ + 9 s² + 26 s + 24)`` ±20 % of

    ITAE = ∫₀¹⁰ t·|1 − y| dt

for a unit step reference plus a 0.5 step disturbance at the plant input at
t = 2 s; a PID ``Kp + Ki/s + Kd·N·s/(s + N)`` with N = 100 rad/s and every
gain in [0, 50]; without the DOB and with it (``Q = 1/(0.02 s + 1)³``,
``Pn`` the nominal plant = the box centre). Compared in one run, on the same
objective and the same scenario plants:

(a) **dobsmc** :func:`design.synthesis.synthesize` on a
    :class:`~design.synthesis.SynthesisProblem` (default options; the
    certifier wraps :func:`verify.certify.certify`, as a study certifies a
    PID); wall time split build / solve / certify from its ``timings``;
(b) **nominal-only**, what the paper does: the same PID tuned on the
    nominal plant alone, scipy Nelder–Mead on the nominal plant's ITAE of
    the sampled-data loop (the evaluator of (c));
(b′) the same on the *continuous-time* loop (``lsim``, the evaluator of
    (c′)): how the issue's nominal-only reference was tuned;
(c) **Nelder–Mead minimax**: ``scipy.optimize.minimize(method="Nelder-Mead")``
    on the maximum over the vertex plants of the ITAE, with the fastest exact
    evaluation of the objective this script has: :class:`SampledLoopITAE`,
    the sampled-data loop (digital PID at h = 1 ms, ZOH plant, analog DOB) in
    closed form — the step responses from powers of the closed-loop
    transition matrix, vectorized over the vertex plants, about a
    millisecond per evaluation of all 8 (equal to :func:`design.simulation.simulate.simulate`
    to round-off; ``tests/design/test_synthesis_evaluator.py``); bounded by
    ``--maxfev``;
(c′) with ``--lsim``: the same Nelder–Mead with ``scipy.signal.lsim`` on
    the continuous-time loop's closed-loop transfer functions
    (:class:`ContinuousLoopITAE`, a quarter of a second per evaluation: how
    the issue's 13–20 s reference was measured), for context only;
(d) the hand-picked gains of the shipped study
    ``reports/examples/paper-third-order.toml`` (its PID with and without DOB).

(a) runs twice with an empty compile cache (``$DOBSMC_CACHE``, a temporary
folder): the first call traces the loop and compiles it to C, the second
loads the cached library; ``--vm`` adds a run with ``compile=False``
(CasADi's virtual machine).

``--msmc`` adds the same comparison for the M-SMC ``u = u_eq + K·S/(|S| + ε)``
(sigmoid, ε = 0.05, surface ``ë + c0·ė + c1·e``, c0, c1, K free): the
peers' Nelder–Mead runs on the batch simulator itself (the law is
nonlinear), once with K within the in-layer limit the synthesis imposes on
boundary-layer laws (:func:`in_layer_gain_limit`; the same feasible set as
(a)) and once without it; the table adds the chattering metrics ``tv_u`` and
``hf_share_u``, since ITAE alone rewards a chattering law.

The peers start from (d)'s gains, scipy's default tolerances. Every design's
worst case is then evaluated the same way, the way ``dobsmc simulate``
reports it: :func:`design.simulation.simulate.simulate` at h = 1 ms and
:func:`design.simulation.metrics.compute_metrics` ``itae`` (trapezoid), worst over the
vertex plants (:func:`vertex_itae`). Wall and CPU times are of one run
each, on the same machine, in the same process. CPU seconds are those of
all the process's threads (synthesis maps the horizon over threads) and of
the C compiler; on a machine shared with other work they vary less than
wall times.
"""

import argparse
import contextlib
import math
import multiprocessing as mp
import os
import platform
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import scipy
from scipy import optimize, signal
from scipy.integrate import trapezoid
from scipy.linalg import expm

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from design.control.values import DOB, MSMC, PID, FreeGain, Strategy  # noqa: E402
from design.plant.interval_plant import IntervalPlant  # noqa: E402
from design.plant.transfer import TransferFunction  # noqa: E402
from design.simulation.disturbances import Step  # noqa: E402
from design.simulation.metrics import compute_metrics  # noqa: E402
from design.simulation.simulate import Run, simulate  # noqa: E402
from readme_block import write_block  # noqa: E402

#: The paper's third-order family, every coefficient ±20 %.
FAMILY = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
#: Derivative-filter bandwidth N [rad/s].
DERIVATIVE_FILTER = 100.0
#: Every gain's bounds.
GAIN_BOUNDS = (0.0, 50.0)
HORIZON, H = 10.0, 1e-3
REFERENCE = 1.0
DISTURBANCE_AMPLITUDE, DISTURBANCE_START = 0.5, 2.0
#: The DOB's Q-filter: order and time constant [s].
Q_ORDER, Q_TAU = 3, 0.02
#: The shipped study whose hand-picked PID gains are design (d).
EXAMPLE = HERE.parent / "reports" / "examples" / "paper-third-order.toml"
#: Figures published in issue 10 (measured outside the toolkit): gains and the
#: worst-case ITAE of those gains as ``dobsmc simulate`` reports it (h = 1 ms).
PUBLISHED = {
    "CasADi minimax": (False, (7.4845, 26.7227, 4.9818), 0.3133),
    "Nelder-Mead minimax": (False, (9.066, 30.843, 4.499), 0.3445),
    "nominal-only": (False, (10.849, 47.627, 9.906), 0.502),
    "CasADi minimax, DOB": (True, (3.4441, 3.3148, 1.2664), 0.1484),
}
#: The keys of the nominal-only rows tuned on the continuous loop and published in the issue.
CONTINUOUS_NOMINAL, QUOTED = "b'", "b''"
#: Nelder-Mead's ``fatol`` (scipy's default), the peers' convergence tolerance on the objective.
NM_FATOL = 1e-4
#: The key of the lsim Nelder-Mead minimax row.
LSIM_MINIMAX = "c'"
#: Objective value given to the peers for a closed loop that is not stable.
UNSTABLE = 1e6


def cpu_seconds() -> float:
    """User + system CPU seconds of this process and of its children that have finished."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def disturbance() -> Step:
    """The benchmark's input disturbance: 0.5 from t = 2 s."""
    return Step(DISTURBANCE_AMPLITUDE, start=DISTURBANCE_START)


def dob_value() -> DOB:
    """``Q = 1/(0.02 s + 1)³`` with ``Pn`` the nominal plant (the box centre)."""
    return DOB.umeno_hori(FAMILY.nominal(), Q_ORDER, Q_TAU)


def scenario_plants() -> tuple[TransferFunction, ...]:
    """The 8 distinct Kharitonov vertex plants of :data:`FAMILY`."""
    return tuple(v.tf for v in FAMILY.vertices())


def pid(gains: Sequence[float]) -> PID:
    """The benchmark's PID with gains ``(kp, ki, kd)``."""
    kp, ki, kd = (float(g) for g in gains)
    return PID(kp, ki, kd, n=DERIVATIVE_FILTER)


# --------------------------------------------------------------------------- the common evaluator


def vertex_itae(designs: Sequence[tuple[Sequence[float], bool]], plants: Sequence[TransferFunction] | None = None,
                *, sample_time: float = H) -> np.ndarray:
    """ITAE of every design on every plant, as ``dobsmc simulate`` reports it.

    One :func:`design.simulation.simulate.simulate` batch (digital PID at ``sample_time``,
    exact ZOH plant, analog DOB) and :func:`design.simulation.metrics.compute_metrics`'s
    ``itae`` (trapezoid on the samples).

    Parameters
    ----------
    designs : sequence of (gains, with_dob)
        ``gains = (kp, ki, kd)``; ``with_dob`` runs the loop inside the DOB.
    plants : sequence of TransferFunction, optional
        Default :func:`scenario_plants`.
    sample_time : float
        h [s].

    Returns
    -------
    ndarray (len(designs), len(plants))
    """
    plants = scenario_plants() if plants is None else tuple(plants)
    dob = dob_value()
    runs = [Run(p, Strategy(pid(g), None, dob if with_dob else None), disturbance(), REFERENCE)
            for g, with_dob in designs for p in plants]
    tr = simulate(runs, horizon=HORIZON, sample_time=sample_time, record=("y", "u", "d_hat", "d"))
    itae = np.empty(len(runs))
    itae[list(tr.input_index)] = compute_metrics(tr).column("itae")  # rows are in the simulator's order
    return itae.reshape(len(designs), len(plants))


def worst_itae(gains: Sequence[float], *, with_dob: bool) -> float:
    """Worst case over the vertex plants of :func:`vertex_itae` for one design."""
    return float(vertex_itae([(gains, with_dob)]).max())


# --------------------------------------------------------------------------- the peers' fast evaluator


def _companion(num: np.ndarray, den: np.ndarray):
    """Controllable canonical (A, B, C, D) of a proper ``num/den`` (descending powers)."""
    A, B, C, D = signal.tf2ss(num, den)
    return np.atleast_2d(A), np.atleast_2d(B), np.atleast_2d(C), np.atleast_2d(D)


def analog_part(plant: TransferFunction, dob: DOB | None):
    """The continuous-time part of the loop, inputs ``(u_c, d)``, output ``y``: ``(A, B, C)``.

    Without DOB the plant ``ẋ = A x + B (u_c + d)``. With the DOB (paper
    Fig. 1) ``u = u_c − d̂``, ``d̂ = (Q/Pn)·y − Q·u`` and the plant input
    ``u + d``: the plant, ``Q/Pn`` (proper: reldeg Q = reldeg Pn) and ``Q``
    (strictly proper) in controllable canonical form, stacked.
    """
    Ap, Bp, Cp, _ = _companion(plant.num.to_float(), plant.den.to_float())
    if dob is None:
        return Ap, np.hstack([Bp, Bp]), Cp
    nq, dq = dob.q.num.to_float(), dob.q.den.to_float()
    nn, dn = dob.pn.num.to_float(), dob.pn.den.to_float()
    Af, Bf, Cf, Df = _companion(np.convolve(nq, dn), np.convolve(dq, nn))  # Q/Pn
    Aq, Bq, Cq, _ = _companion(nq, dq)
    n_p, n_f, n_q = len(Ap), len(Af), len(Aq)
    # u = u_c − Cf xf − Df Cp xp + Cq xq  (as a row over the state (xp, xf, xq), and its u_c column)
    u_row = np.hstack([-Df @ Cp, -Cf, Cq])
    A = np.zeros((n_p + n_f + n_q,) * 2)
    B = np.zeros((n_p + n_f + n_q, 2))
    A[:n_p, :n_p] = Ap
    A[:n_p] += Bp @ u_row
    A[n_p:n_p + n_f, :n_p] = Bf @ Cp
    A[n_p:n_p + n_f, n_p:n_p + n_f] = Af
    A[n_p + n_f:, n_p + n_f:] = Aq
    A[n_p + n_f:] += Bq @ u_row
    B[:n_p, 0] = Bp[:, 0]
    B[:n_p, 1] = Bp[:, 0]
    B[n_p + n_f:, 0] = Bq[:, 0]
    C = np.hstack([Cp, np.zeros((1, n_f + n_q))])
    return A, B, C


def zero_order_hold(A: np.ndarray, B: np.ndarray, h: float):
    """``(Ad, Bd)`` of ``ẋ = A x + B w`` with ``w`` held over each sample (exact)."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * h, B * h
    E = expm(M)
    return E[:n, :n], E[:n, n:]


@dataclass
class SampledLoopITAE:
    """ITAE of the sampled-data PID loop on several plants, in closed form (the peers' objective).

    The loop :func:`design.simulation.simulate.simulate` runs: at every ``t_k = k·h`` the
    digital PID (forward-Euler integral, backward-Euler filtered derivative,
    :func:`design.control.laws.pid_step`) reads ``e_k = r − y(t_k)`` and its command
    is held over the sample; the plant (and DOB) are integrated exactly
    (:func:`zero_order_hold`). The loop is then linear and time invariant,
    ``z_{k+1} = Φ z_k + Γ w_k`` with ``w = (r, d)`` piecewise constant, so the
    response to a step of ``w`` from sample ``k₀`` is
    ``y_k = C v − C Φ^(k−k₀) v`` with ``v = (I − Φ)⁻¹ Γ w``. The rows
    ``C Φ^k`` for all k are products of ``C Φ^(B j)`` and ``Φ^m`` (``m < B``),
    about 2·√K small matrix products per evaluation, batched over the plants.

    Parameters
    ----------
    plants : sequence of TransferFunction
    dob : DOB or None
    h, horizon : float
        Sample time and horizon [s].

    Attributes
    ----------
    evaluations : int
        Calls so far (each evaluates every plant).
    """

    plants: Sequence[TransferFunction]
    dob: DOB | None
    h: float = H
    horizon: float = HORIZON
    evaluations: int = field(default=0, init=False)

    def __post_init__(self):
        parts = [analog_part(p, self.dob) for p in self.plants]
        self._n = parts[0][0].shape[0]
        Ad, Bd, C = [], [], []
        for A, B, Cy in parts:
            a, b = zero_order_hold(A, B, self.h)
            Ad.append(a), Bd.append(b), C.append(Cy[0])
        self._Ad, self._Bd, self._C = np.array(Ad), np.array(Bd), np.array(C)
        self._K = int(round(self.horizon / self.h))
        self._k0 = int(round(DISTURBANCE_START / self.h))
        self._block = int(math.ceil(math.sqrt(self._K + 1)))
        self._t = np.arange(self._K + 1) * self.h

    def __call__(self, gains: Sequence[float]) -> np.ndarray:
        """Per-plant ITAE of ``gains = (kp, ki, kd)``; :data:`UNSTABLE` where the loop is unstable."""
        self.evaluations += 1
        y = self.outputs(gains)
        if y is None:
            return np.full(len(self.plants), UNSTABLE)
        return trapezoid(self._t * np.abs(REFERENCE - y), self._t, axis=1)

    def closed_loop(self, gains: Sequence[float]):
        """``(Φ, Γ, Cz)`` batched over the plants; the state is ``(x, I, D_{k−1}, e_{k−1})``."""
        kp, ki, kd = (float(g) for g in gains)
        h, nf = self.h, DERIVATIVE_FILTER
        a = 1.0 / (1.0 + nf * h)
        P, n = len(self.plants), self._n
        Ad, Bu, Bd, C = self._Ad, self._Bd[:, :, 0], self._Bd[:, :, 1], self._C
        N = n + 3
        # e_k = r − C x_k; D_k = a (D_{k−1} + kd N (e_k − e_{k−1})); u_k = kp e_k + I_k + D_k
        # rows over (x, I, D_{k−1}, e_{k−1}, r): e, D, u
        e_row = np.zeros((P, N + 1))
        e_row[:, :n], e_row[:, N] = -C, 1.0
        d_row = a * kd * nf * e_row
        d_row[:, n + 1] += a
        d_row[:, n + 2] -= a * kd * nf
        u_row = kp * e_row + d_row
        u_row[:, n] += 1.0
        M = np.zeros((P, N, N + 2))  # columns: state, r, d
        M[:, :n, :n] = Ad
        M[:, :n, :N + 1] += Bu[:, :, None] * u_row[:, None, :]
        M[:, :n, N + 1] = Bd
        M[:, n, :N + 1] = h * ki * e_row
        M[:, n, n] += 1.0
        M[:, n + 1, :N + 1] = d_row
        M[:, n + 2, :N + 1] = e_row
        Cz = np.zeros((P, N))
        Cz[:, :n] = C
        return M[:, :, :N], M[:, :, N:], Cz

    def outputs(self, gains: Sequence[float]) -> np.ndarray | None:
        """``y_k`` on every plant, shape (plants, K + 1); None if some closed loop is not stable."""
        Phi, Gamma, Cz = self.closed_loop(gains)
        if np.max(np.abs(np.linalg.eigvals(Phi))) >= 1.0:
            return None
        P, N = Cz.shape
        eye = np.eye(N)
        w = np.array([REFERENCE, DISTURBANCE_AMPLITUDE])
        v = np.linalg.solve(eye - Phi, Gamma * w)  # (P, N, 2): one column per input step
        B, K = self._block, self._K
        W = np.empty((P, N, B, 2))  # Φ^m v, m < B
        W[:, :, 0] = v
        for m in range(1, B):
            W[:, :, m] = Phi @ W[:, :, m - 1]
        PhiB = np.linalg.matrix_power(Phi, B)
        J = (K + 1 + B - 1) // B
        R = np.empty((P, J, 1, N))  # C Φ^(B j)
        R[:, 0, 0] = Cz
        for j in range(1, J):
            R[:, j] = R[:, j - 1] @ PhiB
        G = (R[:, :, 0] @ W.reshape(P, N, 2 * B)).reshape(P, J * B, 2)[:, :K + 1]  # C Φ^k v
        steady = (Cz[:, None, :] @ v)[:, 0]
        y = steady[:, None, 0] - G[:, :, 0]
        k0 = self._k0
        y[:, k0:] += steady[:, None, 1] - G[:, :K + 1 - k0, 1]
        return y


# --------------------------------------------------------------------------- the continuous-time peer (c′)


def _add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    n = max(len(a), len(b))
    return np.pad(a, (n - len(a), 0)) + np.pad(b, (n - len(b), 0))


@dataclass
class ContinuousLoopITAE:
    """ITAE of the continuous-time PID loop by ``scipy.signal.lsim`` on its closed-loop transfer functions.

    ``y = (G_r·r + G_d·d)`` with ``C = Kp + Ki/s + Kd·N·s/(s + N)`` and, with
    ``P = N/D``: without DOB ``G_r = C P/(1 + C P)``, ``G_d = P/(1 + C P)``;
    with the DOB (``Pn = Nn/Dn``, ``Q = NQ/DQ``) the inner loop is
    ``y = (N Nn DQ·u_c + N Nn (DQ − NQ)·d)/Δ``, ``Δ = D Nn (DQ − NQ) + N NQ Dn``,
    closed by C. numpy polynomial algebra, then one two-input ``lsim`` per plant.
    """

    # the fields of SampledLoopITAE: the two evaluate one problem, each its own way, and are compared
    plants: Sequence[TransferFunction]
    dob: DOB | None
    h: float = H
    horizon: float = HORIZON
    evaluations: int = field(default=0, init=False)

    def __post_init__(self):
        self._t = np.arange(int(round(self.horizon / self.h)) + 1) * self.h
        self._u = np.column_stack([np.full_like(self._t, REFERENCE),
                                   np.where(self._t >= DISTURBANCE_START, DISTURBANCE_AMPLITUDE, 0.0)])
        self._inner = []
        for p in self.plants:
            num, den = p.num.to_float(), p.den.to_float()
            if self.dob is None:
                self._inner.append((num, num, den))
                continue
            nq, dq = self.dob.q.num.to_float(), self.dob.q.den.to_float()
            nn, dn = self.dob.pn.num.to_float(), self.dob.pn.den.to_float()
            dqm = _add(dq, -nq)
            delta = _add(np.convolve(np.convolve(den, nn), dqm), np.convolve(np.convolve(num, nq), dn))
            self._inner.append((np.convolve(np.convolve(num, nn), dq), np.convolve(np.convolve(num, nn), dqm), delta))

    def __call__(self, gains: Sequence[float]) -> np.ndarray:
        """Per-plant ITAE of ``gains``; :data:`UNSTABLE` where the loop is unstable."""
        self.evaluations += 1
        kp, ki, kd = (float(g) for g in gains)
        nf = DERIVATIVE_FILTER
        dc = np.array([1.0, nf, 0.0])  # s (s + N)
        nc = _add(kp * np.array([1.0, nf, 0.0]), _add(ki * np.array([1.0, nf]), kd * nf * np.array([1.0, 0.0, 0.0])))
        out = []
        for bu, bd, a in self._inner:
            char = _add(np.convolve(a, dc), np.convolve(bu, nc))
            if np.max(np.roots(char).real) >= 0:
                return np.full(len(self.plants), UNSTABLE)
            # one lsim of the two-input loop: the transpose of the single-input, two-output realization
            num = np.vstack([_add(np.zeros(len(char)), np.convolve(bu, nc)), _add(np.zeros(len(char)), np.convolve(bd, dc))])
            with warnings.catch_warnings():  # the numerators' leading zeros, stripped by scipy's normalize
                warnings.simplefilter("ignore", signal.BadCoefficients)
                A, B, C, D = signal.tf2ss(num, char)
            _, y, _ = signal.lsim((A.T, C.T, B.T, D.T), self._u, self._t)
            out.append(trapezoid(self._t * np.abs(REFERENCE - y), self._t))
        return np.array(out)


# --------------------------------------------------------------------------- the designs


@dataclass(frozen=True)
class Design:
    """One row of the table.

    Attributes
    ----------
    label : str
    gains : tuple of float
        ``(kp, ki, kd)``.
    wall : float or None
        Seconds to obtain the gains (None for hand-picked ones).
    objective : float or None
        The design method's own worst case (its optimizer's value).
    detail : str
        Evaluations, status, timings split.
    hit_limit : bool
        The optimizer stopped at its evaluation limit.
    cpu : float or None
        CPU seconds of this process (all its threads) and its finished
        children (the C compiler) over the same span.
    """

    label: str
    gains: tuple
    wall: float | None
    objective: float | None = None
    detail: str = ""
    hit_limit: bool = False
    cpu: float | None = None


def nelder_mead(label: str, evaluator: Callable[[Sequence[float]], np.ndarray], x0: Sequence[float],
                maxfev: int, t_setup: tuple[float, float] = (0.0, 0.0), bounds=None) -> Design:
    """``scipy.optimize.minimize(method="Nelder-Mead")`` of ``max(evaluator(x))`` within ``bounds``
    (default :data:`GAIN_BOUNDS` for each PID gain).

    scipy's default tolerances (``xatol = fatol = 1e-4``); ``t_setup`` (wall
    and CPU seconds of the evaluator's construction) is added to the times.
    """
    t0, c0 = time.perf_counter(), cpu_seconds()
    res = optimize.minimize(lambda x: float(np.max(evaluator(x))), np.asarray(x0, float), method="Nelder-Mead",
                            bounds=list(bounds or [GAIN_BOUNDS] * 3),
                            options={"maxfev": maxfev, "fatol": NM_FATOL, "xatol": 1e-4})
    wall = t_setup[0] + time.perf_counter() - t0
    cpu = t_setup[1] + cpu_seconds() - c0
    hit = res.nfev >= maxfev or "maximum" in str(res.message).lower()
    return Design(label, tuple(float(x) for x in res.x), wall, float(res.fun),
                  f"{res.nfev} evaluations ({evaluator.evaluations} calls of all plants), {res.message}", hit, cpu)


def peer_minimax(kind: str, with_dob: bool, x0: Sequence[float], maxfev: int, plants=None) -> Design:
    """Nelder–Mead on the worst case over ``plants`` (default the vertices) with the ``kind`` evaluator."""
    plants = scenario_plants() if plants is None else plants
    dob = dob_value() if with_dob else None
    t0, c0 = time.perf_counter(), cpu_seconds()
    ev = SampledLoopITAE(plants, dob) if kind == "sampled" else ContinuousLoopITAE(plants, dob)
    return nelder_mead(kind, ev, x0, maxfev, (time.perf_counter() - t0, cpu_seconds() - c0))


def _example_controllers():
    """The controllers of the shipped study :data:`EXAMPLE` (reports' loader and builder)."""
    from reports.study import load_study
    from reports.study.builder import build_study

    return build_study(load_study(EXAMPLE)).controllers


def example_gains() -> dict[bool, tuple[float, float, float]]:
    """The PID gains of the shipped study :data:`EXAMPLE`, without and with the DOB (no low-pass filter)."""
    out = {}
    for c in _example_controllers():
        if isinstance(c.value, PID) and c.lpf is None and c.dob not in out:
            out[c.dob] = (float(c.value.kp), float(c.value.ki), float(c.value.kd))
    return out


def certifier(with_dob: bool, *, margin=0, samples: int = 2000, seed: int = 0):
    """``controller value -> CertifierVerdict``: :func:`verify.certify.certify` of the PID loop over the box.

    As a study certifies it (``[verification]`` defaults of the shipped
    study: margin 0, 2,000 samples, seed 0), with the DOB when ``with_dob``.
    """
    from design.synthesis import CertifierVerdict
    from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
    from verify.certify import certify
    from verify.robust.linear_controller import linear_controller
    from verify.robust.observer import disturbance_observer_of

    observer = disturbance_observer_of(dob_value()) if with_dob else None

    def decide(value):
        cert = certify(FAMILY, linear_controller(value, FAMILY), dob=observer, margin=margin,
                       samples=samples, seed=seed, edge_fraction=FALSIFICATION_EDGE_FRACTION,
                       balancing_sweeps=BALANCING_SWEEPS)
        cx = cert.counterexample
        plant = None if cx is None or cx.num is None else TransferFunction(cx.num, cx.den)
        return CertifierVerdict(cert.certified, cert.reason, plant)

    return decide


def dobsmc_minimax(with_dob: bool, *, compile: bool = True, certified: bool = True, progress=None):
    """dobsmc's minimax design (a): the :class:`~design.synthesis.Synthesis`, the call's wall and CPU seconds.

    Default :class:`~design.synthesis.SynthesisOptions` but for ``compile``
    (False: CasADi's virtual machine instead of the horizon compiled to C).
    """
    from design.synthesis import SynthesisOptions, SynthesisProblem, synthesize

    free = FreeGain(*GAIN_BOUNDS)
    problem = SynthesisProblem(FAMILY, PID(free, free, free, n=DERIVATIVE_FILTER),
                               dob=dob_value() if with_dob else None,
                               disturbances=(("step", disturbance()),), reference=REFERENCE,
                               horizon=HORIZON, sample_time=H, name="benchmark PID" + (" + DOB" if with_dob else ""))
    check = certifier(with_dob) if certified else None
    t0, c0 = time.perf_counter(), cpu_seconds()
    result = synthesize(problem, certifier=check, options=SynthesisOptions(compile=compile), progress=progress)
    return result, time.perf_counter() - t0, cpu_seconds() - c0


def dobsmc_design(with_dob: bool, *, compile: bool = True, certified: bool = True) -> tuple[Design, object]:
    """(a) as a :class:`Design` row, and the synthesis result."""
    result, wall, cpu = dobsmc_minimax(with_dob, compile=compile, certified=certified)
    g = result.gains
    tm = result.timings
    split = " / ".join(f"{k} {tm[k]:.2f} s" for k in ("build", "solve", "certify", "simulate") if k in tm)
    iters = sum(r.iterations for r in result.rounds)
    detail = (f"{split}; success={result.success}, status {result.status}, certified={result.certified}, "
              f"{len(result.rounds)} round(s), {iters} IPOPT iterations, {len(result.scenario_costs)} scenarios; "
              f"its own simulated worst case {result.simulated_worst:.6f}")
    return Design("dobsmc", (float(g["kp"]), float(g["ki"]), float(g["kd"])), wall,
                  float(result.worst_cost), detail, cpu=cpu), result


@contextlib.contextmanager
def compile_cache(folder: str):
    """Point :func:`design.synthesis.compiled.cache_folder` (``$DOBSMC_CACHE``) at ``folder`` for a while."""
    before = os.environ.get("DOBSMC_CACHE")
    os.environ["DOBSMC_CACHE"] = folder
    try:
        yield folder
    finally:
        if before is None:
            os.environ.pop("DOBSMC_CACHE", None)
        else:
            os.environ["DOBSMC_CACHE"] = before


# --------------------------------------------------------------------------- the run


@dataclass
class Section:
    """The designs of one loop (without or with DOB), their evaluated worst cases (and, for the M-SMC,
    the worst of every metric in ``extra`` and the in-layer limit on K)."""

    with_dob: bool
    designs: dict
    worst: dict = field(default_factory=dict)
    synthesis: object = None
    extra: dict = field(default_factory=dict)
    k_limit: float | None = None


def run_section(with_dob: bool, maxfev: int, lsim: bool, vm: bool, log=print) -> Section:
    """Every design of one loop, then their worst cases by :func:`vertex_itae` in one batch."""
    tag = "with DOB" if with_dob else "without DOB"
    designs = {}
    with tempfile.TemporaryDirectory() as folder, compile_cache(folder):
        log(f"[{tag}] (a) dobsmc synthesize, first call (empty compile cache) ...")
        designs["a0"], _ = dobsmc_design(with_dob)
        log(f"[{tag}] (a) dobsmc synthesize, second call (cached library) ...")
        designs["a"], synthesis = dobsmc_design(with_dob)
    if vm:
        log(f"[{tag}] (a) dobsmc synthesize, compile=False (CasADi virtual machine) ...")
        designs["a-vm"], _ = dobsmc_design(with_dob, compile=False)
    example = example_gains()[with_dob]
    nominal = (FAMILY.nominal(),)
    log(f"[{tag}] (b) nominal-only, sampled-data evaluator ...")
    designs["b"] = peer_minimax("sampled", with_dob, example, maxfev, plants=nominal)
    log(f"[{tag}] (b') nominal-only, lsim on the continuous loop ...")
    designs["b'"] = peer_minimax("lsim", with_dob, example, maxfev, plants=nominal)
    if not with_dob:
        designs["b''"] = Design("issue 10's nominal-only", PUBLISHED["nominal-only"][1], None, None,
                                "published gains (tuned outside the toolkit on the continuous loop)")
    log(f"[{tag}] (c) Nelder-Mead minimax, sampled-data evaluator ...")
    designs["c"] = peer_minimax("sampled", with_dob, example, maxfev)
    if lsim:
        log(f"[{tag}] (c') Nelder-Mead minimax, lsim on the continuous loop ...")
        designs["c'"] = peer_minimax("lsim", with_dob, example, maxfev)
    designs["d"] = Design("shipped example", example, None, None, f"{EXAMPLE.name}")
    keys = list(designs)
    itae = vertex_itae([(designs[k].gains, with_dob) for k in keys])
    return Section(with_dob, designs, {k: float(v) for k, v in zip(keys, itae.max(axis=1))}, synthesis)


LABELS = {
    "a0": "(a) dobsmc minimax, first call (traces, compiles C into an empty cache)",
    "a": "(a) dobsmc minimax, second call (cached compiled library)",
    "a-vm": "(a) dobsmc minimax, compile=False (CasADi virtual machine)",
    "b": "(b) nominal-only: Nelder-Mead, nominal plant, sampled-data loop",
    "b'": "(b') nominal-only: Nelder-Mead, nominal plant, continuous loop (lsim)",
    "c": "(c) Nelder-Mead minimax, sampled-data loop (closed form)",
    "c'": "(c') Nelder-Mead minimax, continuous loop (lsim)",
    "d": "(d) shipped example, hand-picked",
    "b''": "(b'') issue 10's published nominal-only gains",
}


def verdicts(sec: Section) -> list[str]:
    """One line per goal of the issue: met / not met, with the numbers."""
    w, d = sec.worst, sec.designs

    def below(peer):
        return 1 - w["a"] / w[peer]

    def met(ok):
        return "met" if ok else "NOT MET"

    context = f"vs (b'), tuned on the continuous loop, {w[CONTINUOUS_NOMINAL]:.4f}: " \
              f"{100 * below(CONTINUOUS_NOMINAL):.1f} % below"
    if QUOTED in w:
        context += f"; vs (b''), {w[QUOTED]:.4f}: {100 * below(QUOTED):.1f} % below"
    out = [f"(a) worst case >= 20 % below (b): {met(below('b') >= 0.20)} "
           f"({w['a']:.4f} vs {w['b']:.4f}: {100 * below('b'):.1f} % below; {context})",
           f"  the independent minimax (c) is {100 * (1 - w['c'] / w['b']):.1f} % below (b): the gap to (b) is "
           f"what minimax can gain over nominal-only tuning on this objective"]
    out.append(f"(a) worst case no higher than (c) (within (c)'s fatol {NM_FATOL:g}): "
               f"{met(w['a'] <= w['c'] + NM_FATOL)} ({w['a']:.6f} vs {w['c']:.6f}: {w['a'] - w['c']:+.1e})")
    for key, what in (("a", "second call"), ("a0", "first call")):
        ratio, cpu_ratio = d["c"].wall / d[key].wall, d["c"].cpu / d[key].cpu
        out.append(f"(c) >= 10x slower than (a), {what}: {met(ratio >= 10)} "
                   f"((c) {d['c'].wall:.2f} s / (a) {d[key].wall:.2f} s = {ratio:.2f}x wall; "
                   f"CPU {d['c'].cpu:.2f} s / {d[key].cpu:.2f} s = {cpu_ratio:.2f}x)")
    if "c'" in d:
        lsim_wall = d["c'"].wall
        out.append(f"  for context, the lsim peer (c'): {lsim_wall:.2f} s = {lsim_wall / d['a'].wall:.1f}x (a)'s "
                   f"second call, {lsim_wall / d['a0'].wall:.1f}x its first (CPU "
                   f"{d[LSIM_MINIMAX].cpu / d['a'].cpu:.1f}x, {d[LSIM_MINIMAX].cpu / d['a0'].cpu:.1f}x)")
    if "a-vm" in d:
        out.append(f"  compiled vs virtual machine: (a) compile=False {d['a-vm'].wall:.2f} s = "
                   f"{d['a-vm'].wall / d['a'].wall:.1f}x the cached compiled call "
                   f"(CPU {d['a-vm'].cpu / d['a'].cpu:.1f}x)")
    target = PUBLISHED["CasADi minimax, DOB" if sec.with_dob else "CasADi minimax"][2]
    out.append(f"(a) worst case <= the issue's {target:g}: {met(w['a'] <= target)} ({w['a']:.4f})")
    limit = 10.0 if sec.with_dob else 2.0
    certified = sec.synthesis is not None and sec.synthesis.certified
    out.append(f"(a) synthesized and certified in under {limit:g} s: "
               f"{met(certified and d['a'].wall < limit and d['a0'].wall < limit)} "
               f"(certified={certified}; first call {d['a0'].wall:.2f} s, second {d['a'].wall:.2f} s; "
               f"CPU {d['a0'].cpu:.2f} s, {d['a'].cpu:.2f} s)")
    return out


def table(sec: Section) -> list[str]:
    """The rows of one section (markdown)."""
    rows = ["| design | Kp | Ki | Kd | worst-case ITAE (simulate, h = 1 ms) | own objective | wall | CPU |",
            "|---|---|---|---|---|---|---|---|"]
    for k, des in sec.designs.items():
        kp, ki, kd = des.gains
        wall = f"{des.wall:.2f} s" if des.wall is not None else "—"
        cpu = f"{des.cpu:.2f} s" if des.cpu is not None else "—"
        own = f"{des.objective:.6f}" if des.objective is not None else "—"
        lim = " (hit maxfev)" if des.hit_limit else ""
        rows.append(f"| {LABELS[k]}{lim} | {kp:.4f} | {ki:.4f} | {kd:.4f} | {sec.worst[k]:.6f} | {own} | {wall} | {cpu} |")
    return rows


# --------------------------------------------------------------------------- M-SMC (--msmc)

#: M-SMC ``u = u_eq + K·S/(|S| + ε)`` with the surface ``S = ë + c0·ė + c1·e``: ε, and the bounds of (c0, c1, K).
MSMC_WIDTH = 0.05
MSMC_BOUNDS = ((0.1, 50.0), (0.1, 200.0), (0.1, 50.0))
#: The metrics shown for the sliding designs (worst over the vertex plants).
MSMC_METRICS = ("itae", "tv_u", "hf_share_u")


def msmc(x: Sequence[float]) -> MSMC:
    """The benchmark's M-SMC with ``x = (c0, c1, K)``."""
    return MSMC((float(x[0]), float(x[1])), float(x[2]), "sigmoid", MSMC_WIDTH)


def in_layer_gain_limit(plants: Sequence[TransferFunction], h: float = H) -> float:
    """The largest K with ``|b|max·K·h/ε <= 1``: the limit :func:`design.synthesis.synthesize` puts on a
    boundary-layer law (its sampled gain inside the layer, ``design/synthesis/minimax.py``; the
    surface's leading coefficient is 1), with ``|b|max`` the largest high-frequency gain of ``plants``."""
    b_max = max(abs(float(p.num.coeffs[0]) / float(p.den.coeffs[0])) for p in plants)
    return MSMC_WIDTH / (b_max * h)


def msmc_metrics(designs: Sequence[tuple[Sequence[float], bool]],
                 plants: Sequence[TransferFunction] | None = None) -> np.ndarray:
    """:data:`MSMC_METRICS` of every M-SMC design on every plant by :func:`design.simulation.simulate.simulate` at 1 ms.

    The equivalent control's model is the nominal plant. Returns ``(designs, plants, metrics)``.
    """
    plants = scenario_plants() if plants is None else tuple(plants)
    dob, nominal = dob_value(), FAMILY.nominal()
    runs = [Run(p, Strategy(msmc(x), None, dob if with_dob else None), disturbance(), REFERENCE, nominal=nominal)
            for x, with_dob in designs for p in plants]
    tr = simulate(runs, horizon=HORIZON, sample_time=H, record=("y", "u", "d_hat", "d"))
    table = compute_metrics(tr)
    out = np.empty((len(runs), len(MSMC_METRICS)))
    out[list(tr.input_index)] = np.column_stack([table.column(m) for m in MSMC_METRICS])
    return out.reshape(len(designs), len(plants), len(MSMC_METRICS))


@dataclass
class SimulatedITAE:
    """Per-plant ITAE of an M-SMC by the batch simulator (the nonlinear law has no closed form).

    Unstable or diverged runs give :data:`UNSTABLE`.
    """

    plants: Sequence[TransferFunction]
    with_dob: bool
    evaluations: int = field(default=0, init=False)

    def __call__(self, x: Sequence[float]) -> np.ndarray:
        """Per-plant ITAE of ``x = (c0, c1, K)`` (``compute_metrics``' trapezoid, on ``y`` alone)."""
        self.evaluations += 1
        dob, nominal = dob_value() if self.with_dob else None, FAMILY.nominal()
        runs = [Run(p, Strategy(msmc(x), None, dob), disturbance(), REFERENCE, nominal=nominal) for p in self.plants]
        tr = simulate(runs, horizon=HORIZON, sample_time=H, record=("y",))
        t = np.asarray(tr.time)
        itae = trapezoid(t * np.abs(REFERENCE - np.asarray(tr.y)), t, axis=1)
        return np.where(np.isfinite(itae), np.minimum(itae, UNSTABLE), UNSTABLE)


def msmc_section(with_dob: bool, maxfev: int, log=print) -> Section:
    """(a), (b), (c) and (d) for the M-SMC; (c) twice: within (a)'s in-layer limit on K, and without it."""
    from design.synthesis import SynthesisProblem, synthesize

    tag = f"M-SMC {'with' if with_dob else 'without'} DOB"
    plants = scenario_plants()
    k_limit = in_layer_gain_limit(plants)
    example = next(tuple(float(v) for v in (*c.value.c, c.value.k)) for c in _example_controllers()
                   if isinstance(c.value, MSMC) and c.lpf is None and c.dob == with_dob)
    designs = {}
    free = [FreeGain(*b) for b in MSMC_BOUNDS]
    problem = SynthesisProblem(FAMILY, MSMC((free[0], free[1]), free[2], "sigmoid", MSMC_WIDTH),
                               dob=dob_value() if with_dob else None, disturbances=(("step", disturbance()),),
                               reference=REFERENCE, horizon=HORIZON, sample_time=H, name=tag)
    log(f"[{tag}] (a) dobsmc synthesize ...")
    with tempfile.TemporaryDirectory() as folder, compile_cache(folder):
        t0, c0 = time.perf_counter(), cpu_seconds()
        result = synthesize(problem, certifier=certifier(with_dob))
        wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    g = result.gains
    tm = result.timings
    designs["a"] = Design("dobsmc", (float(g["c"][0]), float(g["c"][1]), float(g["k"])), wall,
                          float(result.worst_cost),
                          " / ".join(f"{k} {tm[k]:.2f} s" for k in ("build", "solve", "certify", "simulate") if k in tm)
                          + f"; status {result.status}, certified={result.certified}", cpu=cpu)
    bounds_in_layer = [MSMC_BOUNDS[0], MSMC_BOUNDS[1], (MSMC_BOUNDS[2][0], k_limit)]
    start = (example[0], example[1], min(example[2], k_limit))
    for key, what, plant_set, bounds in (("b", "nominal-only", (FAMILY.nominal(),), bounds_in_layer),
                                         ("c", "Nelder-Mead minimax, K within the in-layer limit", plants,
                                          bounds_in_layer),
                                         ("c-free", "Nelder-Mead minimax, K up to its bound", plants, None)):
        log(f"[{tag}] ({key}) {what} ...")
        t0, c0 = time.perf_counter(), cpu_seconds()
        ev = SimulatedITAE(plant_set, with_dob)
        designs[key] = nelder_mead(key, ev, start if bounds else example, maxfev,
                                   (time.perf_counter() - t0, cpu_seconds() - c0), bounds=bounds or MSMC_BOUNDS)
    designs["d"] = Design("shipped example", example, None, None, f"{EXAMPLE.name}")
    keys = list(designs)
    metrics = msmc_metrics([(designs[k].gains, with_dob) for k in keys]).max(axis=1)
    sec = Section(with_dob, designs, {k: float(m[0]) for k, m in zip(keys, metrics)}, result)
    sec.extra = {k: m for k, m in zip(keys, metrics)}
    sec.k_limit = k_limit
    return sec


MSMC_LABELS = {
    "a": "(a) dobsmc minimax",
    "b": "(b) nominal-only: Nelder-Mead, nominal plant, K within the in-layer limit",
    "c": "(c) Nelder-Mead minimax, K within the in-layer limit",
    "c-free": "(c) Nelder-Mead minimax, K up to 50 (no in-layer limit)",
    "d": "(d) shipped example, hand-picked",
}


def msmc_table(sec: Section) -> list[str]:
    """The rows and verdicts of one M-SMC section (markdown)."""
    rows = [f"In-layer limit of (a): K <= {sec.k_limit:.5f} (|b|max·K·h/ε <= 1).", "",
            "| design | c0 | c1 | K | worst ITAE | worst tv_u | worst hf_share_u | own objective | wall | CPU |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for k, des in sec.designs.items():
        c0, c1, gain = des.gains
        itae, tv, hf = sec.extra[k]
        wall = f"{des.wall:.2f} s" if des.wall is not None else "—"
        cpu = f"{des.cpu:.2f} s" if des.cpu is not None else "—"
        own = f"{des.objective:.6f}" if des.objective is not None else "—"
        lim = " (hit maxfev)" if des.hit_limit else ""
        rows.append(f"| {MSMC_LABELS[k]}{lim} | {c0:.4f} | {c1:.4f} | {gain:.4f} | {itae:.6f} | {tv:.4g} | "
                    f"{hf:.3f} | {own} | {wall} | {cpu} |")
    rows.append("")
    rows += [f"- {MSMC_LABELS[k]}: {d.detail}" for k, d in sec.designs.items() if d.detail]
    w, d = sec.worst, sec.designs
    rows += ["",
             f"- (a) no higher than (c) within the same limit (within fatol {NM_FATOL:g}): "
             f"{'met' if w['a'] <= w['c'] + NM_FATOL else 'NOT MET'} ({w['a']:.6f} vs {w['c']:.6f})",
             f"- (a) below (b): {100 * (1 - w['a'] / w['b']):.1f} %; below the shipped example (d): "
             f"{100 * (1 - w['a'] / w['d']):.1f} %",
             f"- (c)/(a) wall: {d['c'].wall / d['a'].wall:.2f}x (CPU {d['c'].cpu / d['a'].cpu:.2f}x)"]
    return rows


def source_version() -> str:
    """The checkout's commit, and whether ``design/`` differs from it (``git``; "unknown" without it)."""
    import subprocess

    try:
        head = subprocess.run(["git", "-C", str(HERE.parent), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(HERE.parent), "status", "--porcelain", "--", "design"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "commit unknown"
    return f"commit {head or 'unknown'}" + (" + uncommitted changes in design/" if dirty else "")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maxfev", type=int, default=3000, help="evaluation limit of each Nelder-Mead run")
    ap.add_argument("--lsim", action="store_true",
                    help="also run the Nelder-Mead minimax on the continuous loop with lsim (c'; minutes)")
    ap.add_argument("--vm", action="store_true",
                    help="also run (a) with compile=False (CasADi's virtual machine; minutes)")
    ap.add_argument("--msmc", action="store_true",
                    help="also compare M-SMC designs (c0, c1, K free; Nelder-Mead on the batch simulator; minutes)")
    ap.add_argument("--msmc-maxfev", type=int, default=300, help="evaluation limit of each M-SMC Nelder-Mead run")
    ap.add_argument("--write-readme", action="store_true", help="write the numbers into benchmarks/README.md")
    args = ap.parse_args(argv)
    import casadi

    machine = (f"{platform.machine()}, {mp.cpu_count()} CPUs, python {platform.python_version()}, "
               f"numpy {np.__version__}, scipy {scipy.__version__}, casadi {casadi.__version__}; "
               f"dobsmc {source_version()}; load average at start {os.getloadavg()[0]:.1f}")
    print(f"machine: {machine}")
    check = vertex_itae([(g, dob) for dob, g, _ in PUBLISHED.values()]).max(axis=1)
    print("evaluator check against the issue's published figures:")
    for (name, (dob, g, ref)), got in zip(PUBLISHED.items(), check):
        print(f"  {name:22s} {g} -> {got:.4f} (published {ref:g})")
    sections = [run_section(dob, args.maxfev, args.lsim, args.vm) for dob in (False, True)]
    lines = []
    for sec in sections:
        head = f"PID {'with' if sec.with_dob else 'without'} DOB"
        lines += ["", f"**{head}**", ""] + table(sec) + [""]
        lines += [f"- {LABELS[k]}: {d.detail}" for k, d in sec.designs.items() if d.detail]
        lines += [""] + [f"- {v}" for v in verdicts(sec)]
    if args.msmc:
        for dob in (False, True):
            sec = msmc_section(dob, args.msmc_maxfev)
            lines += ["", f"**M-SMC (sigmoid, ε = {MSMC_WIDTH:g}) {'with' if dob else 'without'} DOB**", ""]
            lines += msmc_table(sec)
    print("\n".join(lines))
    if args.write_readme:
        _write_readme(machine, args.maxfev, check, lines)


def _write_readme(machine: str, maxfev: int, check, lines: list[str]) -> None:
    path = HERE / "README.md"
    start, end = "<!-- synthesis:begin -->", "<!-- synthesis:end -->"
    block = [start, "", f"Measured {time.strftime('%Y-%m-%d')} with `benchmarks/synthesis.py --write-readme` "
             f"({machine}; Nelder-Mead maxfev {maxfev}).", "",
             "Evaluator check (published gains → worst case by `design.simulation.simulate` at h = 1 ms): " + "; ".join(
                 f"{name} {got:.4f} (published {ref:g})"
                 for (name, (_, _, ref)), got in zip(PUBLISHED.items(), check)) + "."]
    block += lines + ["", end]
    block = "\n".join(block)
    write_block(path, start, end, block)


if __name__ == "__main__":
    main()
