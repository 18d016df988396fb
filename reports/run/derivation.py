"""The derivations of one study, as the runners pass them: the sections (sympy), their equations, the timings.

Its own module so that the cached path (:mod:`reports.run.derivation_cache`)
and the derivation itself (:mod:`reports.run.derive`, sympy) share it
without importing each other's side.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

__all__ = ["Derivation"]


@dataclass(frozen=True, slots=True)
class Derivation:
    """The derivations of one study.

    Attributes
    ----------
    sections : tuple of Section or None
        What :mod:`reports.render` renders; None when the equations were read
        from the cache (:func:`study_derivation`), which keeps no sympy form.
    timings : mapping of str to float
        Seconds per part: ``"dob"`` and each controller's name
        (:func:`study_derivation` adds ``"equations"``, the rendering, or
        ``"cache"``, the read).
    equations : tuple of reports.render.content.EquationGroup or None
        The sections rendered as the report's equations
        (:func:`reports.render.content.equations_of`); None when not rendered.
    cached : bool
        True when :attr:`equations` were read from the cache folder.
    """

    sections: tuple | None
    timings: Mapping[str, float]
    equations: tuple | None = None
    cached: bool = False
