"""The canonical JSON of a certificate file and the exact values in it: rational strings, finite floats, digests.

One serializer of each kind, shared by the writer of an entry
(:mod:`verify.certificate.writer`) and of its digital block
(:mod:`verify.certificate.digital`), so that an entry and its re-check hash
the same text. Canonical JSON: ``sort_keys``, separators ``(",", ":")``,
UTF-8, ``ensure_ascii=False``, no ``NaN``.
"""

from __future__ import annotations

import hashlib
import json
from fractions import Fraction
from typing import Any, Iterable

__all__ = ["canonical_json", "sha256_of", "rational_string", "rational_strings", "finite_float"]


def canonical_json(value: Any) -> str:
    """Canonical JSON text (sorted keys, no spaces) used for the digests.

    Examples
    --------
    >>> canonical_json({"b": [1, "1/3"], "a": None})
    '{"a":null,"b":[1,"1/3"]}'
    """
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def sha256_of(value: Any) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``value``."""
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()


def rational_string(x) -> str:
    """An exact number as the string ``"p"`` or ``"p/q"`` in lowest terms.

    Examples
    --------
    >>> rational_string(Fraction(6, 4)), rational_string(3)
    ('3/2', '3')
    """
    return str(Fraction(x))


def rational_strings(values: Iterable) -> list[str]:
    """:func:`rational_string` of each value."""
    return [rational_string(v) for v in values]


def finite_float(x) -> float | None:
    """``float(x)``, or ``None`` for ``None``, NaN and ±∞ (JSON has no non-finite numbers).

    Examples
    --------
    >>> finite_float(Fraction(1, 4)), finite_float(float("nan")), finite_float(None)
    (0.25, None, None)
    """
    if x is None:
        return None
    x = float(x)
    return x if x == x and abs(x) != float("inf") else None
