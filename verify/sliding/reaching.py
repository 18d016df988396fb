"""Sliding-mode certificates: stable sliding dynamics and the reaching condition over a box.

Setting (the paper's plants: constant numerator, relative degree ``r = n``)
---------------------------------------------------------------------------
The plant ``b / (a_n s^n + … + a_0)`` is written with normalized coefficients
``α_i = a_i / a_n``, ``β = b / a_n`` as

.. math:: y^{(n)} + α_{n−1} y^{(n−1)} + … + α_0 y = β (u + d),

with a matched disturbance ``|d| <= d_max``. The error is ``e = r − y`` for a
constant reference ``r``, so ``e^{(i)} = −y^{(i)}`` for ``i >= 1``. The surface is

.. math:: S = c_I \\int e + \\sum_{i=0}^{n−1} c_i e^{(i)}, \\qquad c_{n−1} > 0,

(``c_I = 0`` for SMC and M-SMC, e.g. ``S = ė + C e`` for ``n = 2``; the paper's
PID surface ``S = λ1 e + λ2 ∫e + λ3 ė`` is ``c_I = λ2, c_0 = λ1, c_1 = λ3``).

Derivation
----------
Differentiating, with ``e^{(n)} = −y^{(n)} = Σ α_j y^{(j)} − β (u + d)``:

.. math::

    \\dot S = c_I e − \\sum_{i=0}^{n−2} c_i y^{(i+1)}
              + c_{n−1} \\Big[\\sum_j α_j y^{(j)} − β u − β d\\Big].

Setting ``Ṡ = 0`` with the *nominal* ``α̂, β̂`` and ``d = 0`` gives the
equivalent control

.. math::

    u_{eq} = \\frac{1}{β̂}\\Big[\\sum_j α̂_j y^{(j)}
             + \\frac{c_I e − \\sum_{i} c_i y^{(i+1)}}{c_{n−1}}\\Big],

which for ``88.76/(s² + 24 s + 53.25)`` and ``S = ė + C e`` is the paper's
``u_eq = (1/88.76)[53.25 w + ẇ (24 − C)]``. With ``u = u_eq + K·sign(S)``
(the paper's eq. with ``+K sgn(S)``: with ``e = r − y`` the switching term
enters ``Ṡ`` as ``−β K sign S``), and ``ρ = β / β̂``,

.. math::

    \\dot S = c_{n−1}\\,[\\,Δ − β K \\operatorname{sign} S − β d\\,], \\quad
    Δ = \\sum_j (α_j − ρ α̂_j) y^{(j)} + (1 − ρ)
        \\frac{c_I e − \\sum_i c_i y^{(i+1)}}{c_{n−1}}.

``Δ`` vanishes at the nominal plant. The reaching condition
``S Ṡ <= −η |S|`` holds for every plant, state of the region and disturbance
iff, for every ``(α, β)`` of the box,

.. math:: K >= d_{max} + \\frac{\\max_{x} |Δ(α, β, x)| + η / c_{n−1}}{β}.

The state region is a box ``|y^{(i)}| <= Y_i`` (and ``|e| <= E`` for integral
surfaces; ``e`` is bounded on its own, which over-bounds and is sound), so
``max_x |Δ| = Σ |g_j| Y_j + |g_E| E`` with ``g`` the coefficients of ``Δ``.
It is computed exactly in rationals at all ``2^k`` vertices of the plant's
coefficient box (see below why vertices suffice). (This is exact; the simpler
``K β_min >= max|Δ| + β_max d_max + η`` is a sound but coarser bound.)

What is and is not proven
-------------------------
* The maximum is taken over the vertices of the plant's own coefficient box
  ``(a_n, …, a_0, b)``: multiplied by ``a_n``, each sign pattern of the
  bound is a ratio of affine functions of ``(a, b)`` with a positive
  denominator, whose maximum over a box is at a vertex. So the needed gain
  is exact for the family, with no normalized over-bound.
* The reaching condition is proven for states in the declared operating
  region; that trajectories stay in it is an assumption the caller declares.
* With ``switching = "sat"`` (boundary layer ``φ``), ``sat(S/φ) = sign(S)``
  for ``|S| >= φ``, so the condition holds outside the layer and the layer
  is reached in time ``<= (|S(0)| − φ)/η``. Inside the layer the loop is
  linear; it is certified by the generalized Kharitonov segment method
  (:mod:`verify.robust.segments`), not here.

Modules
-------
The surface, region and equivalent-control values are
:mod:`verify.sliding.values` (with the result type :class:`ReachingCertificate`); the actuator-saturation and low-pass-filter
arguments are :mod:`verify.sliding.saturation`. Their public names are
importable from here.
"""

