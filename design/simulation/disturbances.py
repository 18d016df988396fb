"""Disturbance profiles and measurement noise for the batch simulator.

Every profile is a frozen value. A profile is split, for exact simulation,
into a **piecewise-linear part** (steps, square waves, sawtooth ramps, stairs
and offsets) and a list of **sinusoids**. The simulator integrates the
piecewise-linear part exactly with a first-order hold between samples and the
sinusoids exactly through their own matrix exponential, so a profile is
reproduced without interpolation error *provided every breakpoint lies on a
sample instant*: :func:`check_on_grid` enforces that, naming the field, so no
edge is ever missed or smeared.

Conventions (all times in seconds, every profile is 0 before ``start``):

- ``Step(amplitude, start, offset)``: ``offset + amplitude`` for ``t >= start``.
- ``Sine(amplitude, frequency, start, offset)``:
  ``offset + amplitude·sin(2πf (t − start))``.
- ``Square(amplitude, frequency, ...)``: ``offset + amplitude`` for the first
  half of each period, ``offset − amplitude`` for the second half.
- ``Sawtooth(amplitude, frequency, ...)``: rises linearly from
  ``offset − amplitude`` to ``offset + amplitude`` over each period, then
  drops.
- ``Staircase(step_time, step_height=… | levels=…, start, offset)``: with
  ``step_height`` h, ``offset + h·(1 + ⌊(t − start)/step_time⌋)`` (a stair
  generator); with ``levels`` the j-th level for the j-th ``step_time``, the
  last level held.
- ``Sum(terms)`` adds profiles.

:class:`BandLimitedNoise` is seeded Gaussian measurement noise, band-limited by
zeroing its spectrum above ``cutoff`` Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np

from design.errors import DesignError

__all__ = [
    "Step", "Sine", "Square", "Sawtooth", "Staircase", "Sum", "Disturbance",
    "BandLimitedNoise", "Sinusoid", "check_on_grid",
]


def _finite(value: object, field: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DesignError(field, f"must be a finite number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise DesignError(field, f"must be a finite number, got {value!r}")
    if positive and v <= 0:
        raise DesignError(field, f"must be > 0, got {v!r}")
    if nonneg and v < 0:
        raise DesignError(field, f"must be >= 0, got {v!r}")
    return v


@dataclass(frozen=True, slots=True)
class Sinusoid:
    """``amplitude·sin(omega·(t − start) + phase)`` for ``t >= start``, 0 before."""

    amplitude: float
    omega: float
    start: float
    phase: float = 0.0


def _on(t: np.ndarray, start: float, side: str) -> np.ndarray:
    """Where a profile that switches on at ``start`` is on: ``t >= start`` (right limit) or ``t > start`` (left)."""
    return t >= start if side == "right" else t > start


@dataclass(frozen=True, slots=True)
class Step:
    """Step of ``amplitude`` at ``start`` [s], plus ``offset`` after start."""

    amplitude: float
    start: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "amplitude", _finite(self.amplitude, "amplitude"))
        object.__setattr__(self, "start", _finite(self.start, "start", nonneg=True))
        object.__setattr__(self, "offset", _finite(self.offset, "offset"))

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """Value of the piecewise-linear part; ``side="right"`` (t+) or ``"left"`` (t−)."""
        on = _on(t, self.start, side)
        return np.where(on, self.amplitude + self.offset, 0.0)

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """The sinusoidal part (none)."""
        return ()

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """``(field, time)`` of every kink or edge up to ``horizon``."""
        return (("start", self.start),)


@dataclass(frozen=True, slots=True)
class _Periodic:
    amplitude: float
    frequency: float
    start: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        # alike in shape only: each profile checks its own fields, in their order, with the one _finite
        object.__setattr__(self, "amplitude", _finite(self.amplitude, "amplitude"))
        object.__setattr__(self, "frequency", _finite(self.frequency, "frequency", positive=True))
        object.__setattr__(self, "start", _finite(self.start, "start", nonneg=True))
        object.__setattr__(self, "offset", _finite(self.offset, "offset"))

    @property
    def period(self) -> float:
        """``1/frequency`` [s]."""
        return 1.0 / self.frequency

    def _phase(self, t: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Number of whole periods and fraction in [0, 1) (left limit: (0, 1])."""
        x = (t - self.start) * self.frequency
        # Snap to the nearest integer half-period when within round-off, so that
        # edges on the grid are recognized exactly.
        x2 = np.round(2 * x)
        x = np.where(np.abs(2 * x - x2) < 1e-9, x2 / 2, x)
        n = np.floor(x)
        frac = x - n
        if side == "left":
            at_edge = frac == 0
            n = np.where(at_edge, n - 1, n)
            frac = np.where(at_edge, 1.0, frac)
        return n, frac


