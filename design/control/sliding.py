"""Sliding-mode controller values: SMC, M-SMC, PID-surface SMC and the reaching region.

- :class:`SMC` — ``u = u_eq + K·sign(S)`` (paper §IX);
- :class:`MSMC` — ``u = u_eq + K·S/(|S| + ε)`` or ``K·tanh(S/φ)`` (§X);
- :class:`PIDSMC` — ``u = u_eq + K_sw·sat(S/φ)`` on ``S = λ1 e + λ2 ∫e + λ3 ė`` (§XI);
- :class:`ReachingRegion` — the declared operating region of a
  reaching-condition certificate (:mod:`verify.sliding.reaching`).

Sliding surfaces follow the study schema: ``c`` are the coefficients of the
monic Hurwitz polynomial ``s^(r−1) + c[0] s^(r−2) + … + c[r−2]``, i.e.
``S = e^(r−1) + c[0] e^(r−2) + … + c[r−2] e`` (relative degree 2: ``S = c·e + ė``).
``u_eq`` uses the controller's ``model`` (default the nominal plant).

Frozen and exact (:mod:`design.control.gains`: each gain a number or a
:class:`~design.control.gains.FreeGain`). The simulator reads the float view
``sliding_params(r)`` (the parameters of :func:`design.control.laws.sliding_step`,
``"kind"`` being the switching function); the verifier reads the exact
fields. Data only, so :mod:`verify` may read these values (through
:mod:`design.control.values`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from math import comb
from typing import Sequence

from design.errors import DesignError
from design.plant.transfer import TransferFunction
from .gains import FreeGain, Gains, actuator_limit, as_float, gain, number, optional_number, surface_entries

__all__ = ["SMC", "MSMC", "PIDSMC", "ReachingRegion", "surface_terms", "pid_surface_terms"]


@dataclass(frozen=True, slots=True)
class ReachingRegion:
    """The declared operating region of a reaching-condition certificate (:mod:`verify.sliding.reaching`).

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
        object.__setattr__(self, "eta", number(self.eta, "eta", strict=True))
        if isinstance(self.output_bounds, (str, bytes)) or not isinstance(self.output_bounds, Sequence):
            raise DesignError("output_bounds", f"must be a sequence of numbers > 0, got {self.output_bounds!r}")
        object.__setattr__(self, "output_bounds", tuple(
            number(v, f"output_bounds[{i}]", strict=True) for i, v in enumerate(self.output_bounds)))
        object.__setattr__(self, "initial_surface", optional_number(self.initial_surface, "initial_surface"))
        object.__setattr__(self, "error_bound", optional_number(self.error_bound, "error_bound", strict=True))


def surface_terms(c: Sequence, r: int) -> tuple:
    """Ascending coefficients of ``e, ė, …, e^(r−1)`` from the schema's descending ``c``.

    Pure arithmetic on the entries (floats, or CasADi symbols in gain synthesis).

    Parameters
    ----------
    c : sequence
        ``r − 1`` surface coefficients, descending (``S = e^(r−1) + c[0] e^(r−2) + …``).
    r : int
        The model's relative degree.

    Returns
    -------
    tuple
        ``(c[r−2], …, c[0], 1)``.
    """
    if len(c) != r - 1:
        raise DesignError(
            "c", f"has {len(c)} entries, but the model has relative degree {r}; the surface needs "
                 f"r − 1 = {r - 1} coefficients")
    return tuple(reversed(tuple(c))) + (1.0,)


def _surface(c: tuple[Fraction, ...], r: int) -> tuple[float, ...]:
    """Ascending float coefficients of ``e, ė, …, e^(r−1)`` from the schema's descending ``c``."""
    return surface_terms(tuple(float(v) for v in c), r)


def pid_surface_terms(l1, l2, l3, w, r: int) -> tuple[tuple, object]:
    """The PID surface ``S_r = (d/dt + ω)^(r−2)(λ1 e + λ2 ∫e + λ3 ė)`` as ascending coefficients and ``λ_I``.

    Pure arithmetic (floats, or CasADi symbols in gain synthesis).

    Parameters
    ----------
    l1, l2, l3 : number or symbol
        ``λ1, λ2, λ3``.
    w : number or symbol
        ``ω``.
    r : int
        The model's relative degree, ``>= 2``.

    Returns
    -------
    (tuple, number or symbol)
        The coefficients of ``e, ė, …, e^(r−1)`` and the weight of ``∫e``, ``ω^(r−2) λ2``.
    """
    m = r - 2
    coeffs = [0.0] * r
    for j in range(m + 1):
        weight = comb(m, j) * w ** (m - j)
        if j >= 1:
            coeffs[j - 1] = coeffs[j - 1] + weight * l2
        coeffs[j] = coeffs[j] + weight * l1
        coeffs[j + 1] = coeffs[j + 1] + weight * l3
    return tuple(coeffs), w**m * l2


