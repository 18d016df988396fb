"""Equivalent controls, the model-mismatch term and S·Ṡ of a sliding surface (paper §IX, §XI).

The plant ``P = N/D`` has order ``n`` and relative degree ``r``
(``deg N = m = n − r``), ``N = q_m s^m + … + q_0``, ``D = p_n s^n + … + p_0``
(the paper's eq. 7 letters). It is written in *measured coordinates*
``v_0 … v_{n−1}`` with

``v̇_j = v_{j+1}`` (j < n − 1), ``v̇_{n−1} = (g·u − Σ_k p_k v_k) / p_n``, ``y = Σ_k h_k v_k``.

* ``"output"`` coordinates (constant numerator, ``r = n``; every plant of the
  paper): ``v_k = y^(k)``, ``h = (1)``, ``g = q_0``. The state is the output
  and its derivatives, as in §IX (``w``, ``ẇ``).
* ``"state"`` coordinates (``r < n``): ``v`` is the state of the
  controllable canonical form (:func:`design.plant.transfer.controllable_canonical`
  up to the factor ``p_n``: ``x = p_n v``), ``g = 1``, ``h_k = q_k``.

The tracking error is ``e = r − y`` (``r`` the reference, ``r^(i)`` its
derivatives). The controller evaluates ``S`` from the measured coordinates
with its model's output map ``ĥ`` (in output coordinates ``ĥ = h = (1)``:
it measures ``e, ė, …`` exactly; in state coordinates it reconstructs
``ŷ = Σ q̂_k v_k``, so an uncertain numerator changes what is tracked but not
``Ṡ``). A surface is ``S = k_I ∫e + Σ_{i=0}^{r−1} c_i e^(i)``; u first
appears in ``Ṡ`` through ``e^(r)``, which is why the surface must reach
``e^(r−1)``.

The surfaces — conventional (§IX) and PID (§XI) — are built in
:mod:`design.symbolic.surfaces` (re-exported here).

The **equivalent control** ``u_eq`` solves ``Ṡ = 0`` for the *nominal*
model (coefficients ``p̂, q̂``, and ``ĥ``); for a constant reference all
``r^(i)``, ``i >= 1``, vanish. On the true plant,

``Ṡ = Ṡ_nominal(v, u) + Δ(v, u)``, ``Δ = Ṡ_true − Ṡ_nominal``,

an explicit expression in the interval coefficients ``p_k, q_k``: with
output coordinates ``Δ = c_{r−1}·[(q̂_0/p̂_n − q_0/p_n) u + Σ_k (p_k/p_n − p̂_k/p̂_n) y^(k)]``. With
``u = u_eq + u_sw``, ``Ṡ = b·u_sw + Δ`` where ``b = ∂Ṡ_nominal/∂u`` is the
(nominal) control gain of the surface, ``b = −c_{r−1} ĝ ĥ_m / p̂_n``; since
``b < 0`` for a positive plant gain, the switching term ``u_sw = +K·sign(S)``
(the paper's §IX law ``u = u_eq + K sgn(S)``) gives
``S·Ṡ = −|b| K |S| + S·Δ``, the reaching condition ``|b| K > |Δ|`` that the
verifier bounds over the box.

**The paper's PID-surface equivalent control is inconsistent with its own
surface.** §XI states, for ``S = λ1 e + λ2 ∫e + λ3 ė``,

``u_eq = 1/(λ3 c) [λ1 ė + λ2 e + λ3 ẇ_d + λ3 A ẇ]``.

For the second-order plant ``ẅ = −A ẇ − B w + c u`` (e.g. ``A = 24``,
``B = 53.25``, ``c = 88.76``) the surface gives
``Ṡ = λ1 ė + λ2 e + λ3 (ẅ_d + A ẇ + B w − c u)``, so the correct law is

``u_eq = 1/(λ3 c) [λ1 ė + λ2 e + λ3 ẅ_d + λ3 A ẇ + λ3 B w]``:

the reference term is the *second* derivative ``ẅ_d`` (not ``ẇ_d``; both
vanish for a constant reference), and the term ``λ3 B w`` is missing in the
paper — with the paper's law ``Ṡ = λ3 B w ≠ 0`` (constant reference). This module derives
the correct form (the test suite checks it, and that ``Ṡ = 0``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping, Sequence

import sympy as sp

from design.errors import DesignError
from design.plant.transfer import TransferFunction
from .surfaces import Surface, check_sliding_degree, conventional_surface, pid_surface

__all__ = [
    "Surface", "SlidingDerivation", "conventional_surface", "pid_surface", "derive_sliding",
    "plant_symbols", "variables",
]


@lru_cache(maxsize=None)
def variables(order: int, relative_degree: int) -> Mapping[str, tuple[sp.Symbol, ...] | sp.Symbol]:
    """The symbols of the derivation.

    Returns
    -------
    mapping (read-only)
        ``"v"``: coordinates (``y, y^(1), …`` or ``x_1, …``); ``"r"``: the
        reference and its derivatives ``r, r^(1), …, r^(r)``; ``"u"``;
        ``"int_e"``: the integral of e; ``"u_sw"``: the switching term.
    """
    n, r = order, relative_degree
    if r == n:
        v = tuple(sp.Symbol("y" if k == 0 else f"y^({k})") for k in range(n))
    else:
        v = tuple(sp.Symbol(f"x_{k + 1}") for k in range(n))
    ref = tuple(sp.Symbol("r" if k == 0 else f"r^({k})") for k in range(r + 1))
    return MappingProxyType(
        {"v": v, "r": ref, "u": sp.Symbol("u"), "int_e": sp.Symbol("int_e"), "u_sw": sp.Symbol("u_sw")}
    )


def plant_symbols(order: int, relative_degree: int, prefix: str = "") -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """Interval-coefficient symbols ``(q_0 … q_m)`` and ``(p_0 … p_n)``, ascending (eq. 7)."""
    m = order - relative_degree
    q = tuple(sp.Symbol(f"{prefix}q_{k}") for k in range(m + 1))
    p = tuple(sp.Symbol(f"{prefix}p_{k}") for k in range(order + 1))
    return q, p


def _model(order: int, r: int, q: Sequence[sp.Expr], p: Sequence[sp.Expr]):
    """(h, g, v̇) of a model with numerator q and denominator p (ascending)."""
    var = variables(order, r)
    v, u = var["v"], var["u"]
    if r == order:
        h, g = (sp.Integer(1),), q[0]
    else:
        h, g = tuple(q), sp.Integer(1)
    vdot = list(v[1:]) + [(g * u - sum(pk * vk for pk, vk in zip(p, v))) / p[order]]
    return h, g, vdot


def _ddt(expr: sp.Expr, vdot, var, e_expr: sp.Expr) -> sp.Expr:
    v, ref = var["v"], var["r"]
    out = sum(sp.diff(expr, vk) * dk for vk, dk in zip(v, vdot))
    out += sum(sp.diff(expr, ref[i]) * ref[i + 1] for i in range(len(ref) - 1))
    out += sp.diff(expr, var["int_e"]) * e_expr
    return sp.expand(out)


@dataclass(frozen=True, slots=True)
class SlidingDerivation:
    """Everything derived for one surface on one plant structure.

    Attributes
    ----------
    order, relative_degree : int
    coordinates : {"output", "state"}
    surface : Surface
    variables : mapping
        See :func:`variables` (read-only).
    true_coefficients, nominal_coefficients : tuple of (q, p)
        Ascending; the true ones are symbols of the interval coefficients.
    S : sympy.Expr
        The surface in the measured coordinates (true output map).
    S_dot : sympy.Expr
        ``Ṡ`` along the true plant, u free.
    S_dot_nominal : sympy.Expr
        ``Ṡ`` along the nominal model, u free.
    control_gain : sympy.Expr
        ``b = ∂Ṡ_nominal/∂u``.
    u_eq : sympy.Expr
        Equivalent control for a time-varying reference.
    u_eq_constant : sympy.Expr
        The same with ``r^(i) = 0`` for i >= 1.
    mismatch : sympy.Expr
        ``Δ(v, u) = Ṡ − Ṡ_nominal``.
    lyapunov_derivative : sympy.Expr
        ``V̇ = S·Ṡ`` for ``V = S²/2`` along the true plant, u free.
    reaching : sympy.Expr
        ``S·Ṡ`` with ``u = u_eq + u_sw``: ``S·(b·u_sw + Δ(v, u_eq + u_sw))``.
    """

    order: int
    relative_degree: int
    coordinates: str
    surface: Surface
    variables: Mapping
    true_coefficients: tuple
    nominal_coefficients: tuple
    S: sp.Expr
    S_dot: sp.Expr
    S_dot_nominal: sp.Expr
    control_gain: sp.Expr
    u_eq: sp.Expr
    u_eq_constant: sp.Expr
    mismatch: sp.Expr
    lyapunov_derivative: sp.Expr
    reaching: sp.Expr

    def constant_reference(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` with every reference derivative ``r^(i)``, i >= 1, set to 0."""
        return expr.subs({ri: 0 for ri in self.variables["r"][1:]})

    def at_plant(self, expr: sp.Expr, plant: TransferFunction) -> sp.Expr:
        """Substitute a member of the family for the interval-coefficient symbols."""
        q, p = self.true_coefficients
        return expr.subs(_coefficient_subs(q, p, plant, self.order, self.relative_degree))


