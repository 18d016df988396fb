"""Exact discretization of the continuous linear part of a closed-loop run.

:func:`closed_loop_matrices` assembles the continuous linear system of one
run — plant (controllable canonical), optional low-pass filter, optional
DOB filter ``[Q/Pn, −Q]`` — as ``ẋ = A x + B_v u_c + B_w (d, ν)`` with its
output rows; :func:`discretize` turns it into the exact sampled-data maps
(zero-order hold on ``u_c``, first-order hold on ``d`` and ``ν``, exact
sinusoid responses) with one matrix exponential of an augmented matrix
(:func:`scipy.linalg.expm`). :func:`sliding_rows` gives the rows on the plant
state that the sliding laws measure. Used by :mod:`design.simulation.simulate`.
"""

from __future__ import annotations

import mmap
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterator, Sequence

import numpy as np
from scipy.linalg import expm

from design.errors import DesignError
from design.plant.transfer import TransferFunction, controllable_canonical

__all__ = ["closed_loop_matrices", "discretize", "sliding_rows", "big_empty", "tf_key", "single_threaded_blas"]


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """BLAS limited to one thread inside the block (threadpoolctl).

    The discretization's matrix exponentials are of order 10 or less: a
    threaded BLAS only pays its threads' start and, on a loaded machine, their
    contention (one 10×10 ``expm`` 12–16 ms with the default OpenBLAS threads
    against 0.02 ms on one, issue 20's measurement). The controller of the
    loaded BLAS libraries is found once a process (scanning them costs about
    2 ms).
    """
    controller = _blas_controller()
    if controller is None:  # pragma: no cover - a declared dependency; speed only
        yield
        return
    with controller.limit(limits=1, user_api="blas"):
        yield


