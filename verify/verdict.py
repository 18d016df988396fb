"""The outcome of a certificate: certified, refuted by a counterexample, or neither.

:class:`NotApplicable` is the typed "this check does not apply, because …"
that takes the place of a result (a linear loop, a reaching condition) which
cannot be formed for a controller.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = ["Verdict", "NotApplicable"]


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

    @property
    def text(self) -> str:
        """The verdict in words, as every report, the text output and ``dobsmc check`` print it.

        >>> Verdict.NOT_CERTIFIED.text
        'not certified'
        """
        return self.value.replace("_", " ")

    @classmethod
    def words(cls, value: object) -> str:
        """:attr:`text` of a JSON verdict token; anything else as given (``dobsmc check`` reads untrusted files).

        >>> Verdict.words("not_certified"), Verdict.words("bogus")
        ('not certified', 'bogus')
        """
        try:
            return cls(value).text
        except ValueError:
            return str(value)


@dataclass(frozen=True, slots=True)
class NotApplicable:
    """A check that does not apply to a controller, and why (never a verdict by itself).

    Parameters
    ----------
    reason : str
        One sentence: why the check cannot be made, e.g. ``"sign switching
        (plain SMC) is not a linear loop"``.

    Examples
    --------
    >>> NotApplicable("gains not given").reason
    'gains not given'
    """

    reason: str

    def __post_init__(self) -> None:
        if not isinstance(self.reason, str) or not self.reason.strip():
            raise TypeError(f"NotApplicable.reason: must be a non-empty str, got {self.reason!r}")
