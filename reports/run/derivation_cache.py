"""A cache of a study's rendered derivation: the equations of an earlier run, keyed by what decides them.

The symbolic derivation of a study (:func:`reports.run.derive.derive_sections`,
sympy) and its rendering into equations (:func:`reports.render.content.equations_of`:
text, LaTeX, MathML, Typst) take seconds and give the same equations every
time for the same study and the same code. :func:`derivation_key` is the
SHA-256 of the inputs the derivation reads — the plant family, the DOB, every
controller's name, type, value, DOB flag and low-pass filter — and of the
source of the ``design``, ``reports`` and ``verify`` packages and the sympy
version, so that equations rendered by other code are never replayed.
:func:`cached_equations` and :func:`remember_equations` read and write them in
the cache folder (:func:`design.codegen.cache_folder`:
``$DOBSMC_CACHE``, else ``~/.cache/dobsmc``) as ``derivation.json``'s own
format (:func:`reports.render.content.equations_to_json`). Reading or writing
the cache never fails a run: an unreadable or foreign file is a miss.
:func:`study_derivation` is the report's derivation of a study: read from
the cache, or derived, rendered and remembered; it imports sympy (half a
second) only to derive.

Unlike the digital proof's hints (:mod:`reports.run.proof_cache`), cached
equations are not re-derived: they are report content, not a verdict, and
no certificate reads them.
"""

from __future__ import annotations

import hashlib
import json
import time
from types import MappingProxyType

from design.cache_file import read_cached, source_digest, write_cached
from reports.study.builder import StudyValues, build_controllers

from .derivation import Derivation

__all__ = ["study_derivation", "derivation_key", "cached_equations", "remember_equations"]

_FORMAT = "dobsmc-derivation-cache/1"

#: The packages whose source is part of the key.
_PACKAGES = ("design", "reports", "verify")


def _source_digest() -> str:
    """SHA-256 of every Python file of the dobsmc packages (paths and contents) and the sympy version."""
    return source_digest(_PACKAGES)


def derivation_key(study, controllers) -> str | None:
    """The SHA-256 of what a study's derivation reads, or None when it has no stable text form.

    Parameters
    ----------
    study : reports.study.specs.Study
    controllers : sequence of reports.study.builder.BuiltController
        The study's built controllers (the derivation reads their values).

    Returns
    -------
    str or None
        None when a value's ``repr`` is not a stable description (it names a
        memory address): such a study is derived every time.
    """
    text = repr((study.plant.family, study.dob,
                 [(c.name, c.type, c.value, c.dob, c.lpf) for c in controllers]))
    if " at 0x" in text:
        return None
    digest = hashlib.sha256()
    for part in (_FORMAT, _source_digest(), text):
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()


def cached_equations(key: str | None):
    """The equation groups remembered under ``key``, or None (a miss, an unreadable or foreign file).

    Parameters
    ----------
    key : str or None

    Returns
    -------
    tuple of reports.render.content.EquationGroup, or None
    """
    if key is None:
        return None
    from reports.render.content.equations import equations_from_json

    data = read_cached("derivation", key, _FORMAT)
    if data is None or data.get("key") != key:
        return None
    try:
        return equations_from_json(data["equations"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None


def remember_equations(key: str | None, equations) -> None:
    """Keep the equation groups of a derivation under ``key`` (nothing for None).

    Parameters
    ----------
    key : str or None
    equations : sequence of reports.render.content.EquationGroup
    """
    if key is None:
        return
    from reports.render.content.equations import equations_to_json

    write_cached("derivation", key, json.dumps({"format": _FORMAT, "key": key,
                                                "equations": equations_to_json(equations)}, ensure_ascii=False))


def study_derivation(study, values: StudyValues | None = None) -> Derivation:
    """The report's derivation of a study: its sections rendered as equations, once per study and code.

    The equations are read from the cache folder when the same study was
    derived by the same code before (:func:`reports.run.derivation_cache.derivation_key`);
    otherwise the sections are derived (:func:`reports.run.derive.derive_sections`), rendered
    (:func:`reports.render.content.equations_of`) and remembered.

    Parameters
    ----------
    study : reports.study.specs.Study
    values : reports.study.builder.StudyValues, optional
        The study's design values; its controllers are built here otherwise.

    Returns
    -------
    Derivation
        With :attr:`~Derivation.equations`; :attr:`~Derivation.sections` is
        None when they came from the cache.

    Raises
    ------
    DesignError
        If a derivation is impossible (e.g. Q's relative degree below Pn's).
    """
    t0 = time.perf_counter()
    controllers = build_controllers(study) if values is None else values.controllers
    key = derivation_key(study, controllers)
    equations = cached_equations(key)
    if equations is not None:
        return Derivation(None, MappingProxyType({"cache": time.perf_counter() - t0}), equations, True)
    from reports.render.content.equations import equations_of  # sympy: only when derived

    from . import derive

    derivation = derive.derive_sections(study, values)
    t1 = time.perf_counter()
    equations = equations_of(derivation.sections)
    remember_equations(key, equations)
    timings = {**derivation.timings, "equations": time.perf_counter() - t1}
    return Derivation(derivation.sections, MappingProxyType(timings), equations, False)
