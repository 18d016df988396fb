"""The controller values, under the name the simulator and scripts import them by.

The values themselves — :class:`PID`, :class:`SMC`, :class:`MSMC`,
:class:`PIDSMC`, :class:`TransferFunctionController`, :class:`LowPass`,
:class:`DOB`, :class:`Strategy`, :class:`FreeGain` — are defined once, exact
and frozen, by concept (:mod:`design.gains`, :mod:`design.linear_controllers`,
:mod:`design.sliding_controllers`, :mod:`design.controller_values`) and
gathered in :mod:`design.controller_values` (which :mod:`verify` may read as
data); this module re-exports the same classes.
"""

from .controller_values import (
    DOB, MSMC, PID, PIDSMC, SMC, Controller, FreeGain, LowPass, ReachingRegion, SimulatedController, Strategy,
    TransferFunctionController,
)

__all__ = ["PID", "SMC", "MSMC", "PIDSMC", "TransferFunctionController", "LowPass", "DOB", "Strategy",
           "Controller", "SimulatedController", "FreeGain", "ReachingRegion"]
