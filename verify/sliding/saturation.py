"""Input limits on a sliding-mode controller: actuator saturation and a low-pass filter.

The reaching condition of :mod:`verify.sliding.reaching` is proved for the command
``u_c`` applied directly. This module decides whether that proof survives
the limits between the command and the plant.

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

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from verify.verdict import Verdict
from .values import EquivalentControl, SlidingSurface

__all__ = ["InputLimitDecision", "saturated_input_level", "command_bound", "input_limits", "number_text"]


@dataclass(frozen=True, slots=True)
class InputLimitDecision:
    """The reaching verdict after the input limits.

    Attributes
    ----------
    verdict : Verdict
    reason : str
    """

    verdict: Verdict
    reason: str


def saturated_input_level(alpha: Sequence[Fraction], beta: Fraction, surface: SlidingSurface,
                          output_bounds: Sequence[Fraction], error_bound: Fraction, d_max: Fraction,
                          eta: Fraction) -> Fraction:
    """``max L`` over the region at one plant: the input level the condition needs when saturated.

    ``L = d_max + (max|Δ_0| + η/c_{n−1})/β`` with ``Δ_0`` the drift of ``S``
    without input (coefficients ``α_j − c_{j−1}/c_{n−1}`` on ``y^(j)`` and
    ``c_I/c_{n−1}`` on ``e``).

    Parameters
    ----------
    alpha : sequence of Fraction
        The plant's normalized coefficients ``α_0 … α_{n−1}``.
    beta : Fraction
        ``b / a_n > 0``.
    surface : SlidingSurface
    output_bounds : sequence of Fraction
        ``Y_0 … Y_{n−1}``.
    error_bound : Fraction
        ``E`` (0 without an integral term).
    d_max, eta : Fraction

    Returns
    -------
    Fraction
    """
    c = surface.derivative_coeffs[::-1]
    lead = c[-1]
    n = len(alpha)
    drift = sum(abs(alpha[j] - (c[j - 1] / lead if j >= 1 else 0)) * output_bounds[j] for j in range(n))
    drift += abs(surface.integral / lead) * error_bound
    return d_max + (drift + eta / lead) / beta


def command_bound(ueq: EquivalentControl, output_bounds: Sequence[Fraction], error_bound: Fraction,
                  switching_gain: Fraction) -> Fraction:
    """``max |u_c| = Σ|g_i|Y_i + |g_E|E + K`` over the region (``u_eq`` is linear in the state).

    Parameters
    ----------
    ueq : EquivalentControl
    output_bounds : sequence of Fraction
    error_bound : Fraction
    switching_gain : Fraction

    Returns
    -------
    Fraction
    """
    return (sum(abs(g) * y for g, y in zip(ueq.output_gains, output_bounds)) + abs(ueq.error_gain) * error_bound
            + switching_gain)


def input_limits(verdict: Verdict, reason: str, *, command_bound: Fraction, saturated_need: Fraction,
                 u_max: Fraction | None, lpf_tau: Fraction | None) -> InputLimitDecision:
    """The verdict of the unsaturated proof after a low-pass filter and an actuator limit.

    Parameters
    ----------
    verdict, reason
        Of the reaching condition for the command applied directly.
    command_bound : Fraction
        From :func:`command_bound`.
    saturated_need : Fraction
        The maximum of :func:`saturated_input_level` over the box vertices.
    u_max : Fraction or None
        The actuator limit, ``> 0``.
    lpf_tau : Fraction or None
        The low-pass filter's time constant, ``> 0``.

    Returns
    -------
    InputLimitDecision
        Certified only when the filter is absent and the limit provably
        never acts or itself suffices (module docstring).
    """
    tau, u_limit = lpf_tau, u_max
    if verdict is Verdict.CERTIFIED and tau is not None:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            f"not certified: the low-pass filter on the control signal (lpf_tau = {number_text(tau)}) delays the "
            "switching command; the reaching condition is proved only for u applied directly"
        )
    if verdict is Verdict.CERTIFIED and u_limit is not None:
        if command_bound <= u_limit:
            reason += (f"; the actuator limit u_max = {number_text(u_limit)} never acts: |u| <= "
                       f"{float(command_bound):.6g} over the region")
        elif u_limit >= saturated_need:
            reason += (f"; with the actuator limit u_max = {number_text(u_limit)} the saturated command still "
                       f"reaches: u_max >= {float(saturated_need):.6g}, the input level the condition needs")
        else:
            verdict, reason = Verdict.NOT_CERTIFIED, (
                f"not certified: the actuator limit u_max = {number_text(u_limit)} can saturate the command "
                f"(|u| up to {float(command_bound):.6g} over the region) and is below "
                f"{float(saturated_need):.6g}, the input level the reaching condition needs when saturated"
            )
    return InputLimitDecision(verdict, reason)


def number_text(x: Fraction) -> str:
    """A number for a reason string (``%g``)."""
    return f"{float(x):g}"
