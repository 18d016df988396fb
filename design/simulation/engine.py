"""The batch engine: discretize each structure once, then step every run, sample by sample.

Given the grid of :func:`design.simulation.batch.lay_out`, the engine

1. tabulates the exogenous inputs — the distinct disturbances (their
   piecewise-linear part and sinusoids), noises and sinusoid frequencies;
2. discretizes each distinct linear structure (:func:`design.simulation.discretize.discretize`)
   into one gain matrix ``G_g`` with ``[x; m]_{k+1} = z_k G_g``, ``z_k = (x_k,
   u_c,k, d⁺_k, Δd_k, ν_k, Δν_k, Σa·sin θ_k, Σa·cos θ_k per ω)``, which
   advances the state *and* yields the next measurements ``m`` (output, DOB
   estimate, plant input, model drift, output derivatives);
3. builds the law blocks (:mod:`design.simulation.law_blocks`) and steps: per sample,
   each block's law on its 2-D slice, then one batched product per structure.
   The only Python loop is over samples;
4. returns the recorded signals as :class:`~design.simulation.trajectories.Trajectories`,
   read-only views of time-major storage; a signal not recorded is never
   allocated (``None``).

Inputs are validated by :func:`design.simulation.simulate.simulate`, the entry point;
this module assumes a non-empty batch, a horizon of ``K`` whole samples and
disturbance edges on the sample grid.
"""

from __future__ import annotations

import time as _time

import numpy as np

from .batch import lay_out
from .discretize import big_empty, discretize, single_threaded_blas
from .disturbances import Step, check_on_grid, evaluate
from .trajectories import Trajectories

__all__ = ["run_batch", "structure_matrix", "exogenous_inputs", "distinct_inputs"]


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


def structure_matrix(lin, disc, rows, n_a: int, r_max: int, omegas, noise: bool) -> np.ndarray:
    """The gain matrix ``G`` of one structure: ``[x; m]_{k+1} = z_k G`` (see the module docstring).

    Parameters
    ----------
    lin
        The structure's continuous linear part (:func:`design.simulation.discretize.closed_loop_matrices`).
    disc : tuple
        Its discretization (:func:`design.simulation.discretize.discretize` at the sample time and ``omegas``).
    rows : tuple or None
        The sliding laws' measurement rows (:func:`design.simulation.discretize.sliding_rows`), or None.
    n_a : int
        The padded state dimension (>= the structure's).
    r_max : int
        The number of surface terms measured (``e``, then ``r_max − 1`` derivatives).
    omegas : sequence of float
        The sinusoid frequencies of the batch, in slot order.
    noise : bool
        Whether ``z`` has the noise columns ``ν, Δν``.

    Returns
    -------
    ndarray (n_z, n_e)
        ``z = (x [n_a], u_c, d⁺, Δd, [ν, Δν], (Σa·sin θ, Σa·cos θ) per ω)`` to ``[x [n_a]; y, d̂, u,
        drift, e1 … e_{r_max−1}]``. Gain synthesis (:mod:`design.synthesis`) steps the same matrix.
    """
    N = lin.A.shape[0]
    n_e = n_a + 4 + (r_max - 1)
    c_v, c_d, c_nu = n_a, n_a + 1, n_a + 3
    c_sin = c_nu + (2 if noise else 0)
    G = np.zeros((c_sin + 2 * len(omegas), n_e))
    E = np.zeros((n_e, N))
    E[:N, :N] = np.eye(N)
    E[n_a:n_a + 3] = lin.rows
    if rows is not None:
        drift_row, e_rows, _ = rows
        n = len(drift_row)
        E[n_a + 3, :n] = drift_row
        for j, er in enumerate(e_rows[: r_max - 1]):
            E[n_a + 4 + j, :n] = er
    Phi, Gv, G0, G1, sines = disc
    G[:N, :] = (E @ Phi).T
    G[c_v] = E @ Gv
    G[c_d] = E @ G0[:, 0]
    G[c_d + 1] = E @ G1[:, 0]
    if noise:
        G[c_nu] = E @ G0[:, 1]
        G[c_nu + 1] = E @ G1[:, 1]
    for j, w in enumerate(omegas):
        gc, gs = sines[w]
        G[c_sin + 2 * j] = E @ gc  # multiplies Σ a·sin(θ_k) of the run's sinusoids at ω_j
        G[c_sin + 2 * j + 1] = E @ gs  # multiplies Σ a·cos(θ_k)
    return G


