"""Robust performance of a controller's loop over the whole plant box: margins, stability radius, S and T bands.

Robust *stability* is the certificate's (:mod:`verify.certify`); this adds
how *well* the loop holds over the family, for the verification rows of
``dobsmc verify --json`` and ``results.json`` and for the report's
"Robustness margins" section:

* the worst case over the box of Ms, Mt, the gain, phase and disk margins
  (and, with a DOB, the peaks of the DOB loop's S_DOB and T_DOB), each with
  the plant and the frequency that attain it and a rigorous bound
  (:func:`verify.robust.margins.robust_margins`: the extremes lie on the
  generalized Kharitonov segments; between frequency points the bound is
  proven by interval enclosures, not assumed);
* the stability radius: the largest scaling ρ of the box about its centre
  for which the loop stays robustly stable, and the destabilizing plant
  (:func:`verify.robust.radius.stability_radius`, the zero-exclusion locus);
* display curves: |S| and |T| bands over the box with the nominal plant
  (:func:`verify.robust.margins.envelopes`), and the zero-exclusion
  distance ρ(ω) (the box scaling at which δ(jω)'s value set reaches 0;
  > 1 at every ω is robust stability of the declared box).

Everything is about the **continuous-time loop** (the loop the exact
certificate is about, :data:`LOOP`); the digital loop at the sample time is
not an interval family (the sampled plant's coefficients are not affine in
the plant's), so its margins are not computed here.

A loop that is not robustly stable over the box has no worst-case margins
(the loop fails at a plant of the box): its margins are null with that
reason, and its stability radius (< 1) says how far the box would have to
shrink.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from verify.robust.closed_loop import ClosedLoop

__all__ = ["LOOP", "MARGIN_KEYS", "Robustness", "loop_robustness", "frequency_grid",
           "margins_json", "curves_json"]

#: The loop every margin here is about.
LOOP = "continuous-time loop"

#: The keys of a verification row's ``margins`` object, in the report's column order.
MARGIN_KEYS = ("ms", "mt", "gain_margin", "phase_margin", "disk_margin", "stability_radius")

#: Frequencies of the display curves (log-spaced).
CURVE_POINTS = 96
#: Frequencies of the zero-exclusion curve (exact and cheap at each one; its dips are narrow).
ZERO_EXCLUSION_POINTS = 240


@dataclass(frozen=True, slots=True)
class Robustness:
    """The robust performance of one loop over the box (see the module docstring).

    Attributes
    ----------
    margins : verify.robust.margins.RobustMargins or None
        None when the loop is not robustly stable over the box (``reason`` says so).
    radius : verify.robust.radius.StabilityRadius
    envelope : verify.robust.margins.Envelope or None
        The display bands on :attr:`omega` (None with :attr:`margins`).
    omega : numpy.ndarray
        Display frequencies of the bands [rad/s].
    zero_exclusion_omega : numpy.ndarray
        Frequencies of ρ(ω) [rad/s]: denser, and through the radius's own frequency.
    zero_exclusion : numpy.ndarray
        ρ(ω) on :attr:`zero_exclusion_omega`.
    tolerance : float or None
        The box's relative half-width when every uncertain coefficient has the
        same one (``0.2`` for ±20 %), else None.
    reason : str
        Why :attr:`margins` is None; ``""`` otherwise.
    """

    margins: Any
    radius: Any
    envelope: Any
    omega: np.ndarray
    zero_exclusion_omega: np.ndarray
    zero_exclusion: np.ndarray
    tolerance: float | None
    reason: str = ""


def frequency_grid(loop: ClosedLoop, points: int = CURVE_POINTS) -> np.ndarray:
    """Display frequencies of a loop: log-spaced from 1/30 of its slowest nominal pole to 30 times its fastest.

    Parameters
    ----------
    loop : ClosedLoop
    points : int

    Returns
    -------
    numpy.ndarray
        [rad/s], increasing, rounded to whole decades at both ends.

    Examples
    --------
    >>> from design.plant.interval_plant import IntervalPlant
    >>> from verify.robust.closed_loop import closed_loop
    >>> from verify.robust.linear_controller import transfer_function
    >>> loop = closed_loop(IntervalPlant.from_nominal([1], [1, 1], 0.2), transfer_function([9], [1]))
    >>> w = frequency_grid(loop, 5)
    >>> float(w[0]), float(w[-1])
    (0.1, 1000.0)
    """
    nominal = loop.delta(loop.plant.num.centre(), loop.plant.den.centre())
    roots = np.abs(np.roots(nominal.to_float()))
    roots = roots[roots > 1e-9]
    lo, hi = (float(roots.min()), float(roots.max())) if roots.size else (1.0, 1.0)
    lo_dec = math.floor(math.log10(lo / 30))
    hi_dec = math.ceil(math.log10(hi * 30))
    return np.logspace(lo_dec, max(hi_dec, lo_dec + 1), points)


def loop_robustness(loop: ClosedLoop, *, certified: bool) -> Robustness:
    """The robust performance of one loop over its box.

    Parameters
    ----------
    loop : ClosedLoop
        The certificate's loop (:attr:`verify.certify.Certificate.loop`).
    certified : bool
        Whether the loop is certified robustly stable over the box; without it
        the margins are not computed (the box contains a plant whose loop
        fails, or it was not decided), only the stability radius.

    Returns
    -------
    Robustness
    """
    from verify.robust.margins import envelopes, robust_margins
    from verify.robust.radius import relative_tolerance, stability_radius, zero_exclusion

    omega = frequency_grid(loop)
    radius = stability_radius(loop)
    rho_omega = frequency_grid(loop, ZERO_EXCLUSION_POINTS)
    if 0 < radius.frequency < math.inf:  # the curve passes through its minimum: the radius the report marks
        rho_omega = np.unique(np.r_[rho_omega, radius.frequency])
    rho = zero_exclusion(loop, rho_omega)
    common = relative_tolerance(loop.plant)
    tolerance = None if common is None else float(common)
    if not certified:
        return Robustness(None, radius, None, omega, rho_omega, rho, tolerance,
                          "the loop is not certified robustly stable over the box: no worst case over it")
    return Robustness(robust_margins(loop), radius, envelopes(loop, omega), omega, rho_omega, rho, tolerance)


def _plant(num, den) -> dict:
    return {"num": [float(x) for x in num], "den": [float(x) for x in den]}


def _number(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _frequency(w: float) -> float | str | None:
    """[rad/s]; ``"inf"`` for a limit at infinite frequency, None when there is none (NaN)."""
    w = float(w)
    return None if math.isnan(w) else (w if math.isfinite(w) else "inf")


def _worst_json(w) -> dict:
    """One worst case (:class:`verify.robust.margins.WorstCase`) as the row's object."""
    return {"value": _number(w.value), "infinite": bool(w.value == math.inf), "bound": _number(w.bound),
            "bounded": bool(w.bounded),
            "plant": _plant(w.num, w.den) if len(w.den) else None, "segment": w.segment or None,
            "lam": _number(w.lam) if w.segment else None,
            "frequency": _frequency(w.frequency), "loop": LOOP, "reason": w.reason}


