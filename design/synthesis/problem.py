"""The synthesis problem: what is optimized, against which plants, under which limits.

A :class:`SynthesisProblem` is a validated value: the interval plant family,
a controller value whose :class:`~design.control.gains.FreeGain` fields are the
decision variables (their bounds are the gain bounds, their ``start`` an
initial guess), the fixed low-pass filter and DOB, the disturbance profiles,
reference, horizon and sample times, the cost weights (:class:`Weights`)
and the limits (:class:`Limits`). :class:`SynthesisOptions` holds the
solver settings and :class:`CertifierVerdict` what a certifier passed to
:func:`design.synthesis.synthesize` answers. Every error names its field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from design.simulation.disturbances import check_on_grid
from design.errors import DesignError
from design.control.linear import PID, LowPass
from design.control.values import DOB
from design.plant.interval_plant import IntervalPlant
from design.control.sliding import MSMC, PIDSMC, SMC
from design.plant.transfer import TransferFunction

__all__ = ["Weights", "Limits", "SynthesisOptions", "CertifierVerdict", "GainConstraint", "SynthesisProblem",
           "SYNTHESIZED"]

#: The controller values whose gains can be synthesized.
SYNTHESIZED = (PID, SMC, MSMC, PIDSMC)


def _finite(value: object, name: str, *, lower: float = 0.0, strict: bool = False, allow_none: bool = False):
    if value is None and allow_none:
        return None
    bound = f"{'>' if strict else '>='} {lower:g}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignError(name, f"must be a finite number {bound}, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (v <= lower if strict else v < lower):
        raise DesignError(name, f"must be a finite number {bound}, got {value!r}")
    return v


def _count(value: object, name: str, lower: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lower:
        raise DesignError(name, f"must be an integer >= {lower}, got {value!r}")
    return value


@dataclass(frozen=True, slots=True)
class Weights:
    """Weights of the per-run cost ``itae·∫t|e| dt + effort·∫u² dt + chattering·Σ|u_{k+1} − u_k|``.

    ``e = r − y``; ``u`` is the plant input (after the low-pass filter and the
    DOB), as :func:`design.simulation.metrics.compute_metrics` defines ``energy_u`` and
    ``tv_u``. At least one weight is > 0.

    Parameters
    ----------
    itae, effort, chattering : float
        ``>= 0``; default ``1, 0, 0``.
    """

    itae: float = 1.0
    effort: float = 0.0
    chattering: float = 0.0

    def __post_init__(self):
        for name in ("itae", "effort", "chattering"):
            object.__setattr__(self, name, _finite(getattr(self, name), f"weights.{name}"))
        if self.itae == self.effort == self.chattering == 0:
            raise DesignError("weights", "at least one of itae, effort, chattering must be > 0")


@dataclass(frozen=True, slots=True)
class Limits:
    """Limits every scenario run must meet (``None``: no limit).

    Parameters
    ----------
    overshoot : float, optional
        Largest overshoot [% of ``|r|``] over the set-point window (before the
        first disturbance onset), as :func:`design.simulation.metrics.compute_metrics`.
    settling_time : float, optional
        ``|e| <= 2 %·|r|`` from this time [s] to the end of the set-point window.
    u_max : float, optional
        ``|u_c| <= u_max`` at every sample (the controller's command).
    ms_max : float, optional
        Peak sensitivity ``sup_ω |S(jω)| <= ms_max`` (> 1; ``S = 1/(1 + L)``, ``L``
        the loop gain broken at the plant input), for every plant of the box:
        constrained on a frequency grid at the generalized Kharitonov segment
        plants (:mod:`design.synthesis.sensitivity`) and re-checked over the
        whole box by the certifier. Linear loops (PID) only.
    mt_max : float, optional
        Peak complementary sensitivity ``sup_ω |T(jω)| <= mt_max`` (> 0,
        ``T = L/(1 + L)``), likewise. Linear loops (PID) only.

    Examples
    --------
    >>> Limits(overshoot=20, ms_max=2.0).ms_max
    2.0
    """

    overshoot: float | None = None
    settling_time: float | None = None
    u_max: float | None = None
    ms_max: float | None = None
    mt_max: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "overshoot", _finite(self.overshoot, "limits.overshoot", allow_none=True))
        object.__setattr__(self, "settling_time", _finite(self.settling_time, "limits.settling_time", strict=True,
                                                          allow_none=True))
        object.__setattr__(self, "u_max", _finite(self.u_max, "limits.u_max", strict=True, allow_none=True))
        # |S(j∞)| = 1 for a strictly proper loop gain, so no bound <= 1 can be met
        object.__setattr__(self, "ms_max", _finite(self.ms_max, "limits.ms_max", lower=1.0, strict=True,
                                                   allow_none=True))
        object.__setattr__(self, "mt_max", _finite(self.mt_max, "limits.mt_max", strict=True, allow_none=True))

    @property
    def peaks(self) -> tuple[str, ...]:
        """The frequency-domain limits given (``"ms_max"``, ``"mt_max"``)."""
        return tuple(name for name in ("ms_max", "mt_max") if getattr(self, name) is not None)


@dataclass(frozen=True, slots=True)
class SynthesisOptions:
    """Solver settings of :func:`design.synthesis.synthesize`.

    Parameters
    ----------
    starts : int
        IPOPT solves in round 1: from the best ``starts`` candidates of the screened
        multistart (:mod:`design.synthesis.screening`: a seeded space-filling design
        over the bounds, the classical start and the nominal-optimal start, scored
        on every vertex plant); later rounds start from the previous optimum.
    seed : int
        Seed of the space-filling design.
    max_rounds : int
        Counterexample rounds (a round is a solve and a certification).
    max_iter : int
        IPOPT iterations per solve.
    tol : float
        IPOPT's convergence tolerance.
    decay_margin : float
        ``α >= 0``: every scenario's continuous closed loop is constrained to
        have its roots in ``Re s < −α`` (Routh conditions on ``δ(s − α)``).
    smoothing : float
        Relative width of the smooth absolute values: ``|e| ≈ sqrt(e² + w²)``
        with ``w = smoothing·|r|`` in the ITAE (it over-states the ITAE by at
        most ``w·T²/2``), and ``w = smoothing·u_max`` (or ``smoothing``) in TV(u), of the
        traced loops (the sliding laws, the saturated PID); a linear loop's closed form
        uses the exact ``|·|``.
    screen : int
        Space-filling points scored in round 1 for a linear loop (the closed form,
        :mod:`design.synthesis.closed_form`, about 0.3 ms per point and plant).
    screen_sliding : int
        The same for the sliding laws and a saturating PID (one batched simulation).
    polish : int
        Linear loops: the best ``polish`` screened candidates are improved by a batched compass
        search on the closed form before the starts are picked (0: none).
    hops : int
        Linear loops: at most this many extra solves from a better neighbouring basin that a
        compass search from the best optimum finds (:func:`design.synthesis.screening.hop_start`).
    compile : bool
        Compile the traced horizon to C (:mod:`design.synthesis.compiled`);
        the same numbers either way, faster compiled.
    layer_gain : float
        The largest sampled gain ``c_{r−1}|b|max·K·h/width`` a boundary-layer
        law may have inside its layer, in ``(0, 2)``: at most 1 the sampled
        ``S`` decays without changing sign, below 2 it decays oscillating, at 2
        and above the digital loop chatters.
    simulate : bool
        Re-simulate the result with the batch simulator at the problem's
        sample time (:attr:`~design.synthesis.Synthesis.simulated`); a caller
        that re-simulates it itself may skip this.
    """

    starts: int = 3
    seed: int = 0
    max_rounds: int = 5
    max_iter: int = 300
    tol: float = 1e-6
    decay_margin: float = 0.0
    smoothing: float = 1e-6
    screen: int = 128
    screen_sliding: int = 32
    polish: int = 4
    hops: int = 2
    compile: bool = True
    layer_gain: float = 1.0
    simulate: bool = True

    def __post_init__(self):
        _count(self.starts, "starts")
        _count(self.screen, "screen", lower=0)
        _count(self.screen_sliding, "screen_sliding", lower=0)
        _count(self.polish, "polish", lower=0)
        _count(self.hops, "hops", lower=0)
        lg = self.layer_gain
        if isinstance(lg, bool) or not isinstance(lg, (int, float)) or not 0 < lg < 2:
            raise DesignError("layer_gain", f"must be a number in (0, 2), got {lg!r}")
        object.__setattr__(self, "layer_gain", float(lg))
        for name in ("compile", "simulate"):
            if not isinstance(getattr(self, name), bool):
                raise DesignError(name, f"must be true or false, got {getattr(self, name)!r}")
        _count(self.seed, "seed", lower=0)
        _count(self.max_rounds, "max_rounds")
        _count(self.max_iter, "max_iter")
        for name, strict in (("tol", True), ("decay_margin", False), ("smoothing", True)):
            object.__setattr__(self, name, _finite(getattr(self, name), name, strict=strict))


@dataclass(frozen=True, slots=True)
class CertifierVerdict:
    """What a certifier answers for one synthesized controller.

    Parameters
    ----------
    certified : bool
        True iff the whole family is certified.
    reason : str
        One sentence: why.
    counterexample : TransferFunction, optional
        A plant of the family the design fails on (added to the scenarios).
    frequency : float, optional
        With a counterexample to a frequency-domain limit (``Limits.ms_max``,
        ``Limits.mt_max``): the frequency [rad/s, finite, > 0] where it is
        exceeded. The plant then joins the plants of the peak constraints and
        the frequency their grid, not the time-domain scenarios.
    """

    certified: bool
    reason: str
    counterexample: TransferFunction | None = None
    frequency: float | None = None

    def __post_init__(self):
        if not isinstance(self.certified, bool):
            raise DesignError("certified", f"must be a bool, got {self.certified!r}")
        if not isinstance(self.reason, str):
            raise DesignError("reason", f"must be a str, got {type(self.reason).__name__}")
        if self.counterexample is not None and not isinstance(self.counterexample, TransferFunction):
            raise DesignError("counterexample", "must be a design.TransferFunction or None, got "
                                                f"{type(self.counterexample).__name__}")
        if self.frequency is not None:
            object.__setattr__(self, "frequency", _finite(self.frequency, "frequency", strict=True))
            if self.counterexample is None:
                raise DesignError("frequency", "needs a counterexample plant to go with it")


@dataclass(frozen=True, slots=True)
class GainConstraint:
    """Constraints on the gains, ``expressions <= 0``, written as plain arithmetic.

    ``function(values, params)`` receives the gains (:func:`design.synthesis.laws_of.gain_values`:
    name to number or symbol) and the law's parameters
    (:func:`design.synthesis.laws_of.law_parameters`: the surface ``c`` ascending,
    ``ki``, ``k``, …) and returns a sequence of expressions, each ``<= 0`` at an
    admissible design. Synthesis evaluates it on CasADi symbols; it must use
    only arithmetic and the ``abs_`` it is given (``function(values, params, abs_)``).
    The study runner uses it for the reaching condition the verifier computes
    (``K >= K_needed`` at every vertex of the box).

    Parameters
    ----------
    label : str
        What the constraint is, for messages.
    function : callable
        ``function(values, params, abs_) -> sequence of expressions``.
    """

    label: str
    function: Any

    def __post_init__(self):
        if not isinstance(self.label, str) or not self.label:
            raise DesignError("constraints.label", f"must be a non-empty str, got {self.label!r}")
        if not callable(self.function):
            raise DesignError("constraints.function", f"must be callable, got {type(self.function).__name__}")


@dataclass(frozen=True, slots=True)
class SynthesisProblem:
    """Gains to synthesize for one controller over an interval plant family.

    Parameters
    ----------
    plant : IntervalPlant
        The family; the scenarios start as its distinct Kharitonov vertex plants.
    controller : PID, SMC, MSMC or PIDSMC
        With at least one :class:`~design.control.gains.FreeGain`: the decision variables.
    lpf : LowPass, optional
    dob : DOB, optional
    disturbances : tuple of (name, profile)
        Each a scenario run with the reference step; ``()``: the reference step alone.
    reference : float
        Constant step reference, != 0.
    horizon : float
        [s], > 0, a multiple of both sample times.
    sample_time : float
        The study's sample time [s] (every reported figure is simulated at it).
    opt_sample_time : float, optional
        The optimization's sample time [s]; default ``sample_time``.
    weights : Weights
    limits : Limits
    nominal : TransferFunction, optional
        Model of the sliding laws' equivalent control; default ``plant.nominal()``.
    constraints : tuple of GainConstraint
        Further constraints on the gains (e.g. the reaching condition).
    name : str
        Label.
    """

    plant: IntervalPlant
    controller: Any
    lpf: LowPass | None = None
    dob: DOB | None = None
    disturbances: tuple = ()
    reference: float = 1.0
    horizon: float = 10.0
    sample_time: float = 1e-3
    opt_sample_time: float | None = None
    weights: Weights = field(default_factory=Weights)
    limits: Limits = field(default_factory=Limits)
    nominal: TransferFunction | None = None
    constraints: tuple = ()
    name: str = ""

    def __post_init__(self):
        s = object.__setattr__
        s(self, "constraints", tuple(self.constraints))
        for i, c in enumerate(self.constraints):
            if not isinstance(c, GainConstraint):
                raise DesignError(f"constraints[{i}]", f"must be a GainConstraint, got {type(c).__name__}")
        if not isinstance(self.plant, IntervalPlant):
            raise DesignError("plant", f"must be a design.IntervalPlant, got {type(self.plant).__name__}")
        if not isinstance(self.controller, SYNTHESIZED):
            raise DesignError("controller", "must be a PID, SMC, MSMC or PIDSMC value, got "
                                            f"{type(self.controller).__name__}")
        if not self.controller.free_gains():
            raise DesignError("controller", "has no free gain: nothing to synthesize")
        if self.lpf is not None and not isinstance(self.lpf, LowPass):
            raise DesignError("lpf", f"must be a LowPass or None, got {type(self.lpf).__name__}")
        if self.dob is not None and not isinstance(self.dob, DOB):
            raise DesignError("dob", f"must be a DOB or None, got {type(self.dob).__name__}")
        ref = _finite(self.reference, "reference", lower=-math.inf)
        if ref == 0:
            raise DesignError("reference", "must be != 0 (the cost is relative to a step reference)")
        s(self, "reference", ref)
        h = _finite(self.sample_time, "sample_time", strict=True)
        s(self, "sample_time", h)
        ho = h if self.opt_sample_time is None else _finite(self.opt_sample_time, "opt_sample_time", strict=True)
        s(self, "opt_sample_time", ho)
        T = _finite(self.horizon, "horizon", strict=True)
        s(self, "horizon", T)
        for name, step in (("sample_time", h), ("opt_sample_time", ho)):
            k = round(T / step)
            if k < 1 or abs(k * step - T) > 1e-9 * T:
                raise DesignError("horizon", f"must be a positive multiple of {name} = {step!r} s, got {T!r}")
        if not isinstance(self.disturbances, tuple):
            s(self, "disturbances", tuple(self.disturbances))
        for i, item in enumerate(self.disturbances):
            if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
                raise DesignError(f"disturbances[{i}]", "must be a (name, profile) pair")
            if item[1] is not None:
                for step, what in ((h, "sample_time"), (ho, "opt_sample_time")):
                    check_on_grid(item[1], step, T, field=f"disturbances[{i}]")
        if not isinstance(self.weights, Weights):
            raise DesignError("weights", f"must be a Weights, got {type(self.weights).__name__}")
        if not isinstance(self.limits, Limits):
            raise DesignError("limits", f"must be a Limits, got {type(self.limits).__name__}")
        for name in self.limits.peaks:
            if not isinstance(self.controller, PID):
                raise DesignError(f"limits.{name}", f"applies to linear loops (pid) only; the "
                                                    f"{type(self.controller).__name__} sliding-mode law has no "
                                                    "fixed loop gain to bound")
        if self.nominal is not None and not isinstance(self.nominal, TransferFunction):
            raise DesignError("nominal", f"must be a design.TransferFunction, got {type(self.nominal).__name__}")
        if self.plant.nominal().relative_degree < 1:
            raise DesignError("plant", "must be strictly proper to be simulated")

    @property
    def free_gains(self) -> tuple[str, ...]:
        """The controller's free gains, in its stable order."""
        return self.controller.free_gains()

    @property
    def model(self) -> TransferFunction:
        """The sliding laws' model: the controller's own, else ``nominal``, else the box centre."""
        own = getattr(self.controller, "model", None)
        if own is not None:
            return own
        return self.nominal if self.nominal is not None else self.plant.nominal()

    def vertex_plants(self) -> tuple[tuple[str, TransferFunction], ...]:
        """The distinct Kharitonov vertex plants, labelled ``N:…/D:…``."""
        return tuple((v.label, v.tf) for v in self.plant.vertices())

    def window_end(self, profile) -> float:
        """The end of a run's set-point window: its disturbance's first onset in ``(0, T)``, else ``T``.

        As :func:`design.simulation.metrics.compute_metrics` windows the set-point metrics.
        """
        if profile is None:
            return self.horizon
        ts = [t for _, t in profile.breakpoints(self.horizon) if 0 < t < self.horizon]
        return min(ts) if ts else self.horizon