from __future__ import annotations

import itertools
from fractions import Fraction
from typing import Iterator, Sequence

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import exact

from verify.errors import VerifyError
from verify.robust.routh import is_hurwitz
from verify.verdict import Verdict
from .saturation import command_bound as command_bound_of, input_limits, saturated_input_level
from .values import (
    EquivalentControl, OperatingRegion, ReachingCertificate, SlidingSurface, equivalent_control,
    equivalent_control_normalized, normalized_nominal,
)

__all__ = [
    "SlidingSurface",
    "OperatingRegion",
    "EquivalentControl",
    "ReachingCertificate",
    "equivalent_control",
    "reaching_condition",
    "box_vertex_needs",
    "SWITCHING_FUNCTIONS",
]

#: Switching functions whose reaching condition is certified here.
SWITCHING_FUNCTIONS: tuple[str, ...] = ("sign", "sat")


def _exact_positive(value: object, field: str, *, strict: bool) -> Fraction:
    """``value`` exact, ``> 0`` (``strict``) or ``>= 0``, else a :class:`VerifyError` naming ``field``."""
    x = exact(value, field)
    if x < 0 or (strict and x == 0):
        raise VerifyError(field, f"is {x}; it must be {'>' if strict else '>='} 0")
    return x


def _sign(x: Fraction) -> int:
    return -1 if x < 0 else 1


