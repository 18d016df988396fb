"""Reading certificate files safely: bounded, finite JSON before any field is looked at.

A certificate file comes from anywhere, so it is read with limits checked
before any conversion: its size (:data:`MAX_CERTIFICATE_BYTES`), the nesting
depth of ``[`` and ``{`` (:data:`MAX_JSON_DEPTH`, counted without parsing),
no ``NaN``/``Infinity`` constants, finite floats, and number literals of at
most :data:`MAX_NUMBER_CHARS` characters. Anything else is
:class:`CertificateUnreadable` (``dobsmc check`` exit code 2). What the
fields mean is checked by :mod:`verify.certificate.check`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from design.limits import scan_nesting

__all__ = [
    "MAX_JSON_DEPTH", "MAX_NUMBER_CHARS", "MAX_CERTIFICATE_BYTES", "CertificateUnreadable",
    "json_nesting_depth", "parse_certificate", "load_certificate",
]

#: Largest nesting depth of ``[``/``{`` accepted in a certificate file (checked before parsing).
MAX_JSON_DEPTH = 64

#: Longest number accepted, in characters: a rational string ``"p/q"`` or a JSON number literal.
MAX_NUMBER_CHARS = 2000

MAX_CERTIFICATE_BYTES = 64 * 2**20


class CertificateUnreadable(ValueError):
    """A certificate file that is not (bounded, finite) JSON: ``dobsmc check`` exit code 2."""


def json_nesting_depth(text: str, limit: int = MAX_JSON_DEPTH) -> int:
    """The nesting depth of ``[`` and ``{`` in JSON text, counted without parsing.

    Brackets inside strings are skipped (with their escapes). The scan stops
    as soon as the depth exceeds ``limit`` and returns ``limit + 1``, so a
    hostile file costs one linear pass and no recursion. It is the scan
    study files get (:func:`design.limits.scan_nesting`), without its digit
    limit: a certificate's number literals are bounded by
    :data:`MAX_NUMBER_CHARS` when they are parsed.

    Parameters
    ----------
    text : str
        JSON text (need not be valid).
    limit : int
        Depth beyond which counting stops.

    Returns
    -------
    int
        The maximum depth, or ``limit + 1`` if it is larger than ``limit``.

    Examples
    --------
    >>> json_nesting_depth('{"a": [1, [2, "]]]"]]}')
    3
    >>> json_nesting_depth("[" * 100000, limit=64)
    65
    """
    return scan_nesting(text, limit=limit, syntax="json", max_digits=None).depth


def _reject_constant(name: str) -> None:
    raise CertificateUnreadable(f"the JSON constant {name} is not allowed: every number must be finite")


def _float_literal(text: str) -> float:
    if len(text) > MAX_NUMBER_CHARS:
        raise CertificateUnreadable(f"a number literal of {len(text)} characters (at most {MAX_NUMBER_CHARS})")
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise CertificateUnreadable(f"the number {text[:40]} is not a finite float")
    return value


def _int_literal(text: str) -> int:
    if len(text) > MAX_NUMBER_CHARS:
        raise CertificateUnreadable(f"a number literal of {len(text)} characters (at most {MAX_NUMBER_CHARS})")
    return int(text)


def parse_certificate(text: str) -> Any:
    """Parse certificate JSON with its limits: nesting depth, finite numbers, bounded literals.

    Parameters
    ----------
    text : str
        The file's text.

    Returns
    -------
    object
        The parsed JSON value.

    Raises
    ------
    CertificateUnreadable
        Nesting deeper than :data:`MAX_JSON_DEPTH`, a ``NaN``/``Infinity``
        literal, a number that overflows a float or is longer than
        :data:`MAX_NUMBER_CHARS`, or text that is not JSON.

    Examples
    --------
    >>> parse_certificate('{"a": ["1/2"]}')
    {'a': ['1/2']}
    >>> parse_certificate('[NaN]')
    Traceback (most recent call last):
    ...
    verify.certificate.reader.CertificateUnreadable: the JSON constant NaN is not allowed: every number must be finite
    """
    if json_nesting_depth(text) > MAX_JSON_DEPTH:
        raise CertificateUnreadable(f"nested deeper than {MAX_JSON_DEPTH} levels of [ and {{")
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_float_literal,
                          parse_int=_int_literal)
    except CertificateUnreadable:
        raise
    except (ValueError, RecursionError) as e:  # json.JSONDecodeError is a ValueError
        raise CertificateUnreadable(f"not JSON: {e}") from e


def load_certificate(path: str | Path) -> Any:
    """Read and parse a certificate file with its limits (:func:`parse_certificate`).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    object
        The parsed JSON value (a dict for a certificate).

    Raises
    ------
    OSError
        If the file cannot be read.
    CertificateUnreadable
        If it is larger than :data:`MAX_CERTIFICATE_BYTES`, not UTF-8, or not
        bounded, finite JSON.
    """
    path = Path(path)
    with open(path, "rb") as fh:
        raw = fh.read(MAX_CERTIFICATE_BYTES + 1)
    if len(raw) > MAX_CERTIFICATE_BYTES:
        raise CertificateUnreadable(f"larger than {MAX_CERTIFICATE_BYTES} bytes")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise CertificateUnreadable(f"not UTF-8 text: {e}") from e
    return parse_certificate(text)
