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
  (:mod:`verify.segments`), not here.

Actuator saturation ``u = sat(u_c, u_max)`` (``u_max`` given)
--------------------------------------------------------------
Write ``Ṡ = c_{n−1}[Δ_0 − β(u + d)]`` with ``Δ_0`` the drift of ``S`` without
any input (``Δ`` above with ``u_eq`` removed: coefficients
``α_j − c_{j−1}/c_{n−1}`` on ``y^(j)`` and ``c_I/c_{n−1}`` on ``e``). For
``S > 0`` the reaching condition is the *lower* bound
``u >= L = d_max + (Δ_0 + η/c_{n−1})/β`` on the applied input (mirror image
for ``S < 0``). Two sound arguments are tried, both exact:

1. *Saturation never acts*: ``|u_c| <= Σ|g_i|Y_i + |g_E|E + K`` over the
   region (``u_eq`` is the nominal law, linear in the state), and if that is
   ``<= u_max`` the applied input is the command and the unsaturated proof
   stands.
2. *The limit itself suffices*: if ``u_max >= max L`` over the box and the
   region (``U_sat`` below: per sign pattern ``a_n·L`` is a ratio of affine
   functions of ``(a, b)`` with ``b > 0``, so the maximum is at a vertex of
   the plant's box), then whenever the command saturates at ``+u_max`` the
   condition holds, and when it saturates at ``−u_max`` (``u_c < −u_max``)
   the applied input is larger than a command that already satisfies the
   lower bound. With the unsaturated proof, the condition holds for
   ``sat(u_c)`` everywhere.

Neither holding, the certificate is refused with both figures.

Low-pass filter on the control signal (``lpf_tau`` given)
----------------------------------------------------------
The plant then receives the filtered command, which lags (at ``t = 0`` it
is 0 whatever ``S``); no argument here covers it, so the reaching condition
is refused, with that reason.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from design.plant import IntervalPlant
from design.polynomial import Poly, exact, exact_tuple

from .errors import VerifyError
from .routh import is_hurwitz
from .verdict import Verdict

__all__ = [
    "SlidingSurface",
    "OperatingRegion",
    "EquivalentControl",
    "ReachingCertificate",
    "equivalent_control",
    "reaching_condition",
    "SWITCHING_FUNCTIONS",
]

#: Switching functions whose reaching condition is certified here.
SWITCHING_FUNCTIONS: tuple[str, ...] = ("sign", "sat")


@dataclass(frozen=True, slots=True)
class SlidingSurface:
    """A sliding surface ``S = c_I ∫e + Σ c_i e^(i)``.

    Parameters
    ----------
    derivative_coeffs : sequence of numbers
        ``(c_{r−1}, …, c_1, c_0)``, the coefficients of ``e^(r−1), …, ė, e``
        (descending order, like polynomial coefficients); the leading one must
        be ``> 0``. Its length ``r`` must equal the plant's relative degree.
    integral : number
        ``c_I``, the coefficient of ``∫e`` (0 for SMC and M-SMC).

    Examples
    --------
    >>> SlidingSurface([1, 5]).polynomial()          # S = ė + 5 e: sliding dynamics s + 5
    (Fraction(1, 1), Fraction(5, 1))
    >>> SlidingSurface.pid(lambda1=4, lambda2=3, lambda3=1).polynomial()
    (Fraction(1, 1), Fraction(4, 1), Fraction(3, 1))
    """

    derivative_coeffs: tuple[Fraction, ...]
    integral: Fraction

    def __init__(self, derivative_coeffs: Sequence[object], integral: object = 0):
        coeffs = exact_tuple(derivative_coeffs, "surface.derivative_coeffs")
        if not coeffs:
            raise VerifyError("surface.derivative_coeffs", "is empty; give (c_{r-1}, …, c_0)")
        if coeffs[0] <= 0:
            raise VerifyError(
                "surface.derivative_coeffs[0]",
                f"is {coeffs[0]}; the coefficient of the highest error derivative must be > 0",
            )
        object.__setattr__(self, "derivative_coeffs", coeffs)
        object.__setattr__(self, "integral", exact(integral, "surface.integral"))

    @classmethod
    def pid(cls, lambda1: object, lambda2: object, lambda3: object) -> "SlidingSurface":
        """The paper's PID surface ``S = λ1 e + λ2 ∫e + λ3 ė`` (relative degree 2)."""
        return cls((lambda3, lambda1), lambda2)

    @property
    def order(self) -> int:
        """``r``: the number of error derivatives ``e, …, e^(r−1)`` in ``S``."""
        return len(self.derivative_coeffs)

    def polynomial(self) -> tuple[Fraction, ...]:
        """The sliding-dynamics polynomial, descending powers of s.

        On ``S = 0``: ``c_{r−1} s^{r−1} + … + c_0`` acting on ``e``, or, with an
        integral term, ``c_{r−1} s^r + … + c_0 s + c_I`` acting on ``∫e``.
        """
        if self.integral != 0:
            return self.derivative_coeffs + (self.integral,)
        return self.derivative_coeffs


@dataclass(frozen=True, slots=True)
class OperatingRegion:
    """The declared box of states on which the reaching condition is checked.

    Parameters
    ----------
    output_bounds : sequence of numbers
        ``(Y_0, Y_1, …, Y_{n−1})``: ``|y^(i)| <= Y_i``, indexed by derivative
        order (ascending, unlike polynomial coefficients); each ``>= 0``.
    error_bound : number or None
        ``E`` with ``|e| <= E``; required for surfaces with an integral term,
        refused otherwise.
    """

    output_bounds: tuple[Fraction, ...]
    error_bound: Fraction | None

    def __init__(self, output_bounds: Sequence[object], error_bound: object | None = None):
        bounds = exact_tuple(output_bounds, "region.output_bounds")
        for i, b in enumerate(bounds):
            if b < 0:
                raise VerifyError(f"region.output_bounds[{i}]", f"is {b}; a bound must be >= 0")
        E = None if error_bound is None else exact(error_bound, "region.error_bound")
        if E is not None and E < 0:
            raise VerifyError("region.error_bound", f"is {E}; a bound must be >= 0")
        object.__setattr__(self, "output_bounds", bounds)
        object.__setattr__(self, "error_bound", E)


@dataclass(frozen=True, slots=True)
class EquivalentControl:
    """``u_eq = Σ output_gains[i]·y^(i) + error_gain·e`` (nominal plant).

    Attributes
    ----------
    output_gains : tuple of Fraction
        Gains on ``y, ẏ, …, y^(n−1)`` (ascending derivative order).
    error_gain : Fraction
        Gain on ``e`` (nonzero only for integral surfaces).
    """

    output_gains: tuple[Fraction, ...]
    error_gain: Fraction


@dataclass(frozen=True, slots=True)
class ReachingCertificate:
    """Outcome of the sliding-mode certificate.

    Attributes
    ----------
    verdict : Verdict
        ``CERTIFIED`` iff the surface polynomial is Hurwitz and
        ``k_given >= k_needed``; otherwise ``NOT_CERTIFIED``.
    reason : str
    surface_hurwitz : bool
        Sliding dynamics stable (exact Routh test of ``surface_polynomial``).
    surface_polynomial : tuple of Fraction
    k_needed : Fraction
        The smallest switching gain for which ``S Ṡ <= −η|S|`` holds over the
        box, the region and ``|d| <= d_max``.
    k_given : Fraction
    eta : Fraction
    d_max : Fraction
    max_mismatch : Fraction
        ``max |Δ|`` over the region at the worst vertex.
    reaching_time_bound : Fraction or None
        ``|S(0)|/η`` (``(|S(0)| − φ)⁺/η`` to the boundary layer for ``"sat"``);
        given only when certified and ``initial_surface`` was given.
    initial_surface : Fraction or None
    worst_den, worst_num : tuple of Fraction
        Normalized coefficients (descending; ``worst_den[0] = 1``) of the box
        vertex that needs the largest gain.
    worst_state : tuple of Fraction
        ``(y, ẏ, …, y^(n−1))`` where ``|Δ|`` is largest for that vertex.
    worst_error : Fraction or None
        ``e`` at the worst case (integral surfaces only).
    region : OperatingRegion
    equivalent_control : EquivalentControl
    switching : str
    boundary_layer : Fraction or None
    vertex_count : int
    u_max : Fraction or None
        The declared actuator limit ``|u| <= u_max`` (None: no limit).
    lpf_tau : Fraction or None
        The declared low-pass filter time constant on ``u`` (None: none).
    command_bound : Fraction
        ``max |u_c|`` over the region: ``Σ|g_i|Y_i + |g_E|E + K``.
    saturation_level_needed : Fraction
        ``U_sat``: the smallest ``u_max`` for which a saturated command still
        satisfies the reaching condition (module docstring).
    """

    verdict: Verdict
    reason: str
    surface_hurwitz: bool
    surface_polynomial: tuple[Fraction, ...]
    k_needed: Fraction
    k_given: Fraction
    eta: Fraction
    d_max: Fraction
    max_mismatch: Fraction
    reaching_time_bound: Fraction | None
    initial_surface: Fraction | None
    worst_den: tuple[Fraction, ...]
    worst_num: tuple[Fraction, ...]
    worst_state: tuple[Fraction, ...]
    worst_error: Fraction | None
    region: OperatingRegion
    equivalent_control: EquivalentControl
    switching: str
    boundary_layer: Fraction | None
    vertex_count: int
    u_max: Fraction | None = None
    lpf_tau: Fraction | None = None
    command_bound: Fraction = Fraction(0)
    saturation_level_needed: Fraction = Fraction(0)


def _normalized_nominal(num: Sequence[object], den: Sequence[object], n: int) -> tuple[tuple[Fraction, ...], Fraction]:
    N = Poly(num, "nominal_num")
    D = Poly(den, "nominal_den")
    if N.degree != 0 or N.is_zero:
        raise VerifyError("nominal_num", f"is {N}; the nominal plant needs a nonzero constant numerator")
    if D.degree != n:
        raise VerifyError("nominal_den", f"has degree {D.degree}; the plant has degree {n}")
    beta = N.leading / D.leading
    if beta <= 0:
        raise VerifyError("nominal_num", f"gives b/a_n = {beta}; the control direction must be > 0")
    alpha = tuple(c / D.leading for c in D.ascending()[:-1])
    return alpha, beta


def equivalent_control(
    nominal_num: Sequence[object], nominal_den: Sequence[object], surface: SlidingSurface
) -> EquivalentControl:
    """The equivalent control of a surface for a nominal constant-numerator plant.

    Parameters
    ----------
    nominal_num : sequence of one number
        ``b``, the constant numerator (``b / a_n > 0``).
    nominal_den : sequence of numbers
        ``a_n, …, a_0``, descending powers of s; degree ``n = surface.order``.
    surface : SlidingSurface

    Returns
    -------
    EquivalentControl
        ``u_eq = Σ g_i y^(i) + g_E e`` (module docstring for the derivation).

    Examples
    --------
    The paper's §IX plant ``88.76/(s² + 24 s + 53.25)`` with ``S = ė + C e``,
    ``C = 10``: ``u_eq = (1/88.76)[53.25 w + ẇ (24 − C)]``.

    >>> u = equivalent_control([88.76], [1, 24, 53.25], SlidingSurface([1, 10]))
    >>> [float(g) * 88.76 for g in u.output_gains]
    [53.25, 14.0]
    """
    n = surface.order
    alpha, beta = _normalized_nominal(nominal_num, nominal_den, n)
    return _equivalent_control(alpha, beta, surface)


def _equivalent_control(alpha, beta, surface: SlidingSurface) -> EquivalentControl:
    n = surface.order
    c = surface.derivative_coeffs[::-1]  # c_0 … c_{n−1}
    lead = c[-1]
    gains = []
    for j in range(n):
        g = alpha[j]
        if j >= 1:
            g -= c[j - 1] / lead
        gains.append(g / beta)
    return EquivalentControl(tuple(gains), surface.integral / lead / beta)


def _sign(x: Fraction) -> int:
    return -1 if x < 0 else 1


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
    >>> from design.plant import IntervalPlant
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
    K = exact(switching_gain, "switching_gain")
    if K < 0:
        raise VerifyError("switching_gain", f"is {K}; it must be >= 0")
    dmax = exact(d_max, "d_max")
    if dmax < 0:
        raise VerifyError("d_max", f"is {dmax}; it must be >= 0")
    rate = exact(eta, "eta")
    if rate <= 0:
        raise VerifyError("eta", f"is {rate}; it must be > 0")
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
        phi = exact(boundary_layer, "boundary_layer")
        if phi <= 0:
            raise VerifyError("boundary_layer", f"is {phi}; it must be > 0")
    elif boundary_layer is not None:
        raise VerifyError("boundary_layer", "is given but switching is 'sign'; use 'sat' or leave it out")
    u_limit = None
    if u_max is not None:
        u_limit = exact(u_max, "u_max")
        if u_limit <= 0:
            raise VerifyError("u_max", f"is {u_limit}; it must be > 0")
    tau = None
    if lpf_tau is not None:
        tau = exact(lpf_tau, "lpf_tau")
        if tau <= 0:
            raise VerifyError("lpf_tau", f"is {tau}; it must be > 0")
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
    alpha_hat, beta_hat = _normalized_nominal(nominal_num, nominal_den, n)

    # Vertices of the plant's own box (a_n … a_0, b): for a fixed sign pattern
    # of Δ, a_n·(K_needed − d_max) is a ratio of affine functions of (a, b)
    # with b/a_n > 0, so its maximum over the box is at a vertex; the maximum
    # over all patterns too. This is exact for the family (no normalized box).
    lows = list(plant.den.lower) + [num_lo]
    highs = list(plant.den.upper) + [num_hi]
    uncertain = [k for k in range(n + 2) if lows[k] != highs[k]]
    c = surface.derivative_coeffs[::-1]
    lead = c[-1]
    Y = region.output_bounds
    E = region.error_bound if region.error_bound is not None else Fraction(0)

    best = None
    saturated_need = None
    count = 0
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
            coef = alpha[j] - rho * alpha_hat[j]
            if j >= 1:
                coef -= (1 - rho) * c[j - 1] / lead
            g.append(coef)
        g_e = (1 - rho) * surface.integral / lead
        mismatch = sum(abs(gj) * yj for gj, yj in zip(g, Y)) + abs(g_e) * E
        need = dmax + (mismatch + rate / lead) / beta
        # the drift of S without input (Δ with u_eq removed): for the saturated-command argument
        drift = sum(abs(alpha[j] - (c[j - 1] / lead if j >= 1 else 0)) * Y[j] for j in range(n))
        drift += abs(surface.integral / lead) * E
        level = dmax + (drift + rate / lead) / beta
        saturated_need = level if saturated_need is None else max(saturated_need, level)
        count += 1
        if best is None or need > best[0]:
            best = (need, mismatch, alpha, beta, g, g_e, tuple(values[: n + 1]), values[n + 1])
    need, mismatch, alpha, beta, g, g_e = best[:6]

    ueq = _equivalent_control(alpha_hat, beta_hat, surface)
    command_bound = (sum(abs(gj) * yj for gj, yj in zip(ueq.output_gains, Y)) + abs(ueq.error_gain) * E + K)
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
    if verdict is Verdict.CERTIFIED and tau is not None:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            f"not certified: the low-pass filter on the control signal (lpf_tau = {_num(tau)}) delays the "
            "switching command; the reaching condition is proved only for u applied directly"
        )
    if verdict is Verdict.CERTIFIED and u_limit is not None:
        if command_bound <= u_limit:
            reason += (f"; the actuator limit u_max = {_num(u_limit)} never acts: |u| <= "
                       f"{float(command_bound):.6g} over the region")
        elif u_limit >= saturated_need:
            reason += (f"; with the actuator limit u_max = {_num(u_limit)} the saturated command still "
                       f"reaches: u_max >= {float(saturated_need):.6g}, the input level the condition needs")
        else:
            verdict, reason = Verdict.NOT_CERTIFIED, (
                f"not certified: the actuator limit u_max = {_num(u_limit)} can saturate the command "
                f"(|u| up to {float(command_bound):.6g} over the region) and is below "
                f"{float(saturated_need):.6g}, the input level the reaching condition needs when saturated"
            )
    time_bound = None
    if verdict is Verdict.CERTIFIED and s0 is not None:
        distance = s0 if phi is None else max(s0 - phi, Fraction(0))
        time_bound = distance / rate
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


def _num(x: Fraction) -> str:
    """A number for a reason string (``%g``)."""
    return f"{float(x):g}"
