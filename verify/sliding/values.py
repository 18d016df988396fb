"""Sliding-mode values: the surface, the operating region, the equivalent control, the reaching result.

Setting (the paper's plants: constant numerator, relative degree ``r = n``):
the plant ``b / (a_n s^n + … + a_0)`` with normalized coefficients
``α_i = a_i / a_n``, ``β = b / a_n``, the error ``e = r − y`` for a constant
reference, and the surface ``S = c_I ∫e + Σ_{i<n} c_i e^{(i)}`` with
``c_{n−1} > 0``. Setting ``Ṡ = 0`` with the *nominal* ``α̂, β̂`` and no
disturbance gives the equivalent control

.. math::

    u_{eq} = \\frac{1}{β̂}\\Big[\\sum_j α̂_j y^{(j)}
             + \\frac{c_I e − \\sum_{i} c_i y^{(i+1)}}{c_{n−1}}\\Big],

which for ``88.76/(s² + 24 s + 53.25)`` and ``S = ė + C e`` is the paper's
``u_eq = (1/88.76)[53.25 w + ẇ (24 − C)]``. The derivation, and the reaching
condition these values enter, are in :mod:`verify.sliding.reaching`. This module
validates the values and computes ``u_eq`` exactly; it proves nothing
(:class:`ReachingCertificate` is the frozen result :func:`verify.sliding.reaching.reaching_condition` returns).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

from design.plant.polynomial import Poly, exact, exact_tuple

from verify.errors import VerifyError
from verify.verdict import Verdict

__all__ = ["SlidingSurface", "OperatingRegion", "EquivalentControl", "ReachingCertificate", "equivalent_control",
           "normalized_nominal", "equivalent_control_normalized"]


@dataclass(frozen=True, slots=True)
class SlidingSurface:
    """A sliding surface ``S = c_I ∫e + Σ c_i e^(i)``.

    Parameters
    ----------
    derivative_coeffs : sequence of numbers
        ``(c_{r−1}, …, c_1, c_0)``, the coefficients of ``e^(r−1), …, ė, e``
        (descending order, like polynomial coefficients); the leading one must
        be ``> 0``. Its length ``r`` must equal the plant's relative degree.
    integral : number
        ``c_I``, the coefficient of ``∫e`` (0 for SMC and M-SMC).

    Examples
    --------
    >>> SlidingSurface([1, 5]).polynomial()          # S = ė + 5 e: sliding dynamics s + 5
    (Fraction(1, 1), Fraction(5, 1))
    >>> SlidingSurface.pid(lambda1=4, lambda2=3, lambda3=1).polynomial()
    (Fraction(1, 1), Fraction(4, 1), Fraction(3, 1))
    """

    derivative_coeffs: tuple[Fraction, ...]
    integral: Fraction

    def __init__(self, derivative_coeffs: Sequence[object], integral: object = 0):
        coeffs = exact_tuple(derivative_coeffs, "surface.derivative_coeffs")
        if not coeffs:
            raise VerifyError("surface.derivative_coeffs", "is empty; give (c_{r-1}, …, c_0)")
        if coeffs[0] <= 0:
            raise VerifyError(
                "surface.derivative_coeffs[0]",
                f"is {coeffs[0]}; the coefficient of the highest error derivative must be > 0",
            )
        object.__setattr__(self, "derivative_coeffs", coeffs)
        object.__setattr__(self, "integral", exact(integral, "surface.integral"))

    @classmethod
    def pid(cls, lambda1: object, lambda2: object, lambda3: object) -> "SlidingSurface":
        """The paper's PID surface ``S = λ1 e + λ2 ∫e + λ3 ė`` (relative degree 2)."""
        return cls((lambda3, lambda1), lambda2)

    @property
    def order(self) -> int:
        """``r``: the number of error derivatives ``e, …, e^(r−1)`` in ``S``."""
        return len(self.derivative_coeffs)

    def polynomial(self) -> tuple[Fraction, ...]:
        """The sliding-dynamics polynomial, descending powers of s.

        On ``S = 0``: ``c_{r−1} s^{r−1} + … + c_0`` acting on ``e``, or, with an
        integral term, ``c_{r−1} s^r + … + c_0 s + c_I`` acting on ``∫e``.
        """
        if self.integral != 0:
            return self.derivative_coeffs + (self.integral,)
        return self.derivative_coeffs


