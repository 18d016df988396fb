"""Controller values: frozen, exact, one type per strategy (paper §VIII–XV).

- :class:`PID` — parallel ``Kp + Ki/s + Kd·N·s/(s + N)`` or ideal
  ``Kp(1 + 1/(Ti s) + Td·N·s/(s + N))`` (:meth:`PID.ideal`), derivative filter
  ``N``, actuator limit ``u_max`` with clamping, back-calculation or no
  anti-windup;
- :class:`SMC` — ``u = u_eq + K·sign(S)`` (§IX);
- :class:`MSMC` — ``u = u_eq + K·S/(|S| + ε)`` or ``K·tanh(S/φ)`` (§X);
- :class:`PIDSMC` — ``u = u_eq + K_sw·sat(S/φ)`` on ``S = λ1 e + λ2 ∫e + λ3 ė`` (§XI);
- :class:`TransferFunctionController` — a fixed ``C(s) = num/den``;
- :class:`LowPass` — ``1/(τs + 1)`` on the control signal (§XII–XV);
- :class:`DOB` — nominal model ``Pn`` and its one exact Q-filter
  (:func:`design.qfilter.umeno_hori_q` or explicit);
- :class:`Strategy` — a simulated controller with optional low-pass filter and DOB.

Every number is exact (:class:`~fractions.Fraction`; a float is read through
its shortest decimal, :func:`design.polynomial.exact`, so the decimal the
user typed is kept). Each gain is a number or a :class:`FreeGain` — exact
bounds and an optional start, what synthesis fills in: :meth:`free_gains`
names them in a stable order, :meth:`with_gains` returns the value with them
filled in (validated). The simulator reads float views (:meth:`PID.law_params`,
``sliding_params``); the verifier reads the exact fields and recomputes every
polynomial itself.

Sliding surfaces follow the study schema: ``c`` are the coefficients of the
monic Hurwitz polynomial ``s^(r−1) + c[0] s^(r−2) + … + c[r−2]``, i.e.
``S = e^(r−1) + c[0] e^(r−2) + … + c[r−2] e`` (relative degree 2: ``S = c·e + ė``).

This module holds data only: it imports :mod:`design`'s polynomials,
transfer functions, errors and the exact Q-filter, so that :mod:`verify` can
read these values.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction
from math import comb, inf
from typing import Mapping, Sequence

from .errors import DesignError
from .polynomial import exact
from .qfilter import check_dob_buildable, umeno_hori_q
from .transfer import TransferFunction

__all__ = ["FreeGain", "PID", "SMC", "MSMC", "PIDSMC", "TransferFunctionController", "ReachingRegion",
           "LowPass", "DOB", "Strategy", "Controller", "SimulatedController"]


def _number(value: object, name: str, *, lower: Fraction | int | None = 0, strict: bool = False) -> Fraction:
    """``value`` as an exact number, ``>= lower`` (``> lower`` if strict)."""
    bound = "" if lower is None else f" {'>' if strict else '>='} {lower}"
    if isinstance(value, FreeGain):
        raise DesignError(name, f"must be a number{bound}, got a free gain (only gains may be free)")
    try:
        v = exact(value, name)
    except DesignError as e:
        raise DesignError(name, f"must be a finite number{bound}, got {value!r}") from e
    if lower is not None and (v <= lower if strict else v < lower):
        raise DesignError(name, f"must be a number{bound}, got {value!r}")
    return v


def _optional(value: object, name: str, **kwargs) -> Fraction | None:
    return None if value is None else _number(value, name, **kwargs)


def _limit(value: object, name: str = "u_max") -> Fraction | None:
    """An actuator limit ``> 0``; ``None`` or ``inf`` for none."""
    if value is None or (isinstance(value, float) and value == inf):
        return None
    return _number(value, name, strict=True)


@dataclass(frozen=True, slots=True)
class FreeGain:
    """A gain left to synthesis: exact bounds ``lower <= gain <= upper`` and an optional start.

    Parameters
    ----------
    lower, upper : number
        Exact bounds, ``lower <= upper``.
    start : number, optional
        Initial guess, within the bounds.

    Examples
    --------
    >>> FreeGain(0, 10, 1).check(2.5, "kp")
    Fraction(5, 2)
    """

    lower: Fraction
    upper: Fraction
    start: Fraction | None = None

    def __post_init__(self):
        object.__setattr__(self, "lower", _number(self.lower, "lower", lower=None))
        object.__setattr__(self, "upper", _number(self.upper, "upper", lower=None))
        if self.lower > self.upper:
            raise DesignError("upper", f"must be >= lower = {self.lower}, got {self.upper}")
        if self.start is not None:
            object.__setattr__(self, "start", _number(self.start, "start", lower=None))
            if not self.lower <= self.start <= self.upper:
                raise DesignError("start", f"must lie within [{self.lower}, {self.upper}], got {self.start}")

    def check(self, value: object, name: str) -> Fraction:
        """``value`` as an exact number within the bounds.

        Parameters
        ----------
        value : number
            The gain.
        name : str
            The gain's name, for the error message.

        Returns
        -------
        Fraction
        """
        v = _number(value, name, lower=None)
        if not self.lower <= v <= self.upper:
            raise DesignError(name, f"must lie within the free gain's bounds [{self.lower}, {self.upper}], "
                                    f"got {value!r}")
        return v


def _gain(value: object, name: str, *, strict: bool = False) -> Fraction | FreeGain:
    """A gain: a number ``>= 0`` (``> 0`` if strict) or a free gain whose bounds respect that."""
    if isinstance(value, FreeGain):
        if value.lower < 0 or (strict and value.lower == 0):
            raise DesignError(name, f"free gain's lower bound must be {'>' if strict else '>='} 0, "
                                    f"got {value.lower}")
        return value
    return _number(value, name, strict=strict)


def _surface_entries(c: object, name: str = "c") -> tuple[Fraction | FreeGain, ...]:
    if isinstance(c, (int, float, Fraction, FreeGain)) and not isinstance(c, bool):
        c = (c,)
    if isinstance(c, (str, bytes)) or not isinstance(c, Sequence):
        raise DesignError(name, f"must be a number or a sequence of numbers > 0, got {c!r}")
    return tuple(_gain(v, f"{name}[{i}]", strict=True) for i, v in enumerate(c))


def _is_free(value: object) -> bool:
    return isinstance(value, FreeGain) or (isinstance(value, tuple) and any(isinstance(v, FreeGain) for v in value))


def _fill(current: object, value: object, name: str) -> object:
    """``current`` (free gain or surface entries) with ``value`` filled in, validated."""
    if isinstance(current, FreeGain):
        return current.check(value, name)
    values = (value,) if not isinstance(value, (list, tuple)) else tuple(value)
    if len(values) != len(current):
        raise DesignError(name, f"needs {len(current)} entries, got {len(values)}")
    out = []
    for i, (cur, v) in enumerate(zip(current, values)):
        if isinstance(cur, FreeGain):
            out.append(cur.check(v, f"{name}[{i}]"))
        elif _number(v, f"{name}[{i}]", lower=None) != cur:
            raise DesignError(f"{name}[{i}]", f"is fixed at {cur}, got {v!r}")
        else:
            out.append(cur)
    return tuple(out)


def _float(value: Fraction | None, default: float = inf) -> float:
    return default if value is None else float(value)


class _Gains:
    """Free gains and :meth:`with_gains`, shared by the controller values."""

    __slots__ = ()
    _GAINS: tuple[str, ...] = ()

    def gain_names(self) -> tuple[str, ...]:
        """The names of this controller's gains, in a stable order.

        Returns
        -------
        tuple of str
        """
        return self._GAINS

    def free_gains(self) -> tuple[str, ...]:
        """The gains still free (to be synthesized), in :meth:`gain_names` order; empty when fixed.

        Returns
        -------
        tuple of str
        """
        return tuple(n for n in self.gain_names() if _is_free(getattr(self, n)))

    @property
    def is_fixed(self) -> bool:
        """True when no gain is free."""
        return not self.free_gains()

    def with_gains(self, gains: Mapping[str, object]):
        """A new value with free gains filled in.

        Parameters
        ----------
        gains : mapping of str to number (or sequence, for a surface ``c``)
            Keys among :meth:`free_gains`; each value within its free gain's bounds.

        Returns
        -------
        Same type as ``self``.

        Raises
        ------
        DesignError
            For a key that is not a free gain, or a value outside its bounds.
        """
        if not isinstance(gains, Mapping):
            raise DesignError("gains", f"must be a mapping of gain names to numbers, got {type(gains).__name__}")
        free = self.free_gains()
        changes = {}
        for name, value in gains.items():
            if name not in free:
                raise DesignError(str(name), f"is not a free gain of this {type(self).__name__}; free gains: "
                                             f"{', '.join(free) or 'none'}")
            changes[name] = _fill(getattr(self, name), value, name)
        return self._replaced(changes)

    def _replaced(self, changes: dict):
        return replace(self, **changes)

    def _fixed(self, what: str) -> None:
        free = self.free_gains()
        if free:
            raise DesignError(free[0], f"is a free gain; {what} needs every gain (synthesize it first)")


@dataclass(frozen=True, slots=True)
class PID(_Gains):
    """PID with filtered derivative, parallel ``Kp + Ki/s + Kd·N·s/(s + N)``.

    Parameters
    ----------
    kp, ki, kd : number or FreeGain
        Parallel gains, >= 0. In ideal form (:meth:`ideal`) ``ki = kp/ti`` and
        ``kd = kp·td`` are derived (``None`` while a gain is free).
    n : number
        Derivative-filter bandwidth ``N > 0`` [rad/s]; required (the study's
        default is :data:`reports.schema.DERIVATIVE_FILTER`).
    u_max : number, optional
        Actuator limit ``|u| <= u_max`` (> 0); ``None`` for none.
    anti_windup : {"clamping", "back_calculation", "none"}
        Integrator protection under ``u_max`` (see :func:`design.laws.pid_step`).
    kt : number, optional
        Back-calculation gain [1/s]; default ``ki/kp`` when kp > 0, else 1.
    form : {"parallel", "ideal"}
        Which gains are the parameters: ``kp, ki, kd`` or ``kp, ti, td``.
    ti, td : number or FreeGain, optional
        Ideal form: integral time ``Ti > 0`` and derivative time ``Td >= 0`` [s].

    Examples
    --------
    >>> PID.ideal(2.0, ti=0.5, td=0.1, n=100).ki
    Fraction(4, 1)
    >>> PID(1, FreeGain(0, 10), 0, n=100).free_gains()
    ('ki',)
    """

    kp: Fraction | FreeGain
    ki: Fraction | FreeGain | None = 0
    kd: Fraction | FreeGain | None = 0
    n: Fraction = field(default=None, kw_only=True)
    u_max: Fraction | None = field(default=None, kw_only=True)
    anti_windup: str = field(default="clamping", kw_only=True)
    kt: Fraction | None = field(default=None, kw_only=True)
    form: str = field(default="parallel", kw_only=True)
    ti: Fraction | FreeGain | None = field(default=None, kw_only=True)
    td: Fraction | FreeGain | None = field(default=None, kw_only=True)

    def __post_init__(self):
        s = object.__setattr__
        if self.n is None:
            raise DesignError("n", "is required: the derivative-filter bandwidth N > 0 [rad/s]")
        s(self, "n", _number(self.n, "n", strict=True))
        s(self, "kp", _gain(self.kp, "kp"))
        if self.form == "parallel":
            for name in ("ti", "td"):
                if getattr(self, name) is not None:
                    raise DesignError(name, 'is not allowed with form = "parallel" (use kp, ki, kd)')
            s(self, "ki", _gain(self.ki, "ki"))
            s(self, "kd", _gain(self.kd, "kd"))
        elif self.form == "ideal":
            if self.ti is None:
                raise DesignError("ti", 'is required with form = "ideal"')
            s(self, "ti", _gain(self.ti, "ti", strict=True))
            s(self, "td", _gain(0 if self.td is None else self.td, "td"))
            derived = None if _is_free(self.kp) or _is_free(self.ti) or _is_free(self.td) else (
                self.kp / self.ti, self.kp * self.td)
            for name, value in zip(("ki", "kd"), derived or (None, None)):
                given = getattr(self, name)
                if given is not None and (derived is None or _number(given, name) != value):
                    raise DesignError(name, 'is derived with form = "ideal" (Ki = Kp/Ti, Kd = Kp·Td); '
                                            "give kp, ti, td")
                s(self, name, value)
        else:
            raise DesignError("form", f'must be "parallel" or "ideal", got {self.form!r}')
        s(self, "u_max", _limit(self.u_max))
        if self.anti_windup not in ("clamping", "back_calculation", "none"):
            raise DesignError("anti_windup", f'must be "clamping", "back_calculation" or "none", '
                                             f"got {self.anti_windup!r}")
        s(self, "kt", _optional(self.kt, "kt", strict=True))

    @classmethod
    def ideal(cls, kp: object, ti: object, td: object = 0, *, n: object, u_max: object = None,
              anti_windup: str = "clamping", kt: object = None) -> "PID":
        """``Kp(1 + 1/(Ti s) + Td s·N/(s + N))`` (``Ki = Kp/Ti``, ``Kd = Kp·Td``).

        Parameters
        ----------
        kp, ti, td : number or FreeGain
            Proportional gain, integral time [s] (> 0), derivative time [s] (>= 0).
        n : number
            Derivative-filter bandwidth [rad/s].
        u_max, anti_windup, kt
            As for :class:`PID`.

        Returns
        -------
        PID
        """
        return cls(kp, None, None, n=n, form="ideal", ti=ti, td=td, u_max=u_max, anti_windup=anti_windup, kt=kt)

    def gain_names(self) -> tuple[str, ...]:
        """``("kp", "ki", "kd")`` or, in ideal form, ``("kp", "ti", "td")``."""
        return ("kp", "ki", "kd") if self.form == "parallel" else ("kp", "ti", "td")

    def _replaced(self, changes: dict) -> "PID":
        if self.form == "ideal":
            changes = {**changes, "ki": None, "kd": None}
        return replace(self, **changes)

    @property
    def back_calculation_gain(self) -> Fraction:
        """The ``kt`` used by back-calculation."""
        self._fixed("the back-calculation gain")
        if self.kt is not None:
            return self.kt
        return self.ki / self.kp if self.kp > 0 and self.ki > 0 else Fraction(1)

    def law_params(self) -> tuple[float, ...]:
        """``(kp, ki, kd, n, u_max, kt)`` as floats for :func:`design.laws.pid_step`."""
        self._fixed("simulation")
        return (float(self.kp), float(self.ki), float(self.kd), float(self.n), _float(self.u_max),
                float(self.back_calculation_gain))


@dataclass(frozen=True, slots=True)
class ReachingRegion:
    """The declared operating region of a reaching-condition certificate (:mod:`verify.reaching`).

    Parameters
    ----------
    eta : number
        Reaching rate ``η > 0`` of ``S·Ṡ <= −η·|S|``.
    output_bounds : sequence of numbers
        ``|y^(i)| <= Y_i`` (> 0), ascending derivative order.
    initial_surface : number, optional
        ``|S(0)| >= 0``, for the reaching-time bound.
    error_bound : number, optional
        ``|e| <= E`` (> 0), for the PID surface.
    """

    eta: Fraction
    output_bounds: tuple[Fraction, ...]
    initial_surface: Fraction | None = None
    error_bound: Fraction | None = None

    def __post_init__(self):
        object.__setattr__(self, "eta", _number(self.eta, "eta", strict=True))
        if isinstance(self.output_bounds, (str, bytes)) or not isinstance(self.output_bounds, Sequence):
            raise DesignError("output_bounds", f"must be a sequence of numbers > 0, got {self.output_bounds!r}")
        object.__setattr__(self, "output_bounds", tuple(
            _number(v, f"output_bounds[{i}]", strict=True) for i, v in enumerate(self.output_bounds)))
        object.__setattr__(self, "initial_surface", _optional(self.initial_surface, "initial_surface"))
        object.__setattr__(self, "error_bound", _optional(self.error_bound, "error_bound", strict=True))


def _surface(c: tuple[Fraction, ...], r: int) -> tuple[float, ...]:
    """Ascending float coefficients of ``e, ė, …, e^(r−1)`` from the schema's descending ``c``."""
    if len(c) != r - 1:
        raise DesignError(
            "c", f"has {len(c)} entries, but the model has relative degree {r}; the surface needs "
                 f"r − 1 = {r - 1} coefficients")
    return tuple(float(v) for v in reversed(c)) + (1.0,)


