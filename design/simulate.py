"""Batch closed-loop simulation of sampled-data controllers on plant members.

The model of one run
--------------------
The controller is **digital**: at every sample ``t_k = k·h`` it reads the
measurements, evaluates its law (:mod:`design.laws`) and holds the command
``u_c`` constant until ``t_{k+1}`` (zero-order hold). Everything else is
**continuous and linear** and is integrated *exactly*:

- the plant ``P`` (controllable canonical realization, strictly proper);
- the optional low-pass filter ``u_r = u_c/(τ s + 1)``;
- the optional DOB ``d̂ = Q/Pn·(y + ν) − Q·u``, ``u = u_r − d̂`` (analog, so
  it sees the continuous output);
- the plant input is ``u + d`` with the disturbance ``d``; the measured
  output is ``y + ν`` with measurement noise ``ν``.

These parts form one linear system ``ẋ = A x + B_v u_c + B_w (d, ν)``, which is
discretized per distinct structure with one matrix exponential of an
augmented matrix: zero-order hold on ``u_c``, first-order hold on the
piecewise-linear part of ``d`` (using its right limit at ``t_k`` and left limit
at ``t_{k+1}``, so steps and ramps are exact when their edges are on the grid,
which :func:`design.disturbances.check_on_grid` enforces) and on ``ν``, and
exact sinusoid responses (from the exponential of ``A`` augmented with a
harmonic oscillator). The result is the *exact* sampled-data trajectory, up
to round-off: no ODE solver, no step-size control to be confused by sign().

The batch
---------
All runs are stacked (state padded with zeros to the largest dimension) on
a grid ``(structure g, column)``: ``g`` is a distinct discretized structure
(plant member, LPF, DOB, measurement rows), and the columns of every
structure are grouped into law blocks — PID (per anti-windup kind) and
sliding (any switching function, any relative degree: surfaces are
zero-padded) — padded to a common width with inert dummy runs. Per sample,
one batched product ``[x; m]_{k+1} = z_k G_g`` (a small GEMM per structure)
with ``z_k = (x_k, u_c,k, d⁺_k, Δd_k, ν_k, Δν_k, Σa·sin θ_k, Σa·cos θ_k per ω)``
advances every run *and* yields its next measurements ``m`` (output, DOB
estimate, plant input, model drift, output derivatives); each law block is
evaluated once per sample on its 2-D slice. The exogenous entries of ``z``
are gathered each sample from a small table of the distinct disturbances,
noises and sinusoid frequencies. The only Python loop is over samples.

Its speed on the paper's 1,280-run matrix (10 s, h = 1 ms) is measured by
``benchmarks/simulation.py``; the figures are in ``benchmarks/README.md``.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .controllers import PID, Strategy
from .disturbances import BandLimitedNoise, Disturbance, Step, check_on_grid, evaluate
from . import limits
from .errors import DesignError
from .laws import NUMPY, pid_step, sliding_coefficients, sliding_step, switching
from .discretize import big_empty, closed_loop_matrices, discretize, sliding_rows, tf_key
from .transfer import TransferFunction

__all__ = ["Run", "Trajectories", "simulate", "closed_loop_matrices", "SIGNALS", "ARRAYS_PER_RUN",
           "MemoryEstimate", "memory_estimate"]


# --------------------------------------------------------------------------- values


@dataclass(frozen=True, slots=True)
class Run:
    """One closed-loop run.

    Parameters
    ----------
    plant : TransferFunction
        The plant member (strictly proper).
    strategy : Strategy
        Controller, optional low-pass filter and DOB.
    disturbance : profile, optional
        Input disturbance (added to the plant input); ``None`` for none.
    reference : float
        Constant step reference applied at ``t = 0``.
    noise : BandLimitedNoise, optional
        Measurement noise on the output.
    nominal : TransferFunction, optional
        The model the sliding laws use for ``u_eq`` when the controller has
        none (default: the plant itself).
    labels : tuple of (key, value) pairs
        Description of the run (plant, controller, disturbance ...); a bool
        value stays a bool, every other value is stored as str.
    """

    plant: TransferFunction
    strategy: Strategy
    disturbance: Disturbance | None = None
    reference: float = 1.0
    noise: BandLimitedNoise | None = None
    nominal: TransferFunction | None = None
    labels: tuple = ()

    def __post_init__(self):
        if not isinstance(self.plant, TransferFunction):
            raise DesignError("plant", f"must be a design.TransferFunction, got {type(self.plant).__name__}")
        if self.plant.relative_degree < 1:
            raise DesignError("plant", f"{self.plant} must be strictly proper to be simulated")
        if not isinstance(self.strategy, Strategy):
            raise DesignError("strategy", f"must be a design.controllers.Strategy, got {type(self.strategy).__name__}")
        ref = float(self.reference)
        if not math.isfinite(ref):
            raise DesignError("reference", f"must be a finite number, got {self.reference!r}")
        object.__setattr__(self, "reference", ref)
        # booleans stay booleans (JSON outputs write true/false); every other value becomes a str
        object.__setattr__(self, "labels", tuple(
            (str(k), v if isinstance(v, bool) else str(v)) for k, v in dict(self.labels).items()))

    @property
    def model(self) -> TransferFunction:
        """The model of the sliding laws' equivalent control."""
        c = self.strategy.controller
        m = getattr(c, "model", None)
        return m if m is not None else (self.nominal if self.nominal is not None else self.plant)

    def describe(self) -> dict:
        """The labels as a dict."""
        return dict(self.labels)


