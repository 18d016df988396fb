"""The batch engine's compiled path: each law traced into C, the whole horizon stepped in C.

The numpy engine (:mod:`design.simulation.engine`) pays a fixed Python cost per
*sample*; this path pays it per *batch*. For each kind of law — a
:class:`GroupKey`: a PID of one anti-windup kind, or a sliding law of one
switching function and surface order, with or without an actuator limit —
the law's sample is traced into a CasADi function from
:mod:`design.control.laws` over :func:`design.control.laws.casadi_namespace`
(the functions the numpy engine calls on arrays, so each law has one
definition), and CasADi generates its C. A small driver appended to it steps
every run of the group through the horizon, :data:`CHUNK` samples per call
(Python is touched per chunk, not per sample): per sample the
measurements, the law, the recorded signals, and the exact sampled map
``[x; m]_{k+1} = z_k G`` with the matrix of
:func:`design.simulation.engine.structure_matrix` (a product whose dimensions
are read at run time, so one library serves every plant order, low-pass
filter and DOB). The exogenous inputs are read from one table per distinct
disturbance, tabulated a chunk at a time (so the memory is the outputs' and
a fixed overhead, whatever the horizon), each run's state is carried from
chunk to chunk, and the signals are written straight into the result's
rows: no padding, no dummy runs, no copies. A library is compiled once per law kind
and cached on disk (:func:`design.codegen.build_library`); a process loads
it once.

One sample of run ``i`` at ``t_k`` (as the numpy engine):

- ``m = (y, d̂, u, drift, ė …)`` from the extended state, ``e = r − (y + ν)``;
- the law: ``u_c`` and its next state (and ``S`` for a sliding law);
- the recorded ``y``, ``u = u_v u_c + m_u + u_ν ν``, ``u_c``, ``d̂ + d̂_ν ν``, ``S``;
- ``[x; m]_{k+1} = (x, u_c, d⁺, Δd, [ν, Δν], Σa sin θ, Σa cos θ …) G`` (not after ``t_K``).

The driver runs the runs of a group one after another through a chunk; the
calls release the GIL, so :func:`run_compiled` splits a
batch over threads (:data:`THREADS`). Without a C compiler it returns the
reason, and :func:`design.simulation.simulate.simulate` falls back to the
numpy engine with a one-line notice.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import threading
import time as _time
from concurrent.futures import ThreadPoolExecutor, wait
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from design.codegen import FLAGS, build_library, library_path
from design.control.laws import (NUMPY, SlidingCoefficients, casadi_namespace, pid_step, sliding_coefficients,
                                 sliding_step)
from design.control.linear import PID
from .batch import Run
from .discretize import big_empty, closed_loop_matrices, discretize, single_threaded_blas, sliding_rows, tf_key
from .disturbances import evaluate
from .engine import distinct_inputs, exogenous_inputs, structure_matrix
from .trajectories import Trajectories

__all__ = ["GroupKey", "group_key", "law_function", "run_parameters", "run_compiled", "THREADS", "OUTPUTS"]

#: Threads a batch is split over (the C calls release the GIL); at most 4, at most the machine's cores.
THREADS = max(1, min(4, os.cpu_count() or 1))
#: The signals the compiled driver can record, in its order (the numpy engine's names).
OUTPUTS = ("y", "u", "u_c", "d_hat", "s")
#: Samples per chunk: the exogenous inputs are tabulated a chunk at a time (memory), the runs' states carried.
CHUNK = 65_536
#: Run-samples below which a batch, or a law group, is not split over the threads (a hand-off costs more).
_SPLIT_MIN = 20_000


@dataclass(frozen=True, slots=True)
class GroupKey:
    """The kind of law one compiled library serves.

    Attributes
    ----------
    law : {"pid", "sliding"}
    option : str
        The PID's anti-windup kind, or the sliding law's switching function.
    limited : bool
        Whether the law has an actuator limit (a finite ``u_max``).
    r : int
        Surface terms ``e … e^(r−1)`` (the model's relative degree); 1 for a PID.
    """

    law: str
    option: str
    limited: bool
    r: int

    @property
    def n_law(self) -> int:
        """The law's state: ``(integral, derivative, e_previous)`` of a PID, ``∫e`` of a sliding law."""
        return 3 if self.law == "pid" else 1

    @property
    def n_params(self) -> int:
        """Per-run parameters: the reference, then the law's (see :func:`run_parameters`)."""
        return 1 + (6 if self.law == "pid" else self.r + 6)

    @property
    def name(self) -> str:
        """A C identifier naming the group."""
        return f"{self.law}_{self.option}_{'lim' if self.limited else 'free'}_r{self.r}"


def group_key(run: Run) -> GroupKey:
    """The :class:`GroupKey` of one run.

    Parameters
    ----------
    run : Run

    Returns
    -------
    GroupKey
    """
    c = run.strategy.controller
    if isinstance(c, PID):
        return GroupKey("pid", c.anti_windup, c.u_max is not None, 1)
    r = run.model.relative_degree
    p = c.sliding_params(r)
    return GroupKey("sliding", p["kind"], bool(np.isfinite(p["u_max"])), r)


def run_parameters(run: Run, key: GroupKey, b: float) -> np.ndarray:
    """The per-run inputs of the law: ``(reference, kp, ki, kd, N, u_max, kt)`` of a PID; ``(reference,
    c_0 … c_{r−1}, λ_I, 1/(c_{r−1} b), 1/b, K sgn b, width, u_max)`` of a sliding law, its constants computed
    once per run by :func:`design.control.laws.sliding_coefficients` over numpy, as the numpy engine computes
    them."""
    c = run.strategy.controller
    if key.law == "pid":
        return np.array([run.reference, *c.law_params()])
    p = c.sliding_params(key.r)
    coef = sliding_coefficients(NUMPY, {**p, "b": b}, key.r)
    return np.array([run.reference, *coef.c, coef.ki, coef.gain_e, coef.gain_drift, coef.k_signed, coef.width,
                     p["u_max"]])


def law_function(key: GroupKey):
    """One sample of the law of group ``key``, traced into a CasADi SX function.

    Inputs ``(ed, drift, state, p, h)``: ``e, ė, …, e^(r−1)`` (``r`` =
    ``key.r``; just ``e`` for a PID), the model's drift (sliding laws), the
    law's state, the run's parameters (:func:`run_parameters`; ``p[0]``, the
    reference, is the driver's) and the sample time. Outputs ``(u_c, S,
    state_next)`` (``S`` is NaN for a PID).

    Parameters
    ----------
    key : GroupKey

    Returns
    -------
    casadi.Function
        Named ``law``.
    """
    import casadi as ca

    xp = casadi_namespace()
    r = key.r
    ed = ca.SX.sym("ed", r)
    drift = ca.SX.sym("drift")
    state = ca.SX.sym("state", key.n_law)
    p = ca.SX.sym("p", key.n_params)
    h = ca.SX.sym("h")
    if key.law == "pid":
        kp, ki, kd, n_f, u_max, kt = (p[1 + i] for i in range(6))
        params = (kp, ki, kd, n_f, u_max if key.limited else None, kt)
        u_c, nxt = pid_step(xp, ed[0], (state[0], state[1], state[2]), params, h, key.option)
        s, state_next = ca.SX(np.nan), ca.vertcat(*nxt)
    else:
        c = tuple(p[1 + i] for i in range(r))
        ki, gain_e, gain_drift, k_signed, width, u_max = (p[1 + r + i] for i in range(6))
        coef = SlidingCoefficients(c, ki, gain_e, gain_drift, k_signed, width, u_max if key.limited else None)
        u_c, s, state_next = sliding_step(xp, [ed[j] for j in range(r)], drift, state[0], coef, h, key.option)
    return ca.Function("law", [ed, drift, state, p, h], [u_c, s, state_next])


_DRIVER = r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The product z G accumulates each entry in the order of z with fused multiply-adds, as the
   OpenBLAS kernels behind the numpy engine's batched product do: where the CPU has FMA (the
   clone chosen at load time) both engines then round alike; elsewhere fma() is libm's, exact
   and slower. Nothing else is contracted (-ffp-contract=off). */

