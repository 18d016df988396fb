"""The summary of a study as plain data (the source of truth for every rendering).

:func:`study_summary` is pure: it reads a :class:`~reports.study.Study` and
returns a JSON-ready dict (numbers as floats, exact coefficients also as
``"p/q"`` strings, lists, ``None`` for gains left to synthesize). The command
line only renders it (:func:`summary_lines` gives the text form).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Mapping

from design import Poly

from .study import Study

__all__ = ["study_summary", "summary_lines"]


def _fraction(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Fraction):
        return float(value)
    return value


def _poly(p: Poly) -> list[float]:
    return [float(c) for c in p.coeffs]


def _bounds(lower, upper) -> dict[str, list]:
    return {
        "float": [[float(a), float(b)] for a, b in zip(lower, upper)],
        "exact": [[_fraction(a), _fraction(b)] for a, b in zip(lower, upper)],
    }


def study_summary(study: Study) -> dict[str, Any]:
    """What a study contains, as JSON-ready data.

    Parameters
    ----------
    study : Study

    Returns
    -------
    dict
        Keys ``name``, ``source``, ``plant`` (form, bounds in descending
        powers of s as floats and exact strings, order, relative degree,
        nominal centre), ``vertices`` (``count`` of distinct Kharitonov vertex
        plants, ``reason``, ``labels``), ``dob``, ``controllers`` (with
        ``missing_gains``), ``disturbances``, ``simulation``, ``verification``.

    Examples
    --------
    >>> import tomllib
    >>> from reports import parse_study
    >>> s = parse_study(tomllib.loads('''
    ... name = "demo"
    ... [plant]
    ... num = [24.0]
    ... den = [1.0, 9.0, 26.0, 24.0]
    ... tolerance = 0.2
    ... [[controller]]
    ... type = "smc"
    ... '''))
    >>> study_summary(s)["vertices"]["count"]
    8
    """
    family = study.plant.family
    vertices = family.vertices()
    nominal = family.nominal()
    dob = None
    if study.dob is not None:
        d = study.dob
        dob = {
            "pn_num": _poly(d.pn.num), "pn_den": _poly(d.pn.den), "pn_given": d.pn_given,
            "q_order": d.q_order, "q_tau": d.q_tau, "q_relative_degree": d.q_relative_degree,
            "q_coefficients": d.q_coefficients,
            "q_num": _poly(d.q.num) if d.q is not None else None,
            "q_den": _poly(d.q.den) if d.q is not None else None,
        }
    return {
        "name": study.name,
        "source": study.source,
        "plant": {
            "form": study.plant.form,
            "num_bounds": _bounds(family.num.lower, family.num.upper),
            "den_bounds": _bounds(family.den.lower, family.den.upper),
            "order": family.order,
            "relative_degree": family.relative_degree,
            "nominal": {"num": _poly(nominal.num), "den": _poly(nominal.den)},
        },
        "vertices": {
            "count": len(vertices),
            "reason": family.vertex_count_reason(),
            "labels": [v.label for v in vertices],
        },
        "dob": dob,
        "controllers": [
            {
                "name": c.name, "type": c.type, "dob": c.dob, "lpf_tau": c.lpf_tau, "u_max": c.u_max,
                "params": _plain(c.params), "missing_gains": list(c.missing_gains()),
            }
            for c in study.controllers
        ],
        "disturbances": [
            {"name": d.name, "type": d.type, "start": d.start, "offset": d.offset, "params": _plain(d.params)}
            for d in study.disturbances
        ],
        "simulation": {k: getattr(study.simulation, k) for k in study.simulation.__slots__},
        "verification": {k: getattr(study.verification, k) for k in study.verification.__slots__},
    }


def _interval_list(bounds: list[list[str]]) -> str:
    return ", ".join(f"[{a}, {b}]" if a != b else a for a, b in bounds)


def _params(params: Mapping[str, Any]) -> str:
    shown = []
    for k, v in params.items():
        if v is None:
            continue
        if isinstance(v, list):
            v = "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v) + "]"
        elif isinstance(v, float):
            v = f"{v:g}"
        shown.append(f"{k}={v}")
    return ", ".join(shown)


def summary_lines(summary: Mapping[str, Any]) -> list[str]:
    """Render :func:`study_summary`'s data as lines of text.

    Parameters
    ----------
    summary : mapping
        As returned by :func:`study_summary`.

    Returns
    -------
    list of str
    """
    plant = summary["plant"]
    lines = [
        f"study: {summary['name']} ({summary['source']})",
        f"plant ({plant['form']} form, order {plant['order']}, relative degree {plant['relative_degree']}), "
        "descending powers of s:",
        f"  num: {_interval_list(plant['num_bounds']['exact'])}",
        f"  den: {_interval_list(plant['den_bounds']['exact'])}",
        f"vertices: {summary['vertices']['reason']}",
    ]
    dob = summary["dob"]
    if dob is None:
        lines.append("dob: none")
    elif dob["q_num"] is not None:
        lines.append(f"dob: explicit Q, relative degree {dob['q_relative_degree']}")
    else:
        lines.append(
            f"dob: Q of order {dob['q_order']}, tau {dob['q_tau']:g} s, relative degree "
            f"{dob['q_relative_degree']}, {dob['q_coefficients']}"
            + ("" if dob["pn_given"] else "; Pn = box centre")
        )
    lines.append(f"controllers ({len(summary['controllers'])}):")
    for c in summary["controllers"]:
        extras = [f"lpf_tau={c['lpf_tau']:g}"] if c["lpf_tau"] is not None else []
        extras += [f"u_max={c['u_max']:g}"] if c["u_max"] is not None else []
        missing = ", ".join(c["missing_gains"]) if c["missing_gains"] else "none"
        given = ", ".join(x for x in [_params(c["params"]), *extras] if x)
        lines.append(
            f"  {c['name']} [{c['type']}{', with DOB' if c['dob'] else ''}]: {given or '-'}; "
            f"to synthesize: {missing}"
        )
    lines.append(f"disturbances ({len(summary['disturbances'])}):")
    for d in summary["disturbances"]:
        lines.append(f"  {d['name']} [{d['type']}]: start={d['start']:g}, offset={d['offset']:g}, {_params(d['params'])}")
    sim = summary["simulation"]
    lines.append(
        f"simulation: horizon {sim['horizon']:g} s, reference {sim['reference']:g}, "
        f"sample time {sim['sample_time']:g} s, noise std {sim['noise_std']:g}, seed {sim['seed']}"
    )
    ver = summary["verification"]
    lines.append(
        f"verification: margin {ver['margin']:g}, {ver['samples']} samples (seed {ver['seed']}), "
        f"lmi_margin {ver['lmi_margin']:g}"
    )
    return lines
