"""Per-run performance metrics of simulated trajectories, and their worst case over plant members.

All integrals use the trapezoidal rule on the samples. With ``e = r − y``:

- ``iae = ∫|e|``, ``ise = ∫e²``, ``itae = ∫t|e|``, ``itse = ∫t e²`` over the horizon;
- the **set-point response** metrics use the window ``[0, t_d)`` before the first
  disturbance onset ``t_d`` (the whole horizon without disturbance):
  ``overshoot`` [%] ``= 100·max(0, max(y·sgn r) − |r|)/|r|``,
  ``rise_time`` 10–90 % of ``r`` (linear interpolation between samples; NaN if
  not reached), ``settling_time`` (2 % band: the first instant after which
  ``|e| <= 0.02|r|`` for the rest of the window; NaN if it never settles),
  ``error_before_disturbance`` (mean of ``e`` over the last ``tail`` fraction
  of that window: with a disturbance, the error just before it starts, not a
  steady state);
- ``final_error``: mean of ``e`` over the last ``tail`` fraction of the
  horizon (after the disturbances: what is left of them at the end);
- control effort on the plant input u: ``peak_u = max|u|``, ``energy_u = ∫u²``,
  ``tv_u = Σ|u_{k+1} − u_k|`` (total variation), ``tv_rate_u = tv_u/(T·peak_u)``
  [1/s] (how many times per second u sweeps its whole range, the chattering
  index: see :data:`CHATTER_RATE`), and ``hf_share_u``: the share of the power
  of ``u − mean(u)`` above ``cutoff`` Hz;
- after each disturbance onset ``t_o`` (the profile's breakpoints): ``peak_dev``
  ``= max|e|`` until the next onset, and ``recovery_time``: time from ``t_o``
  until ``|e|`` stays within ``band·|r|`` until the next onset (NaN if never);
  the table reports the worst (largest) over onsets;
- ``dob_lag_rms = sqrt(mean((d̂ − d_l)²))`` for runs with a DOB (NaN without):
  the DOB's estimation error against what it is built to estimate, the
  *lumped* disturbance ``d_l = Pn⁻¹P·(u + d) − u`` (:func:`lumped_disturbance`).
  The block diagram (:mod:`design.symbolic.loops`) gives
  ``d̂ = Q·(Pn⁻¹ y_m − u)`` with ``y = P·(u + d)``, so without noise
  ``d̂ = Q·d_l`` and ``d̂ − d_l = (Q − 1)·d_l``: the Q filter's lag, large when
  ``d_l`` has content above Q's bandwidth (a chattering u on a plant that is
  not the nominal one), plus the filtered measurement noise. On the nominal
  plant ``d_l = d``. (``d̂ − d`` is no measure of the observer: on a vertex
  plant it is dominated by the model mismatch ``(Pn⁻¹P − 1)(u + d)``, which the
  DOB is meant to estimate too.)

:func:`worst_case` groups runs that differ only in the plant member and
reports the worst (max) and the spread (max − min) of every metric.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from design.errors import DesignError

__all__ = ["METRICS", "UNITS", "SIGNED", "CHATTER_RATE", "chatters", "MetricsTable", "compute_metrics",
           "metric_settings", "worst_case", "rise_time", "settling_time", "lumped_disturbance", "Aggregate"]


def trapezoid(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``∫ y dx`` over the last axis by the trapezoidal rule (scipy.integrate.trapezoid's formula, same floats).

    Here so that the metrics do not import ``scipy.integrate`` (a third of a
    second of imports, through scipy.optimize, for one line).

    Examples
    --------
    >>> float(trapezoid(np.array([0.0, 1.0, 4.0]), np.array([0.0, 1.0, 2.0])))
    3.0
    """
    d = np.diff(x)
    s = y[..., 1:] + y[..., :-1]
    if s.dtype.kind != "f" or s.dtype != np.result_type(s, d):  # e.g. integer samples: the formula as written
        return (d * s / 2.0).sum(axis=-1)
    s *= d  # in place: the same products and quotients as d * s / 2.0, without two temporaries of y's size
    s /= 2.0
    return s.sum(axis=-1)