/* Every run of the group through samples k0 ... k1 - 1 of 0 ... K (see design/simulation/compiled.py).
   Structure s: n_of[s] states, G row-major (n_z x n_e) at Gpool + g_off[s], Q + 3 s = (u_v, u_nu, d_hat_nu).
   Run i: structure s_of[i], parameters P + N_P i (P[0] the reference), exogenous table exo_of[i]
   ((k1 - k0) x n_exo: the chunk's samples), noise table nu_of[i] ((K + 1) x 2: nu_k, nu_{k+1} - nu_k),
   result row row_of[i]; its extended state XS + xs_stride i and law state LS + N_LAW i at t_k0 (zero at
   k0 = 0), left at t_k1 for the next chunk.
   rec[j]: the j-th recorded signal (y, u, u_c, d_hat, S), (rows x (K / every + 1)), every every-th sample,
   or NULL. */
#if defined(__x86_64__) && (!defined(__clang__) || __clang_major__ >= 14)
#define DOBSMC_CLONES __attribute__((target_clones("fma", "default")))
#else  /* elsewhere (aarch64 always has FMA) one version */
#define DOBSMC_CLONES
#endif

DOBSMC_CLONES
CASADI_SYMBOL_EXPORT int dobsmc_horizon(long long R, long long K, long long k0, long long k1, long long every,
        long long n_exo, long long noise, double h,
        const long long* n_of, const long long* g_off, const double* Gpool, const double* Q,
        const long long* s_of, const double* P, const double* EXO, const long long* exo_of, const double* NU,
        const long long* nu_of, const long long* row_of, double** rec, double* XS, long long xs_stride, double* LS) {
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    if (law_work(&sz_arg, &sz_res, &sz_iw, &sz_w)) return 1;
    long long n_max = 0;
    for (long long i = 0; i < R; ++i) if (n_of[s_of[i]] > n_max) n_max = n_of[s_of[i]];
    const long long ne_max = n_max + 3 + R_TERMS, nz_max = n_max + 1 + n_exo + 2;
    const long long L = k1 - k0;
    const casadi_real** arg = malloc(sizeof(casadi_real*) * (sz_arg > 5 ? sz_arg : 5));
    casadi_real** res = malloc(sizeof(casadi_real*) * (sz_res > 3 ? sz_res : 3));
    casadi_int* iw = malloc(sizeof(casadi_int) * (sz_iw > 1 ? sz_iw : 1));
    casadi_real* w = malloc(sizeof(casadi_real) * (sz_w > 1 ? sz_w : 1));
    double* nxt = malloc(sizeof(double) * ne_max);
    double* z = malloc(sizeof(double) * nz_max);
    casadi_real ed[R_TERMS], drift, state_next[N_LAW], u_c, s_now;
    int failed = !(arg && res && iw && w && nxt && z);
    arg[0] = ed; arg[1] = &drift; arg[4] = &h;
    res[0] = &u_c; res[1] = &s_now; res[2] = state_next;
    for (long long i = 0; i < R && !failed; ++i) {
        const long long st = s_of[i], n = n_of[st], ne = n + 3 + R_TERMS, nz = n + 1 + n_exo + 2 * noise;
        const double* G = Gpool + g_off[st];
        const double u_v = Q[3 * st], u_nu = Q[3 * st + 1], dh_nu = Q[3 * st + 2];
        const double* p = P + N_P * i;
        const double ref = p[0];
        const double* exo = EXO + exo_of[i] * L * n_exo;
        const double* nu = noise ? NU + nu_of[i] * (K + 1) * 2 : 0;
        double* ext = XS + i * xs_stride;  /* the run's [x; m] at t_k0, carried from chunk to chunk */
        double* state = LS + i * N_LAW;
        arg[2] = state;
        arg[3] = p;
        /* the next recorded column and the samples until it */
        long long at = row_of[i] * (K / every + 1) + (k0 + every - 1) / every;
        long long until_record = (every - k0 % every) % every;
        for (long long k = k0; k < k1; ++k) {
            const double* ex = exo + (k - k0) * n_exo;
            const double nu_k = noise ? nu[2 * k] : 0.0;
            const double y = ext[n];
            ed[0] = noise ? ref - (y + nu_k) : ref - y;
            for (int j = 1; j < R_TERMS; ++j) ed[j] = ext[n + 3 + j];
            drift = ext[n + 3];
            if (law(arg, res, iw, w, 0)) { failed = 1; break; }
            double u = u_v * u_c + ext[n + 2], d_hat = ext[n + 1];
            if (noise) { u += u_nu * nu_k; d_hat += dh_nu * nu_k; }
            if (until_record == 0) {
                if (rec[0]) rec[0][at] = y;
                if (rec[1]) rec[1][at] = u;
                if (rec[2]) rec[2][at] = u_c;
                if (rec[3]) rec[3][at] = d_hat;
                if (rec[4]) rec[4][at] = s_now;
                ++at;
                until_record = every;
            }
            --until_record;
            if (k == K) break;
            memcpy(z, ext, sizeof(double) * n);
            z[n] = u_c; z[n + 1] = ex[0]; z[n + 2] = ex[1];
            long long c = n + 3;
            if (noise) { z[c] = nu_k; z[c + 1] = nu[2 * k + 1]; c += 2; }
            for (long long j = 2; j < n_exo; ++j) z[c++] = ex[j];
            memset(nxt, 0, sizeof(double) * ne);
            for (long long a = 0; a < nz; ++a) {
                const double za = z[a];
                const double* Ga = G + a * ne;
                for (long long j = 0; j < ne; ++j) nxt[j] = fma(za, Ga[j], nxt[j]);
            }
            memcpy(ext, nxt, sizeof(double) * ne);
            memcpy(state, state_next, sizeof state_next);
        }
    }
    free(arg); free(res); free(iw); free(w); free(nxt); free(z);
    return failed;
}
"""

_loaded: dict = {}
_lock = threading.Lock()


def _digest(key: GroupKey) -> str:
    """The digest of everything a group's C is generated from: the laws, this module, the flags, CasADi's version.

    It names the cached library, so a warm cache loads it without importing CasADi; a changed law,
    driver or CasADi can never load a stale library.
    """
    return hashlib.sha256((_sources_digest() + repr(key)).encode()).hexdigest()[:20]


@lru_cache(maxsize=1)
def _sources_digest() -> str:
    """The SHA-256 of the laws' and this module's source, the compiler flags and CasADi's version (once a process)."""
    from importlib.metadata import PackageNotFoundError, version

    from design.control import laws

    h = hashlib.sha256()
    for path in (laws.__file__, __file__):
        h.update(Path(path).read_bytes())
    try:
        h.update(version("casadi").encode())
    except PackageNotFoundError:  # pragma: no cover - a declared dependency
        h.update(b"casadi ?")
    h.update(" ".join(FLAGS).encode())
    return h.hexdigest()


