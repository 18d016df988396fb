"""The outcome of a certificate: certified, refuted by a counterexample, or neither."""

from __future__ import annotations

import enum

__all__ = ["Verdict"]


class Verdict(enum.Enum):
    """Outcome of a robust-stability check.

    ``CERTIFIED``
        Proven stable for every member of the family.
    ``COUNTEREXAMPLE``
        A member of the family with a root ``Re >= 0`` was found.
    ``NOT_CERTIFIED``
        Neither proven nor refuted (e.g. a sufficient condition failed);
        the certificate carries the reason.

    Examples
    --------
    >>> Verdict.CERTIFIED.is_certified
    True
    >>> Verdict("counterexample")
    <Verdict.COUNTEREXAMPLE: 'counterexample'>
    """

    CERTIFIED = "certified"
    COUNTEREXAMPLE = "counterexample"
    NOT_CERTIFIED = "not_certified"

    @property
    def is_certified(self) -> bool:
        """True only for :attr:`CERTIFIED`; the JSON ``certified`` flag."""
        return self is Verdict.CERTIFIED
