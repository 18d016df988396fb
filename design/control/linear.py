"""Linear controller values: PID, a fixed transfer function, and the low-pass filter.

- :class:`PID` — parallel ``Kp + Ki/s + Kd·N·s/(s + N)`` or ideal
  ``Kp(1 + 1/(Ti s) + Td·N·s/(s + N))`` (:meth:`PID.ideal`), derivative filter
  ``N``, actuator limit ``u_max`` with clamping, back-calculation or no
  anti-windup (paper §VIII);
- :class:`TransferFunctionController` — a fixed, proper ``C(s) = num/den``;
- :class:`LowPass` — ``1/(τs + 1)`` on the control signal (§XII–XV).

Frozen and exact (:mod:`design.control.gains`: each gain a number or a
:class:`~design.control.gains.FreeGain`); coefficients in descending powers of s.
The simulator reads the float view :meth:`PID.law_params`; the verifier reads
the exact fields and recomputes every polynomial itself. Data only, so
:mod:`verify` may read these values (through :mod:`design.control.values`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from fractions import Fraction

from design.errors import DesignError
from design.plant.transfer import TransferFunction
from .gains import FreeGain, Gains, actuator_limit, as_float, gain, is_free, number, optional_number

__all__ = ["PID", "TransferFunctionController", "LowPass"]


@dataclass(frozen=True, slots=True)
class PID(Gains):
    """PID with filtered derivative, parallel ``Kp + Ki/s + Kd·N·s/(s + N)``.

    Parameters
    ----------
    kp, ki, kd : number or FreeGain
        Parallel gains, >= 0. In ideal form (:meth:`ideal`) ``ki = kp/ti`` and
        ``kd = kp·td`` are derived (``None`` while a gain is free).
    n : number
        Derivative-filter bandwidth ``N > 0`` [rad/s]; required (the study's
        default is :data:`reports.schema.DERIVATIVE_FILTER`).
    u_max : number, optional
        Actuator limit ``|u| <= u_max`` (> 0); ``None`` for none.
    anti_windup : {"clamping", "back_calculation", "none"}
        Integrator protection under ``u_max`` (see :func:`design.control.laws.pid_step`).
    kt : number, optional
        Back-calculation gain [1/s]; default ``ki/kp`` when kp > 0, else 1.
    form : {"parallel", "ideal"}
        Which gains are the parameters: ``kp, ki, kd`` or ``kp, ti, td``.
    ti, td : number or FreeGain, optional
        Ideal form: integral time ``Ti > 0`` and derivative time ``Td >= 0`` [s].

    Examples
    --------
    >>> PID.ideal(2.0, ti=0.5, td=0.1, n=100).ki
    Fraction(4, 1)
    >>> PID(1, FreeGain(0, 10), 0, n=100).free_gains()
    ('ki',)
    """

    kp: Fraction | FreeGain
    ki: Fraction | FreeGain | None = 0
    kd: Fraction | FreeGain | None = 0
    n: Fraction = field(default=None, kw_only=True)
    u_max: Fraction | None = field(default=None, kw_only=True)
    anti_windup: str = field(default="clamping", kw_only=True)
    kt: Fraction | None = field(default=None, kw_only=True)
    form: str = field(default="parallel", kw_only=True)
    ti: Fraction | FreeGain | None = field(default=None, kw_only=True)
    td: Fraction | FreeGain | None = field(default=None, kw_only=True)

    def __post_init__(self):
        s = object.__setattr__
        if self.n is None:
            raise DesignError("n", "is required: the derivative-filter bandwidth N > 0 [rad/s]")
        s(self, "n", number(self.n, "n", strict=True))
        s(self, "kp", gain(self.kp, "kp"))
        if self.form == "parallel":
            for name in ("ti", "td"):
                if getattr(self, name) is not None:
                    raise DesignError(name, 'is not allowed with form = "parallel" (use kp, ki, kd)')
            s(self, "ki", gain(self.ki, "ki"))
            s(self, "kd", gain(self.kd, "kd"))
        elif self.form == "ideal":
            if self.ti is None:
                raise DesignError("ti", 'is required with form = "ideal"')
            s(self, "ti", gain(self.ti, "ti", strict=True))
            s(self, "td", gain(0 if self.td is None else self.td, "td"))
            derived = None if is_free(self.kp) or is_free(self.ti) or is_free(self.td) else (
                self.kp / self.ti, self.kp * self.td)
            for name, value in zip(("ki", "kd"), derived or (None, None)):
                given = getattr(self, name)
                if given is not None and (derived is None or number(given, name) != value):
                    raise DesignError(name, 'is derived with form = "ideal" (Ki = Kp/Ti, Kd = Kp·Td); '
                                            "give kp, ti, td")
                s(self, name, value)
        else:
            raise DesignError("form", f'must be "parallel" or "ideal", got {self.form!r}')
        s(self, "u_max", actuator_limit(self.u_max))
        if self.anti_windup not in ("clamping", "back_calculation", "none"):
            raise DesignError("anti_windup", f'must be "clamping", "back_calculation" or "none", '
                                             f"got {self.anti_windup!r}")
        s(self, "kt", optional_number(self.kt, "kt", strict=True))

    @classmethod
    def ideal(cls, kp: object, ti: object, td: object = 0, *, n: object, u_max: object = None,
              anti_windup: str = "clamping", kt: object = None) -> "PID":
        """``Kp(1 + 1/(Ti s) + Td s·N/(s + N))`` (``Ki = Kp/Ti``, ``Kd = Kp·Td``).

        Parameters
        ----------
        kp, ti, td : number or FreeGain
            Proportional gain, integral time [s] (> 0), derivative time [s] (>= 0).
        n : number
            Derivative-filter bandwidth [rad/s].
        u_max, anti_windup, kt
            As for :class:`PID`.

        Returns
        -------
        PID
        """
        return cls(kp, None, None, n=n, form="ideal", ti=ti, td=td, u_max=u_max, anti_windup=anti_windup, kt=kt)

    def gain_names(self) -> tuple[str, ...]:
        """``("kp", "ki", "kd")`` or, in ideal form, ``("kp", "ti", "td")``."""
        return ("kp", "ki", "kd") if self.form == "parallel" else ("kp", "ti", "td")

    def _replaced(self, changes: dict) -> "PID":
        if self.form == "ideal":
            changes = {**changes, "ki": None, "kd": None}
        return replace(self, **changes)

    @property
    def back_calculation_gain(self) -> Fraction:
        """The ``kt`` used by back-calculation."""
        self.require_fixed("the back-calculation gain")
        if self.kt is not None:
            return self.kt
        return self.ki / self.kp if self.kp > 0 and self.ki > 0 else Fraction(1)

    def law_params(self) -> tuple[float, ...]:
        """``(kp, ki, kd, n, u_max, kt)`` as floats for :func:`design.control.laws.pid_step`."""
        self.require_fixed("simulation")
        return (float(self.kp), float(self.ki), float(self.kd), float(self.n), as_float(self.u_max),
                float(self.back_calculation_gain))



@dataclass(frozen=True, slots=True)
class TransferFunctionController(Gains):
    """A fixed linear controller ``C(s) = num/den`` (descending powers of s), proper.

    Parameters
    ----------
    tf : TransferFunction
        ``C(s)``, exact.
    u_max : number, optional
        Actuator limit (recorded; the linear certificate does not model it).
    """

    tf: TransferFunction
    u_max: Fraction | None = field(default=None, kw_only=True)

    def __post_init__(self):
        if not isinstance(self.tf, TransferFunction):
            raise DesignError("tf", f"must be a design.TransferFunction, got {type(self.tf).__name__}")
        if self.tf.relative_degree < 0:
            raise DesignError("num", f"has degree {self.tf.num.degree} but den has degree {self.tf.den.degree}; "
                                     "a tf controller must be proper (deg num <= deg den)")
        object.__setattr__(self, "u_max", actuator_limit(self.u_max))


@dataclass(frozen=True, slots=True)
class LowPass:
    """First-order low-pass ``1/(τ s + 1)`` on the control signal, ``τ > 0`` [s].

    Parameters
    ----------
    tau : number
        Time constant [s], exact.
    """

    tau: Fraction

    def __post_init__(self):
        object.__setattr__(self, "tau", number(self.tau, "lpf_tau", strict=True))