@dataclass(frozen=True, slots=True)
class OperatingRegion:
    """The declared box of states on which the reaching condition is checked.

    Parameters
    ----------
    output_bounds : sequence of numbers
        ``(Y_0, Y_1, …, Y_{n−1})``: ``|y^(i)| <= Y_i``, indexed by derivative
        order (ascending, unlike polynomial coefficients); each ``>= 0``.
    error_bound : number or None
        ``E`` with ``|e| <= E``; required for surfaces with an integral term,
        refused otherwise.
    """

    output_bounds: tuple[Fraction, ...]
    error_bound: Fraction | None

    def __init__(self, output_bounds: Sequence[object], error_bound: object | None = None):
        bounds = exact_tuple(output_bounds, "region.output_bounds")
        for i, b in enumerate(bounds):
            if b < 0:
                raise VerifyError(f"region.output_bounds[{i}]", f"is {b}; a bound must be >= 0")
        E = None if error_bound is None else exact(error_bound, "region.error_bound")
        if E is not None and E < 0:
            raise VerifyError("region.error_bound", f"is {E}; a bound must be >= 0")
        object.__setattr__(self, "output_bounds", bounds)
        object.__setattr__(self, "error_bound", E)


@dataclass(frozen=True, slots=True)
class EquivalentControl:
    """``u_eq = Σ output_gains[i]·y^(i) + error_gain·e`` (nominal plant).

    Attributes
    ----------
    output_gains : tuple of Fraction
        Gains on ``y, ẏ, …, y^(n−1)`` (ascending derivative order).
    error_gain : Fraction
        Gain on ``e`` (nonzero only for integral surfaces).
    """

    output_gains: tuple[Fraction, ...]
    error_gain: Fraction


@dataclass(frozen=True, slots=True)
class ReachingCertificate:
    """Outcome of the sliding-mode certificate.

    Attributes
    ----------
    verdict : Verdict
        ``CERTIFIED`` iff the surface polynomial is Hurwitz and
        ``k_given >= k_needed``; otherwise ``NOT_CERTIFIED``.
    reason : str
    surface_hurwitz : bool
        Sliding dynamics stable (exact Routh test of ``surface_polynomial``).
    surface_polynomial : tuple of Fraction
    k_needed : Fraction
        The smallest switching gain for which ``S Ṡ <= −η|S|`` holds over the
        box, the region and ``|d| <= d_max``.
    k_given : Fraction
    eta : Fraction
    d_max : Fraction
    max_mismatch : Fraction
        ``max |Δ|`` over the region at the worst vertex.
    reaching_time_bound : Fraction or None
        ``|S(0)|/η`` (``(|S(0)| − φ)⁺/η`` to the boundary layer for ``"sat"``);
        given only when certified and ``initial_surface`` was given.
    initial_surface : Fraction or None
    worst_den, worst_num : tuple of Fraction
        Normalized coefficients (descending; ``worst_den[0] = 1``) of the box
        vertex that needs the largest gain.
    worst_state : tuple of Fraction
        ``(y, ẏ, …, y^(n−1))`` where ``|Δ|`` is largest for that vertex.
    worst_error : Fraction or None
        ``e`` at the worst case (integral surfaces only).
    region : OperatingRegion
    equivalent_control : EquivalentControl
    switching : str
    boundary_layer : Fraction or None
    vertex_count : int
    u_max : Fraction or None
        The declared actuator limit ``|u| <= u_max`` (None: no limit).
    lpf_tau : Fraction or None
        The declared low-pass filter time constant on ``u`` (None: none).
    command_bound : Fraction
        ``max |u_c|`` over the region: ``Σ|g_i|Y_i + |g_E|E + K``.
    saturation_level_needed : Fraction
        ``U_sat``: the smallest ``u_max`` for which a saturated command still
        satisfies the reaching condition (module docstring).
    """

    verdict: Verdict
    reason: str
    surface_hurwitz: bool
    surface_polynomial: tuple[Fraction, ...]
    k_needed: Fraction
    k_given: Fraction
    eta: Fraction
    d_max: Fraction
    max_mismatch: Fraction
    reaching_time_bound: Fraction | None
    initial_surface: Fraction | None
    worst_den: tuple[Fraction, ...]
    worst_num: tuple[Fraction, ...]
    worst_state: tuple[Fraction, ...]
    worst_error: Fraction | None
    region: OperatingRegion
    equivalent_control: EquivalentControl
    switching: str
    boundary_layer: Fraction | None
    vertex_count: int
    u_max: Fraction | None = None
    lpf_tau: Fraction | None = None
    command_bound: Fraction = Fraction(0)
    saturation_level_needed: Fraction = Fraction(0)



