"""The recorded trajectories of a batch simulation, and the memory they take.

:class:`Trajectories` is what :func:`design.simulation.simulate.simulate` returns:
arrays indexed ``(run, sample)``, read-only, in the simulator's order of the
runs (``input_index`` maps back to the order passed in). :data:`SIGNALS`
names the signals that can be recorded (only those are allocated: no
``runs × samples`` array for a signal left out, and none for the noise of a
batch without noise); :func:`recorded_signals` says which a batch holds;
:func:`memory_estimate` says how many bytes a batch needs before anything is
allocated (the simulator checks
it against a budget, :func:`design.limits.default_memory_budget`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from design import limits

__all__ = ["Trajectories", "SIGNALS", "METRIC_TEMPORARIES", "ARRAYS_PER_RUN", "recorded_signals", "MemoryEstimate",
           "memory_estimate"]


@dataclass(frozen=True, slots=True)
class Trajectories:
    """Result of :func:`design.simulation.simulate.simulate`: arrays indexed ``(run, sample)``.

    Attributes
    ----------
    runs : tuple of design.simulation.batch.Run
        The runs, in the simulator's order (see ``input_index``; the compiled
        engine keeps the order passed in).
    time : ndarray (K/every + 1,)
        The recorded sample instants ``k·h`` [s] (see ``every``).
    y : ndarray (R, K+1)
        Plant output (noise-free) at the samples. This and every other
        signal of :data:`SIGNALS` is ``None`` when not recorded (``record=``);
        every signal is read-only (the compiled engine's run-major arrays;
        the numpy engine's transposed views of time-major storage).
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
    noise : ndarray (R, K+1) or None
        Measurement noise at the samples; ``None`` when not recorded or when
        no run of the batch has noise.
    sample_time, horizon : float
    wall_time : float
        Seconds spent in :func:`design.simulation.simulate.simulate` (setup + stepping).
    step_time : float
        Seconds spent in the stepping loop.
    groups : tuple of (law, count)
        The law groups evaluated per sample.
    input_index : tuple of int
        Runs are reordered onto the simulator's grid (by structure and law):
        row ``i`` is run ``input_index[i]`` of the batch passed in (and
        ``runs[i]`` is that run). Use :meth:`row` to look a run up.
    every : int
        The signals hold every ``every``-th sample (``time`` is ``k·h`` for
        ``k = 0, every, 2·every, …, K``); 1: every sample.
    engine : str
        The engine that stepped the batch: ``"compiled"``
        (:mod:`design.simulation.compiled`) or ``"numpy"``
        (:mod:`design.simulation.engine`).
    metrics : MetricsTable or None
        With ``simulate(..., metrics=True)``: every run's
        :func:`design.simulation.metrics.compute_metrics`, computed on every
        sample whatever ``every`` and the signals recorded, its rows in the
        order of :attr:`runs`; None otherwise.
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
    engine: str = "numpy"
    every: int = 1
    metrics: object = None

    def row(self, i: int) -> int:
        """The row of the ``i``-th run passed to :func:`design.simulation.simulate.simulate`."""
        return self.input_index.index(i)

    @property
    def reference(self) -> np.ndarray:
        """References per run, shape (R,)."""
        return np.array([r.reference for r in self.runs])

    def describe(self) -> list[dict]:
        """Each run's labels."""
        return [r.describe() for r in self.runs]


#: The signals :func:`design.simulation.simulate.simulate` can record (all by default);
#: :func:`design.simulation.metrics.compute_metrics` needs ``y``, ``u``, ``d_hat`` and,
#: for runs with a DOB, ``d``.
SIGNALS = ("y", "u", "u_c", "d", "d_hat", "s", "noise")

#: Arrays of one float per sample and run that :func:`design.simulation.metrics.compute_metrics`
#: holds at its peak besides the trajectories: the error, its absolute value,
#: the time-weighted error and the spectrum of ``u``.
METRIC_TEMPORARIES = 4

#: Arrays of one float per sample and run that a study's simulation holds at
#: its peak when it records every signal: :data:`SIGNALS` and
#: :data:`METRIC_TEMPORARIES`.
ARRAYS_PER_RUN = len(SIGNALS) + METRIC_TEMPORARIES


def recorded_signals(record, *, noise: bool) -> tuple[str, ...]:
    """The signals a batch allocates: ``record`` without ``noise`` when no run has noise.

    Parameters
    ----------
    record : sequence of str
        The signals asked for (a subset of :data:`SIGNALS`).
    noise : bool
        Whether some run of the batch has measurement noise.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> recorded_signals(SIGNALS, noise=False)
    ('y', 'u', 'u_c', 'd', 'd_hat', 's')
    """
    return tuple(name for name in record if noise or name != "noise")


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
