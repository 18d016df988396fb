"""The study-file field validators: one checked, normalized value per key.

A validator is a callable ``check(value, path) -> normalized`` that raises
:class:`~reports.study.errors.StudyError` naming ``path``, the value received and
what is allowed. Numbers are returned as finite ``float`` (the exact decimal
the user typed is recovered with :func:`design.plant.polynomial.exact`, which reads
a float through its shortest representation); lists as tuples.
:func:`parse_table` checks one TOML table against a mapping of
:class:`Field` (the tables themselves are in :mod:`reports.study.schema`).

Every number is checked against the limits of :mod:`design.limits` (declared
there once, with the reasons) *before* it is converted: 0 or a magnitude
within [1e-12, 1e12]; integers at most 2**53 unless a key declares less. A
400-digit integer or ``1e400`` is refused naming its key, never an
``OverflowError``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from design import limits

from .errors import StudyError, show

__all__ = [
    "REQUIRED", "OPTIONAL", "Check", "Field", "Context",
    "number", "integer", "boolean", "text", "choice", "number_list", "number_or_list", "table",
    "parse_table", "join",
]

Check = Callable[[Any, str], Any]


class _Marker:
    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return self.name


#: Default of a key that must be given.
REQUIRED = _Marker("REQUIRED")
#: Default of a key that may be left out; it is then stored as ``None``.
OPTIONAL = _Marker("OPTIONAL")


@dataclass(frozen=True, slots=True)
class Field:
    """One key of a table.

    Parameters
    ----------
    check : callable
        ``check(value, path) -> normalized value``; raises StudyError.
    default : object
        :data:`REQUIRED`, :data:`OPTIONAL` (stored as ``None``) or a value.
    gain : bool
        True for a controller gain that is synthesized when left out.
    doc : str
        One line for documentation and summaries.
    """

    check: Check
    default: object = OPTIONAL
    gain: bool = False
    doc: str = ""


@dataclass(frozen=True, slots=True)
class Context:
    """What a per-type check may need from the rest of the study.

    Parameters
    ----------
    relative_degree : int
        The plant's relative degree ``deg D − deg N``.
    has_dob : bool
        True if the study has a ``[dob]`` table.
    """

    relative_degree: int
    has_dob: bool


# --------------------------------------------------------------------------- validators


def _fail(path: str, allowed: str, value: object) -> StudyError:
    return StudyError(path, f"must be {allowed}, got {show(value)}")


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _bound_text(lower: float | None, strict: bool) -> str:
    if lower is None:
        return "a finite number"
    return f"a finite number {'>' if strict else '>='} {lower:g}"


def number(lower: float | None = None, strict: bool = False) -> Check:
    """Validator of a finite real number, optionally bounded below.

    Parameters
    ----------
    lower : float, optional
        Lower bound.
    strict : bool
        True for ``> lower``, False for ``>= lower``.

    Returns
    -------
    callable
        ``check(value, path) -> float``.

    Examples
    --------
    >>> number(0, strict=True)(2, "q_tau")
    2.0
    """
    allowed = _bound_text(lower, strict)

    def check(value: object, path: str) -> float:
        if not _is_number(value) or (isinstance(value, float) and not math.isfinite(value)):
            raise _fail(path, allowed, value)
        problem = limits.magnitude_problem(value)
        if problem is not None:
            raise StudyError(path, f"must be {allowed}, got {show(value)}, which {problem}")
        if lower is not None and (value <= lower if strict else value < lower):
            raise _fail(path, allowed, value)
        return float(value)

    return check


def integer(lower: int | None = None, upper: int | None = None) -> Check:
    """Validator of an integer (TOML integer, not float), ``lower <= value <= upper``.

    Parameters
    ----------
    lower : int, optional
        Smallest value allowed.
    upper : int, optional
        Largest value allowed; default :data:`design.limits.MAX_INTEGER`
        (``2**53``, exact as a float).

    Returns
    -------
    callable
        ``check(value, path) -> int``.

    Examples
    --------
    >>> integer(1, 12)(3, "dob.q_order")
    3
    """
    top = limits.MAX_INTEGER if upper is None else upper
    if lower is None:
        allowed = f"an integer with magnitude <= {top}"
    else:
        allowed = f"an integer >= {lower}" + (f" and <= {top}" if upper is not None else f" (at most {top})")

    def check(value: object, path: str) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise _fail(path, allowed, value)
        if (lower is not None and value < lower) or abs(value) > top or (upper is not None and value > upper):
            raise _fail(path, allowed, value)
        return int(value)

    return check


def boolean() -> Check:
    """Validator of a TOML boolean."""

    def check(value: object, path: str) -> bool:
        if not isinstance(value, bool):
            raise _fail(path, "true or false", value)
        return value

    return check


def text() -> Check:
    """Validator of a non-empty string."""

    def check(value: object, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise _fail(path, "a non-empty string", value)
        return value

    return check


def choice(*options: str) -> Check:
    """Validator of one of ``options`` (strings)."""
    allowed = "one of " + ", ".join(f'"{o}"' for o in options)

    def check(value: object, path: str) -> str:
        if not isinstance(value, str) or value not in options:
            raise _fail(path, allowed, value)
        return value

    return check


def number_list(lower: float | None = None, strict: bool = False, min_length: int = 1) -> Check:
    """Validator of a list of finite numbers; entries' errors name their index.

    Parameters
    ----------
    lower, strict
        Bound on every entry, as for :func:`number`.
    min_length : int
        Fewest entries allowed.

    Returns
    -------
    callable
        ``check(value, path) -> tuple[float, ...]``.
    """
    entry = number(lower, strict)
    entries = _bound_text(lower, strict).replace("a finite number", "finite numbers")
    allowed = f"a list of {'at least ' + str(min_length) + ' ' if min_length > 1 else ''}{entries}"
    if min_length == 0:
        allowed = f"a (possibly empty) list of {entries}"

    def check(value: object, path: str) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) < min_length:
            raise _fail(path, allowed, value)
        return tuple(entry(v, f"{path}[{i}]") for i, v in enumerate(value))

    return check


def number_or_list(lower: float | None = None, strict: bool = False, min_length: int = 1) -> Check:
    """Validator of a number or a list of at least ``min_length`` numbers (float or tuple)."""
    one = number(lower, strict)
    many = number_list(lower, strict, min_length)

    def check(value: object, path: str) -> float | tuple[float, ...]:
        return many(value, path) if isinstance(value, (list, tuple)) else one(value, path)

    return check


def table(fields: Mapping[str, "Field"]) -> Check:
    """Validator of a sub-table (``[synthesis.weights]``) against ``fields``, as :func:`parse_table`.

    Parameters
    ----------
    fields : mapping of str to Field
        Allowed keys.

    Returns
    -------
    callable
        ``check(value, path) -> dict`` (every key of ``fields``, defaults filled in).
    """

    def check(value: object, path: str) -> dict[str, Any]:
        return parse_table(value, fields, path)

    return check


def parse_table(table: object, fields: Mapping[str, Field], path: str) -> dict[str, Any]:
    """Validate a TOML table against ``fields``.

    Parameters
    ----------
    table : object
        The parsed table (must be a dict).
    fields : mapping of str to Field
        Allowed keys.
    path : str
        Key path of the table, for messages (``"controller[0]"``).

    Returns
    -------
    dict
        Every key of ``fields`` that was given or has a default
        (:data:`OPTIONAL` keys left out are ``None``).

    Raises
    ------
    StudyError
        For a non-table, an unknown key (listing the allowed ones), a missing
        required key or an invalid value.
    """
    if not isinstance(table, dict):
        raise _fail(path, "a table", table)
    for key in table:
        if key not in fields:
            raise StudyError(join(path, key), f"unknown key; allowed keys: {', '.join(fields)}")
    out: dict[str, Any] = {}
    for key, spec in fields.items():
        if key in table:
            out[key] = spec.check(table[key], join(path, key))
        elif spec.default is REQUIRED:
            raise StudyError(join(path, key), f"is required ({spec.doc})" if spec.doc else "is required")
        else:
            out[key] = None if spec.default is OPTIONAL else spec.default
    return out



def join(path: str, key: str) -> str:
    """The key path of ``key`` inside the table at ``path`` (``"controller[0].kp"``; ``key`` alone at the top).

    Parameters
    ----------
    path : str
    key : str

    Returns
    -------
    str
    """
    return f"{path}.{key}" if path else key
