"""The robust-stability decision of the continuous-time loop over the whole interval family.

- :mod:`.routh` — exact Routh–Hurwitz;
- :mod:`.roots` — the largest real part of the roots, floating point, for reporting only;
- :mod:`.kharitonov` — Kharitonov's theorem for interval polynomials;
- :mod:`.segment_lemma` — the segment lemma: stability of a polynomial segment, exactly;
- :mod:`.segments` — the generalized Kharitonov segments of ``δ = F1·D + F2·N`` and their decision;
- :mod:`.linear_controller` and :mod:`.observer` — the verifier's own exact ``F1``, ``F2`` of a
  controller and of the DOB around it, from the controller *value*;
- :mod:`.closed_loop` — the closed loop ``δ = F1·D + F2·N`` of a plant family and controller;
- :mod:`.falsify` — a seeded search of the box for an unstable member (refutes, never proves);
- :mod:`.value_set` — the value set at ``jω`` as a zonotope: its gauge (zero exclusion) and distance to 0;
- :mod:`.radius` — the stability radius of the box scaling (zero-exclusion locus), bracketed exactly.
- :mod:`.margins` — worst-case Ms, Mt, gain, phase and disk margins (and the DOB loop's peaks) over the
  box, rigorously bounded between frequencies (branch and bound on the generalized Kharitonov segments;
  its cell enclosures in :mod:`.enclosures`).

May import: numpy, sympy, python-flint (exact products in :mod:`.enclosures`), the standard
library, :mod:`verify.errors`, :mod:`verify.verdict` and :mod:`design`'s plant and controller values
(:mod:`design.plant`, :mod:`design.control` but its laws). The other
subpackages of :mod:`verify` build on this one; it imports none of them.
"""
