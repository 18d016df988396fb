"""dobsmc reports: studies (TOML → validated values), the study runner and its result, the command line.

>>> from reports import load_study, run_study          # doctest: +SKIP
>>> result = run_study(load_study("examples/paper-third-order.toml"))  # doctest: +SKIP
>>> result.controllers[0].certified                     # doctest: +SKIP
True

:func:`run_study` and :func:`write_study` (:mod:`reports.study_cmd`) are
imported on first use, so that ``import reports`` stays light.
"""

from .errors import StudyError
from .result import RESULTS_FORMAT, StudyResult, results_schema
from .study import (
    ControllerSpec,
    DisturbanceSpec,
    DobSpec,
    PlantSpec,
    SimulationSpec,
    Study,
    VerificationSpec,
    load_study,
    parse_study,
)

__all__ = [
    "StudyError", "Study", "PlantSpec", "DobSpec", "ControllerSpec", "DisturbanceSpec",
    "SimulationSpec", "VerificationSpec", "load_study", "parse_study",
    "run_study", "write_study", "StudyResult", "RESULTS_FORMAT", "results_schema",
]

_LAZY = {"run_study": "study_cmd", "write_study": "study_cmd"}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
