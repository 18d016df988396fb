"""Sliding-mode certificates: the reaching condition over a declared operating region.

- :mod:`.values` — the surface, the operating region, the equivalent control and the reaching result;
- :mod:`.saturation` — the reaching condition of a saturated (boundary-layer) switching law;
- :mod:`.reaching` — :func:`~verify.sliding.reaching.reaching_condition`: the needed switching gain over
  the box, decided exactly.

May import: numpy, sympy, the standard library, :mod:`verify.errors`,
:mod:`verify.verdict`, :mod:`verify.robust` (exact Routh of the sliding
dynamics) and :mod:`design.plant`.
"""
