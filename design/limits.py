"""Size limits on input, declared once.

Every number a study (or a certificate) gives is checked against these
limits *before* it is converted to a float, and text input is checked for
size and nesting depth *before* it is parsed, so that hostile input is
refused with one line naming its key instead of an ``OverflowError``, a
``RecursionError`` or an allocation the machine cannot satisfy.

The limits and why they are sound:

``MAX_MAGNITUDE = 1e12``, ``MIN_MAGNITUDE = 1e-12``
    Every real number read from a study is 0 or has ``MIN_MAGNITUDE <= |x| <=
    MAX_MAGNITUDE``. Closed-loop polynomials multiply a handful of study
    numbers (plant, nominal model, controller and Q coefficients; degree at
    most about 20): products of up to 20 numbers within 1e±12 stay within
    1e±240, inside double range (1e±308) with margin, and the exact
    rationals of the verifier stay small. 24 decades cover every physical
    parameter set in SI units (a motor inertia of 1e-7 kg·m², a gain of 1e9).
    Exact integers and decimals stay exact: the limit is checked on the
    ``int`` or ``float`` the parser returned, never by converting a huge
    ``int`` first.
``MAX_INTEGER = 2**53``
    Integers (seeds, counts, orders) must be exactly representable as a
    float; keys with a tighter meaning declare their own upper bound.
``MAX_Q_ORDER = 12``
    ``numpy.roots`` of the binomial ``(s + 1)^N`` from its float
    coefficients puts the poles 9 % away from −1 at N = 12, 23 % at 16 and
    85 % at 30 (a multiple root moves by about ``eps^(1/N)``): beyond 12 the
    float filter the simulator and the stability checks see is no longer
    the declared one.
``Q_COEFFICIENT_RANGE = (1e-100, 1e100)``
    Every denominator coefficient ``a_k τ^k`` of a generated Q-filter lies in
    this range, leaving 1e200 of headroom for its products with the plant's
    and the controller's coefficients in the closed-loop polynomial.
``MAX_TEXT_BYTES = 4 MiB``, ``MAX_NESTING = 64``
    A study is a few kilobytes and nests at most three deep (an array of
    ``[lower, upper]`` pairs in a table); ``tomllib`` and ``json`` recurse once
    per level and fail with ``RecursionError`` near 1,000.
``MAX_DIGITS = 4000``
    Python refuses to parse integers of more than 4,300 digits with a bare
    ``ValueError`` (inside ``tomllib``, before any key could be named), so
    the pre-scan refuses longer digit runs, naming the key; shorter ones are
    parsed exactly and refused by the magnitude limit with their key.
``MEMORY_FRACTION = 0.25``
    The default simulation memory budget is this fraction of the machine's
    physical memory (:func:`default_memory_budget`); a study may set
    ``[simulation] memory_budget_gb``.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

from .errors import DobsmcError

__all__ = [
    "MAX_MAGNITUDE", "MIN_MAGNITUDE", "MAX_INTEGER", "MAX_Q_ORDER", "Q_COEFFICIENT_RANGE",
    "MAX_TEXT_BYTES", "MAX_NESTING", "MAX_DIGITS", "MEMORY_FRACTION", "MAGNITUDE_ALLOWED", "LimitError",
    "NestingScan", "magnitude_problem", "scan_nesting", "check_nesting", "check_text", "default_memory_budget",
    "format_bytes",
]

MAX_MAGNITUDE = 1e12
MIN_MAGNITUDE = 1e-12
MAX_INTEGER = 2**53
MAX_Q_ORDER = 12
Q_COEFFICIENT_RANGE = (1e-100, 1e100)
MAX_TEXT_BYTES = 4 * 1024 * 1024
MAX_NESTING = 64
MAX_DIGITS = 4000
MEMORY_FRACTION = 0.25

#: What :data:`MAX_MAGNITUDE` and :data:`MIN_MAGNITUDE` allow, for messages.
MAGNITUDE_ALLOWED = f"numbers must be 0 or of magnitude within [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]"


_HEADER = re.compile(r"[ \t]*(\[\[?)[ \t]*([A-Za-z0-9_\-. \t]+?)[ \t]*\]\]?[ \t]*(?=#|\r?\n|$)")
_KEY = re.compile(r"[ \t]*([A-Za-z0-9_\-. \t]+?)[ \t]*=")


class LimitError(DobsmcError):
    """Input beyond a declared limit (a :class:`design.errors.DobsmcError`).

    Parameters
    ----------
    field : str
        Key path of the offending value (empty for the whole text).
    message : str
        What was found and what is allowed.
    """


def magnitude_problem(value: int | float) -> str | None:
    """Why ``value`` is outside the magnitude limits, or None if it is within them.

    Parameters
    ----------
    value : int or float
        A number as parsed (a huge ``int`` is never converted to float or text).

    Returns
    -------
    str or None
        A phrase ending in what is allowed; None for 0 and for
        ``MIN_MAGNITUDE <= |value| <= MAX_MAGNITUDE``.

    Examples
    --------
    >>> magnitude_problem(10**400)
    'is above 1e+12 in magnitude; numbers must be 0 or of magnitude within [1e-12, 1e+12]'
    >>> magnitude_problem(5e-324)
    'is below 1e-12 in magnitude; numbers must be 0 or of magnitude within [1e-12, 1e+12]'
    >>> magnitude_problem(0.5) is None
    True
    """
    if isinstance(value, int):
        if abs(value) <= MAX_MAGNITUDE:
            return None
        what = f"is above {MAX_MAGNITUDE:g} in magnitude"  # (never str() a huge int)
    elif not math.isfinite(value):
        what = "is not finite"
    elif abs(value) > MAX_MAGNITUDE:
        what = f"is above {MAX_MAGNITUDE:g} in magnitude"
    elif value != 0 and abs(value) < MIN_MAGNITUDE:
        what = f"is below {MIN_MAGNITUDE:g} in magnitude"
    else:
        return None
    return f"{what}; {MAGNITUDE_ALLOWED}"


def check_text(text: str | bytes, what: str, *, limit_bytes: int = MAX_TEXT_BYTES) -> None:
    """Raise :class:`LimitError` if ``text`` is larger than ``limit_bytes``.

    Parameters
    ----------
    text : str or bytes
        The input.
    what : str
        What it is, for the message (a path).
    limit_bytes : int
        Largest size allowed.
    """
    size = len(text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text)
    if size > limit_bytes:
        raise LimitError("", f"{what}: is {format_bytes(size)}; input files are limited to "
                             f"{format_bytes(limit_bytes)}")


@dataclass(frozen=True, slots=True)
class NestingScan:
    """Where a pre-parse scan of brackets and number literals stopped (:func:`scan_nesting`).

    Parameters
    ----------
    depth : int
        Deepest nesting of ``[`` / ``{`` seen; ``limit + 1`` if the scan
        stopped because the nesting went deeper than ``limit``.
    line : int
        Line (counted from 1) where the scan stopped: the offending line, or
        the last line of a text within the limits.
    field : str
        TOML key path in force where the scan stopped (``table.key``; empty
        for JSON and before the first key).
    long_number : bool
        True if the scan stopped at a number literal of more than
        ``max_digits`` digits.
    """

    depth: int
    line: int
    field: str
    long_number: bool


def scan_nesting(text: str, *, limit: int = MAX_NESTING, syntax: str = "toml",
                 max_digits: int | None = MAX_DIGITS) -> NestingScan:
    """Scan ``text`` for nesting depth and long number literals before it is parsed.

    Counts ``[`` / ``{`` outside strings (and outside ``#`` comments for TOML),
    in one linear pass with no recursion, and stops at the first problem: the
    nesting going deeper than ``limit``, or a run of more than ``max_digits``
    digits outside strings. TOML basic and literal strings, single-line and
    multi-line, are skipped; for JSON only ``"`` strings exist (a stray
    ``'`` or ``#`` in JSON is a syntax error the parser reports at that
    point, before any nesting after it). A closing bracket without an
    opening one does not lower the depth below 0, so unbalanced text cannot
    hide nesting that follows it. The same scan serves study files
    (:func:`check_nesting`) and certificate files
    (:func:`verify.certificate.reader.json_nesting_depth`).

    Parameters
    ----------
    text : str
        The input, not yet parsed (need not be valid).
    limit : int
        Deepest nesting allowed.
    syntax : {"toml", "json"}
        The input's syntax.
    max_digits : int or None
        Longest run of digits allowed outside strings; None checks none.

    Returns
    -------
    NestingScan
        The deepest nesting seen and where the scan stopped.

    Examples
    --------
    >>> scan_nesting('{"a": [1, [2, "]]]"]]}', syntax="json").depth
    3
    >>> scan_nesting("a = 1\\nb = [[[1]]]", limit=2)
    NestingScan(depth=3, line=2, field='b', long_number=False)
    """
    if syntax not in ("toml", "json"):
        raise ValueError(f'syntax: must be "toml" or "json", got {syntax!r}')
    toml = syntax == "toml"
    depth, deepest, i, n, line, digits = 0, 0, 0, len(text), 1, 0
    table, key, counts = "", "", {}

    def stop(long_number: bool) -> NestingScan:
        return NestingScan(deepest, line, ".".join(p for p in (table, key) if p), long_number)

    while i < n:
        c = text[i]
        if toml and depth == 0 and (i == 0 or text[i - 1] == "\n"):
            header = _HEADER.match(text, i)
            if header:
                name = header.group(2).replace(" ", "")
                if header.group(1) == "[[":
                    counts[name] = counts.get(name, -1) + 1
                    table = f"{name}[{counts[name]}]"
                else:
                    table = name
                key = ""
                i = header.end()
                continue
            assignment = _KEY.match(text, i)
            if assignment:
                key = assignment.group(1).replace(" ", "")
        if c.isdigit():
            digits += 1
            if max_digits is not None and digits > max_digits:
                return stop(True)
            i += 1
            continue
        if c != "_":
            digits = 0
        if c == "\n":
            line += 1
        elif c in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > limit:
                    return stop(False)
        elif c in "]}":
            depth = max(0, depth - 1)
        elif c == "#" and toml:
            end = text.find("\n", i)
            i = n if end < 0 else end
            continue
        elif c == '"' or (c == "'" and toml):
            triple = toml and text.startswith(c * 3, i)
            quote = c * 3 if triple else c
            j = i + len(quote)
            while j < n:
                if text[j] == "\\" and c == '"':
                    j += 2
                    continue
                if text.startswith(quote, j):
                    break
                if text[j] == "\n":
                    if not triple:
                        break  # an unterminated string: the parser reports it
                    line += 1
                j += 1
            i = j + len(quote)
            continue
        i += 1
    return stop(False)


def check_nesting(text: str, what: str, *, limit: int = MAX_NESTING, syntax: str = "toml") -> None:
    """Raise :class:`LimitError` if brackets or braces nest deeper than ``limit``, before parsing.

    The scan is :func:`scan_nesting`: ``[`` / ``{`` outside strings (and
    outside ``#`` comments for TOML), in one linear pass. Also refuses
    number literals of more than :data:`MAX_DIGITS` digits.

    Parameters
    ----------
    text : str
        The input, not yet parsed.
    what : str
        What it is, for the message (a path).
    limit : int
        Deepest nesting allowed.
    syntax : {"toml", "json"}
        The input's syntax.

    Examples
    --------
    >>> check_nesting("a = [[1, 2], [3]]", "study.toml")
    >>> try:
    ...     check_nesting("a = " + "[" * 100 + "]" * 100, "study.toml")
    ... except LimitError as e:
    ...     print(e)
    a: brackets nest 65 deep (line 1 of study.toml); at most 64 levels are allowed
    """
    scan = scan_nesting(text, limit=limit, syntax=syntax, max_digits=MAX_DIGITS)
    if scan.long_number:
        raise LimitError(scan.field, f"a number literal of more than {MAX_DIGITS} digits "
                                     f"(line {scan.line} of {what}); {MAGNITUDE_ALLOWED}")
    if scan.depth > limit:
        raise LimitError(scan.field, f"brackets nest {scan.depth} deep (line {scan.line} of {what}); "
                                     f"at most {limit} levels are allowed")


def default_memory_budget() -> int:
    """The default simulation memory budget in bytes: :data:`MEMORY_FRACTION` of physical memory.

    Falls back to 8 GiB × :data:`MEMORY_FRACTION` where the physical memory cannot be read.

    Returns
    -------
    int
    """
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        total = 8 * 1024**3
    if total <= 0:
        total = 8 * 1024**3
    return int(total * MEMORY_FRACTION)


def format_bytes(size: float) -> str:
    """``size`` bytes in a short human unit (decimal: kB, MB, GB, TB, PB).

    Parameters
    ----------
    size : float
        Bytes.

    Returns
    -------
    str

    Examples
    --------
    >>> format_bytes(1.8e12), format_bytes(512)
    ('1.8 TB', '512 B')
    """
    for unit, scale in (("EB", 1e18), ("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            return f"{size / scale:.2g} {unit}" if size / scale < 10 else f"{size / scale:.0f} {unit}"
    return f"{int(size)} B"
