"""The plant family and the disturbance observer of a study (``[plant]``, ``[dob]``).

``[plant]`` takes exactly one of three forms — ``num``/``den``/``tolerance``
(with optional per-polynomial ``num_tolerance``/``den_tolerance``),
``num_bounds``/``den_bounds``, or ``[plant.dc_motor]`` — and is built with
:mod:`design`; its :class:`~design.DesignError` s are re-raised as
:class:`~reports.study.errors.StudyError` with the study's key path. ``[dob]``
gives the nominal model ``Pn`` (default the box centre) and the Q-filter,
generated (``q_order``, ``q_tau``) or explicit (``q_num``, ``q_den``), and
checks that the DOB can be built (:func:`design.control.qfilter.check_dob_buildable`:
Pn proper and minimum phase, Q strictly proper, stable and of relative degree
at least Pn's). Coefficients in descending powers of s.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping


from design import DesignError, IntervalPlant, TransferFunction, dc_motor_family
from design import limits
from design.plant.dc_motor import PARAMETERS
from design.control.qfilter import check_dob_buildable, umeno_hori_q

from .errors import StudyError, show
from .fields import REQUIRED, Field, choice, integer, number, number_list, number_or_list, parse_table

__all__ = ["PlantSpec", "DobSpec", "PLANT_FORMS", "parse_plant", "parse_dob"]

PLANT_FORMS = MappingProxyType({
    "nominal": ("num", "den", "tolerance", "num_tolerance", "den_tolerance"),
    "bounds": ("num_bounds", "den_bounds"),
    "dc_motor": ("dc_motor",),
})


def _frozen(mapping: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping))


# --------------------------------------------------------------------------- plant


@dataclass(frozen=True, slots=True)
class PlantSpec:
    """The plant family and how the study file gave it.

    Parameters
    ----------
    family : design.IntervalPlant
        The exact coefficient box.
    form : {"nominal", "bounds", "dc_motor"}
        ``num``/``den``/``tolerance``; ``num_bounds``/``den_bounds``; or
        ``[plant.dc_motor]`` (the box containing every physical motor: sound
        but conservative, because the coefficients are dependent).
    values : mapping
        The keys as given (lists as tuples), read-only.
    """

    family: IntervalPlant
    form: str
    values: Mapping[str, Any]

    def __post_init__(self):
        if not isinstance(self.family, IntervalPlant):
            raise StudyError("plant", f"family must be a design.IntervalPlant, got {type(self.family).__name__}")
        if self.form not in PLANT_FORMS:
            raise StudyError("plant", f"form must be one of {', '.join(PLANT_FORMS)}, got {show(self.form)}")
        object.__setattr__(self, "values", _frozen(self.values))

    @property
    def relative_degree(self) -> int:
        """``deg D − deg N`` of the nominal model (the box centre): every member's, unless the
        numerator's leading interval contains 0 (see :attr:`design.IntervalPlant.relative_degree_range`)."""
        return self.family.relative_degree


def _pairs(value: object, path: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list) or not value:
        raise StudyError(path, f"must be a non-empty list of [lower, upper] pairs, got {show(value)}")
    pair = number()
    out = []
    for i, item in enumerate(value):
        if not isinstance(item, list) or len(item) != 2:
            raise StudyError(f"{path}[{i}]", f"must be a [lower, upper] pair of finite numbers, got {show(item)}")
        out.append((pair(item[0], f"{path}[{i}][0]"), pair(item[1], f"{path}[{i}][1]")))
    return tuple(out)


def _dc_tolerance(value: object, path: str) -> object:
    if isinstance(value, dict):
        fields = {p: Field(number(0)) for p in PARAMETERS}
        given = parse_table(value, fields, path)
        return _frozen({k: v for k, v in given.items() if v is not None})
    return number(0)(value, path)


_NOMINAL_FIELDS = MappingProxyType({
    "num": Field(number_list(), REQUIRED, doc="nominal numerator"),
    "den": Field(number_list(), REQUIRED, doc="nominal denominator"),
    "tolerance": Field(number(0), doc="relative tolerance of every coefficient"),
    "num_tolerance": Field(number_or_list(0), doc="numerator tolerance, one or per coefficient"),
    "den_tolerance": Field(number_or_list(0), doc="denominator tolerance, one or per coefficient"),
})
_BOUNDS_FIELDS = MappingProxyType({
    "num_bounds": Field(_pairs, REQUIRED, doc="[[lower, upper], ...] of the numerator"),
    "den_bounds": Field(_pairs, REQUIRED, doc="[[lower, upper], ...] of the denominator"),
})
_DC_MOTOR_FIELDS = MappingProxyType({
    **{p: Field(number(), REQUIRED, doc="physical parameter") for p in PARAMETERS},
    "tolerance": Field(_dc_tolerance, 0.0, doc="relative tolerance, a number or a table per parameter"),
})