@dataclass(frozen=True, slots=True)
class Sine(_Periodic):
    """``offset + amplitude·sin(2π·frequency·(t − start))`` for ``t >= start``."""

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """The offset step at ``start`` (the sine itself is in :meth:`sinusoids`)."""
        on = _on(t, self.start, side)
        return np.where(on, self.offset, 0.0)

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """The sine."""
        return (Sinusoid(self.amplitude, 2 * math.pi * self.frequency, self.start),)

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """The start (where the sine and offset switch on)."""
        return (("start", self.start),)


@dataclass(frozen=True, slots=True)
class Square(_Periodic):
    """``offset ± amplitude``: + for the first half of each period, − for the second."""

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """Value at ``t+`` (``side="right"``) or ``t−`` (``"left"``)."""
        _, frac = self._phase(t, side)
        first_half = frac < 0.5 if side == "right" else frac <= 0.5
        v = self.offset + np.where(first_half, self.amplitude, -self.amplitude)
        on = _on(t, self.start, side)
        return np.where(on, v, 0.0)

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """None."""
        return ()

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """Start and every half period."""
        n = int(math.floor((horizon - self.start) * 2 * self.frequency + 1e-9)) if horizon > self.start else 0
        return (("start", self.start),) + tuple(("frequency", self.start + j * self.period / 2) for j in range(1, n + 1))


@dataclass(frozen=True, slots=True)
class Sawtooth(_Periodic):
    """Ramp from ``offset − amplitude`` to ``offset + amplitude`` over each period."""

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """Value at ``t+`` or ``t−``."""
        _, frac = self._phase(t, side)
        v = self.offset + self.amplitude * (2 * frac - 1)
        on = _on(t, self.start, side)
        return np.where(on, v, 0.0)

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """None."""
        return ()

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """Start and every period."""
        n = int(math.floor((horizon - self.start) * self.frequency + 1e-9)) if horizon > self.start else 0
        return (("start", self.start),) + tuple(("frequency", self.start + j * self.period) for j in range(1, n + 1))


@dataclass(frozen=True, slots=True)
class Staircase:
    """Stair generator: a new level every ``step_time`` [s] from ``start``.

    Give exactly one of ``step_height`` (unbounded equal stairs) and
    ``levels`` (successive levels, the last one held).
    """

    step_time: float
    step_height: float | None = None
    levels: tuple[float, ...] | None = None
    start: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "step_time", _finite(self.step_time, "step_time", positive=True))
        if (self.step_height is None) == (self.levels is None):
            raise DesignError("step_height", "give exactly one of step_height and levels")
        if self.step_height is not None:
            object.__setattr__(self, "step_height", _finite(self.step_height, "step_height"))
        else:
            if isinstance(self.levels, (str, bytes)) or not isinstance(self.levels, Sequence) or not self.levels:
                raise DesignError("levels", f"must be a non-empty list of numbers, got {self.levels!r}")
            object.__setattr__(self, "levels", tuple(_finite(v, f"levels[{i}]") for i, v in enumerate(self.levels)))
        object.__setattr__(self, "start", _finite(self.start, "start", nonneg=True))
        object.__setattr__(self, "offset", _finite(self.offset, "offset"))

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """Value at ``t+`` or ``t−``."""
        x = (t - self.start) / self.step_time
        xr = np.round(x)
        x = np.where(np.abs(x - xr) < 1e-9, xr, x)
        j = np.floor(x) if side == "right" else np.ceil(x) - 1
        j = np.maximum(j, 0)
        if self.step_height is not None:
            v = self.offset + self.step_height * (j + 1)
        else:
            v = self.offset + np.asarray(self.levels)[np.minimum(j, len(self.levels) - 1).astype(int)]
        on = _on(t, self.start, side)
        return np.where(on, v, 0.0)

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """None."""
        return ()

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """Start and every stair edge."""
        n = int(math.floor((horizon - self.start) / self.step_time + 1e-9)) if horizon > self.start else 0
        if self.levels is not None:
            n = min(n, len(self.levels) - 1)
        return (("start", self.start),) + tuple(("step_time", self.start + j * self.step_time) for j in range(1, n + 1))


