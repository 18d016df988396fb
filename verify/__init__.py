"""dobsmc verify: certificates of robust stability, in exact arithmetic.

One subpackage per capability:

- :mod:`verify.robust` — the robust-stability decision of the continuous-time loop (exact Routh,
  Kharitonov, the generalized Kharitonov segments, the verifier's own closed loop, falsification);
- :mod:`verify.lyapunov` — common quadratic Lyapunov functions (cvxpy + Clarabel, re-checked exactly);
- :mod:`verify.sliding` — sliding-mode reaching conditions over a declared operating region;
- :mod:`verify.digital` — the digital loop at the sample time h: its exact model, falsification,
  the whole-box certificate;
- :mod:`verify.certificate` — certificate files: writing, bounded reading and the re-check.

At the root: :mod:`verify.certify` (one controller's verdict, routed to the
methods above), :mod:`verify.verdict` and :mod:`verify.errors`.
This package imports numpy, sympy, cvxpy and clarabel, and of :mod:`design`
only the plant and controller *values* (:mod:`design.plant`, the value
modules of :mod:`design.control`, :mod:`design.errors`, :mod:`design.limits`,
:mod:`design.solver_info`): never synthesis, simulation or symbolic code,
and never :mod:`reports`. Coefficients are in descending powers of s throughout.
"""

from .errors import VerifyError
from .robust.kharitonov import Counterexample, KharitonovResult, interval_hurwitz
from .robust.roots import max_real_root
from .robust.routh import RouthResult, is_hurwitz, routh_hurwitz, routh_table
from .verdict import Verdict
from .robust.linear_controller import (
    LinearController, linear_controller, pid, sliding_mode_boundary_layer, transfer_function, with_low_pass,
)
from .robust.observer import DisturbanceObserver, disturbance_observer, disturbance_observer_of
from .robust.closed_loop import ClosedLoop, closed_loop
from .robust.segments import SegmentAnalysis, decide_segments, generalized_kharitonov_segments, segment_hurwitz
from .robust.falsify import Falsification, falsify
from .certify import Certificate, ReachingSpec, certify
from .certificate import CheckResult, check_certificate

__all__ = [
    "VerifyError",
    "Counterexample", "KharitonovResult", "interval_hurwitz",
    "max_real_root",
    "RouthResult", "is_hurwitz", "routh_hurwitz", "routh_table",
    "Verdict",
    "LinearController", "linear_controller", "pid", "sliding_mode_boundary_layer", "transfer_function",
    "with_low_pass", "DisturbanceObserver", "disturbance_observer", "disturbance_observer_of",
    "ClosedLoop", "closed_loop",
    "SegmentAnalysis", "decide_segments", "generalized_kharitonov_segments", "segment_hurwitz",
    "Falsification", "falsify",
    "Certificate", "ReachingSpec", "certify",
    "CheckResult", "check_certificate",
]