@dataclass(frozen=True, slots=True)
class Trajectories:
    """Result of :func:`simulate`: arrays indexed ``(run, sample)``.

    Attributes
    ----------
    runs : tuple of Run
        The runs, in the simulator's order (see ``input_index``).
    time : ndarray (K+1,)
        Sample instants ``k·h`` [s].
    y : ndarray (R, K+1)
        Plant output (noise-free) at the samples. This and ``u``, ``u_c``,
        ``d_hat``, ``s`` are ``None`` when not recorded (``record=``); they
        are read-only transposed views of time-major storage.
    u : ndarray (R, K+1)
        Plant input (after LPF and DOB, without ``d``) just after each sample.
    u_c : ndarray (R, K+1)
        Controller command held over ``[t_k, t_{k+1})``.
    d : ndarray (R, K+1)
        Disturbance (right limit) at the samples.
    d_hat : ndarray (R, K+1)
        DOB estimate (0 without DOB).
    s : ndarray (R, K+1)
        Sliding variable S (NaN for PID).
    noise : ndarray (R, K+1)
        Measurement noise at the samples.
    sample_time, horizon : float
    wall_time : float
        Seconds spent in :func:`simulate` (setup + stepping).
    step_time : float
        Seconds spent in the stepping loop.
    groups : tuple of (law, count)
        The law groups evaluated per sample.
    input_index : tuple of int
        Runs are reordered onto the simulator's grid (by structure and law):
        row ``i`` is run ``input_index[i]`` of the batch passed in (and
        ``runs[i]`` is that run). Use :meth:`row` to look a run up.
    """

    runs: tuple
    time: np.ndarray
    y: np.ndarray
    u: np.ndarray
    u_c: np.ndarray
    d: np.ndarray
    d_hat: np.ndarray
    s: np.ndarray
    noise: np.ndarray
    sample_time: float
    horizon: float
    wall_time: float
    step_time: float
    groups: tuple
    input_index: tuple = ()

    def row(self, i: int) -> int:
        """The row of the ``i``-th run passed to :func:`simulate`."""
        return self.input_index.index(i)

    @property
    def reference(self) -> np.ndarray:
        """References per run, shape (R,)."""
        return np.array([r.reference for r in self.runs])

    def describe(self) -> list[dict]:
        """Each run's labels."""
        return [r.describe() for r in self.runs]


# --------------------------------------------------------------------------- simulate


