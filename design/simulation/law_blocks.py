"""Law blocks of the batch engine: the columns of the run grid that one law call evaluates.

The engine (:mod:`design.simulation.engine`) lays the runs of every linear structure
out in columns and evaluates each law once per sample on a 2-D slice of
them (:mod:`design.simulation.batch`). Which law a run needs follows from the type of
its controller value, :func:`block_key`:

- :class:`PIDBlock` — the :class:`~design.control.linear.PID` runs of
  one anti-windup kind (:func:`design.control.laws.pid_step`);
- :class:`SlidingBlock` — every sliding-mode run (SMC, M-SMC, PID-surface
  SMC), whatever its switching function or relative degree: surfaces are
  zero-padded to the largest relative degree, and a block whose runs use
  different switching functions applies each to its own elements
  (:class:`MixedSwitching`, numpy only — an engine detail, not part of the
  law).

A block holds its column range and the law's parameters as arrays over the
grid (inert dummies where a structure has fewer runs than the block's
width); the law's state is the engine's. The per-run constants of the
sliding law (:func:`design.control.laws.sliding_coefficients`) are computed here
once, not per sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from design.control.laws import NUMPY, SWITCHING_KINDS, pid_step, sliding_coefficients, sliding_step, switching
from design.control.linear import PID
from .discretize import tf_key

__all__ = ["block_key", "block_order", "LawBlock", "PIDBlock", "SlidingBlock", "MixedSwitching"]


@dataclass(frozen=True, slots=True)
class MixedSwitching:
    """The switching function of a sliding block whose runs use different ones.

    The engine evaluates all sliding runs of a structure as one block (one
    call of :func:`design.control.laws.sliding_step` per sample instead of one per
    switching function); this callable, passed as the law's ``kind``, applies
    each :func:`design.control.laws.switching` to its own elements.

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


@dataclass(frozen=True, slots=True)
class LawBlock:
    """Columns ``[start, stop)`` of the grid evaluated by one law call per sample.

    Subclasses add the law's parameters as fields and define
    :meth:`initial_state`, :meth:`step` and :attr:`label`.

    Parameters
    ----------
    start, stop : int
        The block's columns.
    """

    start: int
    stop: int

    #: Order of the blocks on the grid (PID blocks first).
    rank = 0
    #: Whether the law reads the model's rows (drift, output derivatives).
    uses_model = False

    @classmethod
    def build(cls, option: str, start: int, stop: int, cells: np.ndarray, runs, row_cache: dict,
              r_max: int) -> "LawBlock":
        """The block of the runs ``cells`` (run indices, −1 for inert dummies).

        Parameters
        ----------
        option : str
            The block's option from :func:`block_key` (the PID's anti-windup kind).
        start, stop : int
            The block's columns.
        cells : ndarray of int
            ``(n_g, stop − start)`` run indices.
        runs : sequence of design.simulation.batch.Run
            The batch.
        row_cache : dict
            :func:`design.simulation.discretize.sliding_rows` by ``(plant, model)`` key.
        r_max : int
            The largest relative degree of the sliding runs.

        Returns
        -------
        LawBlock
        """
        return cls(start, stop, *cls._fields(option, cells, runs, row_cache, r_max))

    @classmethod
    def _fields(cls, option, cells, runs, row_cache, r_max) -> tuple:
        raise NotImplementedError

    def step(self, e: np.ndarray, mm: np.ndarray, state, h: float):
        """One sample: ``(u_c, S or None, next state)`` of the block's columns.

        Parameters
        ----------
        e : ndarray
            The measured error over the grid.
        mm : ndarray
            The measurements over the grid (model drift in column 3, then the
            output-derivative errors).
        state
            The block's state.
        h : float
            Sample time [s].
        """
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class PIDBlock(LawBlock):
    """PID columns ``[start, stop)`` of the grid, one anti-windup kind.

    Parameters
    ----------
    start, stop : int
        The block's columns.
    params : tuple of ndarray
        ``(kp, ki, kd, n, u_max, kt)`` over the block (``u_max`` ``None`` when
        no run is limited), see :meth:`design.control.linear.PID.law_params`.
    anti_windup : str
        As for :func:`design.control.laws.pid_step`.
    """

    params: tuple
    anti_windup: str

    @classmethod
    def _fields(cls, option, cells, runs, row_cache, r_max) -> tuple:
        shape = cells.shape
        flat = cells.ravel()
        cols = np.zeros((6, flat.size))
        cols[4] = np.inf
        cols[5] = 1.0
        for j, i in enumerate(flat):
            if i >= 0:
                cols[:, j] = runs[i].strategy.controller.law_params()
        par = [c.reshape(shape) for c in cols]
        if np.all(np.isinf(cols[4])):
            par[4] = None
        return tuple(par), option

    @property
    def label(self) -> str:
        """``"pid(<anti-windup>)"``, for :attr:`design.simulation.trajectories.Trajectories.groups`."""
        return f"pid({self.anti_windup})"

    def initial_state(self, n_g: int) -> tuple:
        """Zero integrator, derivative-filter and previous-error states."""
        zeros = np.zeros((n_g, self.stop - self.start))
        return zeros.copy(), zeros.copy(), zeros.copy()

    def step(self, e: np.ndarray, mm: np.ndarray, state, h: float):
        """One sample: ``(u_c, None, next state)`` (:func:`design.control.laws.pid_step`)."""
        u, state = pid_step(NUMPY, e[:, self.start:self.stop], state, self.params, h, self.anti_windup)
        return u, None, state


