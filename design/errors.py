"""The one error base of dobsmc, and the errors raised by :mod:`design` for invalid input.

:class:`DobsmcError` is the base of every input error dobsmc raises —
:mod:`design`'s :class:`DesignError`, :mod:`verify`'s ``VerifyError``,
:mod:`reports`' ``StudyError`` and :class:`design.limits.LimitError`. It is
defined here because :mod:`design` is imported by the other two packages.
Every message names the offending field (a key path), the value received and
what is allowed, so that the command line prints it as one line and exits
with code 2. Any other exception is a bug, never "bad input".

A function names the fields of its own arguments; a caller that knows where
an argument came from locates the error with :meth:`DobsmcError.at`.
"""

from __future__ import annotations

__all__ = ["DobsmcError", "join_path", "DesignError", "InvalidCoefficientError", "IntervalError",
           "ImproperPlantError"]


def join_path(prefix: str, field: str) -> str:
    """The key path ``field`` inside ``prefix``.

    Parameters
    ----------
    prefix : str
        Key path of the enclosing value, e.g. ``"controller[2]"``; empty for
        the top level.
    field : str
        Key path relative to it, e.g. ``"kp"`` or ``"[0]"``; empty for the
        enclosing value itself.

    Returns
    -------
    str
        Joined with ``"."``, except before an index ``[i]``.

    Examples
    --------
    >>> join_path("controller[2]", "kp"), join_path("den_bounds", "[0]"), join_path("dob", "")
    ('controller[2].kp', 'den_bounds[0]', 'dob')
    """
    if not prefix:
        return field
    if not field:
        return prefix
    return f"{prefix}{'' if field.startswith('[') else '.'}{field}"


class DobsmcError(ValueError):
    """Base class of every input error raised by dobsmc.

    Parameters
    ----------
    field : str
        Key path of the offending value, e.g. ``"den_bounds[0]"``; empty for
        an error about the whole input.
    message : str
        What was received and what is allowed.

    Attributes
    ----------
    field : str
        The key path.
    detail : str
        The message without the key path.

    Examples
    --------
    >>> err = DobsmcError("kp", "must be a finite number >= 0, got nan")
    >>> str(err.at("controller[2]"))
    'controller[2].kp: must be a finite number >= 0, got nan'
    """

    def __init__(self, field: str, message: str):
        self.field = str(field)
        self.detail = str(message)
        super().__init__(f"{self.field}: {self.detail}" if self.field else self.detail)

    def at(self, prefix: str) -> "DobsmcError":
        """The same error (same class) with ``prefix`` prepended to its key path.

        Parameters
        ----------
        prefix : str
            Key path of the enclosing value, e.g. ``"controller[2]"``.

        Returns
        -------
        DobsmcError
            Of ``type(self)``, field :func:`join_path` ``(prefix, field)``.

        Examples
        --------
        >>> DesignError("[0]", "is nan").at("den_bounds").field
        'den_bounds[0]'
        >>> type(DesignError("", "empty").at("plant")).__name__
        'DesignError'
        """
        return self._moved(join_path(prefix, self.field))

    def rebase(self, root: str, prefix: str) -> "DobsmcError":
        """The same error with the leading key ``root`` of its path replaced by ``prefix``.

        A kernel names the fields of its own arguments (``controller.kp``,
        ``runs[3].model``); the caller that passed the argument knows its key
        in the study and re-roots the path. Only a whole leading key
        matches (``controller`` in ``controller``, ``controller.kp``,
        ``controller[0]``; not in ``controllers``); any other path is returned
        unchanged.

        Parameters
        ----------
        root : str
            The argument's name, the path's first key.
        prefix : str
            Its key path in the caller, e.g. ``"controller[2]"``.

        Returns
        -------
        DobsmcError
            Of ``type(self)``.

        Examples
        --------
        >>> DesignError("controller.kp", "is nan").rebase("controller", "controller[2]").field
        'controller[2].kp'
        >>> DesignError("runs[3].model", "x").rebase("runs", "run").field
        'run[3].model'
        >>> DesignError("plant.den", "x").rebase("controller", "controller[2]").field
        'plant.den'
        """
        field = self.field
        if field == root:
            return self._moved(prefix)
        if field[len(root):len(root) + 1] in (".", "[") and field[:len(root)] == root:
            rest = field[len(root):]
            return self._moved(join_path(prefix, rest[1:] if rest[0] == "." else rest))
        return self

    def _moved(self, field: str) -> "DobsmcError":
        error = type(self).__new__(type(self))
        error.__dict__.update(self.__dict__)
        DobsmcError.__init__(error, field, self.detail)
        return error


class DesignError(DobsmcError):
    """Base class of every input error raised by :mod:`design`.

    Parameters
    ----------
    field : str
        Dotted path of the offending field, e.g. ``"den_bounds[0]"``.
    message : str
        What was received and what is allowed.
    """


class InvalidCoefficientError(DesignError):
    """A coefficient is not a finite real number."""


class IntervalError(DesignError):
    """Interval bounds are inconsistent (lower > upper, lengths differ, leading interval contains 0)."""


class ImproperPlantError(DesignError):
    """A transfer function has a numerator of higher degree than its denominator."""
