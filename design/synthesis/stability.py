"""Smooth stability constraints: Routh conditions on each scenario's closed-loop polynomial.

For the linear loops (PID, with or without DOB and low-pass filter) the
continuous closed-loop characteristic polynomial of a scenario plant
``N/D`` is the one the verifier certifies, ``δ = F1·D + F2·N``, taken from
its block-diagram derivation (:func:`design.symbolic.characteristic.generic_characteristic`)
and evaluated on polynomials whose coefficients are CasADi expressions of
the gains. Every root has ``Re s < −α`` iff ``δ(s − α)`` is Hurwitz, iff the
first column of its Routh array is positive (leading coefficient > 0); those
entries are the constraints. Sliding-mode laws have no such polynomial
here: their loops are kept stable by the cost (an unstable run's ITAE grows
without bound over the horizon) and decided by the certifier.
"""

from __future__ import annotations

import json
import re
from fractions import Fraction
from functools import lru_cache
from math import comb
from typing import Any, Callable, Sequence

from design.cache_file import read_cached, source_digest, write_cached
from design.control.linear import PID
from design.plant.transfer import TransferFunction
from .laws_of import pid_parallel

__all__ = ["Poly", "pid_polynomials", "characteristic", "routh_column", "shifted"]


class Poly:
    """A polynomial with coefficients of any arithmetic type (floats, Fractions or CasADi symbols), descending powers.

    Padding and accumulation start from the integer 0, so Fraction coefficients stay exact (``0.0 + Fraction``
    would be a float) and floats and symbols are unchanged.
    """

    __slots__ = ("c",)

    def __init__(self, coeffs: Sequence[Any]):
        self.c = list(coeffs) or [0]

    @staticmethod
    def _of(other) -> "Poly":
        return other if isinstance(other, Poly) else Poly([other])

    def __add__(self, other):
        o = Poly._of(other)
        n = max(len(self.c), len(o.c))
        a = [0] * (n - len(self.c)) + self.c
        b = [0] * (n - len(o.c)) + o.c
        return Poly([x + y for x, y in zip(a, b)])

    __radd__ = __add__

    def __neg__(self):
        return Poly([-x for x in self.c])

    def __sub__(self, other):
        return self + (-Poly._of(other))

    def __rsub__(self, other):
        return Poly._of(other) - self

    def __mul__(self, other):
        o = Poly._of(other)
        out = [0] * (len(self.c) + len(o.c) - 1)
        for i, x in enumerate(self.c):
            for j, y in enumerate(o.c):
                out[i + j] = out[i + j] + x * y
        return Poly(out)

    __rmul__ = __mul__

    def __pow__(self, k: int):
        out = Poly([1])
        for _ in range(k):
            out = out * self
        return out


_FORMAT = "dobsmc-characteristic-cache/1"

#: What a cached expression may hold besides the block names: products, sums, differences, powers and integers.
_EXPRESSION = re.compile(r"[A-Za-z_][A-Za-z_0-9]*|\*\*|[0-9]+|[-+*() ]")


def _function(names: list[str], expression: str) -> Callable | None:
    """``δ`` as a function of the blocks ``names`` from its Python expression, or None when the text holds
    anything but those names, integers and ``+ - * ** ( )`` (a foreign or damaged cache file)."""
    tokens = _EXPRESSION.findall(expression)
    if "".join(tokens) != expression or not expression.strip():
        return None
    if any(t[0].isalpha() or t[0] == "_" for t in tokens if t not in names):
        return None
    return eval(f"lambda {', '.join(names)}: {expression}", {"__builtins__": {}})  # noqa: S307 - checked above


def _derived(kind: str) -> tuple[list[str], str]:
    """The block names and ``δ``'s Python expression, derived with sympy and printed as ``lambdify`` prints it."""
    import inspect

    import sympy as sp

    from design.symbolic.characteristic import POLY_SYMBOLS, generic_characteristic

    delta, _, _ = generic_characteristic(kind)
    names = list(POLY_SYMBOLS)
    source = inspect.getsource(sp.lambdify([POLY_SYMBOLS[n] for n in names], delta, modules=[{}]))
    return names, source.split("return ", 1)[1].strip()


@lru_cache(maxsize=None)
def _delta(kind: str) -> tuple[list[str], Callable]:
    """The block names and ``δ`` of the loop ``kind`` as a function of polynomials in them.

    The block-diagram derivation (sympy, 1-2 s with its import) is kept in
    the cache folder under the digest of :mod:`design`'s source and the
    sympy version, as its printed expression: a later process evaluates the
    same expression, in the same order of operations, without sympy.
    """
    key = f"{kind}-{source_digest(('design',))}"
    cached = read_cached("characteristic", key, _FORMAT)
    if cached is not None and isinstance(cached.get("names"), list) and isinstance(cached.get("expression"), str):
        fn = _function(cached["names"], cached["expression"])
        if fn is not None:
            return cached["names"], fn
    names, expression = _derived(kind)
    fn = _function(names, expression)
    if fn is None:  # pragma: no cover - lambdify printed something else than a polynomial expression
        raise RuntimeError(f"characteristic {kind}: unexpected expression {expression!r}")
    write_cached("characteristic", key, json.dumps({"format": _FORMAT, "names": names, "expression": expression}))
    return names, fn


