"""dobsmc design: polynomials, transfer functions, interval plants and controllers.

Coefficients are in descending powers of s throughout.
"""

from .dc_motor import DCMotor, dc_motor, dc_motor_family
from .errors import DesignError, ImproperPlantError, IntervalError, InvalidCoefficientError
from .interval import IntervalPoly
from .plant import IntervalPlant, VertexPlant
from .polynomial import Poly, exact
from .transfer import (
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
