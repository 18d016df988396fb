"""Conversion between dobsmc's exact transfer functions and python-control or scipy.

:func:`to_control` and :func:`to_scipy` round the exact coefficients to
float; :func:`from_control` and :func:`from_scipy` read a continuous-time
SISO system back exactly (each float through its shortest decimal). A
floating-point conversion leaves round-off where the numerator has exact
zeros, which would change the relative degree: leading numerator
coefficients negligible at the tolerance ``rtol`` (in the denominator's
frequency scale, :func:`frequency_scale`) are dropped,
:func:`drop_negligible_leading`. python-control and scipy are imported
lazily, only when a conversion is called. Coefficients are in descending
powers of s.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from design.errors import DesignError
from .transfer import TransferFunction

__all__ = ["to_control", "from_control", "to_scipy", "from_scipy", "drop_negligible_leading", "frequency_scale",
           "CONVERSION_RTOL"]


def to_control(tf: TransferFunction):
    """Convert to a python-control ``TransferFunction`` (needs ``control``).

    Parameters
    ----------
    tf : TransferFunction
        Exact coefficients, rounded to float.

    Returns
    -------
    control.TransferFunction
    """
    import control

    return control.tf(*_float_coefficients(tf))


#: Default relative tolerance below which a leading numerator coefficient
#: computed in floating point is round-off (see :func:`drop_negligible_leading`).
CONVERSION_RTOL = 1e-9


def _check_rtol(rtol: object) -> float:
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float, np.floating, np.integer)):
        raise DesignError("rtol", f"must be a number in [0, 1), got {rtol!r}")
    value = float(rtol)
    if not (0 <= value < 1):
        raise DesignError("rtol", f"must be a number in [0, 1), got {rtol!r}")
    return value


def _float_row(values: object, field: str) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype.kind == "c":
        if np.any(arr.imag != 0):
            raise DesignError(field, f"has complex coefficients {arr.tolist()}; a real system is needed")
        arr = arr.real
    if arr.dtype.kind not in "iuf":
        raise DesignError(field, f"must hold real numbers, got dtype {arr.dtype}")
    arr = np.atleast_1d(np.squeeze(arr.astype(float)))
    if arr.ndim != 1:
        raise DesignError(field, f"must be one polynomial (SISO), got an array of shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise DesignError(field, f"has non-finite coefficients {arr.tolist()}")
    return arr


def frequency_scale(den: Sequence[float]) -> float:
    """The denominator's root scale ``ω0 = |a_j / a_n|^(1/(n − j))`` [rad/s].

    ``a_n`` is the leading coefficient and ``a_j`` the lowest nonzero one:
    ``ω0`` is the geometric mean of the magnitudes of the nonzero roots
    (1 when there are none).

    Parameters
    ----------
    den : sequence of float
        Denominator, descending powers of s, leading coefficient nonzero.

    Returns
    -------
    float

    Examples
    --------
    >>> round(frequency_scale([1, 9, 26, 24]) ** 3, 9)
    24.0
    """
    d = np.trim_zeros(np.asarray(den, dtype=float), "f")
    nonzero = np.flatnonzero(d)
    if d.size == 0 or nonzero.size == 0:
        return 1.0
    n = d.size - 1
    j = n - nonzero[-1]  # power of the lowest nonzero coefficient
    if n == j:
        return 1.0
    return float(abs(d[nonzero[-1]] / d[0]) ** (1.0 / (n - j)))


def drop_negligible_leading(num: Sequence[float], den: Sequence[float], *, rtol: float = CONVERSION_RTOL
                            ) -> tuple[np.ndarray, int]:
    """Drop the numerator's leading coefficients that are round-off, not structure.

    A floating-point conversion (``ss2tf``) leaves terms such as
    ``5.3e-15 s² + 1.4e-14 s`` in the numerator of ``24/(s³ + 9s² + 26s + 24)``:
    kept, they would turn a plant of relative degree 3 into one of relative
    degree 1. In the frequency scale ``ω0`` of the denominator
    (:func:`frequency_scale`), the leading coefficient ``b_k`` (of ``s^k``) is
    dropped while ``|b_k|·ω0^k <= rtol · max_i |b_i|·ω0^i``. Scaling by ``ω0``
    makes the test independent of the time unit (``(s + 1000)³`` has
    coefficients from 1 to 10⁹ without any being negligible). Only *leading*
    coefficients are dropped (they decide the relative degree); interior and
    trailing ones are kept as they are, since zeroing them would move zeros
    onto the origin or the imaginary axis.

    Parameters
    ----------
    num, den : sequence of float
        Coefficients, descending powers of s.
    rtol : float
        Relative tolerance in ``[0, 1)``; ``0`` drops only exact zeros.

    Returns
    -------
    (ndarray, int)
        The numerator without the dropped coefficients, and how many were dropped.

    Examples
    --------
    >>> num, dropped = drop_negligible_leading([5.3e-15, 1.4e-14, 24.0], [1, 9, 26, 24])
    >>> num.tolist(), dropped
    ([24.0], 2)
    """
    tol = _check_rtol(rtol)
    b = np.asarray(num, dtype=float)
    w0 = frequency_scale(den)
    powers = np.arange(b.size - 1, -1, -1)
    with np.errstate(over="ignore"):
        scaled = np.abs(b) * np.power(w0, powers.astype(float))
    top = scaled.max() if scaled.size else 0.0
    if not np.isfinite(top):
        raise DesignError("num", f"coefficients {b.tolist()} overflow in the frequency scale {w0:g} rad/s")
    k = 0
    while k < b.size - 1 and scaled[k] <= tol * top:
        k += 1
    return b[k:], k


def _float_coefficients(tf: object) -> tuple:
    """``(num, den)`` of a :class:`TransferFunction` rounded to float, or an error naming ``tf``."""
    if not isinstance(tf, TransferFunction):
        raise DesignError("tf", f"must be a design.TransferFunction, got {type(tf).__name__}")
    return tf.num.to_float(), tf.den.to_float()


def _from_rows(num: object, den: object, tol: float) -> TransferFunction:
    """The exact transfer function of float rows, round-off leading numerator terms dropped."""
    num = _float_row(num, "sys.num")
    den = np.trim_zeros(_float_row(den, "sys.den"), "f")
    if den.size == 0:
        raise DesignError("sys.den", "is the zero polynomial")
    num, _ = drop_negligible_leading(num, den, rtol=tol)
    return TransferFunction([float(c) for c in num], [float(c) for c in den])


def from_control(sys, *, rtol: float = CONVERSION_RTOL) -> TransferFunction:
    """Convert a continuous-time SISO python-control ``TransferFunction`` or ``StateSpace``.

    A state-space model is converted with ``control.ss2tf``; its numerator
    then carries round-off in place of exact zeros. Leading numerator
    coefficients negligible at tolerance ``rtol`` are dropped
    (:func:`drop_negligible_leading`), so the relative degree is the
    system's, not the round-off's. The same rule applies to a transfer
    function. Remaining float coefficients are read exactly through their
    shortest decimal representation.

    Parameters
    ----------
    sys : control.TransferFunction or control.StateSpace
        Continuous time, one input and one output.
    rtol : float
        Relative tolerance in ``[0, 1)`` (default :data:`CONVERSION_RTOL` =
        1e-9); ``0`` keeps every nonzero coefficient.

    Returns
    -------
    TransferFunction

    Raises
    ------
    DesignError
        Naming ``sys`` (not a python-control system, discrete time, not SISO,
        non-finite or complex coefficients) or ``rtol``.
    """
    import control

    tol = _check_rtol(rtol)
    if not isinstance(sys, (control.TransferFunction, control.StateSpace)):
        raise DesignError("sys", f"must be a python-control TransferFunction or StateSpace, got {type(sys).__name__}")
    if control.isdtime(sys, strict=True):
        raise DesignError("sys", f"is discrete time (dt = {sys.dt}); give a continuous-time system")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise DesignError("sys", f"must be SISO, got {sys.noutputs} outputs and {sys.ninputs} inputs")
    if isinstance(sys, control.StateSpace):
        sys = control.ss2tf(sys)
    return _from_rows(sys.num[0][0], sys.den[0][0], tol)


def to_scipy(tf: TransferFunction):
    """Convert to a continuous-time ``scipy.signal.TransferFunction``.

    Parameters
    ----------
    tf : TransferFunction
        The exact transfer function; each coefficient becomes the nearest float.

    Returns
    -------
    scipy.signal.TransferFunction
    """
    from scipy import signal

    return signal.TransferFunction(*_float_coefficients(tf))


def from_scipy(sys, *, rtol: float = CONVERSION_RTOL) -> TransferFunction:
    """Convert a continuous-time SISO ``scipy.signal.lti`` system.

    ``StateSpace`` is converted with ``scipy.signal.ss2tf`` and
    ``ZerosPolesGain`` with ``zpk2tf``; as in :func:`from_control`, leading
    numerator coefficients negligible at ``rtol`` are round-off and dropped
    (:func:`drop_negligible_leading`).

    Parameters
    ----------
    sys : scipy.signal.TransferFunction, StateSpace or ZerosPolesGain
        Continuous time (``lti``), one input and one output.
    rtol : float
        Relative tolerance in ``[0, 1)`` (default :data:`CONVERSION_RTOL` =
        1e-9); ``0`` keeps every nonzero coefficient.

    Returns
    -------
    TransferFunction

    Raises
    ------
    DesignError
        Naming ``sys`` (not a scipy LTI system, discrete time, not SISO) or ``rtol``.
    """
    # the docstring repeats from_control's (each converter documents its own arguments); the shared
    # work is _check_rtol and _from_rows, the checks of the system differ with its library
    from scipy import signal

    tol = _check_rtol(rtol)
    if not isinstance(sys, (signal.TransferFunction, signal.StateSpace, signal.ZerosPolesGain)):
        raise DesignError("sys", f"must be a scipy.signal lti system (TransferFunction, StateSpace or "
                          f"ZerosPolesGain), got {type(sys).__name__}")
    if getattr(sys, "dt", None) is not None:
        raise DesignError("sys", f"is discrete time (dt = {sys.dt}); give a continuous-time system")
    if isinstance(sys, signal.StateSpace):
        if sys.B.shape[1] != 1 or sys.C.shape[0] != 1:
            raise DesignError("sys", f"must be SISO, got {sys.C.shape[0]} outputs and {sys.B.shape[1]} inputs")
        num, den = signal.ss2tf(sys.A, sys.B, sys.C, sys.D)
    elif isinstance(sys, signal.ZerosPolesGain):
        num, den = signal.zpk2tf(sys.zeros, sys.poles, sys.gain)
    else:
        num, den = sys.num, sys.den
    num_arr = np.asarray(num)
    if num_arr.ndim > 1 and num_arr.shape[0] != 1:
        raise DesignError("sys", f"must be SISO, got {num_arr.shape[0]} outputs")
    return _from_rows(num, den, tol)
