"""The derive runner: a study's symbolic derivations, as data.

:func:`derive_sections` computes them (pure; a frozen :class:`Derivation` of
:class:`reports.render.Section`); :mod:`reports.render` renders them as
text, LaTeX or JSON and ``dobsmc derive`` prints that
(:func:`reports.cli.commands.derive_output`). :func:`study_derivation` is the
study runner's: the report's equations (:func:`reports.render.content.equations_of`
of the sections), derived and rendered once and then read from the cache
folder (:mod:`reports.run.derivation_cache`) while the study and the code are
the same.

What is derived, for the study's plant family ``P = N/D``:

* the plant: the family, the nominal centre, the symbolic coefficients;
* with a ``[dob]``: Q (eq. 5/6) with DC gain, −3 dB bandwidth and the
  frequency where ``|1 − Q|`` crosses 1; the DOB loop of eq. (1)–(3) in
  general form and at ``P = Pn``;
* each ``pid``/``tf`` controller: ``C(s)``, the closed loop at the nominal
  plant (with DOB and low-pass filter as configured) and ``δ = F1·D + F2·N``
  with exact F1, F2;
* each ``smc``/``msmc``/``pidsmc`` controller: the surface S, the equivalent
  control for a constant and a time-varying reference (nominal model), the
  mismatch Δ in the interval coefficients, ``V̇ = S·Ṡ`` and the control law.
  Gains left to synthesis stay symbols.
"""

from __future__ import annotations

import time
from fractions import Fraction
from types import MappingProxyType

import sympy as sp

from design.control.values import MSMC, PID, PIDSMC, SMC, FreeGain, TransferFunctionController
from design.errors import DesignError
from design.symbolic import (
    characteristic_polynomial, check_relative_degree, conventional_surface, derive_sliding,
    dob_inner_loop, dob_loop, explicit_q, feedback_loop, generic_characteristic, pid_surface,
    pid_transfer, poly_expr, s, umeno_hori_q,
)
from design.symbolic.characteristic import POLY_SYMBOLS
from design.plant.transfer import TransferFunction

from reports.render import Entry, Section
from reports.study.builder import BuiltController, StudyValues, build_controllers
from .derivation import Derivation

__all__ = ["Derivation", "derive_sections", "controller_transfer"]


def _q_of(dob):
    if dob.q is not None:
        return explicit_q(dob.q)
    return umeno_hori_q(dob.q_order, dob.q_tau, dob.q_relative_degree, dob.q_coefficients or "binomial")


def _sym(value: object, symbol: str) -> sp.Expr:
    """A gain as sympy: the exact number, or ``symbol`` for a free gain (to be synthesized)."""
    if isinstance(value, FreeGain):
        return sp.Symbol(symbol)
    return sp.Rational(value.numerator, value.denominator)


def controller_transfer(value: PID | TransferFunctionController) -> TransferFunction | sp.Expr:
    """``C(s)`` of a PID or transfer-function controller value: exact when every gain is fixed, else sympy.

    Parameters
    ----------
    value : design.control.values.PID or TransferFunctionController
        Parallel ``kp, ki, kd`` or ideal ``kp, ti, td`` with derivative filter
        ``n``; free gains stay symbols.
    """
    if isinstance(value, TransferFunctionController):
        return value.tf
    n = sp.Rational(value.n.numerator, value.n.denominator)
    if value.form == "ideal":
        kp, ti, td = (_sym(getattr(value, k), k) for k in ("kp", "ti", "td"))
        ki, kd = kp / ti, kp * td
    else:
        kp, ki, kd = (_sym(getattr(value, k), k) for k in ("kp", "ki", "kd"))
    if all(x.is_Rational for x in (kp, ki, kd)):
        fr = lambda x: Fraction(int(x.p), int(x.q))  # noqa: E731
        return pid_transfer(fr(kp), fr(ki), fr(kd), value.n)
    return kp + ki / s + kd * n * s / (s + n)


def _tf_sym(tf: TransferFunction) -> sp.Expr:
    return poly_expr(tf.num.coeffs) / poly_expr(tf.den.coeffs)


def _plant_section(study) -> Section:
    fam = study.plant.family
    nominal = fam.nominal()
    return Section("Plant", (
        Entry("family", f"{fam.num}  /  {fam.den}", "coefficient intervals, descending powers of s"),
        Entry("P_nominal", _tf_sym(nominal), "centre of the box"),
        Entry("order", fam.order),
        Entry("relative degree", fam.relative_degree),
    ))