def parse_plant(table: object) -> PlantSpec:
    """Validate a ``[plant]`` table and build its family.

    Parameters
    ----------
    table : object
        The parsed ``[plant]`` table.

    Returns
    -------
    PlantSpec

    Raises
    ------
    StudyError
        For an unknown key, mixed or missing forms, a bad value, or a
        :class:`~design.DesignError` (chained with ``from``).
    """
    allowed = [k for keys in PLANT_FORMS.values() for k in keys]
    if not isinstance(table, dict):
        raise StudyError("plant", f"must be a table, got {show(table)}")
    for key in table:
        if key not in allowed:
            raise StudyError(f"plant.{key}", f"unknown key; allowed keys: {', '.join(allowed)}")
    used = {form: [k for k in keys if k in table] for form, keys in PLANT_FORMS.items()}
    used = {form: keys for form, keys in used.items() if keys}
    if len(used) != 1:
        if not used:
            raise StudyError(
                "plant",
                "give one form: num + den + tolerance, num_bounds + den_bounds, or [plant.dc_motor]",
            )
        mixed = " with ".join(f"{', '.join(keys)} ({form} form)" for form, keys in used.items())
        raise StudyError("plant", f"mixes {mixed}; give exactly one form")
    (form,) = used
    try:
        if form == "nominal":
            v = parse_table(table, _NOMINAL_FIELDS, "plant")
            tol = {}
            for poly in ("num", "den"):
                t = v[f"{poly}_tolerance"] if v[f"{poly}_tolerance"] is not None else v["tolerance"]
                if t is None:
                    raise StudyError(
                        "plant.tolerance",
                        f"is required unless num_tolerance and den_tolerance are both given ({poly} has none)",
                    )
                if isinstance(t, tuple) and len(t) != len(v[poly]):
                    raise StudyError(
                        f"plant.{poly}_tolerance",
                        f"has {len(t)} entries for {len(v[poly])} coefficients of {poly}; "
                        "give one number or one per coefficient",
                    )
                tol[poly] = t
            family = IntervalPlant.from_nominal(v["num"], v["den"], tol)
            values = {k: x for k, x in v.items() if x is not None}
        elif form == "bounds":
            v = parse_table(table, _BOUNDS_FIELDS, "plant")
            family = IntervalPlant.from_bounds(v["num_bounds"], v["den_bounds"])
            values = v
        else:
            v = parse_table(table["dc_motor"], _DC_MOTOR_FIELDS, "plant.dc_motor")
            tolerance = v["tolerance"]
            family = dc_motor_family(
                *(v[p] for p in PARAMETERS),
                tolerance=dict(tolerance) if isinstance(tolerance, Mapping) else tolerance,
            )
            values = {"dc_motor": _frozen(v)}
    except DesignError as e:
        raise StudyError(_plant_path(e.field, table), e.detail) from e
    return PlantSpec(family, form, values)


def _plant_path(field: str, table: Mapping[str, Any]) -> str:
    """Map a :mod:`design` field (``plant.num.tolerance``) to the study key path."""
    if not field.startswith("plant"):
        field = f"plant.{field}" if field else "plant"
    for poly in ("num", "den"):
        if field.startswith(f"plant.{poly}.tolerance"):
            key = f"{poly}_tolerance" if f"{poly}_tolerance" in table else "tolerance"
            return f"plant.{key}"
    return field.replace("plant.dc_motor.num", "plant.dc_motor").replace("plant.dc_motor.den", "plant.dc_motor")


# --------------------------------------------------------------------------- DOB


