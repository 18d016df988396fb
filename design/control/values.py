"""Controller values: frozen, exact, one type per strategy (paper §VIII–XV), and the DOB.

The one module :mod:`verify` reads controller values from (as data). It
defines the disturbance observer and the simulated strategy, and re-exports
the controllers and gains defined by concept elsewhere:

- :mod:`design.control.gains` — :class:`FreeGain` and the validation of gains;
- :mod:`design.control.linear` — :class:`PID`,
  :class:`TransferFunctionController`, :class:`LowPass`;
- :mod:`design.control.sliding` — :class:`SMC`, :class:`MSMC`,
  :class:`PIDSMC`, :class:`ReachingRegion`;
- here: :class:`DOB` — nominal model ``Pn`` and its one exact Q-filter
  (:func:`design.control.qfilter.umeno_hori_q` or explicit); :class:`Strategy` — a
  simulated controller with optional low-pass filter and DOB; the unions
  :data:`Controller` and :data:`SimulatedController`.

Every number is exact (:class:`~fractions.Fraction`; a float is read through
its shortest decimal, :func:`design.plant.polynomial.exact`, so the decimal the
user typed is kept). Each gain is a number or a :class:`FreeGain` — exact
bounds and an optional start, what synthesis fills in: ``free_gains()``
names them in a stable order, ``with_gains()`` returns the value with them
filled in (validated). The simulator reads float views (:meth:`PID.law_params`,
``sliding_params``); the verifier reads the exact fields and recomputes every
polynomial itself.

This module and the ones it re-exports hold data only: they import
:mod:`design`'s polynomials, transfer functions, errors and the exact
Q-filter, so that :mod:`verify` can read these values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from design.errors import DesignError
from design.plant.transfer import TransferFunction
from .gains import FreeGain
from .linear import PID, LowPass, TransferFunctionController
from .qfilter import check_dob_buildable, umeno_hori_q
from .sliding import MSMC, PIDSMC, SMC, ReachingRegion

__all__ = ["FreeGain", "PID", "SMC", "MSMC", "PIDSMC", "TransferFunctionController", "ReachingRegion",
           "LowPass", "DOB", "Strategy", "Controller", "SimulatedController"]

#: The controllers the batch simulator runs.
SimulatedController = PID | SMC | MSMC | PIDSMC
#: Every controller value.
Controller = PID | SMC | MSMC | PIDSMC | TransferFunctionController


@dataclass(frozen=True, slots=True)
class DOB:
    """Disturbance observer: ``d̂ = Q/Pn·y_m − Q·u``, ``u = u_r − d̂`` (paper Fig. 1–2).

    The one Q-filter: the simulator runs ``q`` and the verifier certifies
    ``q.num``, ``q.den`` — the same exact coefficients.

    Parameters
    ----------
    pn : TransferFunction
        Nominal model, exact.
    q : TransferFunction
        The Q-filter, exact (:meth:`umeno_hori` builds the Umeno–Hori one).
    q_form : str
        How ``q`` was obtained, for reports: ``"binomial"``, ``"butterworth"``,
        ``"coefficients"`` or ``"explicit"``.

    Raises
    ------
    DesignError
        Unless ``reldeg Q >= reldeg Pn``, Q is strictly proper and stable and
        Pn minimum phase (:func:`design.control.qfilter.check_dob_buildable`).
    """

    pn: TransferFunction
    q: TransferFunction
    q_form: str = "explicit"

    def __post_init__(self):
        for name in ("pn", "q"):
            if not isinstance(getattr(self, name), TransferFunction):
                raise DesignError(f"dob.{name}", "must be a design.TransferFunction")
        if self.q_form not in ("binomial", "butterworth", "coefficients", "explicit"):
            raise DesignError("dob.q_form", f'must be "binomial", "butterworth", "coefficients" or "explicit", '
                                            f"got {self.q_form!r}")
        check_dob_buildable(self.pn, self.q)

    @classmethod
    def umeno_hori(cls, pn: TransferFunction, order: int, tau: object, relative_degree: int | None = None,
                   coefficients: str | Sequence[object] = "binomial") -> "DOB":
        """The DOB with the Umeno–Hori Q-filter (:func:`design.control.qfilter.umeno_hori_q`).

        Parameters
        ----------
        pn : TransferFunction
            Nominal model.
        order : int
            ``N`` of Q.
        tau : number
            Time constant [s] of Q.
        relative_degree : int, optional
            Of Q; default Pn's.
        coefficients : "binomial", "butterworth" or sequence of numbers
            The ``a_k`` of Q's denominator.

        Returns
        -------
        DOB
        """
        r = pn.relative_degree if relative_degree is None else relative_degree
        q = umeno_hori_q(order, tau, r, coefficients)
        return cls(pn, q, coefficients if isinstance(coefficients, str) else "coefficients")


@dataclass(frozen=True, slots=True)
class Strategy:
    """A controller with optional low-pass filter and DOB: what one run simulates.

    The signal chain is ``u_c = law(...)`` (sampled, zero-order hold) →
    ``u_r = LPF(u_c)`` (or ``u_c``) → ``u = u_r − d̂`` (or ``u_r``) → plant input
    ``u + d``.

    Parameters
    ----------
    controller : PID, SMC, MSMC or PIDSMC
        With every gain fixed.
    lpf : LowPass, optional
    dob : DOB, optional
    name : str
        Label; default from the type and the options.
    """

    controller: SimulatedController
    lpf: LowPass | None = None
    dob: DOB | None = None
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.controller, (PID, SMC, MSMC, PIDSMC)):
            raise DesignError("controller", f"must be PID, SMC, MSMC or PIDSMC, got {type(self.controller).__name__}")
        self.controller.require_fixed("simulation")
        if self.lpf is not None and not isinstance(self.lpf, LowPass):
            raise DesignError("lpf", f"must be a LowPass or None, got {type(self.lpf).__name__}")
        if self.dob is not None and not isinstance(self.dob, DOB):
            raise DesignError("dob", f"must be a DOB or None, got {type(self.dob).__name__}")
        if not self.name:
            base = {PID: "PID", SMC: "SMC", MSMC: "M-SMC", PIDSMC: "PID-SMC"}[type(self.controller)]
            object.__setattr__(self, "name", base + (" +LPF" if self.lpf else "") + (" +DOB" if self.dob else ""))