def _group_key(run: Run) -> tuple:
    c = run.strategy.controller
    if isinstance(c, PID):
        return ("pid", c.anti_windup)
    return ("sliding", c.switching)


def _law_key(key: tuple) -> tuple:
    """Sliding laws of every switching function share one block (see :class:`_MixedSwitching`)."""
    return ("sliding", "mixed") if key[0] == "sliding" else key


@dataclass(frozen=True, slots=True)
class _MixedSwitching:
    """The switching function of a sliding block whose runs use different ones.

    The engine evaluates all sliding runs of a structure as one block (one
    call of :func:`design.laws.sliding_step` per sample instead of one per
    switching function); this callable, passed as the law's ``kind``, applies
    each :func:`design.laws.switching` to its own elements (numpy only: an
    engine detail, not part of the law).

    Parameters
    ----------
    parts : tuple of (kind, flat_index, width)
        Each switching function, the flat indices of its elements in the
        block and their widths.
    """

    parts: tuple

    def __call__(self, xp, s, width):
        sigma = np.empty(np.shape(s))
        flat_s = np.ascontiguousarray(s).reshape(-1)
        flat_sigma = sigma.reshape(-1)
        for name, idx, w in self.parts:
            flat_sigma[idx] = switching(xp, name, flat_s[idx], w)
        return sigma


def _progress(enabled: bool, total: int):
    if not enabled:
        return None
    try:
        from rich.progress import Progress
    except ImportError:  # pragma: no cover
        return None
    bar = Progress(transient=True)
    bar.start()
    task = bar.add_task("simulating", total=total)
    return bar, task


#: The signals :func:`simulate` can record.
SIGNALS = ("y", "u", "u_c", "d_hat", "s")


#: Arrays of one float per sample and run that a study's simulation holds at
#: its peak: the recorded :data:`SIGNALS`, the disturbance and the noise of
#: :class:`Trajectories`, and four temporaries of
#: :func:`design.metrics.compute_metrics` (the error, its absolute value, the
#: time-weighted error and the spectrum of ``u_c``).
ARRAYS_PER_RUN = len(SIGNALS) + 2 + 4


@dataclass(frozen=True, slots=True)
class MemoryEstimate:
    """The memory a batch simulation needs, estimated before anything is allocated.

    Parameters
    ----------
    samples : int
        Sample instants per run, ``K + 1``.
    runs : int
        Runs in the batch.
    arrays_per_run : int
        Arrays of ``samples`` floats held per run.
    bytes : int
        ``8 · samples · (runs · arrays_per_run + 3 · profiles + 2)``: the
        per-run arrays, three per distinct disturbance profile, the time grid
        and one noise signal.
    """

    samples: int
    runs: int
    arrays_per_run: int
    bytes: int

    def describe(self) -> str:
        """One phrase, e.g. ``"2e+09 samples × 160 runs × 11 arrays of 8 bytes = 28 TB"``."""
        return (f"{self.samples:.3g} samples × {self.runs} runs × {self.arrays_per_run} arrays of 8 bytes "
                f"= {limits.format_bytes(self.bytes)}")


def memory_estimate(runs: int, samples: int, *, profiles: int = 1,
                    arrays_per_run: int = ARRAYS_PER_RUN) -> MemoryEstimate:
    """Estimate the memory of a batch simulation (see :class:`MemoryEstimate`).

    Parameters
    ----------
    runs : int
        Runs in the batch.
    samples : int
        Sample instants per run, ``horizon / sample_time + 1``.
    profiles : int
        Distinct disturbance profiles.
    arrays_per_run : int
        Arrays of ``samples`` floats per run, default :data:`ARRAYS_PER_RUN`.

    Returns
    -------
    MemoryEstimate

    Examples
    --------
    >>> memory_estimate(160, 10_001).describe()
    '1e+04 samples × 160 runs × 11 arrays of 8 bytes = 141 MB'
    """
    size = 8 * int(samples) * (int(runs) * int(arrays_per_run) + 3 * int(profiles) + 2)
    return MemoryEstimate(int(samples), int(runs), int(arrays_per_run), size)