def _library(key: GroupKey):
    """The loaded driver of group ``key`` (a ctypes function), or the reason it is not available (str)."""
    with _lock:
        if key in _loaded:
            return _loaded[key]
        name, digest = f"sim-{key.name}", _digest(key)
        path = library_path(name, digest)
        if not path.exists():
            import casadi as ca

            gen = ca.CodeGenerator("law.c", {"with_header": False})
            gen.add(law_function(key))
            defines = f"#define R_TERMS {key.r}\n#define N_LAW {key.n_law}\n#define N_P {key.n_params}\n"
            built = build_library(gen.dump() + defines + _DRIVER, name, digest=digest)
            if built.path is None:
                _loaded[key] = built.detail
                return built.detail
            path = built.path
        try:
            fn = ctypes.CDLL(str(path)).dobsmc_horizon
        except OSError as e:
            _loaded[key] = f"loading {path} failed: {e}"
            return _loaded[key]
        fn.restype = ctypes.c_int
        fn.argtypes = ([ctypes.c_longlong] * 7 + [ctypes.c_double] + [ctypes.c_void_p] * 13 + [ctypes.c_longlong]
                       + [ctypes.c_void_p])
        _loaded[key] = fn
        return fn


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    """The threads that step parts of a batch, started once a process (a start costs about a millisecond)."""
    return ThreadPoolExecutor(THREADS, thread_name_prefix="dobsmc-sim")


