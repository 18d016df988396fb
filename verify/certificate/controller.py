"""An entry's controller parameters: the one record both of its loops are rebuilt from.

The continuous-time loop of an entry is ``Nc/Dc`` (``inputs.controller.num``,
``den``, low-pass filter folded in); the digital loop runs the controller's
discrete law, which needs what ``Nc/Dc`` does not say (the derivative
filter ``N`` with ``Kd = 0``, the sliding laws' model and switching, the
low-pass ``τ`` apart from ``Dc``). So a linear entry also records the
controller *value*'s parameters (``inputs.controller.parameters``, exact
rational strings), and the re-check rebuilds from them

* the linear controller (:func:`verify.robust.linear_controller.linear_controller`),
  which must be the entry's ``num``, ``den`` and ``description`` — so the
  parameters are bound to the loop the continuous verdict is about;
* the discrete law (:func:`verify.digital.loop.digital_law`), which the
  entry's ``"digital"`` block must record exactly (:mod:`verify.certificate.digital`).

:func:`entry_loop` is that rebuild, shared by the writer (the digital block's
reason is derived from it) and the re-check.

Parameters by type (``lpf_tau`` in every one, null without a filter):

* ``pid`` — ``kp, ki, kd, n, form`` and, in ideal form, ``ti, td`` (else null);
* ``msmc`` — ``c`` (list), ``k, switching, width, model_num, model_den``
  (the model null when the box centre is the model);
* ``pidsmc`` — ``lambda1, lambda2, lambda3, k_sw, phi, omega,
  model_num, model_den``;
* ``tf`` — ``num, den`` (before the low-pass filter).

Fields that change neither loop (``u_max``, anti-windup, ``d_max``, the
reaching region) are not recorded: both certificates are of the loop without
saturation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from design.control.values import MSMC, PID, PIDSMC, LowPass, TransferFunctionController
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.plant.transfer import TransferFunction

from verify.digital.loop import DigitalLaw, digital_law
from verify.errors import VerifyError
from verify.robust.linear_controller import LinearController, linear_controller
from verify.robust.observer import DisturbanceObserver
from verify.verdict import NotApplicable
from .canonical import rational_string as _q, rational_strings as _qs
from .fields import Malformed, exact_keys, interval_plant, optional_rational, polynomial, rational, rationals, text

__all__ = ["controller_parameters_json", "controller_value", "EntryLoop", "entry_loop", "NO_LAW_RECORDED"]

#: Why an entry without controller parameters has no discrete law bound to it.
NO_LAW_RECORDED = ("no discrete law is bound to this entry: it records no parameters of its controller (see the "
                   "entry's reason)")

_KEYS = {
    "pid": ("kp", "ki", "kd", "n", "form", "ti", "td"),
    "msmc": ("c", "k", "switching", "width", "model_num", "model_den"),
    "pidsmc": ("lambda1", "lambda2", "lambda3", "k_sw", "phi", "omega", "model_num", "model_den"),
    "tf": ("num", "den"),
}


def controller_parameters_json(value: object, lpf: LowPass | None) -> dict | None:
    """The ``inputs.controller.parameters`` of a controller value with every gain fixed (None for other types).

    Parameters
    ----------
    value : design.control.values.Controller
    lpf : design.control.values.LowPass or None

    Returns
    -------
    dict or None
        Rational strings; None for a type without a linear loop (plain SMC) or with free gains.
    """
    opt = lambda v: None if v is None else _q(v)
    if value.free_gains():
        return None
    out: dict[str, Any]
    if isinstance(value, PID):
        ideal = value.form == "ideal"
        out = {"kp": _q(value.kp), "ki": None if ideal else _q(value.ki), "kd": None if ideal else _q(value.kd),
               "n": _q(value.n), "form": value.form, "ti": opt(value.ti) if ideal else None,
               "td": opt(value.td) if ideal else None}
    elif isinstance(value, (MSMC, PIDSMC)):
        model = value.model
        out = ({"c": _qs(value.c), "k": _q(value.k), "switching": value.switching, "width": _q(value.width)}
               if isinstance(value, MSMC) else
               {"lambda1": _q(value.lambda1), "lambda2": _q(value.lambda2), "lambda3": _q(value.lambda3),
                "k_sw": _q(value.k_sw), "phi": _q(value.phi), "omega": opt(value.omega)})
        out["model_num"] = None if model is None else _qs(model.num.coeffs)
        out["model_den"] = None if model is None else _qs(model.den.coeffs)
    elif isinstance(value, TransferFunctionController):
        out = {"num": _qs(value.tf.num.coeffs), "den": _qs(value.tf.den.coeffs)}
    else:
        return None
    out["lpf_tau"] = None if lpf is None else _q(lpf.tau)
    return out


def controller_value(parameters: Any, kind: str) -> tuple[object, LowPass | None]:
    """The controller value and low-pass filter an entry's ``parameters`` record.

    Parameters
    ----------
    parameters : object
        The parsed ``inputs.controller.parameters``.
    kind : str
        The entry's ``type``.

    Returns
    -------
    (design.control.values.Controller, LowPass or None)

    Raises
    ------
    verify.certificate.fields.Malformed
        Unknown type, wrong keys, or values the controller refuses.
    """
    field = "inputs.controller.parameters"
    if kind not in _KEYS:
        raise Malformed(f"{field}: recorded for type {kind!r}; only {sorted(_KEYS)} have parameters")
    p = exact_keys(parameters, frozenset({*_KEYS[kind], "lpf_tau"}), field)
    q = lambda k: rational(p[k], f"{field}.{k}")
    oq = lambda k: optional_rational(p[k], f"{field}.{k}")
    model = None
    if kind in ("msmc", "pidsmc") and (p["model_num"] is not None or p["model_den"] is not None):
        model = (polynomial(p["model_num"], f"{field}.model_num"), polynomial(p["model_den"], f"{field}.model_den"))
    try:
        if kind == "pid":
            form = text(p["form"], f"{field}.form")
            value = PID(q("kp"), oq("ki"), oq("kd"), n=q("n"), form=form, ti=oq("ti"), td=oq("td"))
        elif kind == "tf":
            value = TransferFunctionController(TransferFunction(polynomial(p["num"], f"{field}.num"),
                                                                polynomial(p["den"], f"{field}.den")))
        else:
            tf = None if model is None else TransferFunction(*model)
            if kind == "msmc":
                value = MSMC(tuple(rationals(p["c"], f"{field}.c")), q("k"), text(p["switching"], f"{field}.switching"),
                             q("width"), model=tf)
            else:
                value = PIDSMC(q("lambda1"), q("lambda2"), q("lambda3"), q("k_sw"), q("phi"), omega=oq("omega"),
                               model=tf)
        tau = oq("lpf_tau")
        return value, None if tau is None else LowPass(tau)
    except DesignError as e:
        raise Malformed(f"{field}: {e}") from e


@dataclass(frozen=True, slots=True)
class EntryLoop:
    """What an entry's inputs say of its loops, rebuilt: the digital block must be of these.

    Attributes
    ----------
    law : DigitalLaw or NotApplicable
        The controller's discrete law (:func:`verify.digital.loop.digital_law` of the
        recorded parameters), or why there is none (:data:`NO_LAW_RECORDED`
        without parameters).
    dob : DisturbanceObserver or None
        The entry's DOB.
    dob_recorded : bool
        False for an entry whose inputs do not record a DOB (a not-verified
        entry): then nothing binds a digital block's DOB, and its law must be
        absent.
    linear : LinearController or None
        The linear controller rebuilt from the parameters (None without them).
    """

    law: DigitalLaw | NotApplicable
    dob: DisturbanceObserver | None
    dob_recorded: bool
    linear: LinearController | None


def entry_loop(inputs: Any, kind: str) -> EntryLoop:
    """Rebuild an entry's discrete law, DOB and linear controller from its ``inputs`` alone.

    Parameters
    ----------
    inputs : object
        The entry's parsed ``inputs``.
    kind : str
        The entry's ``type``.

    Returns
    -------
    EntryLoop

    Raises
    ------
    verify.certificate.fields.Malformed
        A malformed field, or parameters the controller or the verifier refuses.
    """
    if not isinstance(inputs, Mapping):
        raise Malformed("inputs: must be an object")
    c = inputs.get("controller")
    parameters = c.get("parameters") if isinstance(c, Mapping) else None
    d = inputs.get("dob")
    dob = None
    if d is not None:
        d = exact_keys(d, frozenset({"pn_num", "pn_den", "q_num", "q_den"}), "inputs.dob")
        dob = DisturbanceObserver(*(polynomial(d[k], f"inputs.dob.{k}")
                                    for k in ("pn_num", "pn_den", "q_num", "q_den")))
    if parameters is None:
        return EntryLoop(NotApplicable(NO_LAW_RECORDED), dob, "dob" in inputs, None)
    if "plant" not in inputs:
        raise Malformed("inputs.controller.parameters: recorded without the plant box")
    plant: IntervalPlant = interval_plant(inputs["plant"])
    value, lpf = controller_value(parameters, kind)
    try:
        return EntryLoop(digital_law(value, plant, lpf=lpf), dob, "dob" in inputs,
                         linear_controller(value, plant, lpf=lpf))
    except VerifyError as e:
        raise Malformed(f"inputs.controller.parameters: {e}") from e
