"""The study layer's disturbance conversion: a ``[[disturbance]]`` spec → a design profile.

:mod:`design.simulation.disturbances` knows only its profile values (:class:`~design.simulation.disturbances.Step`,
:class:`~design.simulation.disturbances.Sine`, …), built from plain numbers; the mapping
from a study's :class:`reports.study.DisturbanceSpec` to those values lives
here, in the study layer, next to the other spec → value conversions.
"""

from __future__ import annotations

from design.simulation.disturbances import Disturbance, Sawtooth, Sine, Square, Staircase, Step
from design.errors import DesignError

__all__ = ["disturbance_from_spec"]

_PERIODIC = {"sine": Sine, "square": Square, "sawtooth": Sawtooth}


def disturbance_from_spec(spec, where: str = "disturbance") -> Disturbance:
    """Build the design profile of a study ``DisturbanceSpec``.

    Parameters
    ----------
    spec : reports.study.DisturbanceSpec
        ``.type`` (step, sine, square, sawtooth or staircase), ``.params``,
        ``.start`` [s] and ``.offset``.
    where : str
        Key path of the disturbance in the study, for error messages
        (``"disturbance[2]"``).

    Returns
    -------
    Disturbance
        A :class:`~design.simulation.disturbances.Step`, :class:`~design.simulation.disturbances.Sine`,
        :class:`~design.simulation.disturbances.Square`, :class:`~design.simulation.disturbances.Sawtooth`
        or :class:`~design.simulation.disturbances.Staircase`.

    Raises
    ------
    DesignError
        A value the profile rejects (its field prefixed with ``where``), or an
        unknown ``type``.
    """
    p = dict(spec.params)
    kind = spec.type
    try:
        if kind == "step":
            return Step(p["amplitude"], spec.start, spec.offset)
        if kind in _PERIODIC:
            freq = p.get("frequency") or 1.0 / p["period"]
            return _PERIODIC[kind](p["amplitude"], freq, spec.start, spec.offset)
        if kind == "staircase":
            return Staircase(p["step_time"], p.get("step_height"), p.get("levels"), spec.start, spec.offset)
    except DesignError as e:
        raise e.at(where) from e
    raise DesignError(f"{where}.type", f"must be step, sine, square, sawtooth or staircase, got {kind!r}")
