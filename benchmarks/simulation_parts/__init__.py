"""The parts of ``benchmarks/simulation.py``: its cases, the numba floor kernel and the peers.

- :mod:`.cases` — which runs, horizon, sample time and signals each case has (importable, so the benchmark
  can be re-run unchanged on any engine);
- :mod:`.floor` — the same sampled-data loop as one ``numba.njit`` kernel, with dobsmc's own matrices;
- :mod:`.peers` — python-control and scipy LSODA on the same loop, one run at a time.

Libraries of the benchmark, not benchmarks themselves (no ``main``).
"""