def normalized_nominal(num: Sequence[object], den: Sequence[object], n: int) -> tuple[tuple[Fraction, ...], Fraction]:
    """The nominal plant's ``(α̂_0 … α̂_{n−1}, β̂)``, exact, checked: constant numerator, degree ``n``, ``β̂ > 0``."""
    N = Poly(num, "nominal_num")
    D = Poly(den, "nominal_den")
    if N.degree != 0 or N.is_zero:
        raise VerifyError("nominal_num", f"is {N}; the nominal plant needs a nonzero constant numerator")
    if D.degree != n:
        raise VerifyError("nominal_den", f"has degree {D.degree}; the plant has degree {n}")
    beta = N.leading / D.leading
    if beta <= 0:
        raise VerifyError("nominal_num", f"gives b/a_n = {beta}; the control direction must be > 0")
    alpha = tuple(c / D.leading for c in D.ascending()[:-1])
    return alpha, beta


def equivalent_control(
    nominal_num: Sequence[object], nominal_den: Sequence[object], surface: SlidingSurface
) -> EquivalentControl:
    """The equivalent control of a surface for a nominal constant-numerator plant.

    Parameters
    ----------
    nominal_num : sequence of one number
        ``b``, the constant numerator (``b / a_n > 0``).
    nominal_den : sequence of numbers
        ``a_n, …, a_0``, descending powers of s; degree ``n = surface.order``.
    surface : SlidingSurface

    Returns
    -------
    EquivalentControl
        ``u_eq = Σ g_i y^(i) + g_E e`` (module docstring for the derivation).

    Examples
    --------
    The paper's §IX plant ``88.76/(s² + 24 s + 53.25)`` with ``S = ė + C e``,
    ``C = 10``: ``u_eq = (1/88.76)[53.25 w + ẇ (24 − C)]``.

    >>> u = equivalent_control([88.76], [1, 24, 53.25], SlidingSurface([1, 10]))
    >>> [float(g) * 88.76 for g in u.output_gains]
    [53.25, 14.0]
    """
    n = surface.order
    alpha, beta = normalized_nominal(nominal_num, nominal_den, n)
    return equivalent_control_normalized(alpha, beta, surface)


def equivalent_control_normalized(alpha, beta, surface: SlidingSurface) -> EquivalentControl:
    """``u_eq`` from normalized nominal coefficients ``α̂`` (ascending) and ``β̂``, exact."""
    n = surface.order
    c = surface.derivative_coeffs[::-1]  # c_0 … c_{n−1}
    lead = c[-1]
    gains = []
    for j in range(n):
        g = alpha[j]
        if j >= 1:
            g -= c[j - 1] / lead
        gains.append(g / beta)
    return EquivalentControl(tuple(gains), surface.integral / lead / beta)