def _coefficient_subs(q, p, plant: TransferFunction, n: int, r: int) -> dict:
    if plant.order != n or plant.relative_degree != r:
        raise DesignError(
            "plant", f"has order {plant.order} and relative degree {plant.relative_degree}; "
            f"the derivation is for order {n} and relative degree {r}"
        )
    num, den = plant.num.ascending(), plant.den.ascending()
    out = {qk: sp.Rational(c.numerator, c.denominator) for qk, c in zip(q, num)}
    out.update({pk: sp.Rational(c.numerator, c.denominator) for pk, c in zip(p, den)})
    return out


def derive_sliding(
    order: int,
    relative_degree: int,
    surface: Surface,
    nominal: TransferFunction | None = None,
) -> SlidingDerivation:
    """Derive S, Ṡ, u_eq, Δ and S·Ṡ for a surface on a plant of given order and relative degree.

    Parameters
    ----------
    order : int
        ``n >= 1``, the plant's order.
    relative_degree : int
        ``1 <= r <= n``; must equal ``surface.relative_degree``.
    surface : Surface
        From :func:`conventional_surface` or :func:`pid_surface`.
    nominal : TransferFunction, optional
        The nominal model used by u_eq (order n, relative degree r); ``None``
        keeps symbols ``\\hat q_k``, ``\\hat p_k``.

    Returns
    -------
    SlidingDerivation

    Examples
    --------
    The paper's §IX: ``w = 88.76/(s² + 24 s + 53.25)``, ``S = C·e + ė``.

    >>> C = sp.Symbol("C")
    >>> d = derive_sliding(2, 2, conventional_surface(2, [C]), TransferFunction([88.76], [1, 24, 53.25]))
    >>> sp.collect(sp.expand(d.u_eq_constant * sp.Rational(8876, 100)), sp.Symbol("y^(1)"))
    213*y/4 + y^(1)*(24 - C)
    """
    check_sliding_degree(relative_degree)
    if isinstance(order, bool) or not isinstance(order, int) or order < relative_degree:
        raise DesignError("order", f"must be an integer >= the relative degree {relative_degree}, got {order!r}")
    if surface.relative_degree != relative_degree:
        raise DesignError(
            "surface", f"is built for relative degree {surface.relative_degree}, the plant has {relative_degree}"
        )
    nom_key = None if nominal is None else (nominal.num.coeffs, nominal.den.coeffs)
    if nominal is not None:
        _coefficient_subs((), (), nominal, order, relative_degree)
    return _derive_cached(order, relative_degree, surface.kind, surface.c, surface.k_integral, nom_key)


