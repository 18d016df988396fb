"""The disturbance observer as the verifier sees it: exact polynomials, buildability re-checked.

A DOB (paper Fig. 2) has a nominal model ``Pn = Nn/Dn`` and a Q-filter
``Q = NQ/DQ``. The verifier takes their coefficients from the design's DOB
value (:class:`design.control.values.DOB`, read as data; its Q is the one
exact Q-filter of :func:`design.control.qfilter.umeno_hori_q`, which the simulator
runs too) and re-checks, exactly, that the DOB can be built: ``Pn`` minimum
phase, ``DQ`` Hurwitz, ``Q`` strictly proper, ``relQ >= relPn``
(:class:`DisturbanceObserver`). The loop it closes is
:func:`verify.robust.closed_loop.closed_loop`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from design.control.values import DOB
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from design.control.qfilter import umeno_hori_q

from verify.errors import VerifyError
from .routh import is_hurwitz

__all__ = ["DisturbanceObserver", "disturbance_observer_of", "disturbance_observer"]


@dataclass(frozen=True, slots=True)
class DisturbanceObserver:
    """A buildable disturbance observer: nominal model ``Pn = pn_num/pn_den``, filter ``Q``.

    Validated at construction: ``Pn`` minimum phase (exact Routh on
    ``pn_num``), ``q_den`` Hurwitz, ``Q`` proper, and
    ``relQ >= relPn``. Every failure raises :class:`VerifyError` naming the
    field and both relative degrees.
    """

    pn_num: Poly
    pn_den: Poly
    q_num: Poly
    q_den: Poly

    def __post_init__(self):
        for name in ("pn_num", "pn_den", "q_num", "q_den"):
            if not isinstance(getattr(self, name), Poly) or getattr(self, name).is_zero:
                raise VerifyError(f"dob.{name}", "must be a nonzero polynomial")
        rel_pn = self.pn_den.degree - self.pn_num.degree
        rel_q = self.q_den.degree - self.q_num.degree
        if rel_pn < 0:
            raise VerifyError("dob.pn_num", f"Pn is improper (relative degree {rel_pn}); it must be >= 0")
        if rel_q < rel_pn:
            raise VerifyError(
                "dob.q_relative_degree",
                f"Q has relative degree {rel_q} but Pn has relative degree {rel_pn}; "
                "Q/Pn is improper and the DOB cannot be built (need relQ >= relPn)",
            )
        if self.pn_num.degree > 0 and not is_hurwitz(self.pn_num, "dob.pn_num"):
            raise VerifyError(
                "dob.pn_num",
                f"Pn's numerator {self.pn_num} has a zero with Re >= 0; the DOB inverts Pn, "
                "so Pn must be minimum phase",
            )
        if rel_q < 1:
            raise VerifyError("dob.q_den", f"Q has relative degree {rel_q}; it must be strictly proper (>= 1)")
        if not is_hurwitz(self.q_den, "dob.q_den"):
            raise VerifyError("dob.q_den", f"Q's denominator {self.q_den} is not Hurwitz; Q must be a stable filter")


def disturbance_observer_of(dob: DOB) -> DisturbanceObserver:
    """The verifier's DOB from a design DOB value: the same coefficients, buildability re-checked exactly.

    Parameters
    ----------
    dob : design.control.values.DOB

    Returns
    -------
    DisturbanceObserver
    """
    if not isinstance(dob, DOB):
        raise VerifyError("dob", f"must be a design.control.values.DOB, got {type(dob).__name__}")
    return DisturbanceObserver(dob.pn.num, dob.pn.den, dob.q.num, dob.q.den)


def disturbance_observer(plant: IntervalPlant, *, q_order: int | None = None, q_tau: object = None,
                         q_relative_degree: int | None = None,
                         q_coefficients: str | Sequence[object] = "binomial",
                         pn_num: Sequence[object] | None = None, pn_den: Sequence[object] | None = None,
                         q_num: Sequence[object] | None = None, q_den: Sequence[object] | None = None
                         ) -> DisturbanceObserver:
    """A DOB for scripts and tests: the Umeno–Hori Q of :func:`design.control.qfilter.umeno_hori_q` or an explicit one.

    Parameters
    ----------
    plant : IntervalPlant
        Its box centre is the default nominal model.
    q_order, q_tau, q_relative_degree, q_coefficients
        The Umeno–Hori Q (binomial, Butterworth or given ``a_1 … a_N``);
        ``q_relative_degree`` defaults to ``Pn``'s relative degree.
    pn_num, pn_den : sequence of numbers, optional
        Nominal model; default the box centre.
    q_num, q_den : sequence of numbers, optional
        Explicit Q, instead of the Umeno–Hori one.

    Returns
    -------
    DisturbanceObserver
    """
    try:
        centre = plant.nominal()
        Nn = Poly(pn_num, "dob.pn_num") if pn_num is not None else centre.num
        Dn = Poly(pn_den, "dob.pn_den") if pn_den is not None else centre.den
        if (q_num is None) != (q_den is None):
            raise VerifyError("dob.q_num" if q_num is None else "dob.q_den", "give both q_num and q_den, or neither")
        if q_num is not None:
            NQ, DQ = Poly(q_num, "dob.q_num"), Poly(q_den, "dob.q_den")
        else:
            if q_order is None or q_tau is None:
                raise VerifyError("dob.q_order" if q_order is None else "dob.q_tau",
                                  "is required for the Umeno–Hori Q-filter (or give q_num and q_den)")
            rel = Dn.degree - Nn.degree if q_relative_degree is None else q_relative_degree
            q = umeno_hori_q(q_order, q_tau, rel, q_coefficients)
            NQ, DQ = q.num, q.den
    except DesignError as e:  # Poly's fields name the key already; umeno_hori_q's are inside [dob]
        raise VerifyError(e.field if e.field.startswith("dob.") else f"dob.{e.field}", e.detail) from e
    return DisturbanceObserver(Nn, Dn, NQ, DQ)
