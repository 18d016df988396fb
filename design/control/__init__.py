"""Controllers: exact frozen controller values, their gains, the Q-filter and the control laws.

- :mod:`.gains` — an exact gain or a :class:`~design.control.gains.FreeGain` (bounds and a start)
  left to synthesis;
- :mod:`.linear` — PID, a transfer-function controller, the low-pass filter;
- :mod:`.sliding` — SMC, M-SMC and PID-surface SMC with their surfaces and operating regions;
- :mod:`.qfilter` — the DOB's one exact Umeno–Hori Q-filter;
- :mod:`.values` — the DOB, the strategy (controller, LPF, DOB) and every value gathered in one place;
- :mod:`.laws` — one sample of each digital control law, written once over an array namespace
  (numpy for the simulator, CasADi for synthesis).

May import: numpy, the standard library, :mod:`design.plant`, :mod:`design.errors` and
:mod:`design.limits`. The value modules (all but :mod:`.laws`) are data that
:mod:`verify` reads; this package's import loads them and not the laws.
The values are re-exported here: ``from design.control import PID, DOB, FreeGain``.
"""

from .values import (
    DOB, MSMC, PID, PIDSMC, SMC, Controller, FreeGain, LowPass, ReachingRegion, SimulatedController, Strategy,
    TransferFunctionController,
)

__all__ = ["PID", "SMC", "MSMC", "PIDSMC", "TransferFunctionController", "LowPass", "DOB", "Strategy",
           "Controller", "SimulatedController", "FreeGain", "ReachingRegion"]