def box_vertex_needs(plant: IntervalPlant, c: Sequence, integral, Y: Sequence, E, d_max, eta,
                     nominal_num: Sequence[object], nominal_den: Sequence[object], *, n: int | None = None,
                     abs_=abs, number=None) -> Iterator[tuple]:
    """The switching gain the reaching condition needs at each vertex of the plant's own box.

    ``K_needed(vertex) = d_max + (Σ_j |g_j| Y_j + |g_E| E + η/c_{n−1})/β`` with
    ``g`` the coefficients of Δ (module docstring). The arithmetic is generic:
    the surface entries may be exact rationals (:func:`reaching_condition`)
    or symbols (gain synthesis constrains ``K >= K_needed`` at every vertex
    with CasADi expressions, ``abs_ = casadi.fabs``) — one formula for both.

    Parameters
    ----------
    plant : IntervalPlant
        Constant numerator (``b``) over a monic-normalizable denominator of degree ``n``.
    c : sequence
        Surface coefficients of ``e, ė, …, e^(n−1)`` (ascending; ``c[-1] = c_{n−1} != 0``).
    integral : number or symbol
        Weight of ``∫e`` in S.
    Y : sequence
        Bounds of ``|y^(i)|``, ``i = 0 … n−1``.
    E : number
        Bound of ``|e|`` (integral surfaces).
    d_max, eta : number
        Disturbance bound and reaching rate.
    nominal_num, nominal_den : sequence
        The equivalent control's model.
    n : int, optional
        The plant's order (default its denominator's degree).
    abs_ : callable
        The absolute value of the arithmetic type.
    number : callable, optional
        Applied to the exact plant quantities before they meet the surface
        entries (``float`` for symbols that do not combine with Fractions).

    Yields
    ------
    (need, mismatch, alpha, beta, g, g_e, den_values, b)
        Per vertex: the needed gain, ``max_x |Δ|``, the normalized plant ``(α, β)``,
        Δ's coefficients, and the vertex's coefficients.
    """
    n = plant.den.degree if n is None else n
    alpha_hat, beta_hat = normalized_nominal(nominal_num, nominal_den, n)
    num_lo, num_hi = plant.num.lower[0], plant.num.upper[0]
    # Vertices of the plant's own box (a_n … a_0, b): for a fixed sign pattern of Δ,
    # a_n·(K_needed − d_max) is a ratio of affine functions of (a, b) with b/a_n > 0, so its
    # maximum over the box is at a vertex; the maximum over all patterns too. This is exact
    # for the family (no normalized box).
    lows = list(plant.den.lower) + [num_lo]
    highs = list(plant.den.upper) + [num_hi]
    uncertain = [k for k in range(n + 2) if lows[k] != highs[k]]
    lead = c[-1]
    num = (lambda x: x) if number is None else number
    Y, E, d_max, eta = [num(y) for y in Y], num(E), num(d_max), num(eta)
    for choice in itertools.product((0, 1), repeat=len(uncertain)):
        values = list(lows)
        for k, pick in zip(uncertain, choice):
            values[k] = highs[k] if pick else lows[k]
        a_n = values[0]
        alpha = [values[n - j] / a_n for j in range(n)]
        beta = values[n + 1] / a_n
        rho = beta / beta_hat
        g = []
        for j in range(n):
            coef = num(alpha[j] - rho * alpha_hat[j])
            if j >= 1:
                coef = coef - num(1 - rho) * c[j - 1] / lead
            g.append(coef)
        g_e = num(1 - rho) * integral / lead
        mismatch = sum(abs_(gj) * yj for gj, yj in zip(g, Y)) + abs_(g_e) * E
        need = d_max + (mismatch + eta / lead) / num(beta)
        yield need, mismatch, alpha, beta, g, g_e, tuple(values[: n + 1]), values[n + 1]


