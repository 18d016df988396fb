"""Closed-loop characteristic polynomials of an interval plant and a fixed linear controller.

The verifier never trusts the designer: it recomputes here, in exact rational
arithmetic, the closed-loop polynomial

    δ(s) = F1(s)·D(s) + F2(s)·N(s)

of the plant family ``P = N/D`` (independent coefficient intervals) under a
fixed controller. ``F1`` and ``F2`` are fixed polynomials; the generalized
Kharitonov theorem (:mod:`verify.segments`) needs exactly this form.

Loops
-----
Unity feedback, ``C = Nc/Dc`` acting on ``e = r − y``:
    ``F1 = Dc``, ``F2 = Nc``.
A low-pass filter ``1/(τ s + 1)`` on the control signal is folded into the
controller: ``C ← Nc / (Dc·(τ s + 1))`` (the filter sits between the outer
controller and the plant input; with a DOB, between the outer controller and
the DOB's summing junction).
Disturbance observer (paper Fig. 2; nominal ``Pn = Nn/Dn``, ``Q = NQ/DQ``):
    ``δ = D·Nn·Dc·(DQ − NQ) + N·(Dn·NQ·Dc + Nc·Nn·DQ)``, i.e.
    ``F1 = Nn·Dc·(DQ − NQ)``, ``F2 = Dn·NQ·Dc + Nc·Nn·DQ``.
    It is the characteristic polynomial when ``Q`` and ``Q/Pn`` are realized as
    stable filters, which needs ``Pn`` minimum phase, ``DQ`` Hurwitz and
    ``relQ >= relPn`` (checked; otherwise :class:`~verify.errors.VerifyError`).

Controllers
-----------
* PID with filtered derivative, parallel form
  ``Kp + Ki/s + Kd·n·s/(s + n)``, and ideal form
  ``Kp·(1 + 1/(Ti s) + Td·n·s/(s + n))`` (i.e. ``Ki = Kp/Ti``,
  ``Kd = Kp·Td``), built here as one exact rational ``Nc/Dc``; a zero ``Ki``
  drops the pole at 0 and a zero ``Kd`` the filter pole.
* Sliding-mode types (SMC, M-SMC, PID-surface SMC) inside their boundary
  layer: see :func:`sliding_mode_boundary_layer`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction
from math import comb
from typing import Mapping, Sequence

import numpy as np

from design.errors import DesignError
from design.interval import IntervalPoly
from design.plant import IntervalPlant
from design.polynomial import Poly, exact

from .errors import VerifyError
from .routh import is_hurwitz

__all__ = [
    "LinearController", "DisturbanceObserver", "ClosedLoop",
    "pid", "transfer_function", "with_low_pass", "sliding_mode_boundary_layer",
    "binomial_q_filter", "disturbance_observer", "closed_loop", "shift", "missing_gains",
    "controller_from_params",
]

_ONE = Poly([1])
_S = Poly([1, 0])


@dataclass(frozen=True, slots=True)
class LinearController:
    """A fixed linear controller ``C(s) = num/den`` acting on ``e = r − y``.

    Attributes
    ----------
    num, den : Poly
        Exact coefficients, descending powers of s; ``den`` nonzero.
    kind : str
        ``"pid"``, ``"tf"``, ``"smc"``, ``"msmc"``, ``"pidsmc"``.
    description : str
        How ``num/den`` was obtained (formula and assumptions), for reports.

    Examples
    --------
    >>> C = pid(2, 1, 0)
    >>> C.num, C.den
    (Poly([2, 1]), Poly([1, 0]))
    """

    num: Poly
    den: Poly
    kind: str = "tf"
    description: str = ""

    def __post_init__(self):
        if not isinstance(self.num, Poly) or not isinstance(self.den, Poly):
            raise VerifyError("controller", "num and den must be Poly values")
        if self.den.is_zero:
            raise VerifyError("controller.den", "is the zero polynomial; a transfer function needs a nonzero denominator")


def transfer_function(num: Sequence[object], den: Sequence[object], *, kind: str = "tf") -> LinearController:
    """A controller given by its coefficients (descending powers of s).

    Parameters
    ----------
    num, den : sequence of numbers
        Converted exactly (:func:`design.polynomial.exact`).
    kind : str
        Label of the controller type.

    Returns
    -------
    LinearController
    """
    try:
        return LinearController(Poly(num, "controller.num"), Poly(den, "controller.den"), kind, "C = num/den as given")
    except DesignError as e:
        raise VerifyError(e.field, e.detail) from e


def pid(kp: object, ki: object = 0, kd: object = 0, *, n: object = 100, form: str = "parallel",
        ti: object = None, td: object = None) -> LinearController:
    """PID with a first-order filter on the derivative, as one exact rational.

    Parameters
    ----------
    kp, ki, kd : number
        Parallel-form gains, ``>= 0`` (used when ``form = "parallel"``).
    n : number
        Derivative filter bandwidth [rad/s], ``> 0``.
    form : {"parallel", "ideal"}
        ``"ideal"`` uses ``kp``, ``ti`` [s] (``> 0``) and ``td`` [s] (``>= 0``):
        ``Kp·(1 + 1/(Ti s) + Td·n·s/(s + n))``.
    ti, td : number, optional
        Ideal-form times.

    Returns
    -------
    LinearController
        ``C = [Kp s (s+n) + Ki (s+n) + Kd n s²] / [s (s+n)]``, with the factor
        ``s`` dropped when ``Ki = 0`` and ``s + n`` when ``Kd = 0``.

    Examples
    --------
    >>> pid(1, 2, 3, n=10).num
    Poly([31, 12, 20])
    """
    if form == "ideal":
        if ti is None or exact(ti, "controller.ti") <= 0:
            raise VerifyError("controller.ti", f"must be a number > 0 for form = \"ideal\", got {ti!r}")
        kp_ = exact(kp, "controller.kp")
        ki_ = kp_ / exact(ti, "controller.ti")
        kd_ = kp_ * exact(0 if td is None else td, "controller.td")
    elif form == "parallel":
        kp_, ki_, kd_ = (exact(v, f"controller.{k}") for k, v in (("kp", kp), ("ki", ki), ("kd", kd)))
    else:
        raise VerifyError("controller.form", f'must be "parallel" or "ideal", got {form!r}')
    n_ = exact(n, "controller.n")
    if n_ <= 0:
        raise VerifyError("controller.n", f"must be a number > 0 (derivative filter bandwidth), got {n!r}")
    for name, value in (("kp", kp_), ("ki", ki_), ("kd", kd_)):
        if value < 0:
            raise VerifyError(f"controller.{name}", f"must be >= 0, got {value}")
    filt = Poly([1, n_])
    if kd_ == 0 and ki_ == 0:
        num, den = Poly([kp_]), _ONE
    elif kd_ == 0:
        num, den = Poly([kp_, ki_]), _S
    elif ki_ == 0:
        num, den = Poly([kp_]) * filt + Poly([kd_ * n_, 0]), filt
    else:
        num = Poly([kp_, 0]) * filt + Poly([ki_]) * filt + Poly([kd_ * n_, 0, 0])
        den = _S * filt
    text = f"PID {form}: Kp={kp_}, Ki={ki_}, Kd={kd_}, derivative filter n={n_} rad/s: Kp + Ki/s + Kd·n·s/(s+n)"
    return LinearController(num, den, "pid", text)


def with_low_pass(controller: LinearController, tau: object) -> LinearController:
    """The controller followed by the low-pass filter ``1/(τ s + 1)``.

    Parameters
    ----------
    controller : LinearController
    tau : number
        Time constant [s], ``> 0``.

    Returns
    -------
    LinearController
        ``num / (den·(τ s + 1))``.
    """
    tau_ = exact(tau, "controller.lpf_tau")
    if tau_ <= 0:
        raise VerifyError("controller.lpf_tau", f"must be a number > 0, got {tau!r}")
    return LinearController(
        controller.num, controller.den * Poly([tau_, 1]), controller.kind,
        f"{controller.description}; low-pass 1/({tau_} s + 1) on the control signal",
    )


def sliding_mode_boundary_layer(nominal_num: Poly, nominal_den: Poly, surface: Poly, *,
                                integral: bool, gain: object, layer: object,
                                kind: str = "smc") -> LinearController:
    """The sliding-mode law inside its boundary layer, as linear output feedback.

    Assumptions (documented because the verdict rests on them): constant
    reference ``r``; the nominal plant ``Nn/Dn`` has a constant numerator
    ``b`` (relative degree = order ``n``); the surface is
    ``S = (σ(s)/s^m)·e`` with ``m = 1`` for the integral (PID) surface and
    ``deg σ = n − 1 + m`` so that ``u`` appears in ``Ṡ``; inside the layer
    ``|S| <= φ`` the switching term is ``sgn(b/dn)·(K/φ)·S`` (as in
    :mod:`design.laws`, the sign of the model's high-frequency gain makes
    ``S`` decrease; for ``S/(|S|+ε)`` and
    ``tanh(S/φ)`` this is the linearization at ``S = 0``, so the verdict is
    about that linearization).

    With ``T(s) = s·σ(s)/s^m = (t/dn)·Dn + R`` (``t`` leading coefficient of
    ``T``, ``dn`` of ``Dn``, ``deg R <= n − 1``), ``Ṡ = −(t·b/dn)·u − R·y``
    (+ reference terms), so ``u_eq = −(dn/(t·b))·R(s)·y`` and
    ``u = u_eq + sgn(b/dn)(K/φ)·S`` is ``u = −F(s)/s^m·y`` + reference terms:
    ``C = F/s^m`` with ``F = s^m·(dn/(t·b))·R + sgn(b/dn)(K/φ)·σ``. For the paper's
    ``S = c·e + ė`` on ``b/(s² + a1 s + a0)`` this is
    ``u_eq = (1/b)[a0·y + (a1 − c)·ẏ]`` and, on the nominal plant,
    ``δ = (s + c)(s + b·K/φ)``.

    Parameters
    ----------
    nominal_num, nominal_den : Poly
        The nominal model used in ``u_eq`` (dobsmc uses the box centre).
    surface : Poly
        ``σ(s)``, descending powers.
    integral : bool
        True for the PID surface (``m = 1``).
    gain, layer : number
        Switching gain ``K >= 0`` and boundary layer ``φ > 0``.
    kind : str
        Label of the controller type.

    Returns
    -------
    LinearController
    """
    if nominal_num.degree != 0:
        raise VerifyError(
            "plant.num",
            f"has degree {nominal_num.degree}; the sliding-mode equivalent control is derived for a "
            "constant numerator (relative degree = order)",
        )
    m = 1 if integral else 0
    n = nominal_den.degree
    if surface.degree != n - 1 + m:
        raise VerifyError(
            "controller.c" if not integral else "controller.lambda3",
            f"the surface polynomial has degree {surface.degree}, but a plant of order {n} needs "
            f"degree {n - 1 + m} so that u appears in dS/dt",
        )
    K, phi = exact(gain, "controller.k"), exact(layer, "controller.phi")
    if phi <= 0:
        raise VerifyError("controller.phi", f"the boundary layer must be > 0, got {layer!r}")
    T = _S * surface if m == 0 else surface
    b, dn, t = nominal_num.leading, nominal_den.leading, T.leading
    R = T - nominal_den * (t / dn)
    sign_b = 1 if b / dn > 0 else -1
    F = (_S if m else _ONE) * R * (dn / (t * b)) + surface * (sign_b * K / phi)
    den = _S if m else _ONE
    text = (f"{kind} in the boundary layer: S = (σ/s^{m})·e, σ = {surface}, u = u_eq + (K/φ)·S with K={K}, "
            f"φ={phi}, u_eq from the nominal model {nominal_num}/({nominal_den}), constant reference")
    return LinearController(F, den, kind, text)


def missing_gains(kind: str, params: Mapping[str, object]) -> tuple[str, ...]:
    """The gains a controller of ``kind`` still needs before it can be verified.

    Parameters
    ----------
    kind : str
        Controller type (``pid``, ``smc``, ``msmc``, ``pidsmc``, ``tf``).
    params : mapping
        Its parameters (``None`` for a gain left out).

    Returns
    -------
    tuple of str
        Names of the gains that are ``None`` or absent; empty when fully given.
    """
    if kind == "pid":
        names = ("kp", "ti", "td") if params.get("form") == "ideal" else ("kp", "ki", "kd")
    elif kind in ("smc", "msmc"):
        names = ("c", "k")
    elif kind == "pidsmc":
        names = ("lambda1", "lambda2", "lambda3", "k_sw")
    elif kind == "tf":
        names = ("num", "den")
    else:
        raise VerifyError("controller.type", f"unknown type {kind!r}; allowed: pid, smc, msmc, pidsmc, tf")
    return tuple(k for k in names if params.get(k) is None)


def controller_from_params(kind: str, params: Mapping[str, object], *, plant: IntervalPlant,
                           lpf_tau: object = None) -> LinearController:
    """Build the linear controller of a study's ``[[controller]]`` table.

    Parameters
    ----------
    kind : {"pid", "tf", "smc", "msmc", "pidsmc"}
    params : mapping
        The table's per-type keys (``pid``: kp, ki, kd, n, form, ti, td;
        ``tf``: num, den; ``smc``/``msmc``: c (number for relative degree 2,
        or ``r − 1`` numbers giving ``σ(s) = s^(r−1) + c[0] s^(r−2) + … +
        c[r−2]``), k, and the layer ``phi`` or ``epsilon``; ``pidsmc``:
        lambda1 (e), lambda2 (∫e), lambda3 (ė), k_sw, phi; for relative
        degree ``r != 2`` the surface is generalized as in
        :class:`design.controllers.PIDSMC`: ``σ = (s + ω)^(r−2)·(λ3 s² + λ1 s
        + λ2)`` with ``ω = λ1/λ3`` (1 if ``λ1 = 0``), exact; relative
        degree 1 is refused). Other keys
        (``d_max``, ``anti_windup``, …) do not affect the linear loop.
    plant : IntervalPlant
        Its box centre is the nominal model of the sliding-mode ``u_eq``.
    lpf_tau : number, optional
        Low-pass filter on the control signal.

    Returns
    -------
    LinearController

    Raises
    ------
    VerifyError
        For a gain left out, or a sliding-mode law without a boundary layer
        (field ``controller.phi``): the plain ``sign`` law is not linear.
    """
    missing = missing_gains(kind, params)
    if missing:
        raise VerifyError(f"controller.{missing[0]}", "gains not given; synthesize them first")
    if kind == "pid":
        C = pid(params["kp"], params.get("ki") or 0, params.get("kd") or 0, n=params.get("n") or 100,
                form=params.get("form") or "parallel", ti=params.get("ti"), td=params.get("td"))
    elif kind == "tf":
        C = transfer_function(params["num"], params["den"])
    else:
        nominal = plant.nominal()
        if kind == "pidsmc":
            surface = _pid_surface(params, plant.relative_degree)
            gain, layer, integral = params["k_sw"], params.get("phi"), True
        else:
            c = params["c"]
            cs = (c,) if not isinstance(c, (list, tuple)) else tuple(c)
            surface = Poly([1, *cs], "controller.c")
            gain, integral = params["k"], False
            layer = params.get("phi") if params.get("phi") is not None else params.get("epsilon")
        if layer is None:
            raise VerifyError(
                "controller.phi",
                "the sign-switching law has no boundary layer, so there is no linear loop to certify; "
                "give phi (boundary layer) or use msmc",
            )
        C = sliding_mode_boundary_layer(nominal.num, nominal.den, surface, integral=integral,
                                        gain=gain, layer=layer, kind=kind)
        switching = params.get("switching") or ("sat" if kind == "pidsmc" else "sat (phi given)")
        if switching in ("sigmoid", "tanh"):
            C = replace(C, description=C.description + f"; {switching} switching replaced by its linearization "
                        "at S = 0 (slope 1/width): the verdict is about that linearization (local)")
    if lpf_tau is not None:
        C = with_low_pass(C, lpf_tau)
    return C


def _pid_surface(params: Mapping[str, object], r: int) -> Poly:
    """``σ(s)`` of the PID surface ``S = (σ/s)·e`` for relative degree ``r``."""
    l1, l2, l3 = (exact(params[k], f"controller.{k}") for k in ("lambda1", "lambda2", "lambda3"))
    if r < 2:
        raise VerifyError("controller.lambda3",
                          f"weights ė in the PID surface, which needs relative degree >= 2; the plant has {r}")
    if l3 <= 0:
        raise VerifyError("controller.lambda3", f"must be > 0, got {l3}")
    omega = l1 / l3 if l1 > 0 else Fraction(1)
    sigma = Poly([l3, l1, l2])
    for _ in range(r - 2):
        sigma = sigma * Poly([1, omega])
    return sigma


# --------------------------------------------------------------------------- DOB


@dataclass(frozen=True, slots=True)
class DisturbanceObserver:
    """A buildable disturbance observer: nominal model ``Pn = pn_num/pn_den``, filter ``Q``.

    Validated at construction: ``Pn`` minimum phase (exact Routh on
    ``pn_num``), ``q_den`` Hurwitz, ``Q`` proper, and
    ``relQ >= relPn``. Every failure raises :class:`VerifyError` naming the
    field and both relative degrees.
    """

    pn_num: Poly
    pn_den: Poly
    q_num: Poly
    q_den: Poly

    def __post_init__(self):
        for name in ("pn_num", "pn_den", "q_num", "q_den"):
            if not isinstance(getattr(self, name), Poly) or getattr(self, name).is_zero:
                raise VerifyError(f"dob.{name}", "must be a nonzero polynomial")
        rel_pn = self.pn_den.degree - self.pn_num.degree
        rel_q = self.q_den.degree - self.q_num.degree
        if rel_pn < 0:
            raise VerifyError("dob.pn_num", f"Pn is improper (relative degree {rel_pn}); it must be >= 0")
        if rel_q < rel_pn:
            raise VerifyError(
                "dob.q_relative_degree",
                f"Q has relative degree {rel_q} but Pn has relative degree {rel_pn}; "
                "Q/Pn is improper and the DOB cannot be built (need relQ >= relPn)",
            )
        if self.pn_num.degree > 0 and not is_hurwitz(self.pn_num, "dob.pn_num"):
            raise VerifyError(
                "dob.pn_num",
                f"Pn's numerator {self.pn_num} has a zero with Re >= 0; the DOB inverts Pn, "
                "so Pn must be minimum phase",
            )
        if rel_q < 1:
            raise VerifyError("dob.q_den", f"Q has relative degree {rel_q}; it must be strictly proper (>= 1)")
        if not is_hurwitz(self.q_den, "dob.q_den"):
            raise VerifyError("dob.q_den", f"Q's denominator {self.q_den} is not Hurwitz; Q must be a stable filter")


def binomial_q_filter(order: int, tau: object, relative_degree: int,
                      coefficients: str | Sequence[object] = "binomial") -> tuple[Poly, Poly]:
    """Umeno–Hori Q-filter (paper eq. 5), exact.

    ``Q(s) = (Σ_{k=0}^{N−r} a_k (τ s)^k) / (Σ_{k=0}^{N} a_k (τ s)^k)`` with
    binomial ``a_k = C(N, k)`` (so ``DQ = (τ s + 1)^N``), Butterworth
    ``a_k`` (irrational: computed in floating point and read as the decimals
    of their shortest representation, as :mod:`design.qfilter` does; the
    rationals used are recorded in every certificate), or given
    ``a_1, …, a_N`` (``a_0 = 1``).

    Parameters
    ----------
    order : int
        ``N >= 1``.
    tau : number
        Time constant [s], ``> 0``.
    relative_degree : int
        ``r``, ``1 <= r <= N``.
    coefficients : "binomial", "butterworth" or sequence of numbers
        The ``a_k``.

    Returns
    -------
    (Poly, Poly)
        ``(NQ, DQ)``.

    Examples
    --------
    >>> binomial_q_filter(3, 1, 2)
    (Poly([3, 1]), Poly([1, 3, 3, 1]))
    """
    if not isinstance(order, int) or order < 1:
        raise VerifyError("dob.q_order", f"must be an integer >= 1, got {order!r}")
    if not isinstance(relative_degree, int) or not 1 <= relative_degree <= order:
        raise VerifyError("dob.q_relative_degree", f"must be an integer in [1, q_order = {order}], got {relative_degree!r}")
    tau_ = exact(tau, "dob.q_tau")
    if tau_ <= 0:
        raise VerifyError("dob.q_tau", f"must be a number > 0, got {tau!r}")
    if isinstance(coefficients, str) and coefficients == "binomial":
        a = [Fraction(comb(order, k)) for k in range(order + 1)]
    elif isinstance(coefficients, str) and coefficients == "butterworth":
        a = _butterworth(order)
    elif isinstance(coefficients, str):
        raise VerifyError("dob.q_coefficients", f'must be "binomial" or "butterworth", got {coefficients!r}')
    else:
        given = [exact(c, f"dob.q_coefficients[{i}]") for i, c in enumerate(coefficients)]
        if len(given) != order:
            raise VerifyError("dob.q_coefficients", f"has {len(given)} entries; give a_1 … a_N, N = q_order = {order}")
        a = [Fraction(1), *given]
    den_asc = [a[k] * tau_**k for k in range(order + 1)]
    num_asc = den_asc[: order - relative_degree + 1]
    return Poly(num_asc[::-1]), Poly(den_asc[::-1])


def _butterworth(order: int) -> list[Fraction]:
    k = np.arange(order)
    poles = np.exp(1j * np.pi * (2 * k + order + 1) / (2 * order))
    asc = np.real(np.poly(poles))[::-1]
    return [exact(float(c)) for c in asc / asc[0]]


def disturbance_observer(plant: IntervalPlant, *, q_order: int | None = None, q_tau: object = None,
                         q_relative_degree: int | None = None,
                         q_coefficients: str | Sequence[object] = "binomial",
                         pn_num: Sequence[object] | None = None, pn_den: Sequence[object] | None = None,
                         q_num: Sequence[object] | None = None, q_den: Sequence[object] | None = None
                         ) -> DisturbanceObserver:
    """The DOB of a study's ``[dob]`` table, validated.

    Parameters
    ----------
    plant : IntervalPlant
        Its box centre is the default nominal model.
    q_order, q_tau, q_relative_degree, q_coefficients
        Binomial Q (:func:`binomial_q_filter`); ``q_relative_degree``
        defaults to ``Pn``'s relative degree.
    pn_num, pn_den : sequence of numbers, optional
        Nominal model; default the box centre.
    q_num, q_den : sequence of numbers, optional
        Explicit Q, instead of the binomial one.

    Returns
    -------
    DisturbanceObserver
    """
    try:
        centre = plant.nominal()
        Nn = Poly(pn_num, "dob.pn_num") if pn_num is not None else centre.num
        Dn = Poly(pn_den, "dob.pn_den") if pn_den is not None else centre.den
        if (q_num is None) != (q_den is None):
            raise VerifyError("dob.q_num" if q_num is None else "dob.q_den", "give both q_num and q_den, or neither")
        if q_num is not None:
            NQ, DQ = Poly(q_num, "dob.q_num"), Poly(q_den, "dob.q_den")
        else:
            if q_order is None or q_tau is None:
                raise VerifyError("dob.q_order" if q_order is None else "dob.q_tau",
                                  "is required for the binomial Q-filter (or give q_num and q_den)")
            rel = Dn.degree - Nn.degree if q_relative_degree is None else q_relative_degree
            NQ, DQ = binomial_q_filter(q_order, q_tau, rel, q_coefficients)
    except DesignError as e:
        raise VerifyError(e.field, e.detail) from e
    return DisturbanceObserver(Nn, Dn, NQ, DQ)


# --------------------------------------------------------------------------- closed loop


@dataclass(frozen=True, slots=True)
class ClosedLoop:
    """``δ(s) = F1(s)·D(s) + F2(s)·N(s)`` over an interval plant, degree invariant.

    Build with :func:`closed_loop`.

    Attributes
    ----------
    plant : IntervalPlant
    controller : LinearController
    dob : DisturbanceObserver or None
    F1, F2 : Poly
    degree : int
        Degree of every member of the family.
    leading_bounds : (Fraction, Fraction)
        Range of δ's leading coefficient over the box (excludes 0).
    """

    plant: IntervalPlant
    controller: LinearController
    dob: DisturbanceObserver | None
    F1: Poly
    F2: Poly
    degree: int
    leading_bounds: tuple[Fraction, Fraction]

    def delta(self, num: Poly, den: Poly) -> Poly:
        """δ for one member ``num/den`` of the family.

        Parameters
        ----------
        num, den : Poly
            The member's numerator and denominator, descending powers of s.
        """
        return self.F1 * den + self.F2 * num

    def degree_invariance(self) -> str:
        """Why δ has the same degree for every member — the hypothesis of the
        generalized Kharitonov theorem — in one sentence (for certificates).

        Returns
        -------
        str
        """
        N, D = self.plant.num, self.plant.den
        lo, hi = self.leading_bounds
        top = f"its s^{self.degree} coefficient ranges over [{_show(lo)}, {_show(hi)}], which excludes 0"
        num_top = not self.F2.is_zero and self.F2.degree + N.degree == self.degree
        den_top = not self.F1.is_zero and self.F1.degree + D.degree == self.degree
        if num_top and den_top:
            how = (f"{top} (F1's leading coefficient {_show(self.F1.leading)} × D's leading coefficient "
                   f"∈ [{_show(D.lower[0])}, {_show(D.upper[0])}] + F2's leading coefficient "
                   f"{_show(self.F2.leading)} × N's leading coefficient ∈ [{_show(N.lower[0])}, {_show(N.upper[0])}])")
        elif den_top and N.degree_invariant:
            how = top
        elif den_top:
            how = (f"deg F2 + deg N = {self.F2.degree + N.degree if not self.F2.is_zero else '-∞'} < "
                   f"deg F1 + deg D = {self.degree}, so N's leading coefficient does not reach δ's, and {top} "
                   f"(F1's leading coefficient {_show(self.F1.leading)} × D's leading coefficient ∈ "
                   f"[{_show(D.lower[0])}, {_show(D.upper[0])}])")
        else:
            how = top
        text = f"δ = F1·D + F2·N has degree {self.degree} for every member: {how}"
        if not N.degree_invariant:
            rmin, rmax = self.plant.relative_degree_range
            text = (f"the numerator's leading coefficient interval [{_show(N.lower[0])}, {_show(N.upper[0])}] "
                    f"contains 0 (the plant's relative degree ranges over {rmin}…{rmax}; the theorem needs "
                    f"degree invariance of δ, not of N); " + text)
        return text


def closed_loop(plant: IntervalPlant, controller: LinearController, *,
                dob: DisturbanceObserver | None = None) -> ClosedLoop:
    """Recompute the closed-loop family exactly and check degree invariance.

    Parameters
    ----------
    plant : IntervalPlant
    controller : LinearController
    dob : DisturbanceObserver, optional

    Returns
    -------
    ClosedLoop

    Raises
    ------
    VerifyError
        If δ's leading coefficient can vanish on the box (the degree of δ
        would drop; the generalized Kharitonov theorem needs it constant).

    Examples
    --------
    >>> P = IntervalPlant.fixed([1], [1, 1])
    >>> L = closed_loop(P, pid(2, 1))
    >>> L.delta(Poly([1]), Poly([1, 1]))
    Poly([1, 3, 1])
    """
    if not isinstance(plant, IntervalPlant):
        raise VerifyError("plant", f"must be a design.IntervalPlant, got {type(plant).__name__}")
    if not isinstance(controller, LinearController):
        raise VerifyError("controller", f"must be a verify.LinearController (see pid, transfer_function), "
                          f"got {type(controller).__name__}")
    if dob is not None and not isinstance(dob, DisturbanceObserver):
        raise VerifyError("dob", f"must be None or a verify.DisturbanceObserver, got {type(dob).__name__}")
    Nc, Dc = controller.num, controller.den
    if dob is None:
        F1, F2 = Dc, Nc
    else:
        F1 = dob.pn_num * Dc * (dob.q_den - dob.q_num)
        F2 = dob.pn_den * dob.q_num * Dc + Nc * dob.pn_num * dob.q_den
    if F1.is_zero:
        raise VerifyError("dob.q_num", "Q = 1 makes F1 = 0; the DOB loop is not defined")
    degree, lo, hi = _leading_range(F1, plant.den, F2, plant.num)
    if lo <= 0 <= hi and not plant.num.degree_invariant and not F2.is_zero \
            and F2.degree + plant.num.degree == degree:
        N = plant.num
        raise VerifyError(
            "plant.num_bounds[0]",
            f"the numerator's leading coefficient interval [{_show(N.lower[0])}, {_show(N.upper[0])}] contains 0 "
            f"and reaches the closed-loop polynomial's leading coefficient (s^{degree}), which then ranges over "
            f"[{_show(lo)}, {_show(hi)}] and vanishes for some plant of the box: the loop is ill-posed there "
            "(1 + P·C = 0 at s = ∞, the closed-loop degree drops); the degree of δ must be constant over "
            "the family (generalized Kharitonov theorem)",
        )
    if lo <= 0 <= hi:
        raise VerifyError(
            "controller",
            f"the leading coefficient of the closed-loop polynomial (degree {degree}) ranges over "
            f"[{float(lo):g}, {float(hi):g}] on the plant box and can vanish; the degree must be "
            "constant over the family (degree invariance)",
        )
    return ClosedLoop(plant, controller, dob, F1, F2, degree, (lo, hi))


def _leading_range(F1: Poly, D: IntervalPoly, F2: Poly, N: IntervalPoly) -> tuple[int, Fraction, Fraction]:
    parts = []
    if not F1.is_zero:
        parts.append((F1.degree + D.degree, F1.leading, D.lower[0], D.upper[0]))
    if not F2.is_zero:
        parts.append((F2.degree + N.degree, F2.leading, N.lower[0], N.upper[0]))
    degree = max(p[0] for p in parts)
    lo = hi = Fraction(0)
    for deg, f, a, b in parts:
        if deg == degree:
            lo += min(f * a, f * b)
            hi += max(f * a, f * b)
    return degree, lo, hi


def _show(x: Fraction) -> str:
    """Short decimal rendering of an exact number for reasons."""
    return str(x.numerator) if x.denominator == 1 else f"{float(x):g}"


def shift(poly: Poly, margin: object) -> Poly:
    """``p(s − margin)``, exact: its roots are those of ``p`` moved right by ``margin``.

    ``p(s − α)`` Hurwitz ⇔ every root of ``p`` has ``Re < −α``.

    Examples
    --------
    >>> shift(Poly([1, 3]), 1)     # s + 3 → s + 2
    Poly([1, 2])
    """
    alpha = exact(margin, "margin")
    if alpha == 0:
        return poly
    out = Poly([0])
    base = Poly([1, -alpha])
    for c in poly.coeffs:
        out = out * base + Poly([c])
    return out