@dataclass(frozen=True, slots=True)
class SlidingBlock(LawBlock):
    """Sliding-mode columns ``[start, stop)`` of the grid, every switching function.

    Parameters
    ----------
    start, stop : int
        The block's columns.
    params : design.control.laws.SlidingCoefficients
        The law's constants over the block.
    switching : str or MixedSwitching
        One switching function, or each run's own.
    e_cols : tuple of int
        The measurement columns of ``ė … e^(r_max − 1)``.
    """

    params: object
    switching: object
    e_cols: tuple

    rank = 1
    uses_model = True

    @classmethod
    def _fields(cls, option, cells, runs, row_cache, r_max) -> tuple:
        # option unused: every switching function shares the block
        shape = cells.shape
        flat = cells.ravel()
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
            kind_of[j] = p["kind"]
        present = [kd for kd in SWITCHING_KINDS if np.any(kind_of == kd)]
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
        law = kinds[0][0] if len(kinds) == 1 else MixedSwitching(tuple(kinds))
        return par, law, tuple(range(4, 4 + r_max - 1))

    @property
    def label(self) -> str:
        """``"sliding(<switching>)"`` or ``"sliding(mixed)"``."""
        return f"sliding({'mixed' if isinstance(self.switching, MixedSwitching) else self.switching})"

    def initial_state(self, n_g: int) -> np.ndarray:
        """Zero integral of the error."""
        return np.zeros((n_g, self.stop - self.start))

    def step(self, e: np.ndarray, mm: np.ndarray, state, h: float):
        """One sample: ``(u_c, S, next state)`` (:func:`design.control.laws.sliding_step`)."""
        a, b = self.start, self.stop
        ed = [e[:, a:b]] + [mm[:, a:b, j] for j in self.e_cols]
        return sliding_step(NUMPY, ed, mm[:, a:b, 3], state, self.params, h, self.switching)


def block_key(controller: object) -> tuple:
    """The law block of a controller value: ``(block class, option)``.

    PID runs are grouped per anti-windup kind; every sliding law shares one block.

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
        The run's controller value.

    Returns
    -------
    tuple
    """
    if isinstance(controller, PID):
        return PIDBlock, controller.anti_windup
    return SlidingBlock, ""


def block_order(key: tuple) -> tuple:
    """Sort key of :func:`block_key` values on the grid: PID blocks (by anti-windup kind), then sliding.

    Parameters
    ----------
    key : tuple
        A :func:`block_key` value.

    Returns
    -------
    tuple
    """
    return key[0].rank, key[1]