def row_blocks(rows: int, samples: int, budget: int = 1 << 22) -> list[slice]:
    """Consecutive blocks of ``rows`` whose ``samples``-long float rows take about ``budget`` bytes (at least one
    row each)."""
    per = max(1, budget // max(8 * samples, 1))
    return [slice(i, min(i + per, rows)) for i in range(0, rows, per)]


#: The metric names, in table order.
METRICS = ("iae", "ise", "itae", "itse", "overshoot", "rise_time", "settling_time", "error_before_disturbance",
           "final_error", "peak_u", "energy_u", "tv_u", "tv_rate_u", "hf_share_u", "peak_dev", "recovery_time",
           "dob_lag_rms")

#: The one unit of each metric, as every table and legend prints it (``y``, ``u``: the study's units of the
#: output and of the plant input; ``""``: a ratio).
UNITS = {
    "iae": "y·s", "ise": "y²·s", "itae": "y·s²", "itse": "y²·s²", "overshoot": "% of r", "rise_time": "s",
    "settling_time": "s", "error_before_disturbance": "y", "final_error": "y", "peak_u": "u", "energy_u": "u²·s",
    "tv_u": "u", "tv_rate_u": "1/s", "hf_share_u": "", "peak_dev": "y", "recovery_time": "s", "dob_lag_rms": "u",
}

#: Metrics with a sign (an error's mean): their worst case is the largest ``|value|``.
SIGNED = ("error_before_disturbance", "final_error")

#: Chattering threshold on ``tv_rate_u = TV(u)/(T·max|u|)`` [1/s], per run: a controller whose worst run over the
#: vertex plants and disturbances exceeds it chatters. Calibrated on the shipped studies' worst runs: every smooth
#: controller stays at or below 3.9 /s (third-order plant: PID 0.13, M-SMC 0.44, PID-SMC 0.63, M-SMC + LPF 2.24,
#: PID-SMC + LPF 3.91; synthesized PID 0.15, PID-SMC 0.46), every sign-switching one is at 46 /s or more (DC
#: motor: M-SMC + LPF 46, with 66 % of u's power above 50 Hz, M-SMC, no DOB 861, M-SMC 1,080; plain SMC + LPF
#: 94–96, plain SMC 1,220–1,580 everywhere). 10 /s — u sweeping its whole range ten times a second — lies in
#: the gap, 2.6× above the smoothest and 4.6× below the first switching one; unlike ``hf_share_u`` it needs no
#: cutoff frequency, which a long sample time would put above Nyquist.
CHATTER_RATE = 10.0


def chatters(tv_rate: float | None) -> bool:
    """Whether a worst-case ``tv_rate_u`` [1/s] is above :data:`CHATTER_RATE` (None or NaN: no).

    Parameters
    ----------
    tv_rate : float or None

    Examples
    --------
    >>> chatters(996.0), chatters(1.4), chatters(None)
    (True, False, False)
    """
    return tv_rate is not None and tv_rate == tv_rate and tv_rate > CHATTER_RATE


def _crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time ``y`` reaches ``level`` (from below), linearly interpolated."""
    idx = np.nonzero(y >= level)[0]
    if idx.size == 0:
        return float("nan")
    k = int(idx[0])
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


def rise_time(t: np.ndarray, y: np.ndarray, r: float, low: float = 0.1, high: float = 0.9) -> float:
    """10–90 % rise time of ``y`` towards ``r`` (NaN if ``high·r`` is never reached)."""
    sgn = 1.0 if r >= 0 else -1.0
    return _crossing(t, sgn * y, high * abs(r)) - _crossing(t, sgn * y, low * abs(r))


def settling_time(t: np.ndarray, e: np.ndarray, band: float, t0: float = 0.0) -> float:
    """Time from ``t0`` after which ``|e| <= band`` for the rest of the samples, interpolated at the last exit.

    NaN if ``|e| > band`` at the last sample.
    """
    out = np.abs(e) > band
    if out[-1]:
        return float("nan")
    idx = np.nonzero(out)[0]
    if idx.size == 0:
        return 0.0
    k = int(idx[-1])
    a0, a1 = abs(e[k]), abs(e[k + 1])
    te = t[k] + (a0 - band) / (a0 - a1) * (t[k + 1] - t[k]) if a0 != a1 else t[k + 1]
    return float(te - t0)


def _lumped_response(plant, pn, h: float, samples: int) -> np.ndarray | None:
    """The first ``samples`` terms of the impulse response of ``Pn⁻¹P = (Dn·N)/(Nn·D)`` discretized with a
    zero-order hold at ``h`` (biproper when P and Pn share a relative degree); None when ``P = Pn`` exactly.

    The realization is the controllable canonical form of the normalized
    ratio (``D = b₀``, ``C = b₁.. − b₀·a₁..``, the companion ``A``), held by
    the exponential of ``[[A h, B h], [0, 0]]``; the terms ``C A_dᵏ⁻¹ B_d`` come
    from the columns ``A_dʲ B_d`` doubled with the squared powers of ``A_d``
    (⌈log₂ K⌉ matrix products, not K).
    """
    num, den = pn.den * plant.num, pn.num * plant.den
    scale = den.leading
    num, den = np.array([float(c / scale) for c in num.coeffs]), np.array([float(c / scale) for c in den.coeffs])
    num = np.concatenate([np.zeros(den.size - num.size), num])
    if np.array_equal(num, den):
        return None
    n = den.size - 1
    d0, c = num[0], num[1:] - num[0] * den[1:]
    A = np.zeros((n, n))
    A[0], A[1:, :-1] = -den[1:], np.eye(n - 1)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[0, n] = A * h, h
    E = _expm(M)  # [[e^{Ah}, ∫e^{Aτ}dτ B], [0, 1]]: the zero-order-hold discretization
    Ad, cols = E[:n, :n], E[:n, n:]
    power = Ad
    while cols.shape[1] < samples - 1:
        cols = np.hstack([cols, power @ cols])
        power = power @ power
    g = np.empty(samples)
    g[0], g[1:] = d0, c @ cols[:, :samples - 1]
    return g


def _expm(M: np.ndarray) -> np.ndarray:
    """``e^M`` of a small matrix by scaling and squaring with an 18-term Taylor series (relative error ≈ 1e-16
    once scaled to norm ≤ 1/2; scipy's Padé code costs ~20 ms per call here, this ~50 µs)."""
    norm = float(np.abs(M).sum(axis=0).max())
    k = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.5 else 0
    X = M / 2.0**k
    term, out = np.eye(M.shape[0]), np.eye(M.shape[0])
    for j in range(1, 19):
        term = term @ X / j
        out = out + term
    for _ in range(k):
        out = out @ out
    return out


def lumped_disturbance(plant, pn, u: np.ndarray, d: np.ndarray, sample_time: float) -> np.ndarray:
    """The lumped disturbance ``d_l = Pn⁻¹P·(u + d) − u`` a DOB estimates, from the recorded plant input.

    The DOB sees ``y = P·(u + d)`` and forms ``Pn⁻¹ y − u``: the true
    disturbance plus the model mismatch ``(Pn⁻¹P − 1)(u + d)``. ``Pn⁻¹P`` is
    applied to the samples of ``u + d`` held over each sample (zero-order
    hold; exact for a held command and for disturbance steps on the grid),
    from rest at ``t = 0``.

    Parameters
    ----------
    plant, pn : design.plant.transfer.TransferFunction
        The plant member P and the DOB's nominal model Pn, of the same
        relative degree.
    u, d : ndarray (..., K+1)
        Plant input and disturbance at the samples (rows: runs on this plant).
    sample_time : float
        ``h`` [s].

    Returns
    -------
    ndarray, the shape of ``u``

    Examples
    --------
    >>> from design.plant.transfer import TransferFunction
    >>> P = TransferFunction([2], [1, 1])
    >>> d_l = lumped_disturbance(P, P, np.ones(3), np.full(3, 0.5), 1e-3)  # P = Pn: d_l = d
    >>> d_l.tolist()
    [0.5, 0.5, 0.5]
    """
    if plant.relative_degree != pn.relative_degree:
        raise DesignError("pn", f"relative degree {pn.relative_degree} differs from the plant's "
                                f"{plant.relative_degree}; Pn⁻¹P would not be proper")
    u = np.asarray(u, dtype=float)
    v = u + np.asarray(d, dtype=float)
    g = _lumped_response(plant, pn, sample_time, v.shape[-1])
    if g is None:
        return v - u
    size = 1 << int(2 * v.shape[-1] - 1).bit_length()  # linear (not circular) convolution from rest
    held = np.fft.irfft(np.fft.rfft(v, size) * np.fft.rfft(g, size), size)[..., :v.shape[-1]]
    return held - u


@dataclass(frozen=True, slots=True)
class MetricsTable:
    """Metrics per run: ``values[i, j]`` is metric ``names[j]`` of run ``i``.

    Attributes
    ----------
    names : tuple of str
    values : ndarray (R, len(names))
    labels : tuple of dict
        Each run's description.
    onsets : tuple of tuple of float
        Disturbance onsets per run.
    settings : dict
        ``band``, ``cutoff``, ``tail`` used.
    """

    names: tuple
    values: np.ndarray
    labels: tuple
    onsets: tuple
    settings: dict

    def column(self, name: str) -> np.ndarray:
        """One metric over all runs."""
        if name not in self.names:
            raise DesignError("metric", f"unknown metric {name!r}; known: {', '.join(self.names)}")
        return self.values[:, self.names.index(name)]

    def as_records(self) -> list[dict]:
        """One dict per run: labels and metrics (NaN kept)."""
        return [{**lab, **{n: float(v) for n, v in zip(self.names, row)}} for lab, row in zip(self.labels, self.values)]


def _onsets(run, horizon: float) -> tuple[float, ...]:
    if run.disturbance is None:
        return ()
    ts = sorted({round(t, 12) for _, t in run.disturbance.breakpoints(horizon) if 0 < t < horizon})
    return tuple(ts)


def metric_settings(*, band: float = 0.02, cutoff: float = 50.0, tail: float = 0.05) -> dict:
    """The settings of :func:`compute_metrics`, checked: ``{"band", "cutoff", "tail"}``.

    Raises
    ------
    DesignError
        A setting out of its range (the field named).

    Examples
    --------
    >>> metric_settings(band=0.05)
    {'band': 0.05, 'cutoff': 50.0, 'tail': 0.05}
    """
    def real(v) -> bool:
        return isinstance(v, numbers.Real) and not isinstance(v, bool)

    if not (real(band) and 0 < band < 1):
        raise DesignError("band", f"must be in (0, 1), got {band!r}")
    if not (real(cutoff) and 0 < cutoff < np.inf):
        raise DesignError("cutoff", f"must be > 0 [Hz], got {cutoff!r}")
    if not (real(tail) and 0 < tail <= 1):
        raise DesignError("tail", f"must be in (0, 1], got {tail!r}")
    return {"band": band, "cutoff": cutoff, "tail": tail}


def compute_metrics(traj, *, band: float = 0.02, cutoff: float = 50.0, tail: float = 0.05) -> MetricsTable:
    """Metrics of every run of a :class:`design.simulation.simulate.Trajectories`.

    Parameters
    ----------
    traj : Trajectories
    band : float
        Settling/recovery band as a fraction of ``|r|`` (default 2 %).
    cutoff : float
        Frequency [Hz] above which u's power counts as high-frequency.
    tail : float
        Fraction of the set-point window averaged for the error before the
        disturbance, and of the horizon for the final error.
    """
    metric_settings(band=band, cutoff=cutoff, tail=tail)
    for name in ("y", "u", "d_hat"):
        if getattr(traj, name) is None:
            raise DesignError("traj", f"metrics need the signal {name!r}; simulate with record including y, u, d_hat")
    if getattr(traj, "every", 1) != 1:
        raise DesignError("traj", f"metrics need every sample; these trajectories hold every {traj.every}-th "
                                  "(simulate with every = 1)")
    if traj.d is None and any(r.strategy.dob is not None for r in traj.runs):
        raise DesignError("traj", "metrics of runs with a DOB need the signal 'd'; simulate with record including d")
    t = np.asarray(traj.time)
    R = len(traj.runs)
    y = np.asarray(traj.y)
    u = np.asarray(traj.u)
    ref = traj.reference[:, None]
    e = ref - y
    vals = np.full((R, len(METRICS)), np.nan)
    col = {n: j for j, n in enumerate(METRICS)}
    if R == 0:
        return MetricsTable(METRICS, vals, (), (), {"band": band, "cutoff": cutoff, "tail": tail})
    # the whole-horizon metrics a block of runs at a time: the same operations on each run (so the same floats),
    # on temporaries that stay in the cache instead of a fresh array of every run for each step
    freqs = np.fft.rfftfreq(t.size, d=traj.sample_time)
    high_band = freqs > cutoff
    for rows in row_blocks(R, t.size):
        eb, ub = e[rows], u[rows]
        ae = np.abs(eb)
        vals[rows, col["iae"]] = trapezoid(ae, t)
        vals[rows, col["ise"]] = trapezoid(eb * eb, t)
        vals[rows, col["itae"]] = trapezoid(t * ae, t)
        vals[rows, col["itse"]] = trapezoid(t * eb * eb, t)
        vals[rows, col["peak_u"]] = np.abs(ub).max(axis=1)
        vals[rows, col["energy_u"]] = trapezoid(ub * ub, t)
        vals[rows, col["tv_u"]] = np.abs(np.diff(ub, axis=1)).sum(axis=1)
        uc = ub - ub.mean(axis=1, keepdims=True)
        spec = np.abs(np.fft.rfft(uc, axis=1)) ** 2
        total = spec[:, 1:].sum(axis=1)
        high = spec[:, high_band].sum(axis=1)
        vals[rows, col["hf_share_u"]] = np.where(total > 0, high / np.where(total > 0, total, 1.0), 0.0)
    span = max(float(t[-1] - t[0]), traj.sample_time)
    peak = vals[:, col["peak_u"]]
    vals[:, col["tv_rate_u"]] = np.where(peak > 0, vals[:, col["tv_u"]] / (span * np.where(peak > 0, peak, 1.0)), 0.0)
    nfinal = max(1, int(round(tail * t.size)))
    vals[:, col["final_error"]] = e[:, -nfinal:].mean(axis=1)
    onsets_all = []
    for i, run in enumerate(traj.runs):
        r = run.reference
        ons = _onsets(run, traj.horizon)
        onsets_all.append(ons)
        end = int(np.searchsorted(t, ons[0], side="left")) if ons else t.size
        end = max(end, 2)
        tw, yw, ew = t[:end], y[i, :end], e[i, :end]
        if r != 0:
            sgn = 1.0 if r > 0 else -1.0
            vals[i, col["overshoot"]] = 100.0 * max(0.0, float((sgn * yw).max()) - abs(r)) / abs(r)
            vals[i, col["rise_time"]] = rise_time(tw, yw, r)
            vals[i, col["settling_time"]] = settling_time(tw, ew, band * abs(r))
        ntail = max(1, int(round(tail * end)))
        vals[i, col["error_before_disturbance"]] = float(ew[-ntail:].mean())
        if ons:
            bounds = list(ons) + [t[-1] + traj.sample_time]
            peaks, recs = [], []
            for j, to in enumerate(ons):
                a = int(np.searchsorted(t, to - 1e-12, side="left"))
                b = int(np.searchsorted(t, bounds[j + 1] - 1e-12, side="left"))
                seg = e[i, a:b]
                if seg.size < 2:
                    continue
                peaks.append(float(np.abs(seg).max()))
                recs.append(settling_time(t[a:b], seg, band * max(abs(r), 1e-12), t0=to))
            if peaks:
                vals[i, col["peak_dev"]] = max(peaks)
                vals[i, col["recovery_time"]] = np.nan if np.any(np.isnan(recs)) else max(recs)
    by_plant: dict = {}  # runs with a DOB, grouped by (plant, Pn): one filter per pair, over all its runs at once
    for i, run in enumerate(traj.runs):
        if run.strategy.dob is not None:
            by_plant.setdefault((run.plant, run.strategy.dob.pn), []).append(i)
    for (plant, pn), rows in by_plant.items():
        d_l = lumped_disturbance(plant, pn, u[rows], np.asarray(traj.d)[rows], traj.sample_time)
        dd = np.asarray(traj.d_hat)[rows] - d_l
        vals[rows, col["dob_lag_rms"]] = np.sqrt(np.mean(dd * dd, axis=1))
    vals.setflags(write=False)
    return MetricsTable(METRICS, vals, tuple(traj.describe()), tuple(onsets_all),
                        {"band": band, "cutoff": cutoff, "tail": tail})


@dataclass(frozen=True, slots=True)
class Aggregate:
    """Worst case and spread of each metric over plant members.

    ``keys[g]`` is the label tuple of group g; ``worst[g, j]`` the maximum of
    metric j over the group's members (of ``|value|`` for the :data:`SIGNED`
    errors), ``spread[g, j]`` max − min; ``count[g]`` the members. A NaN member
    (never settled, never reached 90 %) makes the worst case NaN.
    """

    by: tuple
    keys: tuple
    names: tuple
    worst: np.ndarray
    spread: np.ndarray
    count: np.ndarray

    def as_records(self) -> list[dict]:
        """One dict per group."""
        out = []
        for key, w, s, c in zip(self.keys, self.worst, self.spread, self.count):
            rec = dict(zip(self.by, key))
            rec["members"] = int(c)
            rec.update({f"{n}": float(v) for n, v in zip(self.names, w)})
            rec.update({f"{n}_spread": float(v) for n, v in zip(self.names, s)})
            out.append(rec)
        return out


def worst_case(table: MetricsTable, by: Sequence[str] = ("controller", "lpf", "dob", "disturbance")) -> Aggregate:
    """Group runs by the labels ``by`` (everything but the plant) and take worst case and spread."""
    by = tuple(by)
    groups: dict = {}
    for i, lab in enumerate(table.labels):
        missing = [k for k in by if k not in lab]
        if missing:
            raise DesignError("by", f"run {i} has no label {missing[0]!r}; labels: {', '.join(lab)}")
        groups.setdefault(tuple(lab[k] for k in by), []).append(i)
    keys = tuple(groups)
    vals = np.array(table.values, dtype=float)
    absvals = vals.copy()
    for name in SIGNED:
        if name in table.names:
            j = table.names.index(name)
            absvals[:, j] = np.abs(absvals[:, j])
    worst = np.full((len(keys), len(table.names)), np.nan)
    spread = np.full_like(worst, np.nan)
    count = np.zeros(len(keys), dtype=int)
    for g, key in enumerate(keys):
        idx = groups[key]
        block = absvals[idx]
        count[g] = len(idx)
        all_nan = np.all(np.isnan(block), axis=0)
        any_nan = np.any(np.isnan(block), axis=0)
        with np.errstate(invalid="ignore"):
            w = np.where(all_nan, np.nan, np.nanmax(np.where(np.isnan(block), -np.inf, block), axis=0))
            lo = np.where(all_nan, np.nan, np.nanmin(np.where(np.isnan(block), np.inf, vals[idx]), axis=0))
            hi = np.where(all_nan, np.nan, np.nanmax(np.where(np.isnan(block), -np.inf, vals[idx]), axis=0))
        # a member that never settles makes the worst case unknown/infinite; dob_lag_rms is NaN for all without DOB
        w = np.where(any_nan & ~all_nan, np.nan, w)
        worst[g] = w
        spread[g] = hi - lo
    return Aggregate(by, keys, table.names, worst, spread, count)