def simulate(runs: Sequence[Run], *, horizon: float, sample_time: float = 1e-3, progress: bool = False,
             record: Sequence[str] = SIGNALS, chunk: int = 500,
             memory_budget: int | None = None) -> Trajectories:
    """Simulate a batch of closed-loop runs over ``[0, horizon]``.

    Parameters
    ----------
    runs : sequence of Run
        The batch (any mix of plants, strategies, disturbances).
    horizon : float
        Simulated time [s] (> 0, a multiple of ``sample_time``).
    sample_time : float
        Controller sample time ``h`` [s] (> 0), default 1 ms.
    progress : bool
        Show a rich progress bar (for long batches).
    record : sequence of str
        Signals to keep, a subset of :data:`SIGNALS` (``y, u, u_c, d_hat,
        s``); the others are ``None`` in the result. Each costs ``8·R·(K+1)``
        bytes; :func:`design.metrics.compute_metrics` needs ``y``, ``u`` and
        ``d_hat``.
    chunk : int
        Samples per block of precomputed exogenous inputs (memory/speed trade).
    memory_budget : int, optional
        Bytes the trajectories may take (:func:`memory_estimate` of the
        recorded signals, the disturbance and the noise); default
        :func:`design.limits.default_memory_budget`. Checked before anything
        is allocated.

    Returns
    -------
    Trajectories

    Raises
    ------
    DesignError
        Bad horizon or sample time, a disturbance edge off the sample grid, a
        model whose order or relative degree differs from the plant's.
    """
    t_start = _time.perf_counter()
    runs = tuple(runs)
    for i, r in enumerate(runs):
        if not isinstance(r, Run):
            raise DesignError(f"runs[{i}]", f"must be a design.simulate.Run, got {type(r).__name__}")
    h = float(sample_time)
    if not (math.isfinite(h) and h > 0):
        raise DesignError("sample_time", f"must be a finite number > 0 [s], got {sample_time!r}")
    T = float(horizon)
    if not (math.isfinite(T) and T > 0):
        raise DesignError("horizon", f"must be a finite number > 0 [s], got {horizon!r}")
    K = int(round(T / h))
    if K < 1 or abs(K * h - T) > 1e-9 * T:
        raise DesignError("horizon", f"must be a positive multiple of the sample time {h!r} s, got {horizon!r}")
    record = tuple(record)
    for name in record:
        if name not in SIGNALS:
            raise DesignError("record", f"unknown signal {name!r}; allowed: {', '.join(SIGNALS)}")
    if not isinstance(chunk, int) or chunk < 1:
        raise DesignError("chunk", f"must be an integer >= 1, got {chunk!r}")
    R = len(runs)
    budget = limits.default_memory_budget() if memory_budget is None else memory_budget
    estimate = memory_estimate(R, K + 1, profiles=len({r.disturbance for r in runs}) or 1,
                               arrays_per_run=len(record) + 2)
    if estimate.bytes > budget:
        raise DesignError("horizon", f"{T:g} s at sample_time {h:g} s is {estimate.describe()}; "
                                     f"the memory budget is {limits.format_bytes(budget)}")
    tgrid = np.arange(K + 1) * h
    if R == 0:
        z = np.zeros((0, K + 1))
        return Trajectories((), tgrid, z, z, z, z, z, z, z, h, T, 0.0, 0.0, (), ())
    return _core(runs, h, K, T, record, chunk, progress, t_start)


