"""Gain synthesis with CasADi and IPOPT: minimax over the Kharitonov vertex plants, refined by counterexamples.

Build a :class:`SynthesisProblem` (the family, a controller value with free
gains, its low-pass filter and DOB, disturbances, weights and limits), call
:func:`synthesize` with an optional certifier, read the frozen
:class:`Synthesis`. The parts:

- :mod:`~design.synthesis.problem` — the validated problem, weights, limits, options, the certifier's verdict;
- :mod:`~design.synthesis.laws_of` — the free gains as a decision vector and the laws' parameters of it;
- :mod:`~design.synthesis.transcription` — the simulator's loop traced into CasADi (``mapaccum`` over
  samples, ``map`` over plants) with forward sensitivities: the NLP of the sliding laws and the saturated PID;
- :mod:`~design.synthesis.stability` — Routh conditions on each scenario's closed-loop polynomial;
- :mod:`~design.synthesis.sensitivity` — the peak-sensitivity constraints ``|S| <= Ms``, ``|T| <= Mt`` of a PID
  loop at the generalized Kharitonov segment plants on a frequency grid;
- :mod:`~design.synthesis.warm_start` — classical starting gains and seeded random starts;
- :mod:`~design.synthesis.closed_form` — the linear loop's costs for a batch of gain vectors in closed form,
  and the NLP's terms with exact gradients (the NLP of a PID without actuator limit);
- :mod:`~design.synthesis.screening` — the screened multistart (space-filling design, scored) and exact
  vertex stability of candidates;
- :mod:`~design.synthesis.bounds` — declared bounds a synthesis rule narrows (the in-layer gain rule);
- :mod:`~design.synthesis.ipopt` — the IPOPT adapter and its status table;
- :mod:`~design.synthesis.minimax` — the epigraph NLP, the rounds, the result.

Examples
--------
>>> from design import IntervalPlant
>>> from design.control.gains import FreeGain
>>> from design.control.linear import PID
>>> from design.simulation.disturbances import Step
>>> plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
>>> pid = PID(FreeGain(0, 50), FreeGain(0, 50), FreeGain(0, 50), n=100)
>>> problem = SynthesisProblem(plant, pid, disturbances=(("step", Step(0.5, 2.0)),))
>>> result = synthesize(problem)  # doctest: +SKIP
>>> result.success, round(result.simulated_worst, 4)  # doctest: +SKIP
(True, 0.3114)
"""

from .ipopt import NLPStatus
from .problem import (
    SYNTHESIZED, CertifierVerdict, GainConstraint, Limits, SynthesisOptions, SynthesisProblem, Weights,
)
from .minimax import Round, ScenarioCost, Synthesis, scenario_costs, synthesize
from .screening import Screening
from .bounds import NarrowedBound

__all__ = ["SynthesisProblem", "Weights", "Limits", "SynthesisOptions", "CertifierVerdict", "GainConstraint",
           "Synthesis", "Round", "ScenarioCost", "synthesize", "scenario_costs", "NLPStatus", "SYNTHESIZED",
           "Screening", "NarrowedBound"]