if hasattr(os, "register_at_fork"):  # a forked child has none of its parent's threads: it starts its own pool
    os.register_at_fork(after_in_child=_pool.cache_clear)


def _run_all(pool: ThreadPoolExecutor, calls: list) -> None:
    """Run ``calls`` (``(function, *args)``) on ``pool``; return only once every one has ended.

    The threads write through raw pointers into arrays this process owns, so an
    exception here (a failed call, or a termination signal raised in the main
    thread while it waits) must not unwind the caller's frames, and free those
    arrays, while a thread still writes into them.
    """
    futures = []
    try:
        for call in calls:
            futures.append(pool.submit(*call))
        for future in futures:
            future.result()
    finally:
        late = None
        while True:
            try:
                wait(futures)
                break
            except BaseException as error:  # noqa: BLE001 - a signal while waiting: re-raised once the threads end
                late = late or error
        if late is not None:
            raise late


def _ptr(a: np.ndarray | None) -> int | None:
    return None if a is None else a.ctypes.data


def run_compiled(runs: tuple, h: float, K: int, T: float, record: tuple, progress: bool,
                 t_start: float, every: int = 1) -> Trajectories | str:
    """Step one batch over ``K`` samples in compiled code (see the module docstring).

    Parameters
    ----------
    runs : tuple of Run
        The batch, at least one run.
    h : float
        Sample time [s].
    K : int
        Samples; the horizon is ``T = K·h``.
    T : float
        The horizon [s].
    record : tuple of str
        Signals to keep (:data:`design.simulation.trajectories.SIGNALS`).
    progress : bool
        Show a rich progress bar (advanced per chunk of :data:`CHUNK` samples).
    t_start : float
        ``time.perf_counter()`` at the start of the simulation, for the wall time.
    every : int
        Record every ``every``-th sample (``K`` a multiple of it).

    Returns
    -------
    Trajectories or str
        The trajectories, rows in the order of ``runs`` (``input_index`` the identity); or, when a
        group's library cannot be built or loaded, why (the caller falls back to the numpy engine).
    """
    with single_threaded_blas():
        prepared = _prepare(runs, h, K, T)
    if isinstance(prepared, str):
        return prepared
    return _step(prepared, runs, h, K, T, record, progress, t_start, every)