def _law_params(c: tuple[float, ...], ki: float, k: Fraction, width: Fraction | float, u_max: Fraction | None,
                kind: str) -> dict:
    """The float parameters of :func:`design.control.laws.sliding_step` (``kind``: the switching function)."""
    return {"c": c, "ki": ki, "k": float(k), "width": float(width), "u_max": as_float(u_max), "kind": kind}


def _sliding_common(obj) -> None:
    s = object.__setattr__
    s(obj, "u_max", actuator_limit(obj.u_max))
    if obj.model is not None and not isinstance(obj.model, TransferFunction):
        raise DesignError("model", f"must be a design.TransferFunction, got {type(obj.model).__name__}")
    s(obj, "d_max", optional_number(obj.d_max, "d_max"))
    if obj.region is not None and not isinstance(obj.region, ReachingRegion):
        raise DesignError("region", f"must be a ReachingRegion or None, got {type(obj.region).__name__}")


@dataclass(frozen=True, slots=True)
class SMC(Gains):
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
        object.__setattr__(self, "c", surface_entries(self.c))
        object.__setattr__(self, "k", gain(self.k, "k"))
        _sliding_common(self)

    def gain_names(self) -> tuple[str, ...]:
        """``("c", "k")``; ``("k",)`` when the surface is ``S = e`` (no coefficient)."""
        return ("c", "k") if self.c else ("k",)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.control.laws.sliding_step` for relative degree ``r``."""
        self.require_fixed("simulation")
        return _law_params(_surface(self.c, r), 0.0, self.k, 1.0, self.u_max, self.switching)


@dataclass(frozen=True, slots=True)
class MSMC(Gains):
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
        object.__setattr__(self, "c", surface_entries(self.c))
        object.__setattr__(self, "k", gain(self.k, "k"))
        if self.switching not in ("sigmoid", "tanh"):
            raise DesignError("switching", f'must be "sigmoid" or "tanh", got {self.switching!r}')
        object.__setattr__(self, "width", number(self.width, self.width_key, strict=True))
        _sliding_common(self)

    @property
    def width_key(self) -> str:
        """The study key of the width: ``"epsilon"`` (sigmoid) or ``"phi"`` (tanh)."""
        return "epsilon" if self.switching == "sigmoid" else "phi"

    def gain_names(self) -> tuple[str, ...]:
        """``("c", "k")``; ``("k",)`` when the surface is ``S = e``."""
        return ("c", "k") if self.c else ("k",)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.control.laws.sliding_step` for relative degree ``r``."""
        self.require_fixed("simulation")
        return _law_params(_surface(self.c, r), 0.0, self.k, self.width, self.u_max, self.switching)


@dataclass(frozen=True, slots=True)
class PIDSMC(Gains):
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
            object.__setattr__(self, name, gain(getattr(self, name), name))
        object.__setattr__(self, "lambda3", gain(self.lambda3, "lambda3", strict=True))
        object.__setattr__(self, "phi", number(self.phi, "phi", strict=True))
        object.__setattr__(self, "omega", optional_number(self.omega, "omega", strict=True))
        _sliding_common(self)

    def surface_omega(self) -> Fraction:
        """``ω`` of the generalized surface: given, else ``λ1/λ3`` (1 if ``λ1 = 0``), exact."""
        self.require_fixed("the surface")
        if self.omega is not None:
            return self.omega
        return self.lambda1 / self.lambda3 if self.lambda1 > 0 else Fraction(1)

    def sliding_params(self, r: int) -> dict:
        """Float parameters of :func:`design.control.laws.sliding_step` for relative degree ``r``."""
        self.require_fixed("simulation")
        if r < 2:
            raise DesignError(
                "lambda3",
                f"weights ė in S = λ1 e + λ2 ∫e + λ3 ė, which needs relative degree >= 2 (u must not "
                f"appear in S itself); the plant has relative degree {r}",
            )
        coeffs, ki = pid_surface_terms(float(self.lambda1), float(self.lambda2), float(self.lambda3),
                                       float(self.surface_omega()), r)
        return _law_params(coeffs, ki, self.k_sw, self.phi, self.u_max, self.switching)