def _sliding_common(obj) -> None:
    s = object.__setattr__
    s(obj, "u_max", _limit(obj.u_max))
    if obj.model is not None and not isinstance(obj.model, TransferFunction):
        raise DesignError("model", f"must be a design.TransferFunction, got {type(obj.model).__name__}")
    s(obj, "d_max", _optional(obj.d_max, "d_max"))
    if obj.region is not None and not isinstance(obj.region, ReachingRegion):
        raise DesignError("region", f"must be a ReachingRegion or None, got {type(obj.region).__name__}")


@dataclass(frozen=True, slots=True)
class SMC(_Gains):
    """Conventional SMC ``u = u_eq + K·sign(S)``.

    Parameters
    ----------
    c : number, FreeGain or sequence of them
        Surface coefficients (> 0), see the module docstring; ``()`` for
        relative degree 1 (``S = e``).
    k : number or FreeGain
        Switching gain ``K >= 0``.
    u_max : number, optional
        Actuator limit (``None`` for none).
    model : TransferFunction, optional
        The model used for ``u_eq``; default the nominal plant.
    d_max : number, optional
        Bound of ``|d|`` declared for the reaching-condition certificate.
    region : ReachingRegion, optional
        The declared operating region of that certificate.
    """

    c: tuple[Fraction | FreeGain, ...]
    k: Fraction | FreeGain
    u_max: Fraction | None = field(default=None, kw_only=True)
    model: TransferFunction | None = field(default=None, kw_only=True)
    d_max: Fraction | None = field(default=None, kw_only=True)
    region: ReachingRegion | None = field(default=None, kw_only=True)

    _GAINS = ("c", "k")
    switching = "sign"

    def __post_init__(self):
        object.__setattr__(self, "c", _surface_entries(self.c))
        object.__setattr__(self, "k", _gain(self.k, "k"))
        _sliding_common(self)

    def gain_names(self) -> tuple[str, ...]:
        """``("c", "k")``; ``("k",)`` when the surface is ``S = e`` (no coefficient)."""
        return ("c", "k") if self.c else ("k",)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        self._fixed("simulation")
        return {"c": _surface(self.c, r), "ki": 0.0, "k": float(self.k), "width": 1.0,
                "u_max": _float(self.u_max), "kind": "sign"}


