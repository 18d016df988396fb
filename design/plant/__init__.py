"""Plant modelling: exact polynomials, transfer functions, interval plants and the DC motor.

Owns the values every other part of dobsmc reads as data, all exact and
frozen, coefficients in descending powers of s:

- :mod:`.polynomial` — :class:`~design.plant.polynomial.Poly` and :func:`~design.plant.polynomial.exact`
  (a number as the rational the user typed);
- :mod:`.transfer` — exact transfer functions and the float state-space realization;
- :mod:`.interop` — conversion to and from python-control and scipy;
- :mod:`.interval` — interval polynomials, their Kharitonov polynomials and edges;
- :mod:`.interval_plant` — the interval plant, its vertex plants and segments;
- :mod:`.dc_motor` — the physical DC motor and the coefficient box that contains it.

May import: numpy, scipy, the standard library and :mod:`design.errors` /
:mod:`design.limits`; python-control lazily, in :mod:`.interop` only. Nothing
here imports the controllers, the simulator, sympy or CasADi, so
:mod:`verify` may read every module of this package. The public names are
re-exported by :mod:`design` (``from design import IntervalPlant``).
"""