def _prepare(runs, h, K, T) -> "_Prepared | str":
    """The tables, structures, law groups and libraries of a batch, or why a library is not available."""
    # ---- distinct disturbances and noises, tabulated once
    dist_list, dist_index, noise_index, nu, any_noise, omegas = distinct_inputs(runs, h, K, T)
    n_exo = 2 + 2 * len(omegas)
    nu_table = None
    if any_noise:
        nu_table = np.zeros((len(nu), K + 1, 2))
        nu_table[:, :, 0] = nu
        nu_table[:, :-1, 1] = nu[:, 1:] - nu[:, :-1]

    # ---- structures (linear part + measurement rows), law groups, each run's parameters; the values a
    # batch shares (plants, strategies, controllers) are looked at once, by identity (alive for the call)
    lin_cache, disc_cache, row_cache = {}, {}, {}
    by_id: dict = {}  # id(plant) -> tf_key; (id(plant), id(strategy)) -> lkey; id(controller) ... -> law values

    def plant_key(tf):
        k = by_id.get(id(tf))
        if k is None:
            k = by_id[id(tf)] = tf_key(tf)
        return k

    groups: dict = {}  # key -> {"runs", "structures": {skey: index}, "n", "G", "Q", "s_of", "P"}
    for i, run in enumerate(runs):
        st = run.strategy
        ident = (id(run.plant), id(st))
        lkey = by_id.get(ident)
        if lkey is None:
            lkey = by_id[ident] = (plant_key(run.plant), st.lpf.tau if st.lpf else None,
                                   (tf_key(st.dob.pn), tf_key(st.dob.q)) if st.dob else None)
        if lkey not in lin_cache:
            lin_cache[lkey] = closed_loop_matrices(run.plant, st.lpf.tau if st.lpf else None,
                                                   st.dob.pn if st.dob else None, st.dob.q if st.dob else None)
        lin = lin_cache[lkey]
        model = run.model
        law_id = ("law", id(st.controller), id(model))
        key = by_id.get(law_id)
        if key is None:
            key = by_id[law_id] = group_key(run)
        rows, b, rkey = None, 1.0, None
        if key.law == "sliding":
            rkey = (plant_key(run.plant), plant_key(model))
            if rkey not in row_cache:
                row_cache[rkey] = sliding_rows(run.plant, model)
            rows = row_cache[rkey]
            b = rows[2]
        grp = groups.setdefault(key, {"runs": [], "structures": {}, "n": [], "G": [], "Q": [], "s_of": [], "P": []})
        skey = (lkey, rkey)
        if skey not in grp["structures"]:
            if lkey not in disc_cache:
                disc_cache[lkey] = discretize(lin, h, omegas)
            n = lin.A.shape[0]
            grp["structures"][skey] = len(grp["G"])
            grp["G"].append(structure_matrix(lin, disc_cache[lkey], rows, n, key.r, omegas, any_noise).ravel())
            grp["n"].append(n)
            grp["Q"].append((lin.u_v, lin.u_nu, lin.d_hat_nu))
        grp["runs"].append(i)
        grp["s_of"].append(grp["structures"][skey])
        par_id = ("parameters", id(st.controller), b, run.reference)
        par = by_id.get(par_id)
        if par is None:
            par = by_id[par_id] = run_parameters(run, key, b)
        grp["P"].append(par)

    libraries = {key: _library(key) for key in groups}
    for key, lib in libraries.items():
        if isinstance(lib, str):
            return f"the compiled step of {key.name} is not available: {lib}"

    return _Prepared(dist_list, dist_index, noise_index, nu, nu_table, any_noise, n_exo, omegas, groups, libraries)