def _core(runs, h, K, T, record, chunk, progress, t_start) -> Trajectories:
    """One batch: set up the grid of runs and step it (see the module docstring).

    Runs are laid out on a grid ``(n_g, m)``: ``g`` indexes the distinct
    discretized structures (plant, LPF, DOB, measurement rows) and, within a
    structure, columns are grouped into law blocks (PID per anti-windup kind,
    sliding) padded to the same width over all structures with inert dummy
    runs. The per-sample product is then ``n_g`` small GEMMs
    ``(m × n_z)·(n_z × n_e)`` — several times faster than ``R`` matrix-vector
    products — and every law block is a 2-D slice.
    """
    R = len(runs)
    tgrid = np.arange(K + 1) * h

    # ---- distinct disturbances, noises, sinusoid frequencies
    dist_index, dists = [], {}
    for i, r in enumerate(runs):
        prof = r.disturbance if r.disturbance is not None else Step(0.0)
        check_on_grid(prof, h, T, field=f"runs[{i}].disturbance")
        dist_index.append(dists.setdefault(prof, len(dists)))
    dist_list = list(dists)
    d_plus = np.array([p.piecewise_linear(tgrid, "right") for p in dist_list])  # (n_d, K+1)
    d_minus = np.array([p.piecewise_linear(tgrid, "left") for p in dist_list])
    noise_index, noises = [], {}
    for r in runs:
        noise_index.append(noises.setdefault(r.noise, len(noises)))
    nu = np.array([np.zeros(K + 1) if nz is None else nz.samples(K + 1, h) for nz in noises])
    any_noise = bool(np.any(nu != 0))
    omegas = sorted({sn.omega for p in dist_list for sn in p.sinusoids()})
    n_slot = len(omegas)

    # ---- linear structures and measurement rows
    keys = [_group_key(r) for r in runs]
    lin_cache: dict = {}
    lin_index = []
    for r in runs:
        st = r.strategy
        lkey = (tf_key(r.plant), st.lpf.tau if st.lpf else None,
                (tf_key(st.dob.pn), tf_key(st.dob.q)) if st.dob else None)
        if lkey not in lin_cache:
            lin_cache[lkey] = (len(lin_cache), closed_loop_matrices(
                r.plant, st.lpf.tau if st.lpf else None, st.dob.pn if st.dob else None, st.dob.q if st.dob else None))
        lin_index.append(lin_cache[lkey][0])
    lins = [v[1] for v in sorted(lin_cache.values(), key=lambda v: v[0])]
    n_a = max(l.A.shape[0] for l in lins)
    r_max = max([1] + [r.model.relative_degree for r, k in zip(runs, keys) if k[0] != "pid"])
    n_rows = 4 + (r_max - 1)  # y, d_hat, u, drift, e1..e_{r-1}
    n_e = n_a + n_rows
    row_keys: dict = {}
    g_ids: dict = {}
    g_of = []
    for i, r in enumerate(runs):
        model = r.model
        compatible = model.order == r.plant.order and model.relative_degree == r.plant.relative_degree
        if keys[i][0] != "pid" and not compatible:
            raise DesignError(
                f"runs[{i}].model",
                f"the model {model} must have the plant's order {r.plant.order} and relative degree "
                f"{r.plant.relative_degree} for the equivalent control",
            )
        rk = (tf_key(r.plant), tf_key(model)) if compatible else None  # PID runs get (unused) rows too
        if rk is not None and rk not in row_keys:
            row_keys[rk] = sliding_rows(r.plant, model)
        g_of.append(g_ids.setdefault((lin_index[i], rk), len(g_ids)))
    n_g = len(g_ids)

    # ---- grid layout: law blocks padded to a common width
    block_of = [_law_key(k) for k in keys]
    block_keys = sorted(set(block_of))
    members: dict = {}
    for i in range(R):
        members.setdefault((g_of[i], block_of[i]), []).append(i)
    widths = [max(len(members.get((g, L), ())) for g in range(n_g)) for L in block_keys]
    offsets = np.concatenate([[0], np.cumsum(widths)])
    m = int(offsets[-1])
    grid_run = np.full((n_g, m), -1)
    for bi, L in enumerate(block_keys):
        for g in range(n_g):
            for j, i in enumerate(members.get((g, L), ())):
                grid_run[g, offsets[bi] + j] = i
    real = grid_run >= 0

    # ---- discretization and gains G (n_g, n_z, n_e): z = (x, u_c, d+, Δd, [ν, Δν], (sin, cos) per ω)
    discs = [discretize(lin, h, omegas) for lin in lins]
    c_v, c_d, c_nu = n_a, n_a + 1, n_a + 3
    c_sin = c_nu + (2 if any_noise else 0)
    n_z = c_sin + 2 * n_slot
    G = np.zeros((n_g, n_z, n_e))
    u_v = np.zeros((n_g, 1))
    u_nu = np.zeros((n_g, 1))
    dh_nu = np.zeros((n_g, 1))
    for (li, rk), g in g_ids.items():
        lin = lins[li]
        N = lin.A.shape[0]
        E = np.zeros((n_e, N))
        E[:N, :N] = np.eye(N)
        E[n_a:n_a + 3] = lin.rows
        if rk is not None:
            drift_row, e_rows, _ = row_keys[rk]
            n = len(drift_row)
            E[n_a + 3, :n] = drift_row
            for j, er in enumerate(e_rows[: r_max - 1]):
                E[n_a + 4 + j, :n] = er
        Phi, Gv, G0, G1, sines = discs[li]
        G[g, :N, :] = (E @ Phi).T
        G[g, c_v] = E @ Gv
        G[g, c_d] = E @ G0[:, 0]
        G[g, c_d + 1] = E @ G1[:, 0]
        if any_noise:
            G[g, c_nu] = E @ G0[:, 1]
            G[g, c_nu + 1] = E @ G1[:, 1]
        for j, w in enumerate(omegas):
            gc, gs = sines[w]
            G[g, c_sin + 2 * j] = E @ gc  # multiplies Σ a·sin(θ_k) of the run's sinusoids at ω_j
            G[g, c_sin + 2 * j + 1] = E @ gs  # multiplies Σ a·cos(θ_k)
        u_v[g], u_nu[g], dh_nu[g] = lin.u_v, lin.u_nu, lin.d_hat_nu

    # ---- exogenous table columns [d+ | Δd | ν | Δν | (sin, cos) per ω | 0] and each cell's column
    n_d, n_n = len(dist_list), len(noises)
    base_sin = 2 * n_d + 2 * n_n
    col_zero = base_sin + 2 * n_d * n_slot
    dist_grid = np.where(real, np.array(dist_index)[np.maximum(grid_run, 0)], 0)
    noise_grid = np.where(real, np.array(noise_index)[np.maximum(grid_run, 0)], 0)
    col_index = np.full((n_g, m, n_z - n_a - 1), col_zero)
    col_index[..., 0] = np.where(real, dist_grid, col_zero)
    col_index[..., 1] = np.where(real, n_d + dist_grid, col_zero)
    if any_noise:
        col_index[..., 2] = np.where(real, 2 * n_d + noise_grid, col_zero)
        col_index[..., 3] = np.where(real, 2 * n_d + n_n + noise_grid, col_zero)
    for j in range(n_slot):
        cs = c_sin - n_a - 1 + 2 * j
        col_index[..., cs] = np.where(real, base_sin + 2 * n_d * j + dist_grid, col_zero)
        col_index[..., cs + 1] = np.where(real, base_sin + 2 * n_d * j + n_d + dist_grid, col_zero)
    sin_terms = [(di, omegas.index(sn.omega), sn) for di, p in enumerate(dist_list) for sn in p.sinusoids()]

    # ---- law blocks and their parameters (2-D, dummies inert)
    groups = []
    for bi, L in enumerate(block_keys):
        a, b = int(offsets[bi]), int(offsets[bi + 1])
        cells = grid_run[:, a:b]
        par, kinds = _block_params(L, cells, runs, keys, row_keys, r_max)
        key, law_kind = L, L[1]  # the PID's anti-windup kind, or the sliding block's switching
        if L[0] == "sliding":
            if len(kinds) == 1:
                law_kind = kinds[0][0]
                key = ("sliding", law_kind)
            else:
                law_kind = _MixedSwitching(tuple(kinds))
        groups.append((key, a, b, par, law_kind))
    ref = np.where(real, np.array([r.reference for r in runs])[np.maximum(grid_run, 0)], 0.0)

    # ---- outputs, stored time-major over the grid
    P = n_g * m
    rec = {name: big_empty((K + 1, P)) for name in record}
    Y, U, UC, DH, S = (rec[n].reshape(K + 1, n_g, m) if n in rec else None for n in ("y", "u", "u_c", "d_hat", "s"))
    if S is not None:
        S[:] = np.nan

    states = {}
    for key, a, b, _, _ in groups:
        zeros = np.zeros((n_g, b - a))
        states[a] = (zeros.copy(), zeros.copy(), zeros.copy()) if key[0] == "pid" else zeros.copy()
    z = np.zeros((n_g, m, n_z))
    ext = np.zeros((n_g, m, n_e))
    v = np.zeros((n_g, m))
    e_cols = list(range(4, 4 + r_max - 1))
    chunk = min(chunk, K + 1)
    table = np.zeros((chunk, col_zero + 1))
    d_plus_T = np.ascontiguousarray(d_plus.T)
    d_minus_T = np.ascontiguousarray(d_minus.T)
    nu_T = np.ascontiguousarray(nu.T)
    nu_now = None
    bar = _progress(progress, K + 1)
    t_loop = _time.perf_counter()
    for k0 in range(0, K + 1, chunk):
        k1 = min(K + 1, k0 + chunk)
        L_ = k1 - k0
        ks = np.arange(k0, k1)
        kn = np.minimum(ks + 1, K)
        table[:L_, :n_d] = d_plus_T[ks]
        table[:L_, n_d:2 * n_d] = d_minus_T[kn] - d_plus_T[ks]
        table[:L_, 2 * n_d:2 * n_d + n_n] = nu_T[ks]
        table[:L_, 2 * n_d + n_n:base_sin] = nu_T[kn] - nu_T[ks]
        if sin_terms:
            table[:L_, base_sin:col_zero] = 0.0
            t = ks * h
            for di, j, sn in sin_terms:
                on = t >= sn.start - 1e-12 * max(1.0, sn.start)
                theta = sn.omega * (t - sn.start) + sn.phase
                table[:L_, base_sin + 2 * n_d * j + di] += np.where(on, sn.amplitude * np.sin(theta), 0.0)
                table[:L_, base_sin + 2 * n_d * j + n_d + di] += np.where(on, sn.amplitude * np.cos(theta), 0.0)
        for k in range(k0, k1):
            mm = ext[:, :, n_a:]
            sk = table[k - k0].take(col_index)
            if any_noise:
                nu_now = sk[:, :, 2]
                e = ref - (mm[:, :, 0] + nu_now)
            else:
                e = ref - mm[:, :, 0]
            for key, a, b, par, law_kind in groups:
                if key[0] == "pid":
                    u_k, states[a] = pid_step(NUMPY, e[:, a:b], states[a], par, h, law_kind)
                else:
                    ed = [e[:, a:b]] + [mm[:, a:b, j] for j in e_cols]
                    u_k, s_k, states[a] = sliding_step(NUMPY, ed, mm[:, a:b, 3], states[a], par, h, law_kind)
                    if S is not None:
                        S[k, :, a:b] = s_k
                v[:, a:b] = u_k
            if Y is not None:
                Y[k] = mm[:, :, 0]
            if UC is not None:
                UC[k] = v
            if U is not None:
                np.multiply(u_v, v, out=U[k])
                U[k] += mm[:, :, 2]
                if any_noise:
                    U[k] += u_nu * nu_now
            if DH is not None:
                DH[k] = mm[:, :, 1]
                if any_noise:
                    DH[k] += dh_nu * nu_now
            if k < K:
                z[:, :, n_a] = v
                z[:, :, n_a + 1:] = sk
                np.matmul(z, G, out=ext)
                z[:, :, :n_a] = ext[:, :, :n_a]
        if bar is not None:
            bar[0].update(bar[1], completed=k1)
    if bar is not None:
        bar[0].stop()

    # ---- results in grid order (a view when the grid has no dummies)
    flat = grid_run.ravel()
    keep = np.nonzero(flat >= 0)[0]
    order = flat[keep]

    def view(name):
        arr = rec.get(name)
        if arr is None:
            return None
        outv = arr.T if keep.size == P else arr.T[keep]
        outv.setflags(write=False)
        return outv

    NU = big_empty((R, K + 1))
    np.take(nu, np.array(noise_index)[order], axis=0, out=NU)
    NU.setflags(write=False)
    D = big_empty((R, K + 1))
    np.take(np.array([evaluate(p, tgrid) for p in dist_list]), np.array(dist_index)[order], axis=0, out=D)
    D.setflags(write=False)
    tgrid.setflags(write=False)
    t_end = _time.perf_counter()
    group_info = []
    for key, a, b, _, _ in groups:
        group_info.append((f"{key[0]}({key[1]})", int(real[:, a:b].sum())))
    return Trajectories(tuple(runs[i] for i in order), tgrid, view("y"), view("u"), view("u_c"), D,
                        view("d_hat"), view("s"), NU, h, T, t_end - t_start, t_end - t_loop, tuple(group_info),
                        tuple(int(i) for i in order))


