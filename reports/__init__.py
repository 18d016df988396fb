"""dobsmc reports: studies (TOML → validated values), summaries and the command line."""

from .errors import StudyError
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
]
