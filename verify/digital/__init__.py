"""The digital loop at the sample time h: its exact model, falsification, and the whole-box certificate.

- :mod:`.loop` — the sampled-data loop that runs (discrete law, held command, analog plant, LPF and
  DOB) re-derived from the controller value, exactly;
- :mod:`.falsify` — poles of ``J·e^{F(p)h}`` at the vertex, segment and sampled plants: refutes, never proves;
- :mod:`.clock_dependent` — a clock-dependent Lyapunov function for the whole normalized box (an LMI,
  re-checked exactly);
- :mod:`.certify` — :func:`~verify.digital.certify.certify_digital`: the verdict on the digital loop.

May import: numpy, sympy, the standard library, :mod:`verify.errors`,
:mod:`verify.verdict`, :mod:`verify.robust`, :mod:`verify.lyapunov` and
:mod:`design`'s plant and controller values. Never the simulator: the loop is
re-derived here so that the simulation can contradict it.
"""