@dataclass(frozen=True, slots=True)
class DobSpec:
    """The disturbance observer: nominal model ``Pn`` and Q-filter.

    Parameters
    ----------
    pn : design.TransferFunction
        Nominal model (default: the centre of the plant box). Must be proper
        and minimum phase (the DOB inverts it).
    q_relative_degree : int
        Relative degree of Q, at least Pn's so that ``Q/Pn`` is proper.
    q_order : int, optional
        Order of the generated Q (``None`` when Q is explicit).
    q_tau : float, optional
        Time constant [s] of the generated Q.
    q_coefficients : {"binomial", "butterworth"}, optional
        Denominator of the generated Q: ``(τs + 1)^n`` or Butterworth in τs.
    q : design.TransferFunction, optional
        An explicit Q (``q_num``/``q_den``); then q_order and q_tau are None.
    pn_given : bool
        True if ``pn_num``/``pn_den`` were given.
    """

    pn: TransferFunction
    q_relative_degree: int
    q_order: int | None = None
    q_tau: float | None = None
    q_coefficients: str | None = "binomial"
    q: TransferFunction | None = None
    pn_given: bool = False

    def __post_init__(self):
        if not isinstance(self.pn, TransferFunction):
            raise StudyError("dob.pn_num", "Pn must be a design.TransferFunction")
        if (self.q is None) == (self.q_order is None):
            raise StudyError("dob", "give either q_order and q_tau (generated Q) or q_num and q_den (explicit Q)")
        if self.q is None:
            _q_order(self.q_order, "dob.q_order")
            number(0, strict=True)(self.q_tau, "dob.q_tau")
            choice("binomial", "butterworth")(self.q_coefficients, "dob.q_coefficients")
            if self.q_relative_degree > self.q_order:
                raise StudyError(
                    "dob.q_relative_degree",
                    f"must be <= q_order = {self.q_order}, got {self.q_relative_degree}",
                )
        integer(0)(self.q_relative_degree, "dob.q_relative_degree")
        try:
            check_dob_buildable(self.pn, self.filter)
        except DesignError as e:
            raise StudyError(self._key(e.field), e.detail) from e

    def _key(self, field: str) -> str:
        """The study key of a buildability error (a default Pn is the whole ``[dob]``'s choice)."""
        if field == "dob.pn_num" and not self.pn_given:
            return "dob"
        if field == "dob.q_relative_degree" and self.q is not None:
            return "dob.q_den"
        return field

    @property
    def filter(self) -> TransferFunction:
        """The Q-filter: the explicit one, or the Umeno–Hori form of ``q_order``, ``q_tau``, ``q_coefficients``."""
        if self.q is not None:
            return self.q
        try:
            return umeno_hori_q(self.q_order, float(self.q_tau), self.q_relative_degree,
                                self.q_coefficients or "binomial")
        except DesignError as e:
            raise StudyError(f"dob.{e.field}", e.detail) from e

    @property
    def explicit_q(self) -> bool:
        """True if Q was given as ``q_num``/``q_den``."""
        return self.q is not None


_DOB_FIELDS = MappingProxyType({
    "q_order": Field(lambda value, path: _q_order(value, path), doc="order of Q (design.limits.MAX_Q_ORDER)"),
    "q_tau": Field(number(0, strict=True), doc="time constant of Q [s]"),
    "q_relative_degree": Field(integer(0), doc="relative degree of Q, default the plant's"),
    "q_coefficients": Field(choice("binomial", "butterworth"), doc="denominator of Q"),
    "pn_num": Field(number_list(), doc="nominal model numerator"),
    "pn_den": Field(number_list(), doc="nominal model denominator"),
    "q_num": Field(number_list(), doc="explicit Q numerator"),
    "q_den": Field(number_list(), doc="explicit Q denominator"),
})


def _q_order(value: object, path: str) -> int:
    """``dob.q_order``: an integer in [1, MAX_Q_ORDER], with the reason for the upper limit."""
    try:
        return integer(1, limits.MAX_Q_ORDER)(value, path)
    except StudyError as e:
        raise StudyError(path, f"{e.detail} (design.limits.MAX_Q_ORDER: beyond it the floating-point "
                               "poles of Q's multiple pole are off by more than 10 %)") from e


def _both_or_neither(v: Mapping[str, Any], a: str, b: str) -> bool:
    if (v[a] is None) != (v[b] is None):
        missing = a if v[a] is None else b
        raise StudyError(f"dob.{missing}", f"is required when {b if missing == a else a} is given")
    return v[a] is not None


def _transfer(num: tuple, den: tuple, path: str) -> TransferFunction:
    try:
        return TransferFunction(num, den)
    except DesignError as e:
        raise StudyError(f"{path}_{e.field}" if e.field in ("num", "den") else path, e.detail) from e


def parse_dob(table: object, plant: PlantSpec) -> DobSpec:
    """Validate a ``[dob]`` table against the plant.

    Parameters
    ----------
    table : object
        The parsed ``[dob]`` table.
    plant : PlantSpec
        Gives the default Pn (the box centre) and Q's default relative degree.

    Returns
    -------
    DobSpec
    """
    v = parse_table(table, _DOB_FIELDS, "dob")
    pn_given = _both_or_neither(v, "pn_num", "pn_den")
    pn = _transfer(v["pn_num"], v["pn_den"], "dob.pn") if pn_given else plant.family.nominal()
    if _both_or_neither(v, "q_num", "q_den"):
        for key in ("q_order", "q_tau", "q_relative_degree", "q_coefficients"):
            if v[key] is not None:
                raise StudyError(f"dob.{key}", "is not allowed with an explicit Q (q_num, q_den)")
        q = _transfer(v["q_num"], v["q_den"], "dob.q")
        return DobSpec(pn, q.relative_degree, q=q, q_coefficients=None, pn_given=pn_given)
    for key in ("q_order", "q_tau"):
        if v[key] is None:
            raise StudyError(f"dob.{key}", "is required unless an explicit Q (q_num, q_den) is given")
    r = v["q_relative_degree"] if v["q_relative_degree"] is not None else plant.relative_degree
    return DobSpec(
        pn, r, q_order=v["q_order"], q_tau=v["q_tau"],
        q_coefficients=v["q_coefficients"] or "binomial", pn_given=pn_given,
    )