def _radius_json(rob: Robustness) -> dict:
    r = rob.radius
    out = {"value": _number(r.value), "lower": _number(r.lower), "upper": _number(r.upper),
           "certified_lower": bool(r.certified_lower), "plant": _plant(r.num, r.den) if len(r.den) else None,
           "frequency": _frequency(r.frequency), "loop": LOOP, "reason": r.reason}
    if rob.tolerance is not None:
        out["declared_tolerance"] = rob.tolerance
        out["tolerated"] = _number(rob.tolerance * float(r.value))
    return out


def margins_json(rob: Robustness) -> dict:
    """A verification row's ``margins`` object: the keys of :data:`MARGIN_KEYS`.

    Each is ``{"value", "bound", "plant": {"num", "den"}, "frequency", "loop", …}``:
    ``value`` the worst case over the box in absolute units (Ms, Mt and the
    gain margin as ratios, the phase margin in degrees, the disk margin α,
    the stability radius as the box scaling ρ, 1 the declared box), null when
    infinite (``"infinite": true``: no phase crossover, so no gain margin) or not
    computed (``reason``);
    ``frequency`` [rad/s], ``"inf"`` for a limit at infinite frequency.

    Parameters
    ----------
    rob : Robustness

    Returns
    -------
    dict
    """
    out = {}
    if rob.margins is None:
        for key in MARGIN_KEYS[:-1]:
            out[key] = {"value": None, "infinite": False, "bound": None, "bounded": False, "plant": None,
                        "segment": None, "lam": None,
                        "frequency": None, "loop": LOOP, "reason": rob.reason}
    else:
        for key in MARGIN_KEYS[:-1]:
            out[key] = _worst_json(getattr(rob.margins, key))
        for key in ("s_dob", "t_dob"):
            w = getattr(rob.margins, key)
            if w is not None:
                out[key] = _worst_json(w)
        out["method"] = rob.margins.method
    out["stability_radius"] = _radius_json(rob)
    return out


def _curve(values) -> list[float | None]:
    """Four significant digits (display data); an infinite value (ρ(ω) where the box does not move δ(jω)) as null."""
    return [float(f"{v:.4g}") if math.isfinite(v) else None for v in np.asarray(values, dtype=float)]


def curves_json(rob: Robustness) -> dict:
    """A verification row's ``frequency_response`` object: the display curves.

    ``{"loop", "omega", "zero_exclusion_omega", "zero_exclusion", "s", "t", "s_dob", "t_dob"}``, each
    band ``{"min", "max", "nominal"}`` of absolute magnitudes (null without
    margins, the DOB's null without a DOB).

    Parameters
    ----------
    rob : Robustness

    Returns
    -------
    dict
    """
    env = rob.envelope
    out: dict[str, Any] = {"loop": LOOP, "omega": _curve(rob.omega),
                           "zero_exclusion_omega": _curve(rob.zero_exclusion_omega),
                           "zero_exclusion": _curve(rob.zero_exclusion), "s": None, "t": None, "s_dob": None,
                           "t_dob": None}
    if env is None:
        return out
    out["s"] = {"min": _curve(env.s_min), "max": _curve(env.s_max), "nominal": _curve(env.s_nominal)}
    out["t"] = {"min": _curve(env.t_min), "max": _curve(env.t_max), "nominal": _curve(env.t_nominal)}
    if env.s_dob_min is not None:
        out["s_dob"] = {"min": _curve(env.s_dob_min), "max": _curve(env.s_dob_max)}
        out["t_dob"] = {"min": _curve(env.t_dob_min), "max": _curve(env.t_dob_max)}
    return out
