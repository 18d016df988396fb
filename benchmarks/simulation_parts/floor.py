"""The compiled floor of the batch simulation: the same sampled-data loop as one ``numba.njit`` kernel.

A library of ``benchmarks/simulation.py``. Requires numba, which is not a
dependency of dobsmc (``pip install numba``), imported only when the kernel
is first needed (so that importing this module, as the peers do, costs no
numba memory); :func:`numba_module` is None when it is missing, and
:func:`simulate_floor` then raises ``RuntimeError`` saying so.

What the kernel computes is the loop of :mod:`design.simulation.engine`, run
by run instead of all runs at once, with the matrices taken from dobsmc
itself so that both integrate the same map:

- per distinct linear structure (plant, LPF, DOB) the continuous matrices
  (:func:`design.simulation.discretize.closed_loop_matrices`), their exact
  sampled-data maps (:func:`design.simulation.discretize.discretize`: ZOH on
  the command, FOH on the disturbance, exact sinusoids) and the gain matrix
  ``G`` with ``[x; m]_{k+1} = z_k G`` (:func:`design.simulation.engine.structure_matrix`,
  here at the run's own state size and sinusoid frequencies, without padding);
- the exogenous columns ``(d⁺_k, Δd_k, Σa·sin θ_k, Σa·cos θ_k)`` of each
  distinct disturbance (:func:`design.simulation.engine.exogenous_inputs`),
  tabulated chunk by chunk;
- per sample and run: the law — the discrete PID with derivative filter N of
  :func:`design.control.laws.pid_step` (with its actuator limit and
  anti-windup kinds), or the sliding law of
  :func:`design.control.laws.sliding_step` (surface, equivalent control,
  sign / sigmoid / tanh / sat switching, limit), written out with the same
  operations in the same order — then one small matrix-vector product
  ``z_k G``.

The kernel is serial (no ``prange``): one core, like the numpy engine.
Each entry of the product is accumulated in the order of ``z`` with fused
multiply-adds (``llvm.fma.f64``), which is what the OpenBLAS ``dgemm`` kernel
behind numpy's batched product does on this project's machines: there the
kernel's ``y`` and ``u`` equal dobsmc's bit for bit (the laws are the same
IEEE operations in the same order). With plain multiply-then-add they
differed by up to 1.5e-12 (10 s) and 1.4e-11 (1000 s) on the sign() SMC
runs, whose switching amplifies round-off, and by at most 1.5e-13 on the
others; with another BLAS expect agreement to round-off, not bitwise (and
``tanh`` switching is libm's ``tanh``, numpy's may differ in the last bit).
``benchmarks/simulation.py`` checks it (max abs difference ≤ 1e-12).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from design.control.linear import PID
from design.simulation.discretize import closed_loop_matrices, discretize, sliding_rows, tf_key
from design.simulation.disturbances import Step
from design.simulation.engine import exogenous_inputs, structure_matrix

__all__ = ["numba_module", "FloorProblem", "FloorResult", "pack", "simulate_floor", "INSTALL_HINT"]

#: What to tell a user without numba.
INSTALL_HINT = "numba is not installed; `pip install numba` (into this environment) to measure the compiled floor"

_KINDS = {"sign": 0, "sigmoid": 1, "tanh": 2, "sat": 3}
_ANTI_WINDUP = {"clamping": 0, "back_calculation": 1, "none": 2}
CHUNK = 10_000


@dataclass(frozen=True, slots=True)
class FloorProblem:
    """A batch packed for the kernel (arrays over runs, in the order the runs were given).

    Parameters
    ----------
    G : ndarray (R, n_z max, n_e max)
        Each run's ``G`` (zero padded): ``[x; m]_{k+1} = z_k G``.
    dims : ndarray (R, 3) of int
        ``(N, n_z, n_e)``: state size, length of ``z``, length of ``[x; m]``.
    law : ndarray (R,) of int
        0 PID, 1 sliding.
    kind, anti_windup : ndarray (R,) of int
        The switching function (sign, sigmoid, tanh, sat = 0 … 3) and the PID's anti-windup kind
        (clamping, back-calculation, none = 0 … 2).
    pid : ndarray (R, 6)
        ``(kp, ki, kd, n, u_max, kt)``, ``u_max = inf`` for no limit.
    c : ndarray (R, r_max)
        Surface coefficients, zero padded.
    sliding : ndarray (R, 6)
        ``(ki, gain_e, gain_drift, k_signed, width, u_max)`` (:class:`design.control.laws.SlidingCoefficients`).
    ref, u_v : ndarray (R,)
        Reference; feedthrough of the command to the plant input.
    profile : ndarray (R,) of int
        Index into ``profiles``.
    profiles : tuple
        The distinct disturbance profiles, with their sinusoid frequencies: ``(profile, omegas)``.
    r_max : int
        Terms of the surface (the largest relative degree of the sliding runs, 1 without any).
    h : float
        Sample time [s].
    K : int
        Samples of the horizon.
    """

    G: np.ndarray
    dims: np.ndarray
    law: np.ndarray
    kind: np.ndarray
    anti_windup: np.ndarray
    pid: np.ndarray
    c: np.ndarray
    sliding: np.ndarray
    ref: np.ndarray
    u_v: np.ndarray
    profile: np.ndarray
    profiles: tuple
    r_max: int
    h: float
    K: int


@dataclass(frozen=True, slots=True)
class FloorResult:
    """The kernel's outputs and times.

    Parameters
    ----------
    y, u : ndarray (R, K+1) or None
        Output and plant input at the samples (``u`` None unless asked for), in input order.
    setup_time : float
        Seconds to pack the batch (structures, matrix exponentials).
    loop_time : float
        Seconds of the kernel calls and the exogenous tables.
    """

    y: np.ndarray
    u: np.ndarray | None
    setup_time: float
    loop_time: float

    @property
    def wall_time(self) -> float:
        """``setup_time + loop_time``."""
        return self.setup_time + self.loop_time


def pack(runs, horizon: float, h: float) -> FloorProblem:
    """The kernel's arrays of a batch (see :class:`FloorProblem`); matrices from dobsmc's own functions.

    Parameters
    ----------
    runs : sequence of design.simulation.batch.Run
    horizon : float
        [s], a multiple of ``h``.
    h : float
        Sample time [s].

    Returns
    -------
    FloorProblem
    """
    R = len(runs)
    K = int(round(horizon / h))
    profiles: dict = {}
    prof_index = np.zeros(R, dtype=np.int64)
    for i, r in enumerate(runs):
        p = r.disturbance if r.disturbance is not None else Step(0.0)
        if p not in profiles:
            profiles[p] = (len(profiles), tuple(sorted({s.omega for s in p.sinusoids()})))
        prof_index[i] = profiles[p][0]
    sliding_runs = [r for r in runs if not isinstance(r.strategy.controller, PID)]
    r_max = max([1] + [r.model.relative_degree for r in sliding_runs])
    cache: dict = {}
    Gs, dims = [], np.zeros((R, 3), dtype=np.int64)
    law = np.zeros(R, dtype=np.int64)
    kind = np.zeros(R, dtype=np.int64)
    aw = np.zeros(R, dtype=np.int64)
    pid = np.zeros((R, 6))
    pid[:, 4] = np.inf
    c = np.zeros((R, r_max))
    sl = np.zeros((R, 6))
    sl[:, 5] = np.inf
    u_v = np.zeros(R)
    memo: dict = {}  # by the identity of the run's values (alive for the whole call): skips the value keys
    for i, r in enumerate(runs):
        st = r.strategy
        prof = r.disturbance if r.disturbance is not None else Step(0.0)
        ident = (id(r.plant), id(st), id(r.model), id(r.disturbance))
        if ident not in memo:
            memo[ident] = _pack_run(r, profiles[prof][1], h, r_max, cache)
        Gi, N, uv, laws = memo[ident]
        Gs.append(Gi)
        dims[i] = (N, Gi.shape[0], Gi.shape[1])
        u_v[i] = uv
        law[i], kind[i], aw[i] = laws[0], laws[1], laws[2]
        if laws[0] == 0:
            pid[i] = laws[3]
        else:
            c[i, :len(laws[3])] = laws[3]
            sl[i] = laws[4]
    nz = max(g.shape[0] for g in Gs)
    ne = max(g.shape[1] for g in Gs)
    G = np.zeros((R, nz, ne))
    for i, g in enumerate(Gs):
        G[i, :g.shape[0], :g.shape[1]] = g
    ref = np.array([r.reference for r in runs])
    return FloorProblem(G, dims, law, kind, aw, pid, c, sl, ref, u_v, prof_index,
                        tuple((p, om) for p, (_, om) in profiles.items()), r_max, float(h), K)


def _pack_run(r, omegas, h, r_max, cache):
    """One run's ``(G, N, u_v, law constants)``; the structure's matrices cached by value in ``cache``."""
    st = r.strategy
    model = r.model
    compatible = model.order == r.plant.order and model.relative_degree == r.plant.relative_degree
    key = (tf_key(r.plant), st.lpf.tau if st.lpf else None,
           (tf_key(st.dob.pn), tf_key(st.dob.q)) if st.dob else None,
           tf_key(model) if compatible else None, omegas)
    if key not in cache:
        lin = closed_loop_matrices(r.plant, st.lpf.tau if st.lpf else None, st.dob.pn if st.dob else None,
                                   st.dob.q if st.dob else None)
        rows = sliding_rows(r.plant, model) if compatible else None
        N = lin.A.shape[0]
        G = structure_matrix(lin, discretize(lin, h, omegas), rows, N, r_max, omegas, False)
        cache[key] = (np.ascontiguousarray(G), N, lin.u_v, rows)
    Gi, N, uv, rows = cache[key]
    ctrl = st.controller
    if isinstance(ctrl, PID):
        kp, ki, kd, n, u_max, kt = ctrl.law_params()
        laws = (0, 0, _ANTI_WINDUP[ctrl.anti_windup],
                (kp, ki, kd, n, np.inf if u_max is None else u_max, 1.0 if kt is None else kt))
    else:
        p = ctrl.sliding_params(model.relative_degree)
        b = rows[2]
        # the constants of design.control.laws.sliding_coefficients, computed the same way
        laws = (1, _KINDS[p["kind"]], 0, tuple(p["c"]),
                (p["ki"], 1.0 / (p["c"][-1] * b), 1.0 / b, p["k"] * np.sign(b), p["width"],
                 np.inf if p["u_max"] is None else p["u_max"]))
    return Gi, N, uv, laws


def _kernel_source(G, dims, law, kind, aw, pid, c, sl, ref, u_v, prof, exo, h, k0, k1, K, Z, EXT, LS, y, u,
                   record_u):
    """Samples ``k0 … k1 − 1`` of every run; ``Z``, ``EXT``, ``LS`` carry the state between calls.

    ``EXT[r]`` holds ``[x; m]`` at the current sample (zero at ``k = 0``), ``Z[r]`` is the
    product's input, ``LS[r]`` the law's state (PID: integral, derivative, previous error;
    sliding: integral of the error). ``exo[p, k − k0]`` are profile ``p``'s exogenous columns.
    The product ``[x; m] = z G`` runs over the rows of ``G`` (each entry accumulated in the order
    of ``z`` with fused multiply-adds), its inner loop over the contiguous columns.
    """
    R = G.shape[0]
    r_max = c.shape[1]
    for r in range(R):
        N = dims[r, 0]
        nz = dims[r, 1]
        ne = dims[r, 2]
        n_exo = nz - N - 1
        p = prof[r]
        g = G[r]
        z = Z[r]
        ext = EXT[r]
        yr = y[r]
        ref_r = ref[r]
        is_pid = law[r] == 0
        kp = pid[r, 0]
        ki = pid[r, 1]
        kd = pid[r, 2]
        nn = pid[r, 3]
        pid_max = pid[r, 4]
        kt = pid[r, 5]
        aw_r = aw[r]
        lam = sl[r, 0]
        gain_e = sl[r, 1]
        gain_drift = sl[r, 2]
        k_signed = sl[r, 3]
        width = sl[r, 4]
        sl_max = sl[r, 5]
        kd_ = kind[r]
        uv = u_v[r]
        s0 = LS[r, 0]
        s1 = LS[r, 1]
        s2 = LS[r, 2]
        for k in range(k0, k1):
            e = ref_r - ext[N]
            if is_pid:
                d_now = (s1 + kd * nn * (e - s2)) / (1.0 + nn * h)
                u_unsat = kp * e + s0 + d_now
                if math.isinf(pid_max):
                    uc = u_unsat
                    s0 = s0 + h * ki * e
                else:
                    uc = min(max(u_unsat, -pid_max), pid_max)
                    if aw_r == 0:
                        pushing = (u_unsat > pid_max and e > 0) or (u_unsat < -pid_max and e < 0)
                        s0 = s0 + (0.0 * e if pushing else h * ki * e)
                    elif aw_r == 1:
                        s0 = s0 + h * (ki * e + kt * (uc - u_unsat))
                    else:
                        s0 = s0 + h * ki * e
                s1 = d_now
                s2 = e
            else:
                s = lam * s0
                s = s + c[r, 0] * e
                for i in range(1, r_max):
                    s = s + c[r, i] * ext[N + 3 + i]
                num = lam * e
                for i in range(r_max - 1):
                    num = num + c[r, i] * ext[N + 4 + i]
                u_eq = num * gain_e - ext[N + 3] * gain_drift
                if kd_ == 0:
                    sigma = 1.0 if s > 0 else (-1.0 if s < 0 else 0.0)
                elif kd_ == 1:
                    sigma = s / (abs(s) + width)
                elif kd_ == 2:
                    sigma = math.tanh(s / width)
                else:
                    sigma = min(max(s / width, -1.0), 1.0)
                uc = u_eq + k_signed * sigma
                if not math.isinf(sl_max):
                    uc = min(max(uc, -sl_max), sl_max)
                s0 = s0 + h * e
            yr[k] = ext[N]
            if record_u:
                u[r, k] = uv * uc + ext[N + 2]
            if k < K:
                for i in range(N):
                    z[i] = ext[i]
                z[N] = uc
                for i in range(n_exo):
                    z[N + 1 + i] = exo[p, k - k0, i]
                zi = z[0]
                for j in range(ne):
                    ext[j] = zi * g[0, j]
                for i in range(1, nz):
                    zi = z[i]
                    for j in range(ne):
                        ext[j] = FMA(zi, g[i, j], ext[j])
        LS[r, 0] = s0
        LS[r, 1] = s1
        LS[r, 2] = s2


_KERNEL = None
FMA = None


def _fused_multiply_add():
    """``fma(a, b, c) = a·b + c`` rounded once (LLVM's ``llvm.fma.f64``), as a numba intrinsic."""
    from llvmlite import ir
    from numba.core import cgutils, types
    from numba.extending import intrinsic

    @intrinsic
    def fma(typingctx, a, b, c):
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context, builder, signature, args):
            d = ir.DoubleType()
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(d, [d, d, d]), "llvm.fma.f64")
            return builder.call(fn, args)

        return sig, codegen

    return fma


