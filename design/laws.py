"""Control laws, written once over an array namespace (numpy or CasADi).

Each law is one sample of the digital controller: it takes the measurements
at ``t_k`` and the controller's own discrete state, and returns the command
held over ``[t_k, t_k + h)`` and the next state. The functions use only the
operations of a :class:`Namespace`, so the batch simulator evaluates them on
numpy arrays (one element per run) and gain synthesis evaluates *the same
function* on CasADi ``SX``/``MX``/``DM`` — the loop that is optimized is the
loop that is simulated.

Measurements (see :mod:`design.simulate`):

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
from typing import Any, Callable, Sequence

import numpy as np

__all__ = ["Namespace", "NUMPY", "casadi_namespace", "switching", "pid_step", "sliding_step", "SWITCHING_KINDS"]

#: The switching functions a sliding law may use.
SWITCHING_KINDS = ("sign", "sigmoid", "tanh", "sat")


@dataclass(frozen=True, slots=True)
class Namespace:
    """The elementwise operations a control law may use."""

    name: str
    sign: Callable[[Any], Any]
    tanh: Callable[[Any], Any]
    abs: Callable[[Any], Any]
    minimum: Callable[[Any, Any], Any]
    maximum: Callable[[Any, Any], Any]
    where: Callable[[Any, Any, Any], Any]
    logical_and: Callable[[Any, Any], Any]
    logical_or: Callable[[Any, Any], Any]


#: numpy operations (arrays over the batch).
NUMPY = Namespace("numpy", np.sign, np.tanh, np.abs, np.minimum, np.maximum, np.where,
                  np.logical_and, np.logical_or)


def casadi_namespace() -> Namespace:
    """CasADi operations (``SX``, ``MX`` or ``DM``); imports casadi lazily."""
    import casadi as ca

    return Namespace("casadi", ca.sign, ca.tanh, ca.fabs, ca.fmin, ca.fmax,
                     lambda c, a, b: ca.if_else(c, a, b), ca.logic_and, ca.logic_or)


def switching(xp: Namespace, kind: str, s, width):
    """The switching function ``σ(S)``.

    ``sign``: ``sign(S)``; ``sigmoid``: ``S/(|S| + ε)`` with ``ε = width``;
    ``tanh``: ``tanh(S/φ)``; ``sat``: ``clip(S/φ, −1, 1)`` with ``φ = width``.
    ``kind`` is a Python string (static), ``width`` an array or symbol.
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


def _saturate(xp: Namespace, u, u_max):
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
    u = _saturate(xp, u_unsat, u_max)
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


def sliding_step(xp: Namespace, e_derivs: Sequence[Any], drift, integral, params: dict, h: float, kind: str):
    """One sample of ``u = u_eq + K·sgn(b)·σ(S)`` on the surface ``S = λ_I ∫e + Σ c_i e^(i)``.

    Parameters
    ----------
    xp : Namespace
        :data:`NUMPY` or :func:`casadi_namespace`.
    e_derivs : sequence of arrays
        ``e, ė, …, e^(r−1)`` at this sample (``r`` the model's relative
        degree). A batch mixing relative degrees may pass more entries, zero
        beyond each run's ``r − 1``, with ``c`` zero there too.
    drift : array
        ``C_m A_m^r x_m``, the part of ``y^(r)`` that does not depend on u.
    integral : array
        ``∫e`` up to this sample (forward Euler).
    params : dict
        ``c``: surface coefficients of ``e, ė, …, e^(r−1)``; ``lead``: the
        leading one, ``c_{r−1} != 0`` (default ``c[-1]``); ``ki``: weight ``λ_I`` of ``∫e``;
        ``k``: switching gain >= 0; ``b``: the model's high-frequency gain
        ``C_m A_m^(r−1) B_m``; ``width``: ε or φ; ``u_max``.
    h : float
        Sample time [s].
    kind : {"sign", "sigmoid", "tanh", "sat", "mixed"}
        The switching function (see :func:`switching`). ``"mixed"`` (numpy
        only) takes ``params["kinds"]``, a tuple of ``(kind, flat_index,
        width)``: each switching function applies to the elements at its
        flat indices, with their widths.

    Returns
    -------
    u, s, integral_next

    Notes
    -----
    Optional precomputed ``params`` (the numpy engine passes them to save
    operations; they must equal what they replace): ``inv_lead_b`` =
    ``1/(c_{r−1} b)``, ``inv_b`` = ``1/b``, ``k_sign_b`` = ``K·sgn(b)``;
    ``u_max = None`` means no limit.

    With constant reference ``e^(r) = −(drift + b u)``, so
    ``Ṡ = λ_I e + Σ_{i<r−1} c_i e^(i+1) − c_{r−1} (drift + b u)`` and ``Ṡ = 0`` gives

    ``u_eq = (λ_I e + Σ_{i<r−1} c_i e^(i+1) − c_{r−1}·drift) / (c_{r−1} b)``;

    for ``88.76/(s² + 24 s + 53.25)`` and ``S = C e + ė`` this is the paper's
    ``u_eq = (53.25 w + ẇ (24 − C))/88.76`` (§IX). With ``u = u_eq + K sgn(b) σ``,
    ``Ṡ = −c_{r−1} |b| K σ(S)``, so S is driven to 0 when ``c_{r−1} > 0``.
    """
    c = params["c"]
    r = len(e_derivs)
    ki, b, width, u_max = params["ki"], params["b"], params["width"], params["u_max"]
    inv_lead_b = params["inv_lead_b"] if "inv_lead_b" in params else 1.0 / (params.get("lead", c[r - 1]) * b)
    inv_b = params["inv_b"] if "inv_b" in params else 1.0 / b
    k_sign_b = params["k_sign_b"] if "k_sign_b" in params else params["k"] * xp.sign(b)
    s = ki * integral
    for i in range(r):
        s = s + c[i] * e_derivs[i]
    num = ki * e_derivs[0]
    for i in range(r - 1):
        num = num + c[i] * e_derivs[i + 1]
    u_eq = num * inv_lead_b - drift * inv_b
    if kind == "mixed":  # numpy only: each switching function on its own elements
        sigma = np.empty(np.shape(s))
        flat_s = np.ascontiguousarray(s).reshape(-1)
        flat_sigma = sigma.reshape(-1)
        for name, idx, w in params["kinds"]:
            flat_sigma[idx] = switching(xp, name, flat_s[idx], w)
    else:
        sigma = switching(xp, kind, s, width)
    u = u_eq + k_sign_b * sigma
    if u_max is not None:
        u = _saturate(xp, u, u_max)
    # conditional integration of the surface integral under saturation is not
    # needed for stability of S (u_eq is recomputed every sample); plain Euler.
    return u, s, integral + h * e_derivs[0]
