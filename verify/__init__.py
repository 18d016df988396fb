"""dobsmc verify: certificates of robust stability, in exact arithmetic.

Coefficients are in descending powers of s throughout. This package imports
only :mod:`design`'s data modules (polynomials, interval polynomials, plants, errors,
the controller values and the exact Q-filter).
"""

from .errors import VerifyError
from verify.robust.kharitonov import Counterexample, KharitonovResult, interval_hurwitz
from verify.robust.roots import max_real_root
from verify.robust.routh import RouthResult, is_hurwitz, routh_hurwitz, routh_table
from .verdict import Verdict
from verify.robust.linear_controller import (
    LinearController, linear_controller, pid, sliding_mode_boundary_layer, transfer_function, with_low_pass,
)
from verify.robust.observer import DisturbanceObserver, disturbance_observer, disturbance_observer_of
from verify.robust.closed_loop import ClosedLoop, closed_loop
from verify.robust.segments import SegmentAnalysis, decide_segments, generalized_kharitonov_segments, segment_hurwitz
from verify.robust.falsify import Falsification, falsify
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
