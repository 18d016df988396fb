"""Classical starting gains on the nominal plant.

:func:`classical_start` is the rule a control engineer would try first:

- **PID** — Ziegler–Nichols' ultimate-cycle rule (``Kp = 0.6 Ku``,
  ``Ki = 1.2 Ku/Tu``, ``Kd = 0.075 Ku Tu``) when the nominal plant's phase
  reaches −180° (``Ku = 1/|P(jω₁₈₀)|``, ``Tu = 2π/ω₁₈₀``); otherwise (phase
  above −180°, e.g. second order) an IMC/SIMC-style rule: ``Kp = 1/|P(0)|``,
  ``Ki = Kp/T`` with ``T`` the sum of the plant's time constants, ``Kd = Kp T/4``;
- **sliding surfaces** — pole placement: the surface polynomial
  ``(s + λ)^(r−1)`` with ``λ = 2·|a_0|^(1/n)`` (twice the geometric mean of the
  nominal poles' magnitudes), switching gain 1; the PID surface
  ``λ3 = 1, λ1 = 2λ, λ2 = λ²`` (a double root at ``−λ``).

Each value is clipped into its free gain's bounds; a free gain's own
``start`` wins. The other starts of a synthesis come from the screened
space-filling design of :mod:`design.synthesis.screening`.
"""

from __future__ import annotations

import math

import numpy as np

from design.control.linear import PID
from design.control.sliding import PIDSMC
from design.plant.transfer import TransferFunction

__all__ = ["classical_start"]


def _pid_rule(plant: TransferFunction) -> dict[str, float]:
    num = np.asarray(plant.num.to_float(), dtype=float)
    den = np.asarray(plant.den.to_float(), dtype=float)
    dc = np.polyval(num, 0) / np.polyval(den, 0) if np.polyval(den, 0) != 0 else float("inf")
    w = np.logspace(-3, 4, 4000)
    P = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    phase = np.unwrap(np.angle(P))
    phase -= 2 * math.pi * round(phase[0] / (2 * math.pi))
    below = np.nonzero(phase <= -math.pi)[0]
    if below.size and below[0] > 0 and math.isfinite(dc):
        k = int(below[0])
        w180 = float(np.interp(-math.pi, [phase[k], phase[k - 1]], [w[k], w[k - 1]]))
        ku = 1.0 / abs(np.polyval(num, 1j * w180) / np.polyval(den, 1j * w180))
        tu = 2 * math.pi / w180
        return {"kp": 0.6 * ku, "ki": 1.2 * ku / tu, "kd": 0.075 * ku * tu}
    poles = np.roots(den)
    T = float(sum(1.0 / abs(p) for p in poles if abs(p) > 1e-12)) or 1.0
    kp = 1.0 / abs(dc) if math.isfinite(dc) and dc != 0 else 1.0
    return {"kp": kp, "ki": kp / T, "kd": kp * T / 4}


def _lambda(plant: TransferFunction) -> float:
    den = np.asarray(plant.den.to_float(), dtype=float)
    n = len(den) - 1
    a0 = abs(den[-1] / den[0])
    return 2.0 * (a0 ** (1.0 / n) if a0 > 0 else 1.0)


def classical_start(controller, plant: TransferFunction, entries) -> np.ndarray:
    """The classical starting value of every decision entry (see the module docstring).

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
    plant : TransferFunction
        The nominal plant.
    entries : sequence of design.synthesis.laws_of.Entry

    Returns
    -------
    ndarray
        One value per entry, within its bounds.
    """
    if isinstance(controller, PID):
        rule = _pid_rule(plant)
        if controller.form == "ideal":
            rule = {"kp": rule["kp"], "ti": rule["kp"] / rule["ki"], "td": rule["kd"] / rule["kp"]}
        guess = {(k, None): v for k, v in rule.items()}
    elif isinstance(controller, PIDSMC):
        lam = _lambda(plant)
        guess = {("lambda1", None): 2 * lam, ("lambda2", None): lam * lam, ("lambda3", None): 1.0,
                 ("k_sw", None): 1.0}
    else:
        lam = _lambda(plant)
        r = len(controller.c) + 1
        # (s + λ)^(r−1) = s^(r−1) + c[0] s^(r−2) + …: c[i] = C(r−1, i+1) λ^(i+1)
        guess = {("c", i): math.comb(r - 1, i + 1) * lam ** (i + 1) for i in range(r - 1)}
        guess[("k", None)] = 1.0
    out = []
    for e in entries:
        if e.free.start is not None:
            out.append(float(e.free.start))
            continue
        v = guess.get((e.name, e.index), 1.0)
        out.append(min(max(v, float(e.free.lower)), float(e.free.upper)))
    return np.array(out)