def exogenous_inputs(profile, K: int, h: float, omegas, ks: np.ndarray | None = None) -> np.ndarray:
    """The exogenous columns of ``z_k`` for one disturbance profile and no noise.

    Parameters
    ----------
    profile : disturbance profile or None
        None for no disturbance.
    K : int
        Samples of the horizon.
    h : float
        Sample time [s].
    omegas : sequence of float
        Sinusoid frequencies, in slot order (a superset of the profile's).
    ks : ndarray of int, optional
        The samples wanted (a chunk of ``0 … K``); default all.

    Returns
    -------
    ndarray (len(ks), 2 + 2·len(omegas))
        ``(d⁺_k, Δd_k, (Σa·sin θ_k, Σa·cos θ_k) per ω)``, the columns :func:`structure_matrix`
        multiplies (``Δd_k = d⁻ at t_{min(k+1, K)} − d⁺_k``). :func:`run_batch` tabulates
        them chunk by chunk and gain synthesis for the whole horizon.
    """
    prof = profile if profile is not None else Step(0.0)
    ks = np.arange(K + 1) if ks is None else ks
    t = ks * h
    d_plus = prof.piecewise_linear(t, "right")
    out = np.zeros((ks.size, 2 + 2 * len(omegas)))
    out[:, 0] = d_plus
    out[:, 1] = prof.piecewise_linear(np.minimum(ks + 1, K) * h, "left") - d_plus
    for sn in prof.sinusoids():
        j = list(omegas).index(sn.omega)
        on = t >= sn.start - 1e-12 * max(1.0, sn.start)
        theta = sn.omega * (t - sn.start) + sn.phase
        out[:, 2 + 2 * j] += np.where(on, sn.amplitude * np.sin(theta), 0.0)
        out[:, 3 + 2 * j] += np.where(on, sn.amplitude * np.cos(theta), 0.0)
    return out


def distinct_inputs(runs, h: float, K: int, T: float) -> tuple:
    """The distinct disturbances and noises of a batch, each run's index into them, the sinusoid frequencies.

    Parameters
    ----------
    runs : sequence of design.simulation.batch.Run
    h : float
        Sample time [s].
    K : int
        Samples of the horizon.
    T : float
        The horizon [s].

    Returns
    -------
    tuple
        ``(profiles, profile index per run, noise index per run, noise samples (n_noise, K + 1), any noise,
        sinusoid frequencies sorted)``; no disturbance is ``Step(0)``.

    Raises
    ------
    DesignError
        A disturbance edge off the sample grid.
    """
    dist_index, dists = [], {}
    for i, r in enumerate(runs):
        prof = r.disturbance if r.disturbance is not None else Step(0.0)
        check_on_grid(prof, h, T, field=f"runs[{i}].disturbance")
        dist_index.append(dists.setdefault(prof, len(dists)))
    dist_list = list(dists)
    noise_index, noises = [], {}
    for r in runs:
        noise_index.append(noises.setdefault(r.noise, len(noises)))
    nu = np.array([np.zeros(K + 1) if nz is None else nz.samples(K + 1, h) for nz in noises])
    omegas = sorted({sn.omega for p in dist_list for sn in p.sinusoids()})
    return dist_list, dist_index, noise_index, nu, bool(np.any(nu != 0)), omegas