def _dob_sections(study, timings: dict) -> tuple[Section, ...]:
    dob = study.dob
    t0 = time.perf_counter()
    q = _q_of(dob)
    try:
        check_relative_degree(q, dob.pn)
    except DesignError as e:
        raise e.at("dob") from e
    generic = dob_inner_loop()
    nominal = dob_inner_loop(dob.pn, dob.pn, q)
    timings["dob"] = time.perf_counter() - t0
    q_entries = (
        Entry("Q", q.expr, f"{q.coefficients}, order {q.order}, relative degree {q.relative_degree}"
              + ("" if q.tau is None else f", tau = {float(q.tau):g} s")),
        Entry("Q(0)", q.dc_gain),
        Entry("bandwidth", f"{q.bandwidth():.6g} rad/s", "-3 dB"),
        Entry("|1 - Q| = 1 at", f"{q.sensitivity_crossover():.6g} rad/s", "disturbance attenuated below, amplified above"),
        Entry("P_n", _tf_sym(dob.pn)),
    )
    return (
        Section("Q-filter (eq. 5/6)", q_entries),
        Section("DOB loop, general form (eq. 1-3)", tuple(Entry(k, v) for k, v in generic.items())),
        Section("DOB loop at P = P_n", tuple(Entry(k, v) for k, v in nominal.items())),
    )


def _linear_controller_section(study, spec: BuiltController, timings: dict) -> Section:
    t0 = time.perf_counter()
    fam = study.plant.family
    P = fam.nominal()
    C = controller_transfer(spec.value)
    use_dob = spec.dob and study.dob is not None
    q = _q_of(study.dob) if use_dob else None
    lpf = None if spec.lpf is None else spec.lpf.tau
    C_loop = C
    if lpf is not None:
        tau = sp.Rational(lpf.numerator, lpf.denominator)
        C_expr = (_tf_sym(C) if isinstance(C, TransferFunction) else C) / (tau * s + 1)
        C_loop = C_expr
    entries = [Entry("C(s)", _tf_sym(C) if isinstance(C, TransferFunction) else C)]
    if lpf is not None:
        entries.append(Entry("LPF", 1 / (sp.Rational(lpf.numerator, lpf.denominator) * s + 1), "on the control signal"))
    loop = dob_loop(P, study.dob.pn, q, C_loop) if use_dob else feedback_loop(P, C_loop)
    where = "with DOB" if use_dob else "without DOB"
    entries += [Entry(k + " (nominal P)", v, where) for k, v in loop.items() if k.startswith(("y/", "u/r"))]
    if isinstance(C, TransferFunction):
        cp = characteristic_polynomial(C, nominal=study.dob.pn if use_dob else None, q=q, lpf_tau=lpf)
        entries += [
            Entry("delta (generic)", cp.generic, "derived from the block diagram"),
            Entry("F1", cp.F1), Entry("F2", cp.F2),
            Entry("delta (nominal P)", cp.delta(P)),
        ]
    else:
        kind = ("dob+controller" if use_dob else "controller") + ("+lpf" if lpf is not None else "")
        delta, F1, F2 = generic_characteristic(kind)
        num, den = sp.fraction(sp.cancel(sp.together(C)))
        g = POLY_SYMBOLS
        subs = {g["N_c"]: num, g["D_c"]: den}
        if use_dob:
            subs.update({g["N_n"]: poly_expr(study.dob.pn.num.coeffs), g["D_n"]: poly_expr(study.dob.pn.den.coeffs),
                         g["N_Q"]: poly_expr(q.tf.num.coeffs), g["D_Q"]: poly_expr(q.tf.den.coeffs)})
        if lpf is not None:
            subs[g["L"]] = sp.Rational(lpf.numerator, lpf.denominator) * s + 1
        entries += [
            Entry("delta (generic)", delta, "derived from the block diagram"),
            Entry("F1", sp.expand(F1.subs(subs)), "gains to be synthesized"),
            Entry("F2", sp.expand(F2.subs(subs)), "gains to be synthesized"),
        ]
    timings[spec.name] = time.perf_counter() - t0
    return Section(f"{spec.name} ({spec.type})", tuple(entries))


def _gain_or_none(value: object) -> Fraction | None:
    return None if isinstance(value, FreeGain) else value


