"""Controllers as frozen, validated values (paper §VIII–XV).

- :class:`PID` — parallel ``Kp + Ki/s + Kd·N·s/(s + N)`` (``PID.ideal`` builds
  it from ``Kp(1 + 1/(Ti s) + Td s)`` with the same derivative filter),
  optional actuator limit ``u_max`` with clamping (default) or
  back-calculation anti-windup. It measures the output only; its derivative
  is its own filtered differentiator.
- :class:`SMC` — ``u = u_eq + K·sign(S)`` (§IX);
- :class:`MSMC` — ``u = u_eq + K·S/(|S| + ε)`` or ``K·tanh(S/φ)`` (§X);
- :class:`PIDSMC` — ``u = u_eq + K_sw·sat(S/φ)`` on the PID surface
  ``S = λ1 e + λ2 ∫e + λ3 ė`` (§XI).
  The sliding controllers measure the output and the plant state (for the
  output derivatives ``e^(i)``, ``i < r``); ``u_eq`` uses the controller's
  model (default: the nominal plant). See :mod:`design.laws`.
- :class:`LowPass` — first-order ``1/(τs + 1)`` on the control signal (§XII–XV);
- :class:`DOB` — disturbance observer with nominal model ``Pn`` and Q-filter
  (estimate subtracted at the plant input);
- :class:`Strategy` — one controller with optional low-pass filter and DOB:
  what the simulator runs.

Sliding surfaces follow the study schema: ``c`` are the coefficients of the
monic Hurwitz polynomial ``s^(r−1) + c[0] s^(r−2) + … + c[r−2]``, i.e.
``S = e^(r−1) + c[0] e^(r−2) + … + c[r−2] e`` (relative degree 2:
``S = c·e + ė``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from math import comb
from typing import Sequence

import numpy as np

from .errors import DesignError
from .laws import SWITCHING_KINDS
from .qfilter import check_dob_buildable
from .transfer import TransferFunction

__all__ = ["PID", "SMC", "MSMC", "PIDSMC", "LowPass", "DOB", "Strategy", "Controller"]


def _num(value: object, field_name: str, *, lower: float | None = 0.0, strict: bool = False, allow_inf: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DesignError(field_name, f"must be a number, got {value!r}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise DesignError(field_name, f"must be a finite number, got {value!r}")
    if lower is not None and (v <= lower if strict else v < lower):
        raise DesignError(field_name, f"must be {'>' if strict else '>='} {lower}, got {v!r}")
    return v


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


@dataclass(frozen=True, slots=True)
class PID:
    """Parallel PID with filtered derivative ``Kp + Ki/s + Kd·N·s/(s + N)``.

    Parameters
    ----------
    kp, ki, kd : float
        Gains, >= 0.
    n : float
        Derivative-filter bandwidth ``N > 0`` [rad/s].
    u_max : float
        Actuator limit ``|u| <= u_max`` (> 0; ``inf`` for none).
    anti_windup : {"clamping", "back_calculation", "none"}
        Integrator protection under ``u_max`` (see :func:`design.laws.pid_step`).
    kt : float, optional
        Back-calculation gain [1/s]; default ``ki/kp`` when kp > 0, else 1.

    Examples
    --------
    >>> PID.ideal(2.0, ti=0.5, td=0.1).ki
    4.0
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    n: float = 100.0
    u_max: float = math.inf
    anti_windup: str = "clamping"
    kt: float | None = None

    def __post_init__(self):
        for name in ("kp", "ki", "kd"):
            _set(self, name, _num(getattr(self, name), name))
        _set(self, "n", _num(self.n, "n", strict=True))
        _set(self, "u_max", _num(self.u_max, "u_max", strict=True, allow_inf=True))
        if self.anti_windup not in ("clamping", "back_calculation", "none"):
            raise DesignError("anti_windup", f'must be "clamping", "back_calculation" or "none", got {self.anti_windup!r}')
        if self.kt is not None:
            _set(self, "kt", _num(self.kt, "kt", strict=True))

    @classmethod
    def ideal(cls, kp: float, ti: float, td: float = 0.0, n: float = 100.0, **kwargs) -> "PID":
        """``Kp(1 + 1/(Ti s) + Td s·N/(s + N))`` as a parallel PID (``Ki = Kp/Ti``, ``Kd = Kp·Td``)."""
        kp = _num(kp, "kp")
        ti = _num(ti, "ti", strict=True)
        td = _num(td, "td")
        return cls(kp, kp / ti, kp * td, n, **kwargs)

    @property
    def back_calculation_gain(self) -> float:
        """The ``kt`` used by back-calculation."""
        if self.kt is not None:
            return self.kt
        return self.ki / self.kp if self.kp > 0 and self.ki > 0 else 1.0

    def law_params(self) -> tuple[float, ...]:
        """``(kp, ki, kd, n, u_max, kt)`` for :func:`design.laws.pid_step`."""
        return (self.kp, self.ki, self.kd, self.n, self.u_max, self.back_calculation_gain)


