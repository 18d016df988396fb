"""Errors raised by :mod:`verify` for invalid input.

Every message names the offending field, the value received and what is
allowed, so that a command-line front end can print it as one line. Errors
in interval bounds are raised by :mod:`design.interval` and propagate
unchanged (they are :class:`ValueError` too).
"""

from __future__ import annotations

__all__ = ["VerifyError"]


class VerifyError(ValueError):
    """Base class of every input error raised by :mod:`verify`.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``"coeffs[0]"``.
    message : str
        What was received and what is allowed.

    Examples
    --------
    >>> str(VerifyError("coeffs[0]", "leading coefficient is 0"))
    'coeffs[0]: leading coefficient is 0'
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.detail = message
        super().__init__(f"{field}: {message}" if field else message)