def run_batch(runs: tuple, h: float, K: int, T: float, record: tuple, chunk: int, progress: bool,
              t_start: float, every: int = 1) -> Trajectories:
    """Step one batch over ``K`` samples (see the module docstring).

    Parameters
    ----------
    runs : tuple of design.simulation.batch.Run
        The batch, at least one run.
    h : float
        Sample time [s].
    K : int
        Samples; the horizon is ``T = K·h``.
    T : float
        The horizon [s].
    record : tuple of str
        Signals to keep (:data:`design.simulation.trajectories.SIGNALS`).
    chunk : int
        Samples per block of precomputed exogenous inputs.
    progress : bool
        Show a rich progress bar.
    t_start : float
        ``time.perf_counter()`` at the start of the simulation, for the wall time.
    every : int
        Record every ``every``-th sample (``K`` a multiple of it).

    Returns
    -------
    Trajectories
    """
    R = len(runs)
    tgrid = np.arange(K + 1) * h

    # ---- distinct disturbances, noises, sinusoid frequencies
    dist_list, dist_index, noise_index, nu, any_noise, omegas = distinct_inputs(runs, h, K, T)
    noises = range(len(nu))
    n_slot = len(omegas)

    # ---- linear structures, measurement rows and the grid (design.simulation.batch)
    layout = lay_out(runs)
    lins, g_ids, row_keys, grid_run = layout.lins, layout.structures, layout.row_cache, layout.grid_run
    n_a, r_max, n_g, n_e = layout.n_a, layout.r_max, layout.n_g, layout.n_e
    m = grid_run.shape[1]
    real = grid_run >= 0

    # ---- discretization and gains G (n_g, n_z, n_e): z = (x, u_c, d+, Δd, [ν, Δν], (sin, cos) per ω)
    with single_threaded_blas():
        discs = [discretize(lin, h, omegas) for lin in lins]
    c_nu = n_a + 3
    c_sin = c_nu + (2 if any_noise else 0)
    n_z = c_sin + 2 * n_slot
    G = np.zeros((n_g, n_z, n_e))
    u_v = np.zeros((n_g, 1))
    u_nu = np.zeros((n_g, 1))
    dh_nu = np.zeros((n_g, 1))
    for (li, rk), g in g_ids.items():
        lin = lins[li]
        G[g] = structure_matrix(lin, discs[li], row_keys[rk] if rk is not None else None, n_a, r_max, omegas,
                                any_noise)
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

    # ---- law blocks and their parameters (2-D, dummies inert)
    blocks = [key[0].build(key[1], a, b, grid_run[:, a:b], runs, row_keys, r_max) for key, a, b in layout.blocks]
    ref = np.where(real, np.array([r.reference for r in runs])[np.maximum(grid_run, 0)], 0.0)

    # ---- outputs, stored time-major over the grid
    P = n_g * m
    n_rec = K // every + 1
    rec = {name: big_empty((n_rec, P)) for name in record if name in ("y", "u", "u_c", "d_hat", "s")}
    Y, U, UC, DH, S = (rec[n].reshape(n_rec, n_g, m) if n in rec else None for n in ("y", "u", "u_c", "d_hat", "s"))
    if S is not None:
        S[:] = np.nan

    states = [blk.initial_state(n_g) for blk in blocks]
    steps = [(bi, blk.step, blk.start, blk.stop) for bi, blk in enumerate(blocks)]
    z = np.zeros((n_g, m, n_z))
    ext = np.zeros((n_g, m, n_e))
    v = np.zeros((n_g, m))
    chunk = min(chunk, K + 1)
    table = np.zeros((chunk, col_zero + 1))
    nu_T = np.ascontiguousarray(nu.T)
    nu_now = None
    bar = _progress(progress, K + 1)
    t_loop = _time.perf_counter()
    for k0 in range(0, K + 1, chunk):
        k1 = min(K + 1, k0 + chunk)
        L_ = k1 - k0
        ks = np.arange(k0, k1)
        kn = np.minimum(ks + 1, K)
        for di, prof in enumerate(dist_list):  # the profile's columns, as gain synthesis reads them
            cols = exogenous_inputs(prof, K, h, omegas, ks)
            table[:L_, di] = cols[:, 0]
            table[:L_, n_d + di] = cols[:, 1]
            for j in range(n_slot):
                table[:L_, base_sin + 2 * n_d * j + di] = cols[:, 2 + 2 * j]
                table[:L_, base_sin + 2 * n_d * j + n_d + di] = cols[:, 3 + 2 * j]
        table[:L_, 2 * n_d:2 * n_d + n_n] = nu_T[ks]
        table[:L_, 2 * n_d + n_n:base_sin] = nu_T[kn] - nu_T[ks]
        for k in range(k0, k1):
            mm = ext[:, :, n_a:]
            sk = table[k - k0].take(col_index)
            if any_noise:
                nu_now = sk[:, :, 2]
                e = ref - (mm[:, :, 0] + nu_now)
            else:
                e = ref - mm[:, :, 0]
            kr = k // every if k % every == 0 else -1  # the recorded row, or -1
            for bi, step, a, b in steps:
                u_k, s_k, states[bi] = step(e, mm, states[bi], h)
                if s_k is not None and S is not None and kr >= 0:
                    S[kr, :, a:b] = s_k
                v[:, a:b] = u_k
            if kr >= 0:
                if Y is not None:
                    Y[kr] = mm[:, :, 0]
                if UC is not None:
                    UC[kr] = v
                if U is not None:
                    np.multiply(u_v, v, out=U[kr])
                    U[kr] += mm[:, :, 2]
                    if any_noise:
                        U[kr] += u_nu * nu_now
                if DH is not None:
                    DH[kr] = mm[:, :, 1]
                    if any_noise:
                        DH[kr] += dh_nu * nu_now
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

    NU = D = None  # allocated only when recorded (and the noise only when some run has noise)
    if "noise" in record and any_noise:
        NU = big_empty((R, n_rec))
        np.take(nu[:, ::every], np.array(noise_index)[order], axis=0, out=NU)
        NU.setflags(write=False)
    if "d" in record:
        D = big_empty((R, n_rec))
        np.take(np.array([evaluate(p, tgrid[::every]) for p in dist_list]), np.array(dist_index)[order], axis=0,
                out=D)
        D.setflags(write=False)
    tgrid = tgrid[::every]
    tgrid.setflags(write=False)
    t_end = _time.perf_counter()
    group_info = []
    for blk in blocks:
        group_info.append((blk.label, int(real[:, blk.start:blk.stop].sum())))
    return Trajectories(tuple(runs[i] for i in order), tgrid, view("y"), view("u"), view("u_c"), D,
                        view("d_hat"), view("s"), NU, h, T, t_end - t_start, t_end - t_loop, tuple(group_info),
                        tuple(int(i) for i in order), every=every)