def numba_module():
    """numba, imported on first call; None when it is not installed (see :data:`INSTALL_HINT`)."""
    try:
        import numba
    except ImportError:
        return None
    return numba


def kernel():
    """The compiled kernel (compiled on first use; raises ``RuntimeError`` without numba)."""
    global _KERNEL, FMA
    numba = numba_module()
    if numba is None:
        raise RuntimeError(INSTALL_HINT)
    if _KERNEL is None:
        FMA = _fused_multiply_add()
        _KERNEL = numba.njit(cache=False, fastmath=False, nogil=True)(_kernel_source)
    return _KERNEL


def simulate_floor(runs, *, horizon: float, sample_time: float, record=("y",)) -> FloorResult:
    """Run a batch through the kernel (same arguments as ``simulate``; ``record`` ⊆ ``("y", "u")``).

    Parameters
    ----------
    runs : sequence of design.simulation.batch.Run
    horizon, sample_time : float
        [s].
    record : tuple of str
        ``"y"`` always; ``"u"`` adds the plant input.

    Returns
    -------
    FloorResult
    """
    unknown = set(record) - {"y", "u"}
    if unknown:
        raise ValueError(f"record: the floor kernel records y and u only, got {sorted(unknown)}")
    run_kernel = kernel()
    t0 = time.perf_counter()
    P = pack(runs, horizon, sample_time)
    t1 = time.perf_counter()
    R, K = len(runs), P.K
    y = np.empty((R, K + 1))
    record_u = "u" in record
    u = np.empty((R, K + 1)) if record_u else np.empty((1, 1))
    Z = np.zeros((R, P.G.shape[1]))
    EXT = np.zeros((R, P.G.shape[2]))
    LS = np.zeros((R, 3))
    n_p = len(P.profiles)
    exo = np.zeros((n_p, min(CHUNK, K + 1), max(2 + 2 * len(om) for _, om in P.profiles)))
    for k0 in range(0, K + 1, CHUNK):
        k1 = min(K + 1, k0 + CHUNK)
        ks = np.arange(k0, k1)
        for j, (prof, omegas) in enumerate(P.profiles):
            cols = exogenous_inputs(prof, K, P.h, omegas, ks)
            exo[j, :k1 - k0, :cols.shape[1]] = cols
        run_kernel(P.G, P.dims, P.law, P.kind, P.anti_windup, P.pid, P.c, P.sliding, P.ref, P.u_v, P.profile,
                   exo, P.h, k0, k1, K, Z, EXT, LS, y, u, record_u)
    t2 = time.perf_counter()
    return FloorResult(y, u if record_u else None, t1 - t0, t2 - t1)
