"""dobsmc design: plants, controllers, the simulator, symbolic derivations and gain synthesis.

One subpackage per capability, each importing only those before it:

- :mod:`design.plant` — exact polynomials, transfer functions, interval plants, the DC motor;
- :mod:`design.control` — the controller values (gains exact or free), the Q-filter, the control laws;
- :mod:`design.simulation` — disturbances and the batch simulator of the digital loop, metrics;
- :mod:`design.symbolic` — sympy derivations of the closed loops and equivalent controls;
- :mod:`design.synthesis` — CasADi/IPOPT gain synthesis over the vertex plants.

At the root: :mod:`design.errors` (the one error base of dobsmc),
:mod:`design.limits` (size limits on input), :mod:`design.solver_info` and
:mod:`design.codegen` (generated C compiled once into the cache folder).
This package may import numpy, scipy, sympy and casadi, never :mod:`verify`
or :mod:`reports` (synthesis takes its certifier as an argument).
Coefficients are in descending powers of s throughout. The plant values
are re-exported here (``from design import IntervalPlant``).
"""

from .errors import DesignError, ImproperPlantError, IntervalError, InvalidCoefficientError
from .plant.dc_motor import DCMotor, dc_motor, dc_motor_family
from .plant.interop import from_control, from_scipy, to_control, to_scipy
from .plant.interval import IntervalPoly
from .plant.interval_plant import IntervalPlant, VertexPlant
from .plant.polynomial import Poly, exact
from .plant.transfer import StateSpace, TransferFunction, controllable_canonical

__all__ = [
    "DCMotor", "dc_motor", "dc_motor_family",
    "DesignError", "ImproperPlantError", "IntervalError", "InvalidCoefficientError",
    "IntervalPoly", "IntervalPlant", "VertexPlant", "Poly", "exact",
    "StateSpace", "TransferFunction", "controllable_canonical",
    "from_control", "from_scipy", "to_control", "to_scipy",
]