def _surface(c: Sequence[float] | float, r: int, field_name: str = "c") -> tuple[float, ...]:
    """Ascending coefficients of ``e, ė, …, e^(r−1)`` from the schema's descending ``c``."""
    if isinstance(c, (int, float)) and not isinstance(c, bool):
        c = (c,)
    c = tuple(c)
    if len(c) != r - 1:
        raise DesignError(
            field_name,
            f"has {len(c)} entries, but the model has relative degree {r}; the surface needs r − 1 = {r - 1} coefficients",
        )
    return tuple(reversed(c)) + (1.0,)


@dataclass(frozen=True, slots=True)
class _Sliding:
    c: tuple[float, ...]
    k: float
    u_max: float = field(default=math.inf, kw_only=True)
    model: TransferFunction | None = field(default=None, kw_only=True)

    def _check_common(self):
        c = self.c
        if isinstance(c, (int, float)) and not isinstance(c, bool):
            c = (c,)
        if isinstance(c, (str, bytes)) or not isinstance(c, Sequence):
            raise DesignError("c", f"must be a number or a list of numbers > 0, got {self.c!r}")
        _set(self, "c", tuple(_num(v, f"c[{i}]", strict=True) for i, v in enumerate(c)))
        _set(self, "k", _num(self.k, "k"))
        _set(self, "u_max", _num(self.u_max, "u_max", strict=True, allow_inf=True))
        if self.model is not None and not isinstance(self.model, TransferFunction):
            raise DesignError("model", f"must be a design.TransferFunction, got {type(self.model).__name__}")


@dataclass(frozen=True, slots=True)
class SMC(_Sliding):
    """Conventional SMC ``u = u_eq + K·sign(S)``.

    Parameters
    ----------
    c : float or tuple of float
        Surface coefficients (> 0), see the module docstring; ``()`` for
        relative degree 1 (``S = e``).
    k : float
        Switching gain ``K >= 0``.
    u_max : float
        Actuator limit (``inf`` for none).
    model : TransferFunction, optional
        The model used for ``u_eq``; default the nominal plant.
    """

    def __post_init__(self):
        self._check_common()

    switching = "sign"

    def sliding_params(self, r: int) -> dict:
        """Parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        return {"c": _surface(self.c, r), "ki": 0.0, "k": self.k, "width": 1.0, "u_max": self.u_max,
                "kind": "sign"}


@dataclass(frozen=True, slots=True)
class MSMC(_Sliding):
    """Modified SMC with a smooth switching function.

    ``switching="sigmoid"``: ``u = u_eq + K·S/(|S| + ε)``; ``"tanh"``:
    ``u = u_eq + K·tanh(S/φ)``; ``width`` is ε or φ (> 0).
    """

    switching: str = "sigmoid"
    width: float = 0.01

    def __post_init__(self):
        self._check_common()
        if self.switching not in ("sigmoid", "tanh"):
            raise DesignError("switching", f'must be "sigmoid" or "tanh", got {self.switching!r}')
        _set(self, "width", _num(self.width, "epsilon" if self.switching == "sigmoid" else "phi", strict=True))

    def sliding_params(self, r: int) -> dict:
        """Parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        return {"c": _surface(self.c, r), "ki": 0.0, "k": self.k, "width": self.width, "u_max": self.u_max,
                "kind": self.switching}


