"""Gains of the controller values: exact numbers or free gains, and their validation.

A gain is an exact number (:class:`~fractions.Fraction`; a float is read
through its shortest decimal, :func:`design.plant.polynomial.exact`, so the
decimal the user typed is kept) or a :class:`FreeGain` — exact bounds and an
optional start, what synthesis fills in. :class:`Gains` is the part every
controller value shares: :meth:`Gains.free_gains` names the free gains in a
stable order and :meth:`Gains.with_gains` returns the value with them filled
in (validated).

The functions here are the validation helpers of the controller values
(:mod:`design.control.linear`, :mod:`design.control.sliding`,
:mod:`design.control.values`); each raises :class:`~design.errors.DesignError`
naming the field, the value received and what is allowed. This module holds
data only (no numerics beyond exact arithmetic), so :mod:`verify` may read
these values.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction
from math import inf
from typing import Mapping, Sequence

from design.errors import DesignError
from design.plant.polynomial import exact

__all__ = ["FreeGain", "Gains", "number", "optional_number", "actuator_limit", "gain", "surface_entries",
           "is_free", "fill_gain", "as_float"]


def number(value: object, name: str, *, lower: Fraction | int | None = 0, strict: bool = False) -> Fraction:
    """``value`` as an exact number, ``>= lower`` (``> lower`` if strict).

    Parameters
    ----------
    value : number
        The value to read (a free gain is refused: only gains may be free).
    name : str
        Its field name, for the error message.
    lower : number or None
        Lower bound; ``None`` for none.
    strict : bool
        Whether the bound is strict.

    Returns
    -------
    Fraction

    Examples
    --------
    >>> number(0.1, "tau", strict=True)
    Fraction(1, 10)
    """
    bound = "" if lower is None else f" {'>' if strict else '>='} {lower}"
    if isinstance(value, FreeGain):
        raise DesignError(name, f"must be a number{bound}, got a free gain (only gains may be free)")
    try:
        v = exact(value, name)
    except DesignError as e:
        raise DesignError(name, f"must be a finite number{bound}, got {value!r}") from e
    if lower is not None and (v <= lower if strict else v < lower):
        raise DesignError(name, f"must be a number{bound}, got {value!r}")
    return v


def optional_number(value: object, name: str, **kwargs) -> Fraction | None:
    """``None``, or :func:`number` of ``value`` (keyword arguments as for :func:`number`)."""
    return None if value is None else number(value, name, **kwargs)


def actuator_limit(value: object, name: str = "u_max") -> Fraction | None:
    """An actuator limit ``> 0``; ``None`` or ``inf`` for none.

    Parameters
    ----------
    value : number, inf or None
        The limit.
    name : str
        Its field name, for the error message.

    Returns
    -------
    Fraction or None
    """
    if value is None or (isinstance(value, float) and value == inf):
        return None
    return number(value, name, strict=True)


@dataclass(frozen=True, slots=True)
class FreeGain:
    """A gain left to synthesis: exact bounds ``lower <= gain <= upper`` and an optional start.

    Parameters
    ----------
    lower, upper : number
        Exact bounds, ``lower <= upper``.
    start : number, optional
        Initial guess, within the bounds.

    Examples
    --------
    >>> FreeGain(0, 10, 1).check(2.5, "kp")
    Fraction(5, 2)
    """

    lower: Fraction
    upper: Fraction
    start: Fraction | None = None

    def __post_init__(self):
        object.__setattr__(self, "lower", number(self.lower, "lower", lower=None))
        object.__setattr__(self, "upper", number(self.upper, "upper", lower=None))
        if self.lower > self.upper:
            raise DesignError("upper", f"must be >= lower = {self.lower}, got {self.upper}")
        if self.start is not None:
            object.__setattr__(self, "start", number(self.start, "start", lower=None))
            if not self.lower <= self.start <= self.upper:
                raise DesignError("start", f"must lie within [{self.lower}, {self.upper}], got {self.start}")

    def check(self, value: object, name: str) -> Fraction:
        """``value`` as an exact number within the bounds.

        Parameters
        ----------
        value : number
            The gain.
        name : str
            The gain's name, for the error message.

        Returns
        -------
        Fraction
        """
        v = number(value, name, lower=None)
        if not self.lower <= v <= self.upper:
            raise DesignError(name, f"must lie within the free gain's bounds [{self.lower}, {self.upper}], "
                                    f"got {value!r}")
        return v


def gain(value: object, name: str, *, strict: bool = False) -> Fraction | FreeGain:
    """A gain: a number ``>= 0`` (``> 0`` if strict) or a free gain whose bounds respect that.

    Parameters
    ----------
    value : number or FreeGain
        The gain.
    name : str
        Its field name, for the error message.
    strict : bool
        Whether the gain must be ``> 0``.

    Returns
    -------
    Fraction or FreeGain
    """
    if isinstance(value, FreeGain):
        if value.lower < 0 or (strict and value.lower == 0):
            raise DesignError(name, f"free gain's lower bound must be {'>' if strict else '>='} 0, "
                                    f"got {value.lower}")
        return value
    return number(value, name, strict=strict)


def surface_entries(c: object, name: str = "c") -> tuple[Fraction | FreeGain, ...]:
    """Sliding-surface coefficients: a number, a free gain or a sequence of them, each ``> 0``.

    Parameters
    ----------
    c : number, FreeGain or sequence of them
        The coefficients.
    name : str
        Their field name, for the error message.

    Returns
    -------
    tuple of Fraction or FreeGain
    """
    if isinstance(c, (int, float, Fraction, FreeGain)) and not isinstance(c, bool):
        c = (c,)
    if isinstance(c, (str, bytes)) or not isinstance(c, Sequence):
        raise DesignError(name, f"must be a number or a sequence of numbers > 0, got {c!r}")
    return tuple(gain(v, f"{name}[{i}]", strict=True) for i, v in enumerate(c))


def is_free(value: object) -> bool:
    """Whether ``value`` is a free gain or a tuple holding one.

    Parameters
    ----------
    value : object
        A gain or a tuple of surface entries.

    Returns
    -------
    bool
    """
    return isinstance(value, FreeGain) or (isinstance(value, tuple) and any(isinstance(v, FreeGain) for v in value))


def fill_gain(current: object, value: object, name: str) -> object:
    """``current`` (a free gain or surface entries) with ``value`` filled in, validated.

    Parameters
    ----------
    current : FreeGain or tuple
        The gain as it stands.
    value : number or sequence of numbers
        The value to fill in; fixed surface entries must be given unchanged.
    name : str
        The gain's name, for the error message.

    Returns
    -------
    Fraction or tuple of Fraction
    """
    if isinstance(current, FreeGain):
        return current.check(value, name)
    values = (value,) if not isinstance(value, (list, tuple)) else tuple(value)
    if len(values) != len(current):
        raise DesignError(name, f"needs {len(current)} entries, got {len(values)}")
    out = []
    for i, (cur, v) in enumerate(zip(current, values)):
        if isinstance(cur, FreeGain):
            out.append(cur.check(v, f"{name}[{i}]"))
        elif number(v, f"{name}[{i}]", lower=None) != cur:
            raise DesignError(f"{name}[{i}]", f"is fixed at {cur}, got {v!r}")
        else:
            out.append(cur)
    return tuple(out)


def as_float(value: Fraction | None, default: float = inf) -> float:
    """``float(value)``, or ``default`` for ``None`` (no limit: ``inf``).

    Parameters
    ----------
    value : Fraction or None
        An exact number.
    default : float
        The float for ``None``.

    Returns
    -------
    float
    """
    return default if value is None else float(value)


class Gains:
    """Free gains and :meth:`with_gains`, shared by the controller values.

    A subclass names its gains in ``_GAINS`` (or overrides :meth:`gain_names`)
    and is a frozen dataclass; :meth:`with_gains` replaces fields.
    """

    __slots__ = ()
    _GAINS: tuple[str, ...] = ()

    def gain_names(self) -> tuple[str, ...]:
        """The names of this controller's gains, in a stable order.

        Returns
        -------
        tuple of str
        """
        return self._GAINS

    def free_gains(self) -> tuple[str, ...]:
        """The gains still free (to be synthesized), in :meth:`gain_names` order; empty when fixed.

        Returns
        -------
        tuple of str
        """
        return tuple(n for n in self.gain_names() if is_free(getattr(self, n)))

    @property
    def is_fixed(self) -> bool:
        """True when no gain is free."""
        return not self.free_gains()

    def with_gains(self, gains: Mapping[str, object]):
        """A new value with free gains filled in.

        Parameters
        ----------
        gains : mapping of str to number (or sequence, for a surface ``c``)
            Keys among :meth:`free_gains`; each value within its free gain's bounds.

        Returns
        -------
        Same type as ``self``.

        Raises
        ------
        DesignError
            For a key that is not a free gain, or a value outside its bounds.
        """
        if not isinstance(gains, Mapping):
            raise DesignError("gains", f"must be a mapping of gain names to numbers, got {type(gains).__name__}")
        free = self.free_gains()
        changes = {}
        for name, value in gains.items():
            if name not in free:
                raise DesignError(str(name), f"is not a free gain of this {type(self).__name__}; free gains: "
                                             f"{', '.join(free) or 'none'}")
            changes[name] = fill_gain(getattr(self, name), value, name)
        return self._replaced(changes)

    def _replaced(self, changes: dict):
        return replace(self, **changes)

    def require_fixed(self, what: str) -> None:
        """Raise unless every gain is fixed.

        Parameters
        ----------
        what : str
            What needs the gains, for the message (e.g. ``"simulation"``).

        Raises
        ------
        DesignError
            Naming the first free gain.
        """
        free = self.free_gains()
        if free:
            raise DesignError(free[0], f"is a free gain; {what} needs every gain (synthesize it first)")
