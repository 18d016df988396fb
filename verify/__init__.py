"""dobsmc verify: certificates of robust stability, in exact arithmetic.

Coefficients are in descending powers of s throughout. This package imports
only :mod:`design`'s data modules (polynomials, interval polynomials, errors).
"""

from .errors import VerifyError
from .kharitonov import Counterexample, KharitonovResult, interval_hurwitz
from .roots import max_real_root
from .routh import RouthResult, is_hurwitz, routh_hurwitz, routh_table
from .verdict import Verdict

__all__ = [
    "VerifyError",
    "Counterexample", "KharitonovResult", "interval_hurwitz",
    "max_real_root",
    "RouthResult", "is_hurwitz", "routh_hurwitz", "routh_table",
    "Verdict",
]
