"""Closed-loop characteristic polynomials in the form ``δ = F1·D + F2·N``.

For a plant ``P = N/D`` inside an interval family and a *fixed* controller,
the closed-loop characteristic polynomial is affine in the plant's
coefficients: ``δ = F1·D + F2·N``. The generalized Kharitonov theorem
(Chapellat & Bhattacharyya, 1989) certifies the whole family from the 32
segment polynomials built from F1 and F2, so these two polynomials are what
the verifier needs.

The loops, all with unity negative feedback ``e = r − y`` and the
disturbance at the plant input:

``"controller"``
    ``C = Nc/Dc`` alone: ``δ = Dc·D + Nc·N``.
``"controller+lpf"``
    a low-pass filter ``1/(τs + 1)`` on the control signal, i.e. ``C/(τs+1)``:
    ``δ = (τs + 1)·Dc·D + Nc·N``.
``"dob+controller"``
    the DOB of Fig. 2 with ``Pn = Nn/Dn``, ``Q = NQ/DQ``:
    ``δ = D·Nn·Dc·(DQ − NQ) + N·(Dn·NQ·Dc + Nc·Nn·DQ)`` (DESIGN.md).
``"dob+controller+lpf"``
    the same with the filter on the outer controller's output, ``Dc → (τs+1)·Dc``.

Each δ is *derived* from the block diagram: the loop equations of
:mod:`design.symbolic.loops` are solved with generic polynomials N, D, Nn, …
as independent symbols, and δ is the denominator of the reduced closed-loop
transfer function (no accidental cancellation is possible with generic
symbols); F1 = ∂δ/∂D and F2 = ∂δ/∂N. The DOB's own factors — Nn (Pn⁻¹ is
realized through ``Q/Pn``, so Pn must be minimum phase) and DQ — are not part
of δ: they are fixed and stable by construction, and are checked by the study
loader, not by the family certificate.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import sympy as sp

from design.errors import DesignError
from design.plant.polynomial import Poly, exact
from design.plant.transfer import TransferFunction
from ._common import poly_expr, s, to_poly
from .loops import SYMBOLS, solve_block_diagram
from .qfilter import QFilter

__all__ = [
    "POLY_SYMBOLS", "LOOP_KINDS", "CharacteristicPolynomial", "generic_characteristic",
    "design_formula", "characteristic_polynomial", "pid_transfer",
]

#: Generic polynomial symbols of the blocks.
POLY_SYMBOLS = {name: sp.Symbol(name) for name in ("N", "D", "N_n", "D_n", "N_Q", "D_Q", "N_c", "D_c", "L")}

#: The supported loops.
LOOP_KINDS = ("controller", "controller+lpf", "dob+controller", "dob+controller+lpf")


@lru_cache(maxsize=None)
def generic_characteristic(kind: str) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``(δ, F1, F2)`` in the generic polynomial symbols, derived from the block diagram.

    ``L`` stands for the low-pass filter's denominator ``τs + 1``.

    Parameters
    ----------
    kind : str
        One of :data:`LOOP_KINDS`.

    Examples
    --------
    >>> generic_characteristic("controller+lpf")
    (D*D_c*L + N*N_c, D_c*L, N_c)
    """
    if kind not in LOOP_KINDS:
        raise DesignError("loop", f"unknown loop {kind!r}; allowed: {', '.join(LOOP_KINDS)}")
    g = POLY_SYMBOLS
    with_dob = kind.startswith("dob")
    lpf = kind.endswith("lpf")
    subs = {
        SYMBOLS["P"]: g["N"] / g["D"],
        SYMBOLS["C"]: g["N_c"] / (g["D_c"] * (g["L"] if lpf else 1)),
    }
    if with_dob:
        subs[SYMBOLS["P_n"]] = g["N_n"] / g["D_n"]
        subs[SYMBOLS["Q"]] = g["N_Q"] / g["D_Q"]
    generic = solve_block_diagram(with_dob, True)
    # every closed-loop transfer function has δ as denominator; take the lcm to be safe
    delta = sp.Integer(1)
    for key in ("y/r", "y/d", "y/sigma", "u/r", "u/d", "u/sigma"):
        _, den = sp.fraction(sp.cancel(sp.together(generic[key].subs(subs))))
        delta = sp.lcm(delta, den)
    delta = sp.expand(delta)
    # normalize the sign: the term D·Dc (·L·Nn·DQ) of the open loop has coefficient +1
    probe = {v: (0 if k in ("N", "N_Q") else 1) for k, v in g.items()}
    if delta.subs(probe) < 0:
        delta = -delta
    F1 = sp.factor(sp.diff(delta, g["D"]))
    F2 = sp.factor(sp.diff(delta, g["N"]))
    if sp.expand(F1 * g["D"] + F2 * g["N"] - delta) != 0:  # pragma: no cover - mathematical invariant
        raise DesignError("loop", f"δ of {kind!r} is not affine in (N, D)")
    return sp.factor(delta), F1, F2


def design_formula() -> sp.Expr:
    """DESIGN.md's ``δ = D·Nn·Dc·(DQ − NQ) + N·(Dn·NQ·Dc + Nc·Nn·DQ)`` in the generic symbols."""
    g = POLY_SYMBOLS
    return g["D"] * g["N_n"] * g["D_c"] * (g["D_Q"] - g["N_Q"]) + g["N"] * (
        g["D_n"] * g["N_Q"] * g["D_c"] + g["N_c"] * g["N_n"] * g["D_Q"]
    )


