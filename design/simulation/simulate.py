"""Batch closed-loop simulation of sampled-data controllers on plant members.

The model of one run
--------------------
The controller is **digital**: at every sample ``t_k = k·h`` it reads the
measurements, evaluates its law (:mod:`design.control.laws`) and holds the command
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
which :func:`design.simulation.disturbances.check_on_grid` enforces) and on ``ν``, and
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

Where it lives
--------------
This module is the entry point, :func:`simulate`, which validates the batch
and its settings. The parts: :mod:`design.simulation.batch` (:class:`Run` and the grid
layout), :mod:`design.simulation.law_blocks` (the law evaluated per block, chosen by the
type of the controller value), :mod:`design.simulation.engine` (discretization and the
sample loop), :mod:`design.simulation.trajectories` (:class:`Trajectories`,
:data:`SIGNALS`, :func:`memory_estimate`); their public names are re-exported
here.

Its speed on the paper's 1,280-run matrix (10 s, h = 1 ms) is measured by
``benchmarks/simulation.py``; the figures are in ``benchmarks/README.md``.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time as _time
from typing import Mapping, Sequence

import numpy as np

from design import limits
from design.errors import DesignError
from .batch import Run
from .discretize import closed_loop_matrices
from .engine import _progress, run_batch
from .metrics import METRICS, MetricsTable, compute_metrics, metric_settings
from .trajectories import ARRAYS_PER_RUN, SIGNALS, MemoryEstimate, Trajectories, memory_estimate, recorded_signals

#: The engines :func:`simulate` can use.
ENGINES = ("auto", "compiled", "numpy")

__all__ = ["Run", "Trajectories", "simulate", "ENGINES", "METRICS_BLOCK_BYTES", "closed_loop_matrices", "SIGNALS",
           "ARRAYS_PER_RUN", "MemoryEstimate", "memory_estimate", "recorded_signals"]


def simulate(runs: Sequence[Run], *, horizon: float, sample_time: float = 1e-3, progress: bool = False,
             record: Sequence[str] = SIGNALS, chunk: int = 500,
             memory_budget: int | None = None, engine: str = "auto", every: int = 1,
             metrics: bool | Mapping = False) -> Trajectories:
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
        Signals to keep, a subset of :data:`SIGNALS` (``y, u, u_c, d,
        d_hat, s, noise``; default all); the others are ``None`` in the
        result and are not allocated (nor is ``noise`` when no run has
        noise). Each costs ``8·R·(K+1)`` bytes;
        :func:`design.simulation.metrics.compute_metrics` needs ``y``, ``u``, ``d_hat``
        and, for runs with a DOB, ``d``.
    chunk : int
        Samples per block of precomputed exogenous inputs (memory/speed trade).
    memory_budget : int, optional
        Bytes the trajectories may take (:func:`memory_estimate` of the
        recorded signals, :func:`recorded_signals`); default
        :func:`design.limits.default_memory_budget`. Checked before anything
        is allocated.
    engine : {"auto", "compiled", "numpy"}
        ``"compiled"``: every run's whole horizon in generated C
        (:mod:`design.simulation.compiled`); ``"numpy"``: the reference engine
        (:mod:`design.simulation.engine`), one Python step per sample;
        ``"auto"`` (default): compiled, or, when no C compiler is available or
        a library cannot be built, numpy with a one-line notice on stderr
        (once per process and reason). The two agree to round-off
        (``tests/design/test_compiled_engine.py``); ``Trajectories.engine``
        says which ran.
    every : int
        Record every ``every``-th sample only (default 1, all; the horizon must
        be a multiple of ``every·sample_time``): the plant is still stepped at
        ``sample_time``, and ``Trajectories.time`` holds the recorded
        instants. Memory shrinks by that factor; metrics need every sample
        (:func:`design.simulation.metrics.compute_metrics` refuses decimated
        trajectories): ask for them with ``metrics``.
    metrics : bool or mapping
        True: also compute every run's
        :func:`design.simulation.metrics.compute_metrics` on every sample,
        whatever ``every`` and ``record`` (``Trajectories.metrics``); a mapping
        gives its settings (``band``, ``cutoff``, ``tail``). The batch is then
        simulated a block of runs at a time (:data:`METRICS_BLOCK_BYTES`): each
        block with the signals the metrics need at full rate, its metrics
        computed and its recorded signals kept at ``every``, then freed. So
        the memory is the recorded signals and one block, not every signal
        of every run at every sample. The metrics are those of
        ``compute_metrics`` on the whole batch at full rate, to round-off (a
        run's trajectory depends on the runs beside it only through the
        batch's shared set-up: ``tests/design/test_streamed_metrics.py``),
        and the rows of ``Trajectories`` are in the order passed in.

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
            raise DesignError(f"runs[{i}]", f"must be a design.simulation.simulate.Run, got {type(r).__name__}")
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
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise DesignError("every", f"must be an integer >= 1, got {every!r}")
    every = int(every)
    if K % every:
        raise DesignError("every", f"the horizon's {K} samples must be a multiple of every = {every}")
    if engine not in ENGINES:
        raise DesignError("engine", f"must be one of {', '.join(ENGINES)}, got {engine!r}")
    if not isinstance(chunk, int) or chunk < 1:
        raise DesignError("chunk", f"must be an integer >= 1, got {chunk!r}")
    settings = _metric_settings(metrics)
    R = len(runs)
    budget = limits.default_memory_budget() if memory_budget is None else memory_budget
    recorded = recorded_signals(record, noise=any(r.noise is not None for r in runs))
    estimate = memory_estimate(R, K // every + 1, profiles=len({r.disturbance for r in runs}) or 1,
                               arrays_per_run=len(recorded))
    if estimate.bytes > budget:
        raise DesignError("horizon", f"{T:g} s at sample_time {h:g} s is {estimate.describe()}; "
                                     f"the memory budget is {limits.format_bytes(budget)}")
    tgrid = np.arange(0, K + 1, every) * h
    if R == 0:
        z = np.zeros((0, K + 1))
        empty = Trajectories((), tgrid, z, z, z, z, z, z, z, h, T, 0.0, 0.0, (), ())
        if settings is None:
            return empty
        return dataclasses.replace(empty, metrics=compute_metrics(dataclasses.replace(empty, every=1), **settings))
    if settings is not None:
        return _with_metrics(runs, h, K, T, recorded, every, chunk, engine, progress, t_start, settings,
                             budget - estimate.bytes)
    if engine != "numpy":
        from .compiled import run_compiled

        done = run_compiled(runs, h, K, T, recorded, progress, t_start, every)
        if not isinstance(done, str):
            return done
        if engine == "compiled":
            raise DesignError("engine", f"compiled was asked for, but {done}")
        _notice(done)
    return run_batch(runs, h, K, T, recorded, chunk, progress, t_start, every)


#: Bytes one block of runs may take at full rate with ``metrics`` (its signals and the metrics' temporaries).
METRICS_BLOCK_BYTES = 128 * 2 ** 20
#: Arrays of one float per sample and run that ``compute_metrics`` holds at its peak besides its inputs, for a run
#: with a DOB (the lumped disturbance's FFT convolution): measured with tracemalloc, 115 MB for one run of 10⁶
#: samples, 14.4 such arrays.
METRICS_PEAK_ARRAYS = 15


def _metric_settings(metrics) -> dict | None:
    """``simulate``'s ``metrics`` as :func:`~design.simulation.metrics.compute_metrics`' settings, or None."""
    if metrics is False:
        return None
    if metrics is True:
        return metric_settings()
    if not isinstance(metrics, Mapping):
        raise DesignError("metrics", f"must be True, False or a mapping of band, cutoff, tail; got {metrics!r}")
    unknown = sorted(set(metrics) - {"band", "cutoff", "tail"})
    if unknown:
        raise DesignError("metrics", f"unknown setting {unknown[0]!r}; allowed: band, cutoff, tail")
    try:
        return metric_settings(**metrics)
    except DesignError as e:
        raise e.at("metrics") from None


def _with_metrics(runs, h, K, T, recorded, every, chunk, engine, progress, t_start, settings, room):
    """``simulate`` with ``metrics``: a block of runs at a time, at full rate (see ``simulate``)."""
    R = len(runs)
    needed = {"y", "u", "d_hat"} | ({"d"} if any(r.strategy.dob is not None for r in runs) else set())
    block_signals = tuple(n for n in SIGNALS if n in needed or n in recorded)
    row_bytes = 8 * (K + 1) * (len(block_signals) + METRICS_PEAK_ARRAYS)
    if row_bytes > room:
        raise DesignError("horizon", f"{T:g} s at sample_time {h:g} s needs {limits.format_bytes(row_bytes)} "
                                     f"for one run's metrics at full rate besides the recorded signals; the memory "
                                     f"budget leaves {limits.format_bytes(max(room, 0))}")
    rows = max(1, min(R, room // row_bytes, METRICS_BLOCK_BYTES // row_bytes))
    samples = K // every + 1
    kept = {name: np.empty((R, samples)) for name in recorded}
    values = np.empty((R, len(METRICS)))
    labels, onsets = [None] * R, [None] * R
    step_time, groups, engines = 0.0, {}, []
    bar = _progress(progress, R)
    try:
        for a in range(0, R, rows):
            part = simulate(runs[a:a + rows], horizon=T, sample_time=h, record=block_signals, chunk=chunk,
                            memory_budget=room, engine=engine)
            table = compute_metrics(part, **settings)
            at = a + np.asarray(part.input_index, dtype=int)  # row j of the block is run at[j] of the batch
            for name, out in kept.items():
                signal = getattr(part, name)  # None: the noise of a block whose runs have none, which is 0
                out[at] = 0.0 if signal is None else signal[:, ::every]
            values[at] = table.values
            for j, i in enumerate(at):
                labels[i], onsets[i] = table.labels[j], table.onsets[j]
            step_time += part.step_time
            for law, count in part.groups:
                groups[law] = groups.get(law, 0) + count
            if part.engine not in engines:
                engines.append(part.engine)
            if bar is not None:
                bar[0].update(bar[1], advance=len(at))
    finally:
        if bar is not None:
            bar[0].stop()
    for out in (*kept.values(), values):
        out.setflags(write=False)
    names = table.names
    signal = {name: kept.get(name) for name in SIGNALS}
    return Trajectories(tuple(runs), np.arange(0, K + 1, every) * h, signal["y"], signal["u"], signal["u_c"],
                        signal["d"], signal["d_hat"], signal["s"], signal["noise"], h, T,
                        _time.perf_counter() - t_start, step_time, tuple(groups.items()), tuple(range(R)),
                        "+".join(engines), every, MetricsTable(names, values, tuple(labels), tuple(onsets), settings))


_noticed: set = set()


def _notice(reason: str) -> None:
    """One line on stderr, once per process and reason, when the numpy engine stands in for the compiled one."""
    if reason not in _noticed:
        _noticed.add(reason)
        print(f"dobsmc: simulating with the numpy engine (slower): {reason}", file=sys.stderr)