@dataclass(frozen=True, slots=True)
class Sum:
    """The sum of several profiles."""

    terms: tuple

    def __post_init__(self):
        terms = tuple(self.terms)
        for i, term in enumerate(terms):
            if not isinstance(term, _PROFILE_TYPES):
                raise DesignError(f"terms[{i}]", f"must be a disturbance profile, got {type(term).__name__}")
        object.__setattr__(self, "terms", terms)

    def piecewise_linear(self, t: np.ndarray, side: str) -> np.ndarray:
        """Sum of the terms' piecewise-linear parts."""
        out = np.zeros_like(np.asarray(t, dtype=float))
        for term in self.terms:
            out = out + term.piecewise_linear(t, side)
        return out

    def sinusoids(self) -> tuple[Sinusoid, ...]:
        """All the terms' sinusoids."""
        return tuple(s for term in self.terms for s in term.sinusoids())

    def breakpoints(self, horizon: float) -> tuple[tuple[str, float], ...]:
        """All the terms' breakpoints, field names prefixed by the term index."""
        return tuple((f"terms[{i}].{f}", t) for i, term in enumerate(self.terms) for f, t in term.breakpoints(horizon))


_PROFILE_TYPES = (Step, Sine, Square, Sawtooth, Staircase, Sum)
Disturbance = Union[Step, Sine, Square, Sawtooth, Staircase, Sum]


def evaluate(profile: Disturbance, t: np.ndarray, side: str = "right") -> np.ndarray:
    """Total value of ``profile`` at times ``t`` (right limit by default).

    Examples
    --------
    >>> evaluate(Square(1.0, 1.0), np.array([0.0, 0.25, 0.5, 0.75])).tolist()
    [1.0, 1.0, -1.0, -1.0]
    """
    t = np.asarray(t, dtype=float)
    out = np.asarray(profile.piecewise_linear(t, side), dtype=float)
    for s in profile.sinusoids():
        out = out + np.where(t >= s.start, s.amplitude * np.sin(s.omega * (t - s.start) + s.phase), 0.0)
    return out


def check_on_grid(profile: Disturbance, sample_time: float, horizon: float, field: str = "disturbance") -> None:
    """Raise :class:`DesignError` unless every breakpoint of ``profile`` is a sample instant."""
    for name, t in profile.breakpoints(horizon):
        k = t / sample_time
        if abs(k - round(k)) > 1e-9 * max(1.0, abs(k)):
            raise DesignError(
                f"{field}.{name}",
                f"puts an edge at t = {t!r} s, which is not a multiple of the sample time {sample_time!r} s; "
                "edges must land on simulation steps",
            )


@dataclass(frozen=True, slots=True)
class BandLimitedNoise:
    """Seeded Gaussian measurement noise, band-limited to ``cutoff`` [Hz].

    White Gaussian samples (``numpy.random.default_rng(seed)``) are transformed
    with an FFT, every bin above ``cutoff`` is zeroed, and the result is
    rescaled to standard deviation ``std`` exactly. Between samples the noise
    is linear (first-order hold).
    """

    std: float
    cutoff: float = 100.0
    seed: int = 0

    def __post_init__(self):
        object.__setattr__(self, "std", _finite(self.std, "noise_std", nonneg=True))
        object.__setattr__(self, "cutoff", _finite(self.cutoff, "noise_cutoff", positive=True))
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise DesignError("seed", f"must be an integer >= 0, got {self.seed!r}")

    def samples(self, count: int, sample_time: float) -> np.ndarray:
        """``count`` samples at spacing ``sample_time`` [s]."""
        if self.std == 0 or count == 0:
            return np.zeros(count)
        white = np.random.default_rng(int(self.seed)).standard_normal(count)
        spectrum = np.fft.rfft(white)
        freqs = np.fft.rfftfreq(count, d=sample_time)
        spectrum[freqs > self.cutoff] = 0.0
        spectrum[0] = 0.0
        x = np.fft.irfft(spectrum, n=count)
        sd = x.std()
        return x * (self.std / sd) if sd > 0 else x