@dataclass(frozen=True, slots=True)
class _Prepared:
    """A batch ready to step: the disturbance and noise tables, the law groups and their drivers."""

    dist_list: list
    dist_index: list
    noise_index: list
    nu: np.ndarray
    nu_table: np.ndarray | None
    any_noise: bool
    n_exo: int
    omegas: list
    groups: dict
    libraries: dict


def _step(prepared: _Prepared, runs, h, K, T, record, progress, t_start, every) -> Trajectories:
    """Every run through the horizon, in the compiled drivers (threads over parts of the law groups)."""
    p = prepared
    dist_list, nu, nu_table, any_noise, n_exo, omegas, groups, libraries = (
        p.dist_list, p.nu, p.nu_table, p.any_noise, p.n_exo, p.omegas, p.groups, p.libraries)
    dist_index, noise_index = p.dist_index, p.noise_index
    R = len(runs)
    tgrid = np.arange(K + 1) * h

    # ---- outputs, run-major, in the order of the runs
    n_rec = K // every + 1
    rec = {name: big_empty((R, n_rec)) for name in OUTPUTS if name in record}
    ptrs = (ctypes.c_void_p * 5)(*[_ptr(rec.get(name)) for name in OUTPUTS])
    dist_arr = np.array(dist_index, dtype=np.int64)
    noise_arr = np.array(noise_index, dtype=np.int64)
    nu_ptr = _ptr(nu_table)

    jobs = []
    for key, grp in groups.items():
        idx = np.array(grp["runs"], dtype=np.int64)
        sizes = np.array([g.size for g in grp["G"]], dtype=np.int64)
        shared = (np.array(grp["n"], dtype=np.int64), np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64),
                  np.concatenate(grp["G"]), np.ascontiguousarray(np.array(grp["Q"], dtype=float)))
        s_of = np.array(grp["s_of"], dtype=np.int64)
        P = np.ascontiguousarray(np.array(grp["P"], dtype=float))
        n_part = min(THREADS, idx.size) if idx.size * (K + 1) >= _SPLIT_MIN else 1
        for part in np.array_split(np.arange(idx.size), n_part):
            if part.size:
                sl = slice(int(part[0]), int(part[-1]) + 1)
                own = tuple(np.ascontiguousarray(a[sl]) for a in (s_of, P, dist_arr[idx], noise_arr[idx], idx))
                n_e = int(max(grp["n"])) + 3 + key.r
                carried = (np.zeros((part.size, n_e)), np.zeros((part.size, key.n_law)))  # [x; m] and law state
                jobs.append((libraries[key], part.size, shared, own, carried))

    chunks = range(0, K + 1, CHUNK)
    bar = None
    if progress:
        from .engine import _progress
        bar = _progress(True, K + 1)
    t_loop = _time.perf_counter()
    exo = None

    def run_job(job, k0, k1):
        fn, n_runs, (n_of, g_off, G, Q), (s_of, P, ex_of, nz_of, rows), (XS, LS) = job
        status = fn(n_runs, K, k0, k1, every, n_exo, int(any_noise), h, _ptr(n_of), _ptr(g_off), _ptr(G), _ptr(Q),
                    _ptr(s_of), _ptr(P), _ptr(exo), _ptr(ex_of), nu_ptr, _ptr(nz_of), _ptr(rows),
                    ctypes.cast(ptrs, ctypes.c_void_p), _ptr(XS), XS.shape[1], _ptr(LS))
        if status:
            raise RuntimeError("the compiled law failed")  # pragma: no cover - no failing path
        return n_runs

    pool = _pool() if len(jobs) > 1 and THREADS > 1 and R * (K + 1) >= _SPLIT_MIN else None
    try:
        for k0 in chunks:  # the exogenous inputs a chunk of samples at a time: memory bounded by the outputs
            k1 = min(K + 1, k0 + CHUNK)
            exo = np.ascontiguousarray(np.stack([exogenous_inputs(d, K, h, omegas, np.arange(k0, k1))
                                                 for d in dist_list]))
            if pool is not None:
                _run_all(pool, [(run_job, job, k0, k1) for job in jobs])
            else:
                for job in jobs:
                    run_job(job, k0, k1)
            if bar is not None:
                bar[0].update(bar[1], completed=k1)
    finally:
        if bar is not None:
            bar[0].stop()
    t_steps = _time.perf_counter()

    for arr in rec.values():
        arr.setflags(write=False)
    NU = D = None
    if "noise" in record and any_noise:
        NU = nu[noise_arr][:, ::every].copy()
        NU.setflags(write=False)
    if "d" in record:
        D = np.array([evaluate(p, tgrid[::every]) for p in dist_list])[dist_arr]
        D.setflags(write=False)
    tgrid = tgrid[::every].copy()
    tgrid.setflags(write=False)
    t_end = _time.perf_counter()
    info = tuple((f"{key.law}({key.option})", len(grp["runs"])) for key, grp in groups.items())
    return Trajectories(tuple(runs), tgrid, rec.get("y"), rec.get("u"), rec.get("u_c"), D, rec.get("d_hat"),
                        rec.get("s"), NU, h, T, t_end - t_start, t_steps - t_loop, info, tuple(range(R)),
                        engine="compiled", every=every)
