"""The batch: its runs, and how they are laid out on the engine's grid.

A :class:`Run` is one closed loop (plant member, strategy, disturbance,
reference, noise, the model of the equivalent control). :func:`lay_out`
groups a batch of runs for the engine (:mod:`design.simulation.engine`):

- by **linear structure** — the distinct (plant, low-pass filter, DOB)
  triples, each with its continuous-time matrices
  (:func:`design.simulation.discretize.closed_loop_matrices`), and the sliding laws'
  measurement rows per (plant, model) pair
  (:func:`design.simulation.discretize.sliding_rows`); a structure ``g`` is one of each;
- by **law block** (:func:`design.simulation.law_blocks.block_key`, from the type of the
  controller value) within a structure, each block padded to a common width
  over all structures with inert dummy runs (index −1).

The grid ``(structure g, column)`` makes the per-sample product ``n_g``
small GEMMs and every law block a 2-D slice. Assumptions: plants strictly
proper; a sliding law's model has the plant's order and relative degree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from design.control import Strategy
from design.errors import DesignError
from design.plant.transfer import TransferFunction
from .discretize import closed_loop_matrices, sliding_rows, tf_key
from .disturbances import BandLimitedNoise, Disturbance
from .law_blocks import block_key, block_order

__all__ = ["Run", "Layout", "lay_out"]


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
            raise DesignError("strategy", f"must be a design.control.Strategy, got {type(self.strategy).__name__}")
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
class Layout:
    """The grid of a batch (see the module docstring).

    Parameters
    ----------
    lins : tuple
        The distinct linear structures' matrices, in index order.
    structures : dict
        ``(linear index, row key) -> g``; the row key is ``None`` when the
        run has no model rows.
    row_cache : dict
        :func:`design.simulation.discretize.sliding_rows` by ``(plant, model)`` key.
    n_a : int
        The largest state dimension.
    r_max : int
        The largest relative degree of the sliding runs (1 without any).
    grid_run : ndarray of int
        ``(n_g, m)`` run index per cell, −1 for a dummy.
    blocks : tuple of (key, start, stop)
        Each law block's :func:`design.simulation.law_blocks.block_key` and columns, in grid order.
    """

    lins: tuple
    structures: dict
    row_cache: dict
    n_a: int
    r_max: int
    grid_run: np.ndarray
    blocks: tuple

    @property
    def n_g(self) -> int:
        """The number of distinct structures."""
        return len(self.structures)

    @property
    def n_e(self) -> int:
        """Columns of the extended state: the padded state and the measurement rows
        (``y, d_hat, u, drift, e1 … e_{r−1}``)."""
        return self.n_a + 4 + (self.r_max - 1)


def lay_out(runs: Sequence[Run]) -> Layout:
    """Group a batch by linear structure and law block (see the module docstring).

    Parameters
    ----------
    runs : sequence of Run
        The batch, at least one run.

    Returns
    -------
    Layout

    Raises
    ------
    DesignError
        A sliding law's model whose order or relative degree differs from the plant's.
    """
    R = len(runs)
    keys = [block_key(r.strategy.controller) for r in runs]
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
    lins = tuple(v[1] for v in sorted(lin_cache.values(), key=lambda v: v[0]))
    n_a = max(l.A.shape[0] for l in lins)
    r_max = max([1] + [r.model.relative_degree for r, k in zip(runs, keys) if k[0].uses_model])
    row_keys: dict = {}
    g_ids: dict = {}
    g_of = []
    for i, r in enumerate(runs):
        model = r.model
        compatible = model.order == r.plant.order and model.relative_degree == r.plant.relative_degree
        if keys[i][0].uses_model and not compatible:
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

    # law blocks padded to a common width
    block_keys = sorted(set(keys), key=block_order)
    members: dict = {}
    for i in range(R):
        members.setdefault((g_of[i], keys[i]), []).append(i)
    widths = [max(len(members.get((g, L), ())) for g in range(n_g)) for L in block_keys]
    offsets = np.concatenate([[0], np.cumsum(widths)])
    m = int(offsets[-1])
    grid_run = np.full((n_g, m), -1)
    for bi, L in enumerate(block_keys):
        for g in range(n_g):
            for j, i in enumerate(members.get((g, L), ())):
                grid_run[g, offsets[bi] + j] = i
    blocks = tuple((L, int(offsets[bi]), int(offsets[bi + 1])) for bi, L in enumerate(block_keys))
    return Layout(lins, g_ids, row_keys, n_a, r_max, grid_run, blocks)
