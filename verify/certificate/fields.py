"""The fields of a certificate file: exact key sets, rational strings, bounded values.

Every reader of a field raises :class:`Malformed` (a ``ValueError``) naming
the field and what is allowed; :func:`verify.certificate.check.check_certificate`
reports it as one line, never an exception. A rational is a string
``"p"`` or ``"p/q"`` in lowest terms of at most
:data:`verify.certificate.reader.MAX_NUMBER_CHARS` characters; key sets are
exact (a field the re-check cannot re-prove may not be recorded).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Mapping

from design.plant.interval import IntervalPoly
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly

from .reader import MAX_NUMBER_CHARS

__all__ = [
    "Malformed", "exact_keys", "rational", "rationals", "optional_rational", "polynomial", "text", "count",
    "finite_or_none", "interval_plant", "reaching_spec", "differs", "REACHING_KEYS",
]

class Malformed(ValueError):
    """A field of the certificate has the wrong type, shape or size."""


_RATIONAL_CHARS = frozenset("-/0123456789")
REACHING_KEYS = frozenset({"surface", "integral", "switching_gain", "d_max", "eta", "output_bounds",
                            "error_bound", "switching", "boundary_layer", "initial_surface", "u_max", "lpf_tau",
                            "nominal"})


def exact_keys(value: Any, allowed: frozenset, field: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise Malformed(f"{field}: must be an object, got {type(value).__name__}")
    extra = sorted(set(value) - allowed)
    missing = sorted(allowed - set(value))
    if extra or missing:
        raise Malformed(f"{field}: " + "; ".join(
            ([f"unknown keys {extra} (not re-provable, so not allowed)"] if extra else [])
            + ([f"missing keys {missing}"] if missing else [])))
    return value


def rational(value: Any, field: str) -> Fraction:
    if not isinstance(value, str):
        raise Malformed(f"{field}: must be a rational string like \"811/5000\", got {type(value).__name__}")
    if len(value) > MAX_NUMBER_CHARS:
        raise Malformed(f"{field}: a number of {len(value)} characters (at most {MAX_NUMBER_CHARS})")
    if not value or not set(value) <= _RATIONAL_CHARS:
        raise Malformed(f"{field}: {value[:40]!r} is not a rational string \"p\" or \"p/q\"")
    try:
        x = Fraction(value)
    except (ValueError, ZeroDivisionError) as e:  # Fraction("p/0") and malformed text: documented failures
        raise Malformed(f"{field}: {value[:40]!r} is not a rational string: {e}") from e
    if str(x) != value:
        raise Malformed(f"{field}: {value[:40]!r} is not in lowest terms (expected {str(x)[:40]!r})")
    return x


def rationals(value: Any, field: str) -> list[Fraction]:
    if not isinstance(value, list):
        raise Malformed(f"{field}: must be a list of rational strings, got {type(value).__name__}")
    return [rational(v, f"{field}[{i}]") for i, v in enumerate(value)]


def optional_rational(value: Any, field: str) -> Fraction | None:
    return None if value is None else rational(value, field)


def polynomial(values: Any, field: str) -> Poly:
    return Poly(rationals(values, field), field)


def text(value: Any, field: str) -> str:
    if not isinstance(value, str):
        raise Malformed(f"{field}: must be a string, got {type(value).__name__}")
    return value


def count(value: Any, field: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise Malformed(f"{field}: must be an integer >= 0, got {value!r}"[:200])
    return value


def finite_or_none(value: Any, field: str) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value \
            or value in (float("inf"), float("-inf")):
        raise Malformed(f"{field}: must be a finite number or null")


def interval_plant(p: Any) -> IntervalPlant:
    p = exact_keys(p, frozenset({"num_lower", "num_upper", "den_lower", "den_upper"}), "inputs.plant")
    return IntervalPlant(
        IntervalPoly(rationals(p["num_lower"], "inputs.plant.num_lower"),
                     rationals(p["num_upper"], "inputs.plant.num_upper"), "plant.num",
                     leading_may_vanish=True),  # a numerator may lose degree (IntervalPlant)
        IntervalPoly(rationals(p["den_lower"], "inputs.plant.den_lower"),
                     rationals(p["den_upper"], "inputs.plant.den_upper"), "plant.den"))


def reaching_spec(r: Any):
    from verify.certify import ReachingSpec

    r = exact_keys(r, REACHING_KEYS, "inputs.reaching")
    if r["nominal"] != "box centre":
        raise Malformed("inputs.reaching.nominal: must be \"box centre\"")
    f = "inputs.reaching."
    return ReachingSpec(rationals(r["surface"], f + "surface"), rational(r["integral"], f + "integral"),
                        rational(r["switching_gain"], f + "switching_gain"), rational(r["d_max"], f + "d_max"),
                        rational(r["eta"], f + "eta"), rationals(r["output_bounds"], f + "output_bounds"),
                        optional_rational(r["error_bound"], f + "error_bound"), text(r["switching"], f + "switching"),
                        optional_rational(r["boundary_layer"], f + "boundary_layer"),
                        optional_rational(r["initial_surface"], f + "initial_surface"),
                        optional_rational(r["u_max"], f + "u_max"), optional_rational(r["lpf_tau"], f + "lpf_tau"))


def differs(recorded: Any, expected: Mapping[str, Any]) -> list[str]:
    if not isinstance(recorded, Mapping):
        return ["(the whole block)"]
    keys = set(recorded) | set(expected)
    return sorted(k for k in keys if recorded.get(k, ...) != expected.get(k, ...))

