"""The study: its schema, the specs a study file is read into, the loader, and the builder of design values.

- :mod:`~reports.study.fields` — value validators and :func:`~reports.study.fields.parse_table`;
- :mod:`~reports.study.schema` — every key of a study file, its validator and default (declared once);
- :mod:`~reports.study.plant_spec`, :mod:`~reports.study.specs` — the frozen specs (``[plant]``,
  ``[dob]``, controllers, disturbances, settings, the whole :class:`Study`);
- :mod:`~reports.study.loader` — TOML → :class:`Study`;
- :mod:`~reports.study.builder` (with :mod:`~reports.study.disturbance_values`) — specs → design values, once;
- :mod:`~reports.study.summary` — what a study contains, as plain data;
- :mod:`~reports.study.errors` — :class:`StudyError`.

May import: :mod:`design` only (the values the builder makes); never :mod:`verify`
or the rest of :mod:`reports`, which all build on this package.
"""

from .errors import StudyError
from .loader import check_memory, load_study, loads_study, parse_study
from .plant_spec import DobSpec, PlantSpec
from .specs import ControllerSpec, DisturbanceSpec, SimulationSpec, Study, VerificationSpec

__all__ = [
    "Study", "PlantSpec", "DobSpec", "ControllerSpec", "DisturbanceSpec",
    "SimulationSpec", "VerificationSpec", "load_study", "loads_study", "parse_study", "check_memory", "StudyError",
]
