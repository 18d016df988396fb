"""dobsmc reports: the study layer, laid out in the order a study flows.

- :mod:`reports.study` — schema, specs, loader (TOML → validated specs) and the builder (specs → design values);
- :mod:`reports.run` — the runners (derive, simulate, verify, study): study in, frozen result out, no printing;
- :mod:`reports.result` — :class:`StudyResult` and its JSON forms (``results.json``, ``verify --json``);
- :mod:`reports.output` — output folders and the files written into them;
- :mod:`reports.render` — rendering (the derivations; HTML and PDF reports next);
- :mod:`reports.cli` — the ``dobsmc`` command line (parse, call a runner, print).

>>> from reports import load_study, run_study          # doctest: +SKIP
>>> result = run_study(load_study("examples/paper-third-order.toml"))  # doctest: +SKIP
>>> result.controllers[0].certified                     # doctest: +SKIP
True

:func:`run_study` (:mod:`reports.run.study`) and :func:`write_study`
(:mod:`reports.output.study_files`) are imported on first use, so that
``import reports`` stays light.
"""

import time as _time

#: ``time.perf_counter()`` when this package began to import: the first of dobsmc's modules a command loads
#: (:func:`reports.cli.timing.time_before_command`).
_import_started = _time.perf_counter()

from .result import RESULTS_FORMAT, StudyResult, results_schema  # noqa: E402
from .study import (
    StudyError,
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

_LAZY = {"run_study": "run.study", "write_study": "output.study_files"}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module

        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