@dataclass(frozen=True, slots=True)
class MSMC(_Gains):
    """Modified SMC with a smooth switching function.

    Parameters
    ----------
    c, k
        As for :class:`SMC`.
    switching : {"sigmoid", "tanh"}
        ``u = u_eq + K·S/(|S| + ε)`` or ``u = u_eq + K·tanh(S/φ)``.
    width : number
        ``ε`` or ``φ`` (> 0); required (the study's default is
        :data:`reports.schema.BOUNDARY_LAYER`).
    u_max, model, d_max, region
        As for :class:`SMC`.
    """

    c: tuple[Fraction | FreeGain, ...]
    k: Fraction | FreeGain
    switching: str
    width: Fraction
    u_max: Fraction | None = field(default=None, kw_only=True)
    model: TransferFunction | None = field(default=None, kw_only=True)
    d_max: Fraction | None = field(default=None, kw_only=True)
    region: ReachingRegion | None = field(default=None, kw_only=True)

    _GAINS = ("c", "k")

    def __post_init__(self):
        object.__setattr__(self, "c", _surface_entries(self.c))
        object.__setattr__(self, "k", _gain(self.k, "k"))
        if self.switching not in ("sigmoid", "tanh"):
            raise DesignError("switching", f'must be "sigmoid" or "tanh", got {self.switching!r}')
        object.__setattr__(self, "width", _number(self.width, self.width_key, strict=True))
        _sliding_common(self)

    @property
    def width_key(self) -> str:
        """The study key of the width: ``"epsilon"`` (sigmoid) or ``"phi"`` (tanh)."""
        return "epsilon" if self.switching == "sigmoid" else "phi"

    def gain_names(self) -> tuple[str, ...]:
        """``("c", "k")``; ``("k",)`` when the surface is ``S = e``."""
        return ("c", "k") if self.c else ("k",)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        self._fixed("simulation")
        return {"c": _surface(self.c, r), "ki": 0.0, "k": float(self.k), "width": float(self.width),
                "u_max": _float(self.u_max), "kind": self.switching}