@dataclass(frozen=True, slots=True)
class PIDSMC:
    """PID-surface SMC ``u = u_eq + K_sw·sat(S/φ)``, ``S = λ1 e + λ2 ∫e + λ3 ė`` (relative degree 2).

    For relative degree ``r != 2`` the surface is generalized as
    ``S_r = (d/dt + ω)^(r−2) S_2`` (``r >= 2``), whose sliding dynamics are
    those of ``S_2`` times ``(s + ω)^(r−2)`` (Hurwitz for ``λ's, ω > 0``). For
    ``r = 1``, ``ė`` already contains ``u``: :meth:`sliding_params` raises.

    Parameters
    ----------
    lambda1, lambda2 : float
        Weights on e and ∫e, >= 0.
    lambda3 : float
        Weight on ė, > 0.
    k_sw : float
        Switching gain >= 0.
    phi : float
        Boundary layer > 0.
    omega : float, optional
        ``ω`` of the generalization, default ``λ1/λ3`` (1 if that is 0).
    u_max : float
        Actuator limit.
    model : TransferFunction, optional
        Model for ``u_eq``; default the nominal plant.
    """

    lambda1: float
    lambda2: float
    lambda3: float
    k_sw: float
    phi: float = 0.01
    omega: float | None = field(default=None, kw_only=True)
    u_max: float = field(default=math.inf, kw_only=True)
    model: TransferFunction | None = field(default=None, kw_only=True)

    def __post_init__(self):
        for name in ("lambda1", "lambda2", "k_sw"):
            _set(self, name, _num(getattr(self, name), name))
        _set(self, "lambda3", _num(self.lambda3, "lambda3", strict=True))
        _set(self, "phi", _num(self.phi, "phi", strict=True))
        if self.omega is not None:
            _set(self, "omega", _num(self.omega, "omega", strict=True))
        _set(self, "u_max", _num(self.u_max, "u_max", strict=True, allow_inf=True))

    switching = "sat"

    def sliding_params(self, r: int) -> dict:
        """Parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        l1, l2, l3 = self.lambda1, self.lambda2, self.lambda3
        if r < 2:
            raise DesignError(
                "lambda3",
                f"weights ė in S = λ1 e + λ2 ∫e + λ3 ė, which needs relative degree >= 2 (u must not "
                f"appear in S itself); the plant has relative degree {r}",
            )
        m = r - 2
        w = self.omega if self.omega is not None else (l1 / l3 if l1 > 0 else 1.0)
        coeffs = [0.0] * r
        for j in range(m + 1):
            weight = comb(m, j) * w ** (m - j)
            if j >= 1:
                coeffs[j - 1] += weight * l2
            coeffs[j] += weight * l1
            coeffs[j + 1] += weight * l3
        coeffs, ki = tuple(coeffs), w**m * l2
        return {"c": coeffs, "ki": ki, "k": self.k_sw, "width": self.phi, "u_max": self.u_max, "kind": "sat"}


Controller = PID | SMC | MSMC | PIDSMC


@dataclass(frozen=True, slots=True)
class LowPass:
    """First-order low-pass ``1/(τ s + 1)`` on the control signal, ``τ > 0`` [s]."""

    tau: float

    def __post_init__(self):
        _set(self, "tau", _num(self.tau, "lpf_tau", strict=True))


@dataclass(frozen=True, slots=True)
class DOB:
    """Disturbance observer: ``d̂ = Q/Pn·y_m − Q·u``, ``u = u_r − d̂`` (paper Fig. 1–2).

    Raises :class:`DesignError` unless ``reldeg Q >= reldeg Pn``, Q is strictly
    proper and stable and Pn minimum phase (:func:`design.qfilter.check_dob_buildable`).
    """

    pn: TransferFunction
    q: TransferFunction

    def __post_init__(self):
        for name in ("pn", "q"):
            if not isinstance(getattr(self, name), TransferFunction):
                raise DesignError(f"dob.{name}", "must be a design.TransferFunction")
        check_dob_buildable(self.pn, self.q)


@dataclass(frozen=True, slots=True)
class Strategy:
    """A controller with optional low-pass filter and DOB: what one run simulates.

    The signal chain is ``u_c = law(...)`` (sampled, zero-order hold) →
    ``u_r = LPF(u_c)`` (or ``u_c``) → ``u = u_r − d̂`` (or ``u_r``) → plant input
    ``u + d``.
    """

    controller: Controller
    lpf: LowPass | None = None
    dob: DOB | None = None
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.controller, (PID, SMC, MSMC, PIDSMC)):
            raise DesignError("controller", f"must be PID, SMC, MSMC or PIDSMC, got {type(self.controller).__name__}")
        if self.lpf is not None and not isinstance(self.lpf, LowPass):
            raise DesignError("lpf", f"must be a LowPass or None, got {type(self.lpf).__name__}")
        if self.dob is not None and not isinstance(self.dob, DOB):
            raise DesignError("dob", f"must be a DOB or None, got {type(self.dob).__name__}")
        if not self.name:
            base = {PID: "PID", SMC: "SMC", MSMC: "M-SMC", PIDSMC: "PID-SMC"}[type(self.controller)]
            _set(self, "name", base + (" +LPF" if self.lpf else "") + (" +DOB" if self.dob else ""))

    @property
    def kind(self) -> str:
        """``"pid"`` or the switching function of the sliding law."""
        return "pid" if isinstance(self.controller, PID) else self.controller.switching
