"""Closed-loop transfer functions of the disturbance-observer loop (paper eq. 1–3).

The block diagram (paper Fig. 1 and 2), with every block a SISO transfer
function and all signals Laplace transforms:

* plant, disturbance at the plant input: ``y = P (u + d)``;
* one sensor, measurement noise added: ``y_m = y + σ``;
* DOB: ``d̂ = Q (Pn⁻¹ y_m − u)``, ``u = u_r − d̂``;
* outer controller (Fig. 2), unity negative feedback: ``u_r = C (r − y_m)``,
  so ``e = r − y`` when there is no noise.

``u`` is the command sent to the actuator (before the disturbance adds).
Solving these linear equations gives eq. (1) of the paper,

``y = P Pn/(Pn + (P − Pn) Q) u_r + P Pn (1 − Q)/(Pn + (P − Pn) Q) d − P Q/(Pn + (P − Pn) Q) σ``,

with ``S_DOB = y/d`` (eq. 2) and ``T_DOB = −y/σ`` (eq. 3). The equations are
solved once with P, Pn, Q, C as symbols (cached); given polynomials are
substituted afterwards and each result reduced with :func:`sympy.cancel`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from design.errors import DesignError
from design.plant.transfer import TransferFunction
from ._common import s, tf_expr, tf_key, to_poly
from .qfilter import QFilter

__all__ = ["SYMBOLS", "ClosedLoop", "dob_inner_loop", "dob_loop", "feedback_loop", "solve_block_diagram"]

#: The block symbols used when a block is not given.
SYMBOLS = {name: sp.Symbol(name) for name in ("P", "P_n", "Q", "C")}
_SIGNALS = {name: sp.Symbol(name) for name in ("y", "u", "dhat", "u_r", "r", "d", "sigma")}


@dataclass(frozen=True, slots=True)
class ClosedLoop:
    """Closed-loop transfer functions of one loop, as reduced sympy rational functions.

    Attributes
    ----------
    kind : str
        ``"dob"`` (eq. 1, input ``u_r``), ``"dob+controller"`` (Fig. 2, input
        ``r``) or ``"controller"`` (no DOB).
    inputs : tuple of str
        The exogenous inputs, in the order of :attr:`to_output` and :attr:`to_control`.
    to_output, to_control : tuple of sympy.Expr
        Transfer functions from each input to ``y`` and to ``u``.
    S_DOB, T_DOB : sympy.Expr or None
        Eq. (2) and (3) of the inner DOB loop (``None`` without DOB).
    """

    kind: str
    inputs: tuple[str, ...]
    to_output: tuple[sp.Expr, ...]
    to_control: tuple[sp.Expr, ...]
    S_DOB: sp.Expr | None
    T_DOB: sp.Expr | None

    def items(self) -> tuple[tuple[str, sp.Expr], ...]:
        """``(label, expression)`` pairs, e.g. ``("y/r", …)``, for rendering."""
        out = [(f"y/{i}", e) for i, e in zip(self.inputs, self.to_output)]
        out += [(f"u/{i}", e) for i, e in zip(self.inputs, self.to_control)]
        if self.S_DOB is not None:
            out += [("S_DOB", self.S_DOB), ("T_DOB", self.T_DOB)]
        return tuple(out)

    def transfer(self, label: str) -> TransferFunction:
        """One entry of :meth:`items` as an exact :class:`TransferFunction` (all blocks numeric).

        Raises
        ------
        DesignError
            If the label is unknown or the expression still contains symbols.
        """
        table = dict(self.items())
        if label not in table:
            raise DesignError("label", f"unknown {label!r}; allowed: {', '.join(table)}")
        num, den = sp.fraction(sp.cancel(table[label]))
        return TransferFunction(to_poly(num, label), to_poly(den, label))


@lru_cache(maxsize=None)
def solve_block_diagram(with_dob: bool, with_controller: bool) -> dict[str, sp.Expr]:
    """Solve the loop equations with P, Pn, Q, C as symbols (cached).

    Returns
    -------
    dict
        ``"y/<input>"`` and ``"u/<input>"`` for each exogenous input
        (``u_r`` or ``r``, ``d``, ``sigma``).
    """
    P, Pn, Q, C = (SYMBOLS[k] for k in ("P", "P_n", "Q", "C"))
    y, u, dhat, u_r, r, d, sigma = (_SIGNALS[k] for k in ("y", "u", "dhat", "u_r", "r", "d", "sigma"))
    if not with_dob and not with_controller:
        raise DesignError("loop", "needs a DOB, an outer controller or both")
    command = C * (r - (y + sigma)) if with_controller else u_r
    equations = [sp.Eq(y, P * (u + d))]
    unknowns = [y, u]
    if with_dob:
        equations += [sp.Eq(dhat, Q * ((y + sigma) / Pn - u)), sp.Eq(u, command - dhat)]
        unknowns.append(dhat)
    else:
        equations.append(sp.Eq(u, command))
    solution = sp.solve(equations, unknowns, dict=True)[0]
    inputs = (r if with_controller else u_r, d, sigma)
    out = {}
    for signal, name in ((y, "y"), (u, "u")):
        expr = sp.expand(solution[signal])
        for i in inputs:
            out[f"{name}/{i}"] = sp.factor(sp.cancel(expr.coeff(i)))
    return out


def _block(value: object, name: str) -> tuple | sp.Expr | None:
    """The hashable cache key of a block: exact ``(num, den)`` coefficients, a sympy expression, or None.

    ``None`` keeps the block as its symbol; a rational Q-filter or a transfer
    function is keyed by its exact coefficients (:func:`tf_key`), anything
    else symbolic by its expression.
    """
    if value is None:
        return None
    if isinstance(value, QFilter):
        return tf_key(value.tf) if value.is_rational else value.expr
    if isinstance(value, TransferFunction):
        return tf_key(value)
    if isinstance(value, sp.Expr):
        return value
    raise DesignError(name, f"must be None (a symbol), a TransferFunction, a QFilter or a sympy expression, got {value!r}")


def _expr_of(key: tuple | sp.Expr | None, name: str) -> sp.Expr:
    if key is None:
        return SYMBOLS[name]
    if isinstance(key, sp.Expr):
        return key
    num, den = tf_expr(key)
    return num / den


@lru_cache(maxsize=512)
def _loop_cached(with_dob: bool, with_controller: bool, keys: tuple) -> ClosedLoop:
    generic = solve_block_diagram(with_dob, with_controller)
    names = ("P", "P_n", "Q", "C")
    subs = {SYMBOLS[n]: _expr_of(k, n) for n, k in zip(names, keys) if k is not None}
    inputs = ("r" if with_controller else "u_r", "d", "sigma")

    def reduce(expr: sp.Expr) -> sp.Expr:
        if not subs:
            return expr
        return sp.cancel(sp.together(expr.subs(subs)))

    to_y = tuple(reduce(generic[f"y/{i}"]) for i in inputs)
    to_u = tuple(reduce(generic[f"u/{i}"]) for i in inputs)
    S = T = None
    if with_dob:
        inner = solve_block_diagram(True, False)
        S = reduce(inner["y/d"])
        T = reduce(-inner["y/sigma"])
    kind = ("dob+controller" if with_controller else "dob") if with_dob else "controller"
    return ClosedLoop(kind, inputs, to_y, to_u, S, T)


def _keys(**blocks: object) -> tuple:
    return tuple(_block(blocks.get(name), name) for name in ("P", "P_n", "Q", "C"))


def dob_inner_loop(P: object = None, Pn: object = None, Q: object = None) -> ClosedLoop:
    """The DOB loop of Fig. 1 (eq. 1–3): inputs ``u_r``, ``d``, ``σ``.

    Parameters
    ----------
    P, Pn, Q : TransferFunction, QFilter, sympy.Expr or None
        Plant, nominal model and Q-filter; ``None`` keeps the block as a
        symbol (``P``, ``P_n``, ``Q``), which gives the paper's general form.

    Returns
    -------
    ClosedLoop

    Examples
    --------
    >>> loop = dob_inner_loop()
    >>> loop.S_DOB
    -P*P_n*(Q - 1)/(P*Q - P_n*Q + P_n)
    """
    return _loop_cached(True, False, _keys(P=P, P_n=Pn, Q=Q))


def dob_loop(P: object = None, Pn: object = None, Q: object = None, C: object = None) -> ClosedLoop:
    """The DOB with an outer controller C (Fig. 2): inputs ``r``, ``d``, ``σ``.

    ``u_r = C (r − y − σ)``; the other blocks as in :func:`dob_inner_loop`.

    Examples
    --------
    >>> dob_loop().to_output[0]
    C*P*P_n/(C*P*P_n + P*Q - P_n*Q + P_n)
    """
    return _loop_cached(True, True, _keys(P=P, P_n=Pn, Q=Q, C=C))


def feedback_loop(P: object = None, C: object = None) -> ClosedLoop:
    """Unity negative feedback without DOB: ``u = C (r − y − σ)``, ``y = P (u + d)``.

    Examples
    --------
    >>> feedback_loop().to_output[0]
    C*P/(C*P + 1)
    """
    return _loop_cached(False, True, _keys(P=P, C=C))