@dataclass(frozen=True, slots=True)
class CharacteristicPolynomial:
    """``δ = F1·D + F2·N`` for one loop with fixed controller (and DOB).

    Attributes
    ----------
    kind : str
        One of :data:`LOOP_KINDS`.
    F1, F2 : Poly
        Exact, descending powers of s.
    generic : sympy.Expr
        δ in the generic block symbols, as derived.
    """

    kind: str
    F1: Poly
    F2: Poly
    generic: sp.Expr

    def delta(self, num: Poly | TransferFunction, den: Poly | None = None) -> Poly:
        """``F1·D + F2·N`` for one plant (``delta(P)`` or ``delta(N, D)``)."""
        if isinstance(num, TransferFunction):
            num, den = num.num, num.den
        if den is None:
            raise DesignError("den", "give a TransferFunction or both num and den")
        return self.F1 * den + self.F2 * num


def _poly_of(value: object, field: str) -> Poly:
    if isinstance(value, Poly):
        return value
    return Poly(value, field)


@lru_cache(maxsize=512)
def _characteristic_cached(kind: str, values: tuple) -> CharacteristicPolynomial:
    delta, F1, F2 = generic_characteristic(kind)
    subs = {POLY_SYMBOLS[name]: poly_expr(coeffs) for name, coeffs in values}
    return CharacteristicPolynomial(
        kind, to_poly(F1.subs(subs), f"{kind}.F1"), to_poly(F2.subs(subs), f"{kind}.F2"), delta
    )


def characteristic_polynomial(
    controller: TransferFunction,
    *,
    nominal: TransferFunction | None = None,
    q: QFilter | TransferFunction | None = None,
    lpf_tau: object = None,
) -> CharacteristicPolynomial:
    """F1 and F2 of the loop formed by ``controller`` (and a DOB if ``nominal`` and ``q`` are given).

    Parameters
    ----------
    controller : TransferFunction
        ``C = Nc/Dc`` (may be improper, e.g. an unfiltered PID).
    nominal, q : TransferFunction / QFilter, optional
        The DOB's nominal model Pn and Q-filter; both or neither. A
        :class:`QFilter` enters through its exact rational ``tf`` (irrational
        Butterworth coefficients rounded to doubles first, as the verifier
        does), so F1 and F2 are exact polynomials.
    lpf_tau : number, optional
        Time constant ``τ > 0`` [s] of a low-pass filter ``1/(τs+1)`` on the
        (outer) control signal.

    Returns
    -------
    CharacteristicPolynomial

    Examples
    --------
    >>> cp = characteristic_polynomial(TransferFunction([1, 2, 3], [1, 0]))
    >>> cp.F1, cp.F2
    (Poly([1, 0]), Poly([1, 2, 3]))
    >>> cp.delta(TransferFunction([24], [1, 9, 26, 24]))
    Poly([1, 9, 50, 72, 72])
    """
    if (nominal is None) != (q is None):
        raise DesignError("dob", "give both the nominal model and Q, or neither")
    values = [("N_c", controller.num.coeffs), ("D_c", controller.den.coeffs)]
    kind = "controller"
    if nominal is not None:
        qtf = q.tf if isinstance(q, QFilter) else q
        values += [("N_n", nominal.num.coeffs), ("D_n", nominal.den.coeffs),
                   ("N_Q", qtf.num.coeffs), ("D_Q", qtf.den.coeffs)]
        kind = "dob+controller"
    if lpf_tau is not None:
        tau = exact(lpf_tau, "lpf_tau")
        if tau <= 0:
            raise DesignError("lpf_tau", f"must be > 0 [s], got {tau}")
        values.append(("L", (tau, Fraction(1))))
        kind += "+lpf"
    return _characteristic_cached(kind, tuple(values))


def pid_transfer(kp: object, ki: object = 0, kd: object = 0, n: object = None) -> TransferFunction:
    """The parallel PID ``kp + ki/s + kd·s`` or, with a derivative filter, ``kp + ki/s + kd·n·s/(s + n)``.

    Parameters
    ----------
    kp, ki, kd : number
        Gains (exact as typed).
    n : number, optional
        Derivative filter bandwidth [rad/s], ``> 0``; ``None`` for the
        unfiltered (improper) PID.

    Examples
    --------
    >>> pid_transfer(2, 1, 0.5)
    TransferFunction(num=Poly([1/2, 2, 1]), den=Poly([1, 0]))
    >>> print(pid_transfer(2, 1, 0.5, 100))
    (52 s^2 + 201 s + 100) / (s^2 + 100 s)
    """
    kp_, ki_, kd_ = exact(kp, "kp"), exact(ki, "ki"), exact(kd, "kd")
    if n is None:
        if ki_ == 0:
            return TransferFunction([kd_, kp_], [1])
        return TransferFunction([kd_, kp_, ki_], [1, 0])
    n_ = exact(n, "n")
    if n_ <= 0:
        raise DesignError("n", f"must be > 0 [rad/s], got {n_}")
    return TransferFunction([kp_ + kd_ * n_, kp_ * n_ + ki_, ki_ * n_], [1, n_, 0])