def reaching_condition(
    plant: IntervalPlant,
    surface: SlidingSurface,
    *,
    switching_gain: object,
    d_max: object,
    eta: object,
    region: OperatingRegion,
    nominal_num: Sequence[object] | None = None,
    nominal_den: Sequence[object] | None = None,
    initial_surface: object | None = None,
    switching: str = "sign",
    boundary_layer: object | None = None,
    u_max: object | None = None,
    lpf_tau: object | None = None,
) -> ReachingCertificate:
    """Certify a sliding-mode controller on an interval plant: sliding dynamics and reaching.

    The control is ``u = u_eq(nominal) + K·sign(S)`` (or ``K·sat(S/φ)``). The
    certificate checks (1) the surface polynomial is Hurwitz, exactly, and
    (2) ``S Ṡ <= −η|S|`` for every plant of the box, every state of ``region``
    and every ``|d| <= d_max`` (outside the boundary layer for ``"sat"``).
    See the module docstring for the derivation and its assumptions.

    Parameters
    ----------
    plant : IntervalPlant
        Constant numerator ``b`` (``b/a_n > 0`` on the box), degree ``n >= 1``.
    surface : SlidingSurface
        ``surface.order`` must equal ``n`` (the relative degree).
    switching_gain : number
        ``K >= 0``, the gain given.
    d_max : number
        ``>= 0``, bound of the matched disturbance ``|d|`` (input units).
    eta : number
        ``> 0``, the reaching rate (units of ``S`` per second).
    region : OperatingRegion
        ``n`` output-derivative bounds; an error bound iff the surface has an
        integral term.
    nominal_num, nominal_den : sequence of numbers, optional
        The nominal plant used in ``u_eq``; both or neither. Default: the
        centre of the coefficient box.
    initial_surface : number, optional
        ``|S(0)| >= 0`` for the reaching-time bound.
    switching : {"sign", "sat"}
    boundary_layer : number, optional
        ``φ > 0``; required for ``"sat"``, refused for ``"sign"``.
    u_max : number, optional
        ``> 0``: the actuator limit, ``u = sat(u_c, u_max)``. Certified only
        when saturation provably never acts or the limit itself suffices
        (module docstring).
    lpf_tau : number, optional
        ``> 0``: a low-pass filter on the control signal; the reaching
        condition is then refused (the filtered input lags the command).

    Returns
    -------
    ReachingCertificate

    Raises
    ------
    VerifyError
        Naming the offending argument.

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> P = IntervalPlant.fixed([88.76], [1, 24, 53.25])
    >>> cert = reaching_condition(P, SlidingSurface([1, 10]), switching_gain=2, d_max=1,
    ...                           eta=1, region=OperatingRegion([5, 50]))
    >>> cert.verdict.value, cert.k_needed == 1 + 1 / Fraction("88.76")
    ('certified', True)
    """
    if not isinstance(plant, IntervalPlant):
        raise VerifyError("plant", f"must be an IntervalPlant, got {type(plant).__name__}")
    if not isinstance(surface, SlidingSurface):
        raise VerifyError("surface", f"must be a SlidingSurface, got {type(surface).__name__}")
    n = plant.den.degree
    if plant.num.degree != 0 or n < 1:
        raise VerifyError(
            "plant.num",
            f"has degree {plant.num.degree} over a denominator of degree {n}; the sliding-mode "
            "certificate covers constant-numerator plants of degree >= 1 (relative degree = order)",
        )
    if surface.order != n:
        raise VerifyError(
            "surface.derivative_coeffs",
            f"has {surface.order} coefficients (e … e^({surface.order - 1})); a plant of relative "
            f"degree {n} needs {n} (e … e^({n - 1})) for u to appear in dS/dt",
        )
    K = _exact_positive(switching_gain, "switching_gain", strict=False)
    dmax = _exact_positive(d_max, "d_max", strict=False)
    rate = _exact_positive(eta, "eta", strict=True)
    if not isinstance(region, OperatingRegion):
        raise VerifyError("region", f"must be an OperatingRegion, got {type(region).__name__}")
    if len(region.output_bounds) != n:
        raise VerifyError(
            "region.output_bounds",
            f"has {len(region.output_bounds)} bounds; give {n}, for y, …, y^({n - 1})",
        )
    if surface.integral != 0 and region.error_bound is None:
        raise VerifyError("region.error_bound", "is missing; a surface with ∫e needs a bound on |e|")
    if surface.integral == 0 and region.error_bound is not None:
        raise VerifyError("region.error_bound", "is given but the surface has no ∫e term; leave it out")
    if switching not in SWITCHING_FUNCTIONS:
        raise VerifyError("switching", f"is {switching!r}; allowed: {', '.join(SWITCHING_FUNCTIONS)}")
    phi = None
    if switching == "sat":
        if boundary_layer is None:
            raise VerifyError("boundary_layer", "is missing; 'sat' needs the layer width φ > 0")
        phi = _exact_positive(boundary_layer, "boundary_layer", strict=True)
    elif boundary_layer is not None:
        raise VerifyError("boundary_layer", "is given but switching is 'sign'; use 'sat' or leave it out")
    u_limit = None if u_max is None else _exact_positive(u_max, "u_max", strict=True)
    tau = None if lpf_tau is None else _exact_positive(lpf_tau, "lpf_tau", strict=True)
    s0 = None
    if initial_surface is not None:
        s0 = exact(initial_surface, "initial_surface")
        if s0 < 0:
            raise VerifyError("initial_surface", f"is {s0}; give |S(0)| >= 0")
    num_lo, num_hi = plant.num.lower[0], plant.num.upper[0]
    den_lo, den_hi = plant.den.lower[0], plant.den.upper[0]
    if num_lo * den_lo <= 0 or num_lo * num_hi <= 0 or (num_lo > 0) != (den_lo > 0):
        raise VerifyError(
            "plant.num",
            f"b in [{num_lo}, {num_hi}] over a_n in [{den_lo}, {den_hi}]: the high-frequency gain b/a_n "
            "must be > 0 over the box (it changes sign, or is negative: flip the sign of u); the reaching "
            "condition divides by it",
        )
    if (nominal_num is None) != (nominal_den is None):
        raise VerifyError("nominal_num", "give both nominal_num and nominal_den, or neither")
    if nominal_num is None:
        centre = plant.nominal()
        nominal_num, nominal_den = centre.num.coeffs, centre.den.coeffs
    alpha_hat, beta_hat = normalized_nominal(nominal_num, nominal_den, n)

    c = surface.derivative_coeffs[::-1]
    Y = region.output_bounds
    E = region.error_bound if region.error_bound is not None else Fraction(0)
    best = None
    saturated_need = None
    count = 0
    for vertex in box_vertex_needs(plant, c, surface.integral, Y, E, dmax, rate, nominal_num, nominal_den, n=n):
        need, mismatch, alpha, beta, g, g_e, den_values, b_value = vertex
        # the drift of S without input (Δ with u_eq removed): for the saturated-command argument
        level = saturated_input_level(alpha, beta, surface, Y, E, dmax, rate)
        saturated_need = level if saturated_need is None else max(saturated_need, level)
        count += 1
        if best is None or need > best[0]:
            best = vertex
    need, mismatch, alpha, beta, g, g_e = best[:6]

    ueq = equivalent_control_normalized(alpha_hat, beta_hat, surface)
    command_bound = command_bound_of(ueq, Y, E, K)
    hurwitz = is_hurwitz(surface.polynomial(), "surface")
    if not hurwitz:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            "the surface polynomial is not Hurwitz: the sliding dynamics are unstable"
        )
    elif K < need:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            f"switching gain {float(K):.6g} < needed {float(need):.6g}: the reaching condition "
            "fails at the worst vertex and state of the region"
        )
    else:
        verdict, reason = Verdict.CERTIFIED, (
            f"surface Hurwitz and switching gain {float(K):.6g} >= needed {float(need):.6g} "
            f"over {count} box vertices and the declared region"
            + (" (outside the boundary layer; the linear loop inside it is certified separately)"
               if phi is not None else "")
        )
    limited = input_limits(verdict, reason, command_bound=command_bound, saturated_need=saturated_need,
                           u_max=u_limit, lpf_tau=tau)
    verdict, reason = limited.verdict, limited.reason
    time_bound = None
    if verdict is Verdict.CERTIFIED and s0 is not None:
        distance = s0 if phi is None else max(s0 - phi, Fraction(0))
        time_bound = distance / rate
    # one keyword a field of ReachingCertificate: the lines alike in shape are its field list, not logic
    return ReachingCertificate(
        verdict=verdict,
        reason=reason,
        surface_hurwitz=hurwitz,
        surface_polynomial=surface.polynomial(),
        k_needed=need,
        k_given=K,
        eta=rate,
        d_max=dmax,
        max_mismatch=mismatch,
        reaching_time_bound=time_bound,
        initial_surface=s0,
        worst_den=(Fraction(1),) + tuple(alpha[::-1]),
        worst_num=(beta,),
        worst_state=tuple(Fraction(_sign(gj)) * yj for gj, yj in zip(g, Y)),
        worst_error=None if region.error_bound is None else Fraction(_sign(g_e)) * E,
        region=region,
        equivalent_control=ueq,
        switching=switching,
        boundary_layer=phi,
        vertex_count=count,
        u_max=u_limit,
        lpf_tau=tau,
        command_bound=command_bound,
        saturation_level_needed=saturated_need,
    )