@lru_cache(maxsize=256)
def _derive_cached(n: int, r: int, kind: str, c: tuple, k_i: sp.Expr, nom_key) -> SlidingDerivation:
    var = variables(n, r)
    v, ref, u = var["v"], var["r"], var["u"]
    q, p = plant_symbols(n, r)
    if nom_key is None:
        qn, pn = plant_symbols(n, r, prefix="\\hat ")
    else:
        qn = tuple(sp.Rational(x.numerator, x.denominator) for x in nom_key[0][::-1])
        pn = tuple(sp.Rational(x.numerator, x.denominator) for x in nom_key[1][::-1])
    _, _, vdot = _model(n, r, q, p)
    h_ctrl, _, vdot_n = _model(n, r, qn, pn)
    # the controller's error and its derivatives up to e^(r−1): pure shifts of v, no p_k involved
    e = [ref[0] - sum(hk * vk for hk, vk in zip(h_ctrl, v))]
    for _i in range(1, r):
        e.append(_ddt(e[-1], vdot_n, var, 0))
    S = sp.expand(k_i * var["int_e"] + sum(ci * ei for ci, ei in zip(c, e)))
    S_dot = _ddt(S, vdot, var, e[0])
    S_dot_nom = _ddt(S, vdot_n, var, e[0])
    b = sp.diff(S_dot_nom, u)
    u_eq = sp.expand(-S_dot_nom.subs(u, 0) / b)
    u_eq_c = u_eq.subs({ri: 0 for ri in ref[1:]})
    mismatch = sp.factor_terms(sp.together(S_dot - S_dot_nom))
    lyap = S * S_dot
    u_sw = var["u_sw"]
    reaching = S * (b * u_sw + mismatch.subs(u, u_eq + u_sw))
    coords = "output" if r == n else "state"
    return SlidingDerivation(
        n, r, coords, Surface(kind, c, k_i), var, (q, p), (qn, pn), S, S_dot, S_dot_nom, b,
        u_eq, u_eq_c, mismatch, lyap, reaching,
    )