def pid_polynomials(values: dict, controller: PID, *, exact: bool = False,
                    convert: Callable[[Fraction], Any] | None = None) -> tuple[Poly, Poly]:
    """``Nc, Dc`` of the PID ``Kp + Ki/s + Kd·N·s/(s + N)`` from gain values (numbers or symbols).

    ``Nc = (Kp + Kd N) s² + (Kp N + Ki) s + Ki N``, ``Dc = s² + N s``, as
    :func:`design.symbolic.characteristic.pid_transfer`; as the verifier
    builds it, the factor ``s`` is dropped when ``Ki`` is fixed at 0 and
    ``s + N`` when ``Kd`` is (a free gain keeps its factor, whatever its value).
    ``exact``: the values are Fractions and ``N`` is taken as one (``convert``
    = ``Fraction``). ``convert``: ``N`` and the constants exactly as
    Fractions, mapped into the values' arithmetic (balls, for instance).
    """
    convert = Fraction if convert is None and exact else convert
    number = (lambda v: convert(Fraction(v))) if convert is not None else float
    n, one, zero = number(controller.n), number(1), number(0)
    kp, ki, kd = pid_parallel(controller, values)
    free = set(controller.free_gains())
    no_i = _fixed_zero(ki) and not free & {"ki", "ti"}
    no_d = _fixed_zero(kd) and not free & {"kd", "td"}
    if no_i and no_d:
        return Poly([kp]), Poly([one])
    if no_d:
        return Poly([kp, ki]), Poly([one, zero])
    if no_i:
        return Poly([kp + kd * n, kp * n]), Poly([one, n])
    return Poly([kp + kd * n, kp * n + ki, ki * n]), Poly([one, n, zero])


def _fixed_zero(v) -> bool:
    """Whether a gain value is the number 0 (a CasADi symbol is not)."""
    return isinstance(v, (int, float, Fraction)) and v == 0


def _poly(tf_part, convert: Callable[[Fraction], Any] | None = None) -> Poly:
    if convert is not None:
        return Poly([convert(Fraction(v)) for v in tf_part.coeffs])
    return Poly([float(v) for v in tf_part.to_float()])


def characteristic(problem, plant: TransferFunction, nc: Poly, dc: Poly, *, exact: bool = False,
                   convert: Callable[[Fraction], Any] | None = None) -> Poly:
    """``δ`` of ``plant`` in the loop of ``problem`` (its DOB and low-pass filter) with controller ``Nc/Dc``.

    ``exact``: every block in rationals (``nc``, ``dc`` then of Fractions), so ``δ`` is exact (``convert`` =
    ``Fraction``). ``convert``: every block's exact coefficients mapped into ``nc``'s arithmetic (balls, for
    instance).
    """
    dob, lpf = problem.dob, problem.lpf
    kind = ("dob+" if dob else "") + "controller" + ("+lpf" if lpf else "")
    names, fn = _delta(kind)
    convert = Fraction if convert is None and exact else convert
    num = (lambda v: convert(Fraction(v))) if convert is not None else float
    blocks = {"N": _poly(plant.num, convert), "D": _poly(plant.den, convert), "N_c": nc, "D_c": dc,
              "L": Poly([num(lpf.tau), num(1)]) if lpf else Poly([num(1)])}
    if dob:
        blocks.update({"N_n": _poly(dob.pn.num, convert), "D_n": _poly(dob.pn.den, convert),
                       "N_Q": _poly(dob.q.num, convert), "D_Q": _poly(dob.q.den, convert)})
    args = [blocks.get(n, Poly([num(1)])) for n in names]
    out = fn(*args)
    return out if isinstance(out, Poly) else Poly([out])


def shifted(p: Poly, alpha: float) -> Poly:
    """``p(s − α)``: its roots moved right by ``α`` (``Re < −α`` for ``p`` iff Hurwitz for the result)."""
    if alpha == 0:
        return p
    n = len(p.c) - 1
    out = [0.0] * (n + 1)
    for i, a in enumerate(p.c):  # a·s^(n−i) → a·(s − α)^(n−i)
        d = n - i
        for j in range(d + 1):  # coefficient of s^j
            out[n - j] = out[n - j] + a * comb(d, j) * (-alpha) ** (d - j)
    return Poly(out)


def routh_column(p: Poly) -> list:
    """The first column of the Routh array of ``p`` (descending coefficients), without division guards.

    ``p`` (leading coefficient > 0) is Hurwitz iff every entry is > 0.
    """
    c = list(p.c)
    rows = [c[0::2], c[1::2]]
    width = len(rows[0])
    rows[1] = rows[1] + [0] * (width - len(rows[1]))
    column = [rows[0][0], rows[1][0]]
    for _ in range(len(c) - 2):
        a, b = rows[-2], rows[-1]
        new = [(b[0] * a[j + 1] - a[0] * b[j + 1]) / b[0] for j in range(width - 1)] + [0]
        rows.append(new)
        column.append(new[0])
    return column
