"""Errors raised by :mod:`design` for invalid input.

Every message names the offending field, the value received and what is
allowed, so that a command-line front end can print it as one line.
"""

from __future__ import annotations

__all__ = ["DesignError", "InvalidCoefficientError", "IntervalError", "ImproperPlantError"]


class DesignError(ValueError):
    """Base class of every input error raised by :mod:`design`.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``"den_bounds[0]"``.
    message : str
        What was received and what is allowed.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        self.detail = message
        super().__init__(f"{field}: {message}" if field else message)

    def at(self, prefix: str) -> "DesignError":
        """Return the same error with ``prefix`` prepended to its field path."""
        field = f"{prefix}.{self.field}" if self.field else prefix
        error = type(self).__new__(type(self))
        DesignError.__init__(error, field, self.detail)
        return error


class InvalidCoefficientError(DesignError):
    """A coefficient is not a finite real number."""


class IntervalError(DesignError):
    """Interval bounds are inconsistent (lower > upper, lengths differ, leading interval contains 0)."""


class ImproperPlantError(DesignError):
    """A transfer function has a numerator of higher degree than its denominator."""
