"""Errors raised by :mod:`verify`.

:class:`VerifyError` is :mod:`verify`'s invalid-input error, a
:class:`design.errors.DobsmcError` (the one error base of dobsmc: a
``ValueError`` with ``field``, ``detail`` and ``.at(prefix)``). Every message
names the offending field, the value received and what is allowed, so that a
command-line front end can print it as one line. Errors in interval bounds
are raised by :mod:`design.plant.interval` and propagate unchanged (they are
``DobsmcError`` too).

:class:`EdgeTheoremLimit` is not bad input: the edge theorem
(:func:`verify.robust.segments.box_edges`) was not run because the box has more
uncertain coefficients than it is limited to. :func:`verify.certify.certify`
catches exactly this error and reports ``NOT_CERTIFIED`` with the reason.
"""

from __future__ import annotations

from design.errors import DobsmcError

__all__ = ["DobsmcError", "VerifyError", "EdgeTheoremLimit"]


class VerifyError(DobsmcError):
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
    # alike in docstring only: DesignError and VerifyError are two packages' bases of one DobsmcError


class EdgeTheoremLimit(VerifyError):
    """The edge theorem was not run: more uncertain coefficients than its limit.

    Parameters
    ----------
    field : str
        The family, ``"plant"``.
    message : str
        How many coefficients are uncertain and the limit.
    """
