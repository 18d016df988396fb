"""Errors raised by :mod:`reports` for an invalid study.

Every message is one line naming the key path of the offending value, the
value received and what is allowed, e.g.::

    controller[1].kp: must be a finite number >= 0, got "abc"

The command line prints it as ``error: <message>`` and exits with code 2.
"""

from __future__ import annotations

from design.errors import DobsmcError

__all__ = ["StudyError", "show"]


class StudyError(DobsmcError):
    """An invalid study file or study mapping (a :class:`design.errors.DobsmcError`).

    Parameters
    ----------
    field : str
        Key path of the offending value, e.g. ``"controller[1].kp"`` or
        ``"plant.den_bounds[0]"``; empty for errors about the whole file.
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
    >>> str(StudyError("controller[1].kp", 'must be a finite number >= 0, got "abc"'))
    'controller[1].kp: must be a finite number >= 0, got "abc"'
    """

    # the docstring repeats DobsmcError's on purpose (each error class documents itself); the behaviour is
    # inherited, only the message is folded onto one line here
    def __init__(self, field: str, message: str):
        super().__init__(field, " ".join(str(message).split()))


def show(value: object) -> str:
    """Render a received value for an error message, TOML-like and on one line.

    Parameters
    ----------
    value : object
        The value as parsed from TOML.

    Returns
    -------
    str
        Strings in double quotes, booleans as ``true``/``false``, tables as
        ``{...}``; long renderings are shortened.

    Examples
    --------
    >>> show("abc"), show(True), show(float("nan")), show([1, 2.5])
    ('"abc"', 'true', 'nan', '[1, 2.5]')
    """
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(show(v) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {show(v)}" for k, v in value.items()) + "}"
    elif isinstance(value, int) and value.bit_length() > 256:
        # never convert a huge int to text in full (Python refuses above 4,300 digits)
        digits = int(value.bit_length() * 0.30103) + 1
        text = f"{'-' if value < 0 else ''}<an integer of about {digits} digits>"
    else:
        text = repr(value)
    if len(text) > 4000:
        text = text[:200]
    text = " ".join(text.split())
    return text if len(text) <= 80 else text[:77] + "..."