def _sliding_section(study, spec: BuiltController, timings: dict) -> Section:
    t0 = time.perf_counter()
    fam = study.plant.family
    n, r = fam.order, fam.relative_degree
    c = spec.value
    notes = []
    if isinstance(c, PIDSMC):
        lambdas = [_gain_or_none(getattr(c, k)) for k in ("lambda1", "lambda2", "lambda3")]
        omega = None
        if r > 2:
            # the simulator's generalization (design.control.PIDSMC): S_r = (d/dt + ω)^(r−2) S_2, ω = λ1/λ3
            l1, l3 = lambdas[0], lambdas[2]
            omega = sp.Symbol("omega") if l1 is None or l3 is None else (l1 / l3 if l1 > 0 else 1)
            shown = omega if isinstance(omega, sp.Symbol) else f"{float(omega):g}"
            notes.append(Entry(
                "surface",
                f"relative degree {r}: S = (d/dt + omega)^{r - 2} (lambda1 e + lambda2 int e + lambda3 de/dt), "
                f"omega = lambda1/lambda3 = {shown}",
                "the generalization of design.controllers.PIDSMC",
            ))
        surface = pid_surface(r, *lambdas, omega=omega)
    else:
        surface = conventional_surface(r, None if "c" in c.free_gains() else list(c.c))
    d = derive_sliding(n, r, surface, fam.nominal())
    S = sp.Symbol("S")
    if isinstance(c, SMC):
        law = sp.Symbol("u_eq") + _sym(c.k, "K") * sp.sign(S)
    elif isinstance(c, MSMC) and c.switching == "tanh":
        law = sp.Symbol("u_eq") + _sym(c.k, "K") * sp.tanh(S / _sym(c.width, "phi"))
    elif isinstance(c, MSMC):
        law = sp.Symbol("u_eq") + _sym(c.k, "K") * S / (sp.Abs(S) + _sym(c.width, "epsilon"))
    else:
        law = sp.Symbol("u_eq") + _sym(c.k_sw, "K_sw") * sp.Function("sat")(S / _sym(c.phi, "phi"))
    v = ", ".join(str(x) for x in d.variables["v"])
    if spec.dob and study.dob is not None:
        notes.append(Entry(
            "with DOB", "u = u_eq + u_sw is the DOB's command u_r (eq. 1); at P = Pn the DOB is transparent, "
            "y = Pn u_r, so u_eq is derived for the plant alone",
        ))
    entries = (
        *notes,
        Entry("coordinates", f"{d.coordinates}: {v}"),
        Entry("S", d.S),
        Entry("u_eq (constant r)", d.u_eq_constant, "nominal model"),
        Entry("u_eq (time-varying r)", d.u_eq),
        Entry("dS/dt gain b", d.control_gain, "dS/dt = b*u_sw + Delta with u = u_eq + u_sw"),
        Entry("Delta", d.mismatch, "mismatch, interval coefficients q_k, p_k (ascending)"),
        # S*(b*u_sw + Delta at u = u_eq + u_sw) (design.symbolic.sliding): written with the two rows above, since
        # Delta expanded in place is a formula several screens wide
        Entry("S*dS/dt", S * (d.control_gain * d.variables["u_sw"] + sp.Symbol("Delta")),
              "V = S^2/2, u = u_eq + u_sw; Delta of the row above at u = u_eq + u_sw"),
        Entry("u", law),
    )
    timings[spec.name] = time.perf_counter() - t0
    return Section(f"{spec.name} ({spec.type})", entries)


def derive_sections(study, values: StudyValues | None = None) -> Derivation:
    """The derivations of a study as data, and the time each took.

    Parameters
    ----------
    study : reports.study.specs.Study
    values : reports.study.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.study.builder.build_study`); its controllers are built
        here otherwise.

    Returns
    -------
    Derivation

    Raises
    ------
    DesignError
        If a derivation is impossible (e.g. Q's relative degree below Pn's).
    """
    timings: dict[str, float] = {}
    sections = [_plant_section(study)]
    if study.dob is not None:
        sections += _dob_sections(study, timings)
    for spec in build_controllers(study) if values is None else values.controllers:
        if isinstance(spec.value, (PID, TransferFunctionController)):
            sections.append(_linear_controller_section(study, spec, timings))
        else:
            sections.append(_sliding_section(study, spec, timings))
    return Derivation(tuple(sections), MappingProxyType(timings))
