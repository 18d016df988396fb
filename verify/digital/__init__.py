"""The digital loop at the sample time h: its exact model, falsification, and the whole-box certificate.

- :mod:`.loop` — the sampled-data loop that runs (discrete law, held command, analog plant, LPF and
  DOB) re-derived from the controller value, exactly;
- :mod:`.falsify` — poles of ``J·e^{F(p)h}`` at the vertex, segment and sampled plants: refutes, never proves;
- :mod:`.enclosure` — the flow as an exact affine function of the plant's normalized coefficients, a
  ball-arithmetic (Arb) enclosure of the monodromy over a box of plants, and the proof that a quadratic
  form contracts at every plant of it;
- :mod:`.subdivision` — the whole-box proof: a branch and bound over the normalized box with one
  quadratic form per sub-box (the default proof);
- :mod:`.clock_dependent` — a clock-dependent Lyapunov function for the whole normalized box (an LMI,
  re-checked exactly; kept for the certificate files that carry one);
- :mod:`.certify` — :func:`~verify.digital.certify.certify_digital`: the verdict on the digital loop.

May import: numpy, scipy, sympy, python-flint (Arb, lazily), the standard library, :mod:`verify.errors`,
:mod:`verify.verdict`, :mod:`verify.robust`, :mod:`verify.lyapunov` and
:mod:`design`'s plant and controller values. Never the simulator: the loop is
re-derived here so that the simulation can contradict it.
"""
