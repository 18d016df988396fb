"""dobsmc design: polynomials, transfer functions, interval plants and controllers.

Coefficients are in descending powers of s throughout.
"""

from design.plant.dc_motor import DCMotor, dc_motor, dc_motor_family
from .errors import DesignError, ImproperPlantError, IntervalError, InvalidCoefficientError
from design.plant.interval import IntervalPoly
from design.plant.interval_plant import IntervalPlant, VertexPlant
from design.plant.polynomial import Poly, exact
from design.plant.transfer import (
    StateSpace,
    TransferFunction,
    controllable_canonical,
    from_control,
    from_scipy,
    to_control,
    to_scipy,
)

__all__ = [
    "DCMotor", "dc_motor", "dc_motor_family",
    "DesignError", "ImproperPlantError", "IntervalError", "InvalidCoefficientError",
    "IntervalPoly", "IntervalPlant", "VertexPlant", "Poly", "exact",
    "StateSpace", "TransferFunction", "controllable_canonical",
    "from_control", "from_scipy", "to_control", "to_scipy",
]
