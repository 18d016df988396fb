"""The summary of a study as plain data (the source of truth for every rendering).

:func:`study_summary` is pure: it reads a :class:`~reports.study.specs.Study` and
returns a JSON-ready dict (numbers as floats, exact coefficients also as
``"p/q"`` strings, lists, ``None`` for gains left to synthesize). The command
line only renders it (:func:`summary_lines` gives the text form).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any, Mapping

from design import Poly

from .builder import StudyValues, build_controllers
from .specs import Study

__all__ = ["study_summary"]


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


def study_summary(study: Study, values: StudyValues | None = None) -> dict[str, Any]:
    """What a study contains, as JSON-ready data.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues, optional
        The study's design values, when the caller has built them
        (:func:`reports.study.builder.build_study`; they name each
        controller's ``missing_gains``); its controllers are built here otherwise.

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
    built_controllers = build_controllers(study) if values is None else values.controllers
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
                "params": _plain(c.params), "missing_gains": list(built.value.free_gains()),
            }
            for c, built in zip(study.controllers, built_controllers)
        ],
        "disturbances": [
            {"name": d.name, "type": d.type, "start": d.start, "offset": d.offset, "params": _plain(d.params)}
            for d in study.disturbances
        ],
        "simulation": {k: getattr(study.simulation, k) for k in study.simulation.__slots__},
        "verification": {k: getattr(study.verification, k) for k in study.verification.__slots__},
    }