def _block_params(L: tuple, cells: np.ndarray, runs, keys, row_cache: dict, r_max: int):
    """2-D law parameters of one block (``cells`` holds run indices, −1 for inert dummies)."""
    shape = cells.shape
    flat = cells.ravel()
    if L[0] == "pid":
        cols = np.zeros((6, flat.size))
        cols[4] = np.inf
        cols[5] = 1.0
        for j, i in enumerate(flat):
            if i >= 0:
                cols[:, j] = runs[i].strategy.controller.law_params()
        par = [c.reshape(shape) for c in cols]
        if np.all(np.isinf(cols[4])):
            par[4] = None
        return tuple(par), ()
    c = np.zeros((r_max, flat.size))
    c[0] = 1.0  # dummies: S = e
    lead, b, ki, k, width, u_max = (np.ones(flat.size), np.ones(flat.size), np.zeros(flat.size),
                                    np.zeros(flat.size), np.ones(flat.size), np.full(flat.size, np.inf))
    kind_of = np.full(flat.size, "", dtype=object)
    for j, i in enumerate(flat):
        if i < 0:
            continue
        run = runs[i]
        p = run.strategy.controller.sliding_params(run.model.relative_degree)
        c[:len(p["c"]), j] = p["c"]
        c[len(p["c"]):, j] = 0.0
        lead[j] = p["c"][-1]
        b[j] = row_cache[(tf_key(run.plant), tf_key(run.model))][2]
        ki[j], k[j], width[j], u_max[j] = p["ki"], p["k"], p["width"], p["u_max"]
        kind_of[j] = keys[i][1]
    present = [kd for kd in ("sign", "sigmoid", "tanh", "sat") if np.any(kind_of == kd)]
    kind_of[kind_of == ""] = present[0] if present else "sign"
    kinds = [(kd, np.nonzero(kind_of == kd)[0], width[kind_of == kd]) for kd in present]
    if not kinds:
        kinds = [("sign", np.arange(flat.size), width)]
    R2 = lambda a: a.reshape(shape)
    # the law's constants, computed once for the whole run (not per sample); surfaces of lower
    # relative degree are zero-padded to r_max terms, so the leading coefficient is passed explicitly
    par = sliding_coefficients(NUMPY, {
        "c": tuple(R2(c[i]) for i in range(r_max)),
        "lead": R2(lead), "b": R2(b), "ki": R2(ki), "k": R2(k), "width": R2(width),
        "u_max": None if np.all(np.isinf(u_max)) else R2(u_max),
    }, r_max)
    return par, kinds
