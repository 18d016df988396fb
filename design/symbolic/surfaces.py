"""Sliding surfaces ``S = k_I ∫e + Σ_{i<r} c_i e^(i)`` (paper §IX, §XI), symbolic.

``e = r − y`` is the tracking error and ``r`` the plant's relative degree; u
first appears in ``Ṡ`` through ``e^(r)``, which is why a surface must reach
``e^(r−1)``.

* :func:`conventional_surface` (§IX): ``c_{r−1} = 1``, ``k_I = 0``; for r = 2
  ``S = C·e + ė``;
* :func:`pid_surface` (§XI): ``S = λ1·e + λ2·∫e + λ3·ė`` for r = 2,
  generalized to ``S = λ1·e + λ2·∫e + λ3·ė + λ4·ë + … + λ_{r+1}·e^(r−1)``, or
  to ``(d/dt + ω)^(r−2)`` applied to the second-order surface.

Weights are sympy expressions (numbers read exactly, ``None`` kept as a
symbol). The equivalent control of a surface is derived in
:mod:`design.symbolic.sliding`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import sympy as sp

from design.errors import DesignError
from design.plant.polynomial import exact

__all__ = ["Surface", "conventional_surface", "pid_surface", "check_sliding_degree"]


def _sym(value: object, name: str) -> sp.Expr:
    if value is None:
        return sp.Symbol(name)
    if isinstance(value, sp.Basic):
        return value
    f = exact(value, name)
    return sp.Rational(f.numerator, f.denominator)


@dataclass(frozen=True, slots=True)
class Surface:
    """``S = k_I ∫e + Σ_{i<r} c_i e^(i)``.

    Attributes
    ----------
    kind : {"conventional", "pid"}
    c : tuple of sympy.Expr
        Ascending: ``c[i]`` multiplies ``e^(i)``, ``i = 0 … r−1``.
    k_integral : sympy.Expr
        Weight of ``∫e`` (0 for the conventional surface, λ2 for the PID surface).
    """

    kind: str
    c: tuple[sp.Expr, ...]
    k_integral: sp.Expr

    @property
    def relative_degree(self) -> int:
        """The relative degree the surface is made for (``len(c)``)."""
        return len(self.c)


def _entries(values: Sequence[object] | None, count: int, name: str, relative_degree: int) -> list:
    """``count`` weights (``None`` for symbols), or an error naming ``name``."""
    if values is None:
        return [None] * count
    values = list(values)
    if len(values) != count:
        raise DesignError(name, f"has {len(values)} entries; relative degree {relative_degree} needs "
                                f"r − {relative_degree - count} = {count}")
    return values


def conventional_surface(relative_degree: int, c: Sequence[object] | None = None) -> Surface:
    """``S = e^(r−1) + c[0] e^(r−2) + … + c[r−2] e`` (§IX; r = 2: ``S = C·e + ė``).

    Parameters
    ----------
    relative_degree : int
        ``r >= 1`` of the plant.
    c : sequence of numbers or sympy expressions, optional
        The ``r − 1`` coefficients below the leading one, in **descending**
        order like every polynomial in dobsmc (the study's ``c``): the
        surface polynomial is ``s^(r−1) + c[0] s^(r−2) + … + c[r−2]``.
        ``None`` keeps them as symbols ``c_0 … c_{r−2}``.

    Examples
    --------
    >>> conventional_surface(2).c
    (c_0, 1)
    >>> conventional_surface(3, [10, 25]).c     # S = ë + 10 ė + 25 e
    (25, 10, 1)
    """
    check_sliding_degree(relative_degree)
    c = _entries(c, relative_degree - 1, "c", relative_degree)
    descending = [_sym(v, f"c_{i}") for i, v in enumerate(c)]
    return Surface("conventional", tuple(descending[::-1]) + (sp.Integer(1),), sp.Integer(0))


def pid_surface(
    relative_degree: int,
    lambda1: object = None,
    lambda2: object = None,
    lambda3: object = None,
    higher: Sequence[object] | None = None,
    *,
    omega: object = None,
) -> Surface:
    """The PID surface ``S = λ1 e + λ2 ∫e + λ3 ė + λ4 ë + … + λ_{r+1} e^(r−1)`` (§XI).

    Parameters
    ----------
    relative_degree : int
        ``r >= 2``: for r = 1, ``ė`` already contains u and the surface of
        §XI is not a sliding variable of relative degree one.
    lambda1, lambda2, lambda3 : number or sympy expression, optional
        Weights of e, ∫e and ė; ``None`` keeps the symbol.
    higher : sequence, optional
        ``λ4 … λ_{r+1}`` for ``r > 2`` (``r − 2`` entries); ``None`` keeps symbols.
        The sliding dynamics are ``(λ_{r+1} s^r + … + λ3 s^2 + λ1 s + λ2) ∫e = 0``,
        Hurwitz only with every higher weight chosen accordingly (all > 0 is
        necessary), so there is no default value.
    omega : number or sympy expression, optional
        Instead of ``higher``: the generalization ``S_r = (d/dt + ω)^(r−2) S_2``
        of the second-order surface ``S_2 = λ1 e + λ2 ∫e + λ3 ė``, whose sliding
        dynamics are those of ``S_2`` times ``(s + ω)^(r−2)``. This is the
        generalization of :class:`design.control.PIDSMC` (there with the
        default ``ω = λ1/λ3``).

    Notes
    -----
    The paper's §XI gives ``u_eq = 1/(λ3 c) [λ1 ė + λ2 e + λ3 ẇ_d + λ3 A ẇ]``
    for this surface. That is not what ``Ṡ = 0`` yields for the plant
    ``ẅ = −A ẇ − B w + c u``: :func:`derive_sliding` gives
    ``u_eq = 1/(λ3 c) [λ1 ė + λ2 e + λ3 ẅ_d + λ3 A ẇ + λ3 B w]`` — the
    reference enters through its second derivative, and the paper omits
    ``λ3 B w``, so its law leaves ``Ṡ = λ3 B w`` (constant reference). See
    :mod:`design.symbolic.sliding`.

    Examples
    --------
    >>> s3 = pid_surface(3, 5, 2, 1)
    >>> s3.c, s3.k_integral
    ((5, 1, lambda_4), 2)
    """
    check_sliding_degree(relative_degree)
    if relative_degree < 2:
        raise DesignError(
            "type", "the PID surface λ1 e + λ2 ∫e + λ3 ė needs a plant of relative degree >= 2, the plant has 1"
        )
    if omega is not None:
        if higher is not None:
            raise DesignError("omega", "give either higher or omega, not both")
        return _filtered_pid_surface(
            relative_degree, _sym(lambda1, "lambda_1"), _sym(lambda2, "lambda_2"), _sym(lambda3, "lambda_3"),
            _sym(omega, "omega"),
        )
    higher = _entries(higher, relative_degree - 2, "higher", relative_degree)
    c = (_sym(lambda1, "lambda_1"), _sym(lambda3, "lambda_3")) + tuple(
        _sym(v, f"lambda_{i + 4}") for i, v in enumerate(higher)
    )
    return Surface("pid", c, _sym(lambda2, "lambda_2"))


def _filtered_pid_surface(r: int, l1: sp.Expr, l2: sp.Expr, l3: sp.Expr, w: sp.Expr) -> Surface:
    """``(d/dt + ω)^(r−2) (λ1 e + λ2 ∫e + λ3 ė)`` as weights on ``∫e, e, …, e^(r−1)``."""
    D = sp.Symbol("D")  # d/dt acting on ∫e
    op = sp.Poly(sp.expand((D + w) ** (r - 2) * (l3 * D**2 + l1 * D + l2)), D)
    weights = [op.coeff_monomial(D**k) for k in range(r + 1)]
    return Surface("pid", tuple(sp.expand(x) for x in weights[1:]), sp.expand(weights[0]))


def check_sliding_degree(r: object) -> None:
    """Raise unless ``r`` is an integer relative degree >= 1 (what sliding-mode control needs).

    Parameters
    ----------
    r : int
        The plant's relative degree.
    """
    if isinstance(r, bool) or not isinstance(r, int) or r < 1:
        raise DesignError("relative_degree", f"sliding-mode control needs an integer relative degree >= 1, got {r!r}")
