"""The batch simulator of the digital loop: disturbances, discretization, the engine, trajectories, metrics.

One call, :func:`design.simulation.simulate.simulate`, runs every closed loop
of a batch (plant member × strategy × disturbance) sample by sample, the
command computed at each sample and held (exact zero-order hold of the plant,
LPF and DOB), the way the controller runs on hardware:

- :mod:`.disturbances` — the input-disturbance profiles and band-limited noise;
- :mod:`.batch` — a run and the layout of a batch on the engine's grid;
- :mod:`.discretize` — the closed-loop matrices of a linear structure and their ZOH;
- :mod:`.law_blocks` — which columns of the grid one law call evaluates;
- :mod:`.engine` — the numpy reference engine: the sample loop over the grid;
- :mod:`.compiled` — the compiled engine: each law traced into C, the whole horizon stepped in C;
- :mod:`.trajectories` — the recorded signals and their memory;
- :mod:`.simulate` — the entry function;
- :mod:`.metrics` — ITAE, IAE, overshoot, settling and the chattering indices of a trajectory;
- :mod:`.interior` — the search of the coefficient box for plants worse than the vertices (a lower bound).

May import: numpy, scipy, the standard library, :mod:`design.plant`,
:mod:`design.control`, :mod:`design.errors`, :mod:`design.limits` and
:mod:`design.codegen` (CasADi, lazily, to generate the compiled laws' C).
:mod:`verify` never imports this package (it re-derives the digital loop
itself); :mod:`design.synthesis` traces the same laws and matrices.
"""
