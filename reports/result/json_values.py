"""JSON data as values: frozen JSON (read-only mappings, tuples) and exact numbers as strings.

Used by :mod:`reports.result`: exact rationals are written as strings
(``"96/5"``), a measured metric that is not finite is ``null``.
"""

from __future__ import annotations

from collections.abc import Mapping  # not typing.Mapping: its isinstance check costs microseconds
from fractions import Fraction
from types import MappingProxyType
from typing import Any

__all__ = ["freeze", "thaw", "exact_strings", "fractions", "metric_value", "solver_label"]


def freeze(value: Any) -> Any:
    """A JSON value made immutable: objects become read-only mappings, arrays tuples.

    Parameters
    ----------
    value : object
        JSON data (dict, list, str, int, float, bool, None).

    Returns
    -------
    object
    """
    if isinstance(value, Mapping):
        return MappingProxyType({str(k): freeze(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """The JSON data of a :func:`freeze`-d value (mappings become dicts, tuples lists).

    Parameters
    ----------
    value : object

    Returns
    -------
    object
    """
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [thaw(v) for v in value]
    return value


def exact_strings(coeffs) -> list[str]:
    """Exact numbers as strings (``Fraction(96, 5)`` → ``"96/5"``).

    Parameters
    ----------
    coeffs : iterable of rational numbers
    """
    return [str(Fraction(c)) for c in coeffs]


def fractions(items) -> tuple[Fraction, ...]:
    """Exact numbers (strings such as ``"96/5"``, ints, Fractions) as a tuple of Fraction.

    Parameters
    ----------
    items : iterable
    """
    return tuple(Fraction(x) for x in items)


def metric_value(value: Any) -> float | None:
    """A measured metric: a finite float, or None (NaN, infinity and None).

    Parameters
    ----------
    value : float or None
    """
    if value is None:
        return None
    value = float(value)
    return value if value - value == 0 else None


def solver_label(solver: Mapping[str, Any]) -> str:
    """A solver record (the JSON of :class:`design.solver_info.SolverInfo`) as one phrase.

    ``"ipopt bundled with casadi 3.8.2"`` — the interface named only when its version is not
    already in the solver's — then ``": <status>, <n> iterations"``.

    Parameters
    ----------
    solver : mapping
        ``name``, ``version``, ``interface``, ``interface_version``, ``status``, ``iterations``.

    Returns
    -------
    str
    """
    via = ("" if solver["interface_version"] in solver["version"]
           else f" via {solver['interface']} {solver['interface_version']}")
    iterations = "—" if solver.get("iterations") is None else solver["iterations"]
    return f"{solver['name']} {solver['version']}{via}: {solver['status']}, {iterations} iterations"