@lru_cache(maxsize=1)
def _blas_controller():
    """threadpoolctl's controller of the BLAS libraries loaded (scipy's and numpy's), or None without it."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - a declared dependency
        return None
    return ThreadpoolController()


def big_empty(shape: tuple) -> np.ndarray:
    """An uninitialized float array backed by an anonymous mmap.

    On this project's machines first-touching ``np.empty`` memory of hundreds
    of MB costs about 1.5 ms/MB (numpy's hugepage advice); mmap-backed memory
    is about five times cheaper to fault in.
    """
    size = int(np.prod(shape)) * 8
    if size < (1 << 22):
        return np.empty(shape)
    return np.frombuffer(mmap.mmap(-1, size), dtype=float).reshape(shape)


# --------------------------------------------------------------------------- the linear part


def tf_key(tf: TransferFunction) -> tuple:
    return (tuple(tf.num.to_float()), tuple(tf.den.to_float()))


@dataclass(frozen=True, slots=True)
class _Linear:
    """The continuous linear part of one structure (plant, LPF, DOB)."""

    A: np.ndarray  # (n, n)
    Bv: np.ndarray  # (n,)
    Bw: np.ndarray  # (n, 2): d, nu
    rows: np.ndarray  # (3, n): y, d_hat, u  (on the state)
    d_hat_nu: float  # feedthrough of nu to d_hat
    u_v: float  # feedthrough of u_c to u
    u_nu: float  # feedthrough of nu to u
    plant_A: np.ndarray
    plant_C: np.ndarray


def closed_loop_matrices(plant: TransferFunction, lpf_tau: float | None, pn: TransferFunction | None,
                         q: TransferFunction | None) -> _Linear:
    """The continuous linear part ``ẋ = A x + B_v u_c + B_w (d, ν)`` and its output rows.

    State order: plant (controllable canonical), low-pass filter (if any), DOB
    filter (if any; observable canonical realization of ``[Q/Pn, −Q]`` over
    the common denominator ``DQ·Nn``).
    """
    p = controllable_canonical(plant)
    if abs(float(p.D[0, 0])) > 0:
        raise DesignError("plant", f"{plant} must be strictly proper to be simulated")
    n = p.A.shape[0]
    Ap, Bp, Cp = p.A, p.B[:, 0], p.C[0]
    nf = 1 if lpf_tau is not None else 0
    if pn is not None:
        den = q.den * pn.num
        f1 = controllable_canonical(TransferFunction(q.num * pn.den, den))
        f2 = controllable_canonical(TransferFunction(-(q.num * pn.num), den))
        Ao = f1.A.T
        Bo = np.column_stack([f1.C[0], f2.C[0]])
        Co = f1.B[:, 0]
        D1, D2 = float(f1.D[0, 0]), float(f2.D[0, 0])
        if D2 != 0:  # pragma: no cover - excluded by check_dob_buildable
            raise DesignError("dob.q", "Q must be strictly proper")
        m = Ao.shape[0]
    else:
        m = 0
    N = n + nf + m
    ip, jf, iq = slice(0, n), n, slice(n + nf, N)
    # u = U_x x + U_v v + U_nu nu ;  d_hat = H_x x + H_nu nu
    U_x, H_x = np.zeros(N), np.zeros(N)
    U_v = 0.0 if nf else 1.0
    if nf:
        U_x[jf] = 1.0
    H_nu = 0.0
    if m:
        H_x[ip] = D1 * Cp
        H_x[iq] = Co
        H_nu = D1
    U_x = U_x - H_x
    U_nu = -H_nu
    A = np.zeros((N, N))
    Bv = np.zeros(N)
    Bw = np.zeros((N, 2))
    A[ip, ip] = Ap
    Bw[ip, 0] = Bp
    # plant input u
    A[ip, :] += np.outer(Bp, U_x)
    Bv[ip] += Bp * U_v
    Bw[ip, 1] += Bp * U_nu
    if nf:
        A[jf, jf] = -1.0 / lpf_tau
        Bv[jf] = 1.0 / lpf_tau
    if m:
        A[iq, iq] += Ao
        A[iq, ip] += np.outer(Bo[:, 0], Cp)
        Bw[iq, 1] += Bo[:, 0]
        A[iq, :] += np.outer(Bo[:, 1], U_x)
        Bv[iq] += Bo[:, 1] * U_v
        Bw[iq, 1] += Bo[:, 1] * U_nu
    rows = np.zeros((3, N))
    rows[0, ip] = Cp
    rows[1] = H_x
    rows[2] = U_x
    return _Linear(A, Bv, Bw, rows, H_nu, U_v, U_nu, Ap, Cp)


def discretize(lin: _Linear, h: float, omegas: Sequence[float]):
    """ZOH on u_c, FOH on (d, ν), exact sinusoids: ``Φ, Γv, Γ0, Γ1, {ω: (Γcos, Γsin)}``."""
    N = lin.A.shape[0]
    P = N + 1 + 2 + 2
    M = np.zeros((P, P))
    M[:N, :N] = lin.A
    M[:N, N] = lin.Bv
    M[:N, N + 1:N + 3] = lin.Bw
    M[N + 1:N + 3, N + 3:N + 5] = np.eye(2) / h
    E = expm(M * h)
    Phi, Gv, G0, G1 = E[:N, :N], E[:N, N], E[:N, N + 1:N + 3], E[:N, N + 3:N + 5]
    sines = {}
    for w in omegas:
        S = np.zeros((N + 2, N + 2))
        S[:N, :N] = lin.A
        S[:N, N] = lin.Bw[:, 0]
        S[N, N + 1] = w
        S[N + 1, N] = -w
        Es = expm(S * h)
        sines[w] = (Es[:N, N], Es[:N, N + 1])  # input cos(ωs), sin(ωs)
    return Phi, Gv, G0, G1, sines


def sliding_rows(plant: TransferFunction, model: TransferFunction):
    """Rows on the plant state: drift ``C_m A_m^r T``, ``−C_p A_p^i`` (i = 1..r−1), and ``b``."""
    p = controllable_canonical(plant)
    mo = controllable_canonical(model)
    n = p.A.shape[0]
    r = model.relative_degree
    Op = np.vstack([p.C[0] @ np.linalg.matrix_power(p.A, i) for i in range(n)])
    Om = np.vstack([mo.C[0] @ np.linalg.matrix_power(mo.A, i) for i in range(n)])
    Tm = np.linalg.solve(Om, Op)
    drift = mo.C[0] @ np.linalg.matrix_power(mo.A, r) @ Tm
    e_rows = [-(p.C[0] @ np.linalg.matrix_power(p.A, i)) for i in range(1, r)]
    b = float(mo.C[0] @ np.linalg.matrix_power(mo.A, r - 1) @ mo.B[:, 0])
    return drift, e_rows, b
