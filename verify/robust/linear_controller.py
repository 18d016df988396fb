"""Controllers as exact linear controllers ``C(s) = Nc/Dc`` acting on ``e = r − y``.

The verifier never trusts the designer: from a controller *value*
(:mod:`design.control.values`, read as data) it recomputes ``Nc/Dc`` here,
in exact rational arithmetic (:func:`linear_controller`).

* PID with filtered derivative, parallel form
  ``Kp + Ki/s + Kd·n·s/(s + n)``, and ideal form
  ``Kp·(1 + 1/(Ti s) + Td·n·s/(s + n))`` (i.e. ``Ki = Kp/Ti``,
  ``Kd = Kp·Td``), built as one exact rational ``Nc/Dc``; a zero ``Ki``
  drops the pole at 0 and a zero ``Kd`` the filter pole (:func:`pid`).
* A given transfer function (:func:`transfer_function`).
* Sliding-mode types (SMC, M-SMC, PID-surface SMC) inside their boundary
  layer: see :func:`sliding_mode_boundary_layer`.
* A low-pass filter ``1/(τ s + 1)`` on the control signal is folded into the
  controller: ``C ← Nc / (Dc·(τ s + 1))`` (:func:`with_low_pass`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Sequence

from design.control.values import MSMC, PID, PIDSMC, SMC, LowPass, TransferFunctionController
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError

__all__ = ["LinearController", "pid", "transfer_function", "with_low_pass", "sliding_mode_boundary_layer",
           "linear_controller"]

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
    >>> C = pid(2, 1, 0, n=100)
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
        Converted exactly (:func:`design.plant.polynomial.exact`).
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


def pid(kp: object, ki: object = 0, kd: object = 0, *, n: object, form: str = "parallel",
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
    :mod:`design.control.laws`, the sign of the model's high-frequency gain makes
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




def _fixed(value) -> None:
    free = value.free_gains()
    if free:
        raise VerifyError(f"controller.{free[0]}", "gains not given; synthesize them first")


def linear_controller(value: PID | SMC | MSMC | PIDSMC | TransferFunctionController, plant: IntervalPlant, *,
                      lpf: LowPass | None = None) -> LinearController:
    """The exact linear controller of a controller value, recomputed by the verifier.

    Parameters
    ----------
    value : PID, MSMC, PIDSMC or TransferFunctionController
        A :mod:`design.control.values` value with every gain fixed, read as
        data. For the sliding-mode types the law inside its boundary layer
        (:func:`sliding_mode_boundary_layer`); for relative degree ``r != 2``
        the PID surface is generalized as in
        :class:`design.control.values.PIDSMC`: ``σ = (s + ω)^(r−2)·(λ3 s² +
        λ1 s + λ2)`` with ``ω = λ1/λ3`` (1 if ``λ1 = 0``) unless given, exact;
        relative degree 1 is refused. Other fields (``d_max``, ``anti_windup``,
        …) do not affect the linear loop.
    plant : IntervalPlant
        Its box centre is the nominal model of the sliding-mode ``u_eq``
        (unless the value carries its own ``model``).
    lpf : LowPass, optional
        Low-pass filter on the control signal.

    Returns
    -------
    LinearController

    Raises
    ------
    VerifyError
        For a free gain (``gains not given``), or the plain SMC (field
        ``controller.phi``): the ``sign`` law has no boundary layer, so no
        linear loop.
    """
    if isinstance(value, SMC):
        raise VerifyError(
            "controller.phi",
            "the sign-switching law has no boundary layer, so there is no linear loop to certify; "
            "give phi (boundary layer) or use msmc",
        )
    if not isinstance(value, (PID, MSMC, PIDSMC, TransferFunctionController)):
        raise VerifyError("controller", f"must be a design controller value (PID, MSMC, PIDSMC, "
                                        f"TransferFunctionController), got {type(value).__name__}")
    _fixed(value)
    if isinstance(value, PID):
        C = pid(value.kp, value.ki, value.kd, n=value.n, form=value.form, ti=value.ti, td=value.td)
    elif isinstance(value, TransferFunctionController):
        C = LinearController(value.tf.num, value.tf.den, "tf", "C = num/den as given")
    else:
        model = value.model if value.model is not None else plant.nominal()
        kind = "pidsmc" if isinstance(value, PIDSMC) else "msmc"
        if isinstance(value, PIDSMC):
            surface, gain, layer, integral = _pid_surface(value, plant.relative_degree), value.k_sw, value.phi, True
        else:
            surface = Poly([1, *value.c], "controller.c")
            gain, layer, integral = value.k, value.width, False
        C = sliding_mode_boundary_layer(model.num, model.den, surface, integral=integral,
                                        gain=gain, layer=layer, kind=kind)
        if isinstance(value, MSMC):
            C = replace(C, description=C.description + f"; {value.switching} switching replaced by its "
                        "linearization at S = 0 (slope 1/width): the verdict is about that linearization (local)")
    if lpf is not None:
        if not isinstance(lpf, LowPass):
            raise VerifyError("controller.lpf_tau", f"must be a design LowPass or None, got {type(lpf).__name__}")
        C = with_low_pass(C, lpf.tau)
    return C


def _pid_surface(value: PIDSMC, r: int) -> Poly:
    """``σ(s)`` of the PID surface ``S = (σ/s)·e`` for relative degree ``r``."""
    if r < 2:
        raise VerifyError("controller.lambda3",
                          f"weights ė in the PID surface, which needs relative degree >= 2; the plant has {r}")
    l1, l2, l3 = value.lambda1, value.lambda2, value.lambda3
    omega = value.omega if value.omega is not None else (l1 / l3 if l1 > 0 else Fraction(1))
    sigma = Poly([l3, l1, l2])
    for _ in range(r - 2):
        sigma = sigma * Poly([1, omega])
    return sigma
