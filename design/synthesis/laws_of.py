"""The free gains as a decision vector, and the control law's parameters as functions of it.

:func:`decision_entries` lists the scalar free entries of a controller value
(a free gain, or a free entry of a sliding surface ``c``), with their bounds;
:func:`gain_values` maps a vector of those entries (numbers or CasADi
symbols) back to every gain of the controller; :func:`law_parameters` turns
the gains into the parameters of :func:`design.control.laws.pid_step` or
:func:`design.control.laws.sliding_coefficients` with the controller value's own
arithmetic (:func:`design.control.sliding.surface_terms`,
:func:`~design.control.sliding.pid_surface_terms`) — so the synthesized
law is the simulated one; :func:`exact_gains` rounds an optimum to exact
decimals inside the bounds.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Mapping, Sequence

from design.control.gains import FreeGain
from design.control.linear import PID
from design.control.sliding import MSMC, PIDSMC, SMC, pid_surface_terms, surface_terms

__all__ = ["Entry", "decision_entries", "gain_values", "pid_parallel", "law_parameters", "exact_gains",
           "is_sliding"]


@dataclass(frozen=True, slots=True)
class Entry:
    """One scalar decision variable: gain ``name`` (entry ``index`` of a surface), its free gain."""

    name: str
    index: int | None
    free: FreeGain

    @property
    def label(self) -> str:
        """``kp`` or ``c[1]``."""
        return self.name if self.index is None else f"{self.name}[{self.index}]"


def is_sliding(controller: object) -> bool:
    """Whether the controller is a sliding-mode law (SMC, M-SMC, PID-SMC)."""
    return isinstance(controller, (SMC, MSMC, PIDSMC))


def decision_entries(controller) -> tuple[Entry, ...]:
    """The scalar free entries of ``controller``, in :meth:`~design.control.gains.Gains.free_gains` order."""
    out = []
    for name in controller.free_gains():
        value = getattr(controller, name)
        if isinstance(value, FreeGain):
            out.append(Entry(name, None, value))
        else:
            out.extend(Entry(name, i, v) for i, v in enumerate(value) if isinstance(v, FreeGain))
    return tuple(out)


def gain_values(controller, entries: Sequence[Entry], x: Sequence[Any]) -> dict[str, Any]:
    """Every gain of ``controller``: the fixed ones as floats, the free ones from ``x``.

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
    entries : sequence of Entry
        :func:`decision_entries` of ``controller``.
    x : sequence
        One value (number or symbol) per entry.

    Returns
    -------
    dict
        Gain name to value; a surface ``c`` as a tuple.
    """
    given = {(e.name, e.index): v for e, v in zip(entries, x)}
    out = {}
    for name in controller.gain_names():
        value = getattr(controller, name)
        if isinstance(value, tuple):
            out[name] = tuple(given[(name, i)] if isinstance(v, FreeGain) else float(v) for i, v in enumerate(value))
        elif isinstance(value, FreeGain):
            out[name] = given[(name, None)]
        else:
            out[name] = float(value)
    return out


def pid_parallel(controller: PID, values: Mapping[str, Any]) -> tuple:
    """``(Kp, Ki, Kd)`` of a PID from gain values: as given, or ``Ki = Kp/Ti``, ``Kd = Kp·Td`` in ideal form."""
    kp = values["kp"]
    if controller.form == "parallel":
        return kp, values["ki"], values["kd"]
    return kp, kp / values["ti"], kp * values["td"]


def law_parameters(controller, values: Mapping[str, Any], r: int) -> tuple | dict:
    """The law's parameters from gain values (numbers or CasADi symbols).

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
        Its non-gain settings (``n``, ``u_max``, switching, width, …) are used as they are.
    values : mapping
        :func:`gain_values`.
    r : int
        The model's relative degree (sliding laws).

    Returns
    -------
    tuple or dict
        ``(kp, ki, kd, n, u_max, kt)`` for :func:`design.control.laws.pid_step` (as
        :meth:`design.control.linear.PID.law_params`), or the mapping of
        :func:`design.control.laws.sliding_coefficients` without ``b`` (as ``sliding_params``).
    """
    if isinstance(controller, PID):
        kp, ki, kd = pid_parallel(controller, values)
        if controller.kt is not None:
            kt = float(controller.kt)
        elif controller.free_gains():
            kt = ki / kp  # back-calculation default Ki/Kp (only read under back-calculation)
        else:
            kt = float(controller.back_calculation_gain)
        u_max = None if controller.u_max is None else float(controller.u_max)  # None: no limit, as the engine passes it
        return (kp, ki, kd, float(controller.n), u_max, kt)
    if isinstance(controller, PIDSMC):
        l1, l2, l3 = values["lambda1"], values["lambda2"], values["lambda3"]
        if controller.omega is not None:
            w = float(controller.omega)
        elif isinstance(l1, float):
            w = l1 / l3 if l1 > 0 else 1.0
        else:
            w = l1 / l3
        c, ki = pid_surface_terms(l1, l2, l3, w, r)
        k, width = values["k_sw"], float(controller.phi)
    else:
        c, ki = (surface_terms(values["c"], r) if r > 1 else (1.0,)), 0.0
        k = values["k"]
        width = float(controller.width) if isinstance(controller, MSMC) else 1.0
    return {"c": c, "ki": ki, "k": k, "width": width,
            "u_max": None if controller.u_max is None else float(controller.u_max),
            "kind": controller.switching}


def exact_gains(controller, entries: Sequence[Entry], x: Sequence[float], digits: int = 6) -> dict[str, object]:
    """The optimum ``x`` as exact decimals of ``digits`` significant digits, clipped into the bounds.

    Returns
    -------
    dict
        For :meth:`~design.control.gains.Gains.with_gains`: a surface ``c`` as a tuple
        with its fixed entries unchanged.
    """
    def decimal(v: float, free: FreeGain) -> Fraction:
        q = Fraction(f"{float(v):.{digits}g}") if v != 0 else Fraction(0)
        return min(max(q, free.lower), free.upper)

    given = {(e.name, e.index): decimal(v, e.free) for e, v in zip(entries, x)}
    out: dict[str, object] = {}
    for name in controller.free_gains():
        value = getattr(controller, name)
        if isinstance(value, tuple):
            out[name] = tuple(given[(name, i)] if isinstance(v, FreeGain) else v for i, v in enumerate(value))
        else:
            out[name] = given[(name, None)]
    return out
