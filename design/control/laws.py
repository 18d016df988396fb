"""Control laws, written once over an array namespace (numpy or CasADi).

Each law is one sample of the digital controller: it takes the measurements
at ``t_k`` and the controller's own discrete state, and returns the command
held over ``[t_k, t_k + h)`` and the next state. The functions are pure and
use only the operations of a :class:`Namespace`, so the batch simulator
evaluates them on numpy arrays (one element per run) and gain synthesis
evaluates *the same functions* on CasADi ``SX``/``MX``/``DM`` — the loop that
is optimized is the loop that is simulated. How a batch is laid out, padded
or grouped is the engine's business (:mod:`design.simulation.simulate`), not the laws'.

The laws:

- :func:`pid_step` — parallel PID with filtered derivative, actuator limit
  and anti-windup;
- :func:`sliding_step` — SMC, M-SMC and PID-surface SMC: surface
  (:func:`sliding_surface`), equivalent control (:func:`equivalent_control`),
  switching function (:func:`switching`), limit (:func:`saturate`); its
  per-run constants are :func:`sliding_coefficients`;
- :func:`lowpass_step` — the low-pass filter ``1/(τ s + 1)`` on the held
  command, sampled exactly;
- :func:`linear_step` — the exact sampled map ``x_{k+1} = Φ x_k + Γ w_k`` of
  the analog linear part (plant, low-pass filter and the analog DOB
  ``d̂ = Q/Pn·y − Q·u``, discretized together by
  :func:`design.simulation.discretize.discretize`).

Measurements (see :mod:`design.simulation.simulate`):

- ``e = r − y_m`` with the *measured* (possibly noisy) output ``y_m``;
- for the sliding laws, the derivatives ``e^(i) = −y^(i) = −C A^i x``,
  ``1 <= i < r``, taken from the plant state (an ideal state measurement,
  exact because ``C A^(i−1) B = 0`` for ``i < r``), and the drift of ``y^(r)``
  as predicted by the controller's *model* (``C_m A_m^r x_m``; the model state
  ``x_m`` is the plant state mapped so that the model's first ``n`` output
  derivatives equal the plant's);
- the reference is a constant step, so its derivatives are 0.

The PID's derivative comes from its own filtered differentiator
(``Kd·N·s/(s + N)``, backward Euler), not from the plant state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

__all__ = ["Namespace", "NUMPY", "casadi_namespace", "SWITCHING_KINDS", "switching", "saturate",
           "pid_step", "SlidingCoefficients", "sliding_coefficients", "sliding_surface",
           "equivalent_control", "sliding_step", "lowpass_step", "linear_step"]

#: The switching functions a sliding law may use.
SWITCHING_KINDS = ("sign", "sigmoid", "tanh", "sat")


@dataclass(frozen=True, slots=True)
class Namespace:
    """The elementwise operations a control law may use (and a matrix product)."""

    name: str
    sign: Callable[[Any], Any]
    tanh: Callable[[Any], Any]
    abs: Callable[[Any], Any]
    minimum: Callable[[Any, Any], Any]
    maximum: Callable[[Any, Any], Any]
    where: Callable[[Any, Any, Any], Any]
    logical_and: Callable[[Any, Any], Any]
    logical_or: Callable[[Any, Any], Any]
    exp: Callable[[Any], Any]
    matmul: Callable[[Any, Any], Any]


#: numpy operations (arrays over the batch).
NUMPY = Namespace("numpy", np.sign, np.tanh, np.abs, np.minimum, np.maximum, np.where,
                  np.logical_and, np.logical_or, np.exp, np.matmul)


def casadi_namespace() -> Namespace:
    """CasADi operations (``SX``, ``MX`` or ``DM``); imports casadi lazily.

    Returns
    -------
    Namespace
        ``sign``, ``tanh``, ``fabs``, ``fmin``, ``fmax``, ``if_else``,
        ``logic_and``, ``logic_or``, ``exp`` and ``mtimes``.
    """
    import casadi as ca

    return Namespace("casadi", ca.sign, ca.tanh, ca.fabs, ca.fmin, ca.fmax,
                     lambda c, a, b: ca.if_else(c, a, b), ca.logic_and, ca.logic_or, ca.exp, ca.mtimes)


def switching(xp: Namespace, kind: str, s, width):
    """The switching function ``σ(S)``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    kind : {"sign", "sigmoid", "tanh", "sat"}
        ``sign``: ``sign(S)``; ``sigmoid``: ``S/(|S| + ε)`` with ``ε = width``;
        ``tanh``: ``tanh(S/φ)``; ``sat``: ``clip(S/φ, −1, 1)`` with ``φ = width``.
        A Python string (static).
    s : array or symbol
        The sliding variable ``S``.
    width : array or symbol
        ``ε`` or ``φ`` (> 0; unused by ``sign``).

    Returns
    -------
    array or symbol
        ``σ(S)``, in ``[−1, 1]``.
    """
    if kind == "sign":
        return xp.sign(s)
    if kind == "sigmoid":
        return s / (xp.abs(s) + width)
    if kind == "tanh":
        return xp.tanh(s / width)
    if kind == "sat":
        return xp.minimum(xp.maximum(s / width, -1.0), 1.0)
    raise ValueError(f"switching: must be one of {SWITCHING_KINDS}, got {kind!r}")


def saturate(xp: Namespace, u, u_max):
    """The actuator limit ``clip(u, −u_max, u_max)``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    u : array or symbol
        The unlimited command.
    u_max : array, symbol or None
        The limit (> 0, ``inf`` allowed); ``None``: no limit, ``u`` is returned.

    Returns
    -------
    array or symbol
    """
    if u_max is None:
        return u
    return xp.minimum(xp.maximum(u, -u_max), u_max)


def pid_step(xp: Namespace, e, state: Sequence[Any], params: Sequence[Any], h: float, anti_windup: str = "clamping"):
    """One sample of the parallel PID ``Kp + Ki/s + Kd·N·s/(s + N)`` with actuator limit.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    e : array or symbol
        Error ``r − y_m`` at this sample.
    state : (integral, derivative, e_previous)
        ``integral`` is the integral term in units of u (``Ki ∫e``),
        ``derivative`` the filtered derivative term at the previous sample,
        ``e_previous`` the previous error (0 before the first sample, so the
        reference step at ``t = 0`` is seen by the derivative, as in the
        continuous loop).
    params : (kp, ki, kd, n, u_max, kt)
        Gains, derivative-filter bandwidth ``N`` [rad/s], actuator limit
        (``inf`` or ``None`` for none) and back-calculation gain ``kt`` [1/s].
    h : float
        Sample time [s].
    anti_windup : {"clamping", "back_calculation", "none"}
        Clamping (conditional integration: the integral is frozen while the
        output is saturated and the error drives it further into saturation)
        or back-calculation (``Ki e + kt (u − u_unsat)`` is integrated).

    Returns
    -------
    u, next_state
        The saturated command and ``(integral, derivative, e)``.

    Notes
    -----
    Integral: forward Euler, ``I_{k+1} = I_k + h·Ki·e_k``. Derivative:
    backward Euler, ``D_k = (D_{k−1} + Kd·N·(e_k − e_{k−1}))/(1 + N h)``,
    stable for every ``N h``.
    """
    integral, derivative, e_prev = state
    kp, ki, kd, n, u_max, kt = params
    d_now = (derivative + kd * n * (e - e_prev)) / (1.0 + n * h)
    u_unsat = kp * e + integral + d_now
    if u_max is None:  # no actuator limit: nothing to wind up
        return u_unsat, (integral + h * ki * e, d_now, e)
    u = saturate(xp, u_unsat, u_max)
    if anti_windup == "clamping":
        pushing = xp.logical_or(xp.logical_and(u_unsat > u_max, e > 0), xp.logical_and(u_unsat < -u_max, e < 0))
        integral_next = integral + xp.where(pushing, 0.0 * e, h * ki * e)
    elif anti_windup == "back_calculation":
        integral_next = integral + h * (ki * e + kt * (u - u_unsat))
    elif anti_windup == "none":
        integral_next = integral + h * ki * e
    else:
        raise ValueError(f"anti_windup: must be clamping, back_calculation or none, got {anti_windup!r}")
    return u, (integral_next, d_now, e)


@dataclass(frozen=True, slots=True)
class SlidingCoefficients:
    """The per-run constants of :func:`sliding_step` (see :func:`sliding_coefficients`).

    Parameters
    ----------
    c : tuple of arrays or symbols
        Surface coefficients of ``e, ė, …, e^(r−1)``.
    ki : array or symbol
        Weight ``λ_I`` of ``∫e``.
    gain_e : array or symbol
        ``1/(c_{r−1} b)``.
    gain_drift : array or symbol
        ``1/b``.
    k_signed : array or symbol
        ``K·sgn(b)``.
    width : array or symbol
        ε or φ of the switching function.
    u_max : array, symbol or None
        Actuator limit; ``None`` for none.
    """

    c: tuple
    ki: Any
    gain_e: Any
    gain_drift: Any
    k_signed: Any
    width: Any
    u_max: Any


def sliding_coefficients(xp: Namespace, params: Mapping[str, Any], r: int) -> SlidingCoefficients:
    """The constants of a sliding law on a surface in ``e, …, e^(r−1)``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    params : mapping
        ``c``: surface coefficients of ``e, ė, …, e^(r−1)`` (entries beyond
        ``r`` are ignored); ``lead``: the leading one, ``c_{r−1} != 0``
        (default ``c[r−1]``; give it when the trailing entries are zero
        padding); ``ki``: weight ``λ_I`` of ``∫e``; ``k``: switching gain
        >= 0; ``b``: the model's high-frequency gain ``C_m A_m^(r−1) B_m``;
        ``width``: ε or φ; ``u_max``: actuator limit (``None`` for none).
        Other keys are ignored.
    r : int
        Number of surface terms, the model's relative degree.

    Returns
    -------
    SlidingCoefficients
    """
    c = tuple(params["c"])[:r]
    lead = params["lead"] if "lead" in params else c[r - 1]
    b = params["b"]
    return SlidingCoefficients(c, params["ki"], 1.0 / (lead * b), 1.0 / b, params["k"] * xp.sign(b),
                               params["width"], params["u_max"])


def sliding_surface(e_derivs: Sequence[Any], integral, c: Sequence[Any], ki):
    """The surface ``S = λ_I ∫e + Σ_i c_i e^(i)``.

    Parameters
    ----------
    e_derivs : sequence of arrays or symbols
        ``e, ė, …, e^(r−1)``.
    integral : array or symbol
        ``∫e`` up to this sample.
    c : sequence
        ``c_0, …, c_{r−1}``.
    ki : array or symbol
        ``λ_I``.

    Returns
    -------
    array or symbol
    """
    s = ki * integral
    for i in range(len(e_derivs)):
        s = s + c[i] * e_derivs[i]
    return s


def equivalent_control(e_derivs: Sequence[Any], drift, coef: SlidingCoefficients):
    """``u_eq = (λ_I e + Σ_{i<r−1} c_i e^(i+1)) / (c_{r−1} b) − drift / b`` (``Ṡ = 0``).

    Parameters
    ----------
    e_derivs : sequence of arrays or symbols
        ``e, ė, …, e^(r−1)``.
    drift : array or symbol
        ``C_m A_m^r x_m``, the part of ``y^(r)`` that does not depend on u.
    coef : SlidingCoefficients
        The law's constants.

    Returns
    -------
    array or symbol
    """
    c = coef.c
    num = coef.ki * e_derivs[0]
    for i in range(len(e_derivs) - 1):
        num = num + c[i] * e_derivs[i + 1]
    return num * coef.gain_e - drift * coef.gain_drift


def sliding_step(xp: Namespace, e_derivs: Sequence[Any], drift, integral, params, h: float, kind):
    """One sample of ``u = u_eq + K·sgn(b)·σ(S)`` on the surface ``S = λ_I ∫e + Σ c_i e^(i)``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    e_derivs : sequence of arrays or symbols
        ``e, ė, …, e^(r−1)`` at this sample (``r`` the model's relative
        degree).
    drift : array or symbol
        ``C_m A_m^r x_m``, the part of ``y^(r)`` that does not depend on u.
    integral : array or symbol
        ``∫e`` up to this sample (forward Euler).
    params : mapping or SlidingCoefficients
        The law's parameters as for :func:`sliding_coefficients`, or its
        constants already computed by it (an engine computes them once per
        run, not per sample).
    h : float
        Sample time [s].
    kind : {"sign", "sigmoid", "tanh", "sat"} or callable
        The switching function (see :func:`switching`), or a callable
        ``kind(xp, s, width) -> σ`` with the same meaning.

    Returns
    -------
    u, s, integral_next

    Notes
    -----
    With constant reference ``e^(r) = −(drift + b u)``, so
    ``Ṡ = λ_I e + Σ_{i<r−1} c_i e^(i+1) − c_{r−1} (drift + b u)`` and ``Ṡ = 0`` gives

    ``u_eq = (λ_I e + Σ_{i<r−1} c_i e^(i+1) − c_{r−1}·drift) / (c_{r−1} b)``;

    for ``88.76/(s² + 24 s + 53.25)`` and ``S = C e + ė`` this is the paper's
    ``u_eq = (53.25 w + ẇ (24 − C))/88.76`` (§IX). With ``u = u_eq + K sgn(b) σ``,
    ``Ṡ = −c_{r−1} |b| K σ(S)``, so S is driven to 0 when ``c_{r−1} > 0``.
    """
    coef = params if isinstance(params, SlidingCoefficients) else sliding_coefficients(xp, params, len(e_derivs))
    s = sliding_surface(e_derivs, integral, coef.c, coef.ki)
    u_eq = equivalent_control(e_derivs, drift, coef)
    sigma = switching(xp, kind, s, coef.width) if isinstance(kind, str) else kind(xp, s, coef.width)
    u = saturate(xp, u_eq + coef.k_signed * sigma, coef.u_max)
    # conditional integration of the surface integral under saturation is not
    # needed for stability of S (u_eq is recomputed every sample); plain Euler.
    return u, s, integral + h * e_derivs[0]


def lowpass_step(xp: Namespace, x, u, tau, h: float):
    """One sample of the low-pass filter ``1/(τ s + 1)`` driven by the held command.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    x : array or symbol
        The filter's output (its state) at ``t_k``.
    u : array or symbol
        The command held over ``[t_k, t_k + h)``.
    tau : array or symbol
        Time constant ``τ`` [s], > 0.
    h : float
        Sample time [s].

    Returns
    -------
    y, x_next
        The output at ``t_k`` (``x``) and at ``t_{k+1}``:
        ``e^(−h/τ) x + (1 − e^(−h/τ)) u``, exact for a held input — the
        filter's rows of the simulator's discretization.
    """
    a = xp.exp(-h / tau)
    return x, a * x + (1.0 - a) * u


def linear_step(xp: Namespace, phi, gamma, x, w):
    """One sample of a discretized linear system, ``x_{k+1} = Φ x_k + Γ w_k``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    phi : matrix
        ``Φ = e^(A h)`` (n × n).
    gamma : matrix
        ``Γ`` (n × m): the held inputs' (and first-order-hold slopes')
        responses over one sample.
    x : vector
        State at ``t_k`` (n).
    w : vector
        Inputs over ``[t_k, t_{k+1})`` (m).

    Returns
    -------
    vector
        The state at ``t_{k+1}``. The batch simulator applies the same map to
        every run at once, as one product per structure.
    """
    return xp.matmul(phi, x) + xp.matmul(gamma, w)
