"""``trajectories.npz``: a simulation's recorded signals, sized for people, and the one function that reads it.

The file holds

- ``time`` — the sample instants kept [s], shape ``(N,)``;
- one array per recorded signal, shape ``(runs, N)``: ``y`` (output),
  ``u`` (plant input), ``u_c`` (controller command), ``d`` (disturbance),
  ``d_hat`` (DOB estimate), ``s`` (sliding variable, NaN for PID), and
  ``noise`` when the study has measurement noise;
- ``labels`` — a numpy structured array, one record per run (row ``i`` of
  every signal): ``controller``, ``type``, ``lpf``, ``dob``,
  ``disturbance``, ``plant``, …, the labels of the run;
- ``stride`` — every ``stride``-th sample of the simulation is kept (1 = all),
  and ``sample_time`` — the simulation's sample time [s].

By default (:data:`PLOT_POINTS`) the signals are float32 at plot resolution:
every ``stride``-th sample, ``stride`` chosen so that at most
:data:`PLOT_POINTS` samples are kept (the last sample always is). With
``full=True`` (``--full-trajectories``) every sample is kept in float64. The
metrics are always computed from the full-rate trajectories, before this
file is written.

Renderers read the file with :func:`read_trajectories` (no pickle).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

__all__ = ["PLOT_POINTS", "FILE_SIGNALS", "kept_samples", "labels_array", "trajectory_arrays",
           "read_trajectories"]

#: The most samples per run kept in ``trajectories.npz`` by default (plot resolution).
PLOT_POINTS = 500

#: The signals written, in this order, when the simulation recorded them.
FILE_SIGNALS = ("y", "u", "u_c", "d", "d_hat", "s", "noise")


def kept_samples(samples: int, *, full: bool = False, points: int = PLOT_POINTS) -> tuple[np.ndarray, int]:
    """The sample indices kept in the file, and the stride.

    Parameters
    ----------
    samples : int
        Samples per run in the simulation (``K + 1``).
    full : bool
        Keep every sample.
    points : int
        At most this many samples (>= 2) when not ``full``; the first and the last are kept.

    Returns
    -------
    (ndarray of int, int)

    Examples
    --------
    >>> idx, stride = kept_samples(10_001)
    >>> stride, idx.size, int(idx[-1])
    (21, 478, 10000)
    """
    samples = int(samples)
    if full or samples <= points:
        return np.arange(samples), 1
    stride = math.ceil((samples - 1) / (points - 1))
    idx = np.arange(0, samples, stride)
    if idx[-1] != samples - 1:
        idx = np.append(idx, samples - 1)
    return idx, stride


def labels_array(labels: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """The runs' labels as a structured array: one record per run, one field per label.

    Strings become unicode fields, booleans ``?``, integers ``i8``,
    numbers ``f8``; a label a run lacks is empty, False, 0 or NaN.

    Parameters
    ----------
    labels : sequence of mapping
        One mapping per run (:meth:`design.simulation.trajectories.Trajectories.describe`).

    Returns
    -------
    ndarray
        Structured, shape ``(runs,)``.

    Examples
    --------
    >>> a = labels_array([{"controller": "PID", "dob": True}, {"controller": "SMC", "dob": False}])
    >>> a["controller"].tolist(), a["dob"].tolist()
    (['PID', 'SMC'], [True, False])
    """
    keys: list[str] = []
    for rec in labels:
        for k in rec:
            if k not in keys:
                keys.append(k)
    fields = []
    for k in keys:
        values = [rec[k] for rec in labels if k in rec and rec[k] is not None]
        if values and all(isinstance(v, bool) for v in values):
            fields.append((k, "?"))
        elif values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            fields.append((k, "i8"))
        elif values and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            fields.append((k, "f8"))
        else:
            width = max([1] + [len(str(v)) for v in values])
            fields.append((k, f"U{width}"))
    out = np.zeros(len(labels), dtype=fields)
    for i, rec in enumerate(labels):
        for k, kind in fields:
            v = rec.get(k)
            if v is None:
                if kind == "f8":
                    out[k][i] = np.nan
                continue
            out[k][i] = str(v) if kind.startswith("U") else v
    return out


def trajectory_arrays(traj, *, full: bool = False, points: int = PLOT_POINTS) -> dict[str, np.ndarray]:
    """The arrays of ``trajectories.npz`` for a simulation (see the module docstring).

    Parameters
    ----------
    traj : design.simulation.trajectories.Trajectories
    full : bool
        Every sample in float64 (``--full-trajectories``); default float32 at
        most ``points`` samples per run.
    points : int
        Samples per run kept when not ``full``.

    Returns
    -------
    dict of str to ndarray
        The keyword arguments of ``numpy.savez_compressed``.
    """
    idx, stride = kept_samples(traj.time.size, full=full, points=points)
    dtype = np.float64 if full else np.float32
    arrays: dict[str, np.ndarray] = {"time": np.asarray(traj.time)[idx].astype(np.float64)}
    for name in FILE_SIGNALS:
        sig = getattr(traj, name, None)
        if sig is None:
            continue
        sig = np.asarray(sig)
        arrays[name] = (sig if stride == 1 else sig[:, idx]).astype(dtype)
    arrays["labels"] = labels_array(traj.describe())
    arrays["stride"] = np.array(stride)
    arrays["sample_time"] = np.array(float(traj.sample_time))
    return arrays


def read_trajectories(path: str | Path) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Read a ``trajectories.npz`` written by dobsmc: the one reader for renderers.

    Parameters
    ----------
    path : str or Path
        The file (``DIR/trajectories.npz``), or the output folder holding it.

    Returns
    -------
    (ndarray, dict, ndarray)
        ``t`` — the sample instants kept [s], shape ``(N,)``; ``signals`` —
        signal name (``y``, ``u``, ``u_c``, ``d``, ``d_hat``, ``s`` and
        ``noise`` when recorded) to an array ``(runs, N)``; ``labels`` — a
        structured array, one record per run (``labels["controller"][i]``,
        ``labels["dob"][i]`` …), row ``i`` of every signal. Files of
        earlier versions, whose labels are one JSON string, are read too.

    Raises
    ------
    OSError
        If the file cannot be read.
    ValueError
        If it is not a trajectories file.
    """
    path = Path(path)
    if path.is_dir():
        path = path / "trajectories.npz"
    with np.load(path, allow_pickle=False) as data:
        if "time" not in data.files or "labels" not in data.files:
            raise ValueError(f"{path}: not a dobsmc trajectories file (no 'time' or 'labels' array)")
        t = data["time"]
        signals = {name: data[name] for name in FILE_SIGNALS if name in data.files}
        labels = data["labels"]
    if labels.dtype.names is None:  # an earlier format: one JSON string
        labels = labels_array(json.loads(str(labels)))
    return t, signals, labels