@dataclass(frozen=True, slots=True)
class PIDSMC(_Gains):
    """PID-surface SMC ``u = u_eq + K_sw·sat(S/φ)``, ``S = λ1 e + λ2 ∫e + λ3 ė`` (relative degree 2).

    For relative degree ``r != 2`` the surface is generalized as
    ``S_r = (d/dt + ω)^(r−2) S_2`` (``r >= 2``), whose sliding dynamics are
    those of ``S_2`` times ``(s + ω)^(r−2)`` (Hurwitz for ``λ's, ω > 0``). For
    ``r = 1``, ``ė`` already contains ``u``: :meth:`sliding_params` raises.

    Parameters
    ----------
    lambda1, lambda2 : number or FreeGain
        Weights on e and ∫e, >= 0.
    lambda3 : number or FreeGain
        Weight on ė, > 0.
    k_sw : number or FreeGain
        Switching gain >= 0.
    phi : number
        Boundary layer > 0; required (the study's default is
        :data:`reports.schema.BOUNDARY_LAYER`).
    omega : number, optional
        ``ω`` of the generalization, default ``λ1/λ3`` (1 if that is 0).
    u_max, model, d_max, region
        As for :class:`SMC`.
    """

    lambda1: Fraction | FreeGain
    lambda2: Fraction | FreeGain
    lambda3: Fraction | FreeGain
    k_sw: Fraction | FreeGain
    phi: Fraction
    omega: Fraction | None = field(default=None, kw_only=True)
    u_max: Fraction | None = field(default=None, kw_only=True)
    model: TransferFunction | None = field(default=None, kw_only=True)
    d_max: Fraction | None = field(default=None, kw_only=True)
    region: ReachingRegion | None = field(default=None, kw_only=True)

    _GAINS = ("lambda1", "lambda2", "lambda3", "k_sw")
    switching = "sat"

    def __post_init__(self):
        for name in ("lambda1", "lambda2", "k_sw"):
            object.__setattr__(self, name, _gain(getattr(self, name), name))
        object.__setattr__(self, "lambda3", _gain(self.lambda3, "lambda3", strict=True))
        object.__setattr__(self, "phi", _number(self.phi, "phi", strict=True))
        object.__setattr__(self, "omega", _optional(self.omega, "omega", strict=True))
        _sliding_common(self)

    def surface_omega(self) -> Fraction:
        """``ω`` of the generalized surface: given, else ``λ1/λ3`` (1 if ``λ1 = 0``), exact."""
        self._fixed("the surface")
        if self.omega is not None:
            return self.omega
        return self.lambda1 / self.lambda3 if self.lambda1 > 0 else Fraction(1)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.laws.sliding_step` for relative degree ``r``."""
        self._fixed("simulation")
        if r < 2:
            raise DesignError(
                "lambda3",
                f"weights ė in S = λ1 e + λ2 ∫e + λ3 ė, which needs relative degree >= 2 (u must not "
                f"appear in S itself); the plant has relative degree {r}",
            )
        l1, l2, l3 = float(self.lambda1), float(self.lambda2), float(self.lambda3)
        m = r - 2
        w = float(self.surface_omega())
        coeffs = [0.0] * r
        for j in range(m + 1):
            weight = comb(m, j) * w ** (m - j)
            if j >= 1:
                coeffs[j - 1] += weight * l2
            coeffs[j] += weight * l1
            coeffs[j + 1] += weight * l3
        return {"c": tuple(coeffs), "ki": w**m * l2, "k": float(self.k_sw), "width": float(self.phi),
                "u_max": _float(self.u_max), "kind": "sat"}


@dataclass(frozen=True, slots=True)
class TransferFunctionController(_Gains):
    """A fixed linear controller ``C(s) = num/den`` (descending powers of s), proper.

    Parameters
    ----------
    tf : TransferFunction
        ``C(s)``, exact.
    u_max : number, optional
        Actuator limit (recorded; the linear certificate does not model it).
    """

    tf: TransferFunction
    u_max: Fraction | None = field(default=None, kw_only=True)

    def __post_init__(self):
        if not isinstance(self.tf, TransferFunction):
            raise DesignError("tf", f"must be a design.TransferFunction, got {type(self.tf).__name__}")
        if self.tf.relative_degree < 0:
            raise DesignError("num", f"has degree {self.tf.num.degree} but den has degree {self.tf.den.degree}; "
                                     "a tf controller must be proper (deg num <= deg den)")
        object.__setattr__(self, "u_max", _limit(self.u_max))


#: The controllers the batch simulator runs.
SimulatedController = PID | SMC | MSMC | PIDSMC
#: Every controller value.
Controller = PID | SMC | MSMC | PIDSMC | TransferFunctionController


@dataclass(frozen=True, slots=True)
class LowPass:
    """First-order low-pass ``1/(τ s + 1)`` on the control signal, ``τ > 0`` [s].

    Parameters
    ----------
    tau : number
        Time constant [s], exact.
    """

    tau: Fraction

    def __post_init__(self):
        object.__setattr__(self, "tau", _number(self.tau, "lpf_tau", strict=True))


@dataclass(frozen=True, slots=True)
class DOB:
    """Disturbance observer: ``d̂ = Q/Pn·y_m − Q·u``, ``u = u_r − d̂`` (paper Fig. 1–2).

    The one Q-filter: the simulator runs ``q`` and the verifier certifies
    ``q.num``, ``q.den`` — the same exact coefficients.

    Parameters
    ----------
    pn : TransferFunction
        Nominal model, exact.
    q : TransferFunction
        The Q-filter, exact (:meth:`umeno_hori` builds the Umeno–Hori one).
    q_form : str
        How ``q`` was obtained, for reports: ``"binomial"``, ``"butterworth"``,
        ``"coefficients"`` or ``"explicit"``.

    Raises
    ------
    DesignError
        Unless ``reldeg Q >= reldeg Pn``, Q is strictly proper and stable and
        Pn minimum phase (:func:`design.qfilter.check_dob_buildable`).
    """

    pn: TransferFunction
    q: TransferFunction
    q_form: str = "explicit"

    def __post_init__(self):
        for name in ("pn", "q"):
            if not isinstance(getattr(self, name), TransferFunction):
                raise DesignError(f"dob.{name}", "must be a design.TransferFunction")
        if self.q_form not in ("binomial", "butterworth", "coefficients", "explicit"):
            raise DesignError("dob.q_form", f'must be "binomial", "butterworth", "coefficients" or "explicit", '
                                            f"got {self.q_form!r}")
        check_dob_buildable(self.pn, self.q)

    @classmethod
    def umeno_hori(cls, pn: TransferFunction, order: int, tau: object, relative_degree: int | None = None,
                   coefficients: str | Sequence[object] = "binomial") -> "DOB":
        """The DOB with the Umeno–Hori Q-filter (:func:`design.qfilter.umeno_hori_q`).

        Parameters
        ----------
        pn : TransferFunction
            Nominal model.
        order : int
            ``N`` of Q.
        tau : number
            Time constant [s] of Q.
        relative_degree : int, optional
            Of Q; default Pn's.
        coefficients : "binomial", "butterworth" or sequence of numbers
            The ``a_k`` of Q's denominator.

        Returns
        -------
        DOB
        """
        r = pn.relative_degree if relative_degree is None else relative_degree
        q = umeno_hori_q(order, tau, r, coefficients)
        return cls(pn, q, coefficients if isinstance(coefficients, str) else "coefficients")


@dataclass(frozen=True, slots=True)
class Strategy:
    """A controller with optional low-pass filter and DOB: what one run simulates.

    The signal chain is ``u_c = law(...)`` (sampled, zero-order hold) →
    ``u_r = LPF(u_c)`` (or ``u_c``) → ``u = u_r − d̂`` (or ``u_r``) → plant input
    ``u + d``.

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
        With every gain fixed.
    lpf : LowPass, optional
    dob : DOB, optional
    name : str
        Label; default from the type and the options.
    """

    controller: SimulatedController
    lpf: LowPass | None = None
    dob: DOB | None = None
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.controller, (PID, SMC, MSMC, PIDSMC)):
            raise DesignError("controller", f"must be PID, SMC, MSMC or PIDSMC, got {type(self.controller).__name__}")
        self.controller._fixed("simulation")
        if self.lpf is not None and not isinstance(self.lpf, LowPass):
            raise DesignError("lpf", f"must be a LowPass or None, got {type(self.lpf).__name__}")
        if self.dob is not None and not isinstance(self.dob, DOB):
            raise DesignError("dob", f"must be a DOB or None, got {type(self.dob).__name__}")
        if not self.name:
            base = {PID: "PID", SMC: "SMC", MSMC: "M-SMC", PIDSMC: "PID-SMC"}[type(self.controller)]
            object.__setattr__(self, "name", base + (" +LPF" if self.lpf else "") + (" +DOB" if self.dob else ""))

    @property
    def kind(self) -> str:
        """``"pid"`` or the switching function of the sliding law."""
        return "pid" if isinstance(self.controller, PID) else self.controller.switching
