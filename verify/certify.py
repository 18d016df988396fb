"""Certify robust stability of a fixed linear controller on an interval plant.

:func:`certify` recomputes the closed-loop family exactly
(:mod:`verify.closed_loop`), falsifies it by seeded sampling
(:mod:`verify.falsify`), decides it exactly with the generalized Kharitonov
theorem or, for a margin, the edge theorem (:mod:`verify.segments`), and
optionally looks for a common quadratic Lyapunov function
(:mod:`verify.lyapunov`, supplementary: sufficient, not necessary). It
returns a frozen :class:`Certificate` whose verdict is an enum; the
``certified`` flag is derived from it.

Soundness rules the combination: ``CERTIFIED`` only when every segment was
proven Hurwitz by exact arithmetic and nothing contradicts it; a sampled
"stable" never certifies; a counterexample is always an exact member of the
box whose closed loop fails the exact Routh test of ``δ(s − margin)``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Mapping

from design.plant import IntervalPlant
from design.polynomial import exact

from .closed_loop import ClosedLoop, DisturbanceObserver, LinearController, closed_loop
from .errors import VerifyError
from .falsify import Falsification, falsify
from .segments import SegmentAnalysis, decide_segments
from .verdict import Verdict

__all__ = ["Certificate", "certify"]


@dataclass(frozen=True, slots=True)
class Certificate:
    """The outcome of :func:`certify`, with everything needed to re-check it.

    Attributes
    ----------
    verdict : Verdict
        ``CERTIFIED``, ``COUNTEREXAMPLE`` or ``NOT_CERTIFIED``.
    method : str
        The theorem used for the verdict.
    reason : str
        One sentence: why this verdict.
    loop : ClosedLoop
        The recomputed family ``F1·D + F2·N`` (plant, controller, DOB).
    margin : Fraction
        Required stability margin ``α``: certified means every root has
        ``Re < −α``.
    samples, seed : int
        Falsification settings.
    lmi_margin : Fraction or None
        Margin of the Lyapunov LMIs; None if no Lyapunov search was asked for.
    segments : SegmentAnalysis or None
        Per-vertex and per-segment exact results (None if not run).
    falsification : Falsification
    lyapunov : object or None
        :class:`verify.lyapunov.LyapunovCertificate`, or a string saying why
        it was not applicable.
    counterexample : dict or None
        ``{"num", "den", "root", "source", "lambda"}``: a plant inside the box
        whose closed loop has a root with ``Re >= −margin``.
    timings : mapping of str to float
        Seconds per stage.
    name : str
        The controller's label.
    """

    verdict: Verdict
    method: str
    reason: str
    loop: ClosedLoop
    margin: Fraction
    samples: int
    seed: int
    lmi_margin: Fraction | None
    segments: SegmentAnalysis | None
    falsification: Falsification
    lyapunov: object | None
    counterexample: dict | None
    timings: Mapping[str, float] = field(default_factory=dict)
    name: str = ""

    @property
    def certified(self) -> bool:
        """True only for :attr:`Verdict.CERTIFIED`."""
        return self.verdict.is_certified

    @property
    def vertices_alone_pass(self) -> bool | None:
        """Whether checking the Kharitonov vertex plants alone would have passed."""
        return None if self.segments is None else self.segments.vertices_alone_pass


def _lyapunov(loop: ClosedLoop, lmi_margin: Fraction):
    try:
        from .lyapunov import closed_loop_vertex_matrices, quadratic_stability
    except ImportError as e:  # pragma: no cover - the module ships with verify
        return f"not available: {e}"
    try:
        vertices = closed_loop_vertex_matrices(loop.plant, loop.F2.coeffs, loop.F1.coeffs)
    except VerifyError as e:
        return f"not applicable: {e}"
    return quadratic_stability(vertices, margin=lmi_margin)


def certify(plant: IntervalPlant, controller: LinearController, *, dob: DisturbanceObserver | None = None,
            margin: object, samples: int, seed: int, lmi_margin: object | None = None,
            name: str = "") -> Certificate:
    """Decide whether ``controller`` stabilizes every plant of the box.

    Parameters
    ----------
    plant : IntervalPlant
        The family; coefficients in descending powers of s.
    controller : LinearController
        ``C = Nc/Dc`` on ``e = r − y`` (build with :func:`verify.closed_loop.pid`,
        :func:`~verify.closed_loop.transfer_function`,
        :func:`~verify.closed_loop.controller_from_params`, …).
    dob : DisturbanceObserver, optional
        Wrap the loop in the disturbance observer.
    margin : number
        ``α >= 0``; certified means every closed-loop root has ``Re < −α``.
        Recorded in the certificate. No default: it can change the verdict.
    samples : int
        Random members drawn for falsification (``>= 0``).
    seed : int
        Seed of those draws.
    lmi_margin : number, optional
        If given (``> 0``), also search a common quadratic Lyapunov function
        with ``P ≽ lmi_margin·I`` (supplementary; needs a strictly proper
        plant and a proper ``F2/F1``).
    name : str
        Label recorded in the certificate.

    Returns
    -------
    Certificate

    Raises
    ------
    VerifyError
        If the loop is not degree invariant, or the margin is negative.

    Examples
    --------
    >>> from verify.closed_loop import pid
    >>> P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    >>> cert = certify(P, pid(2, 1.5, 0.3), margin=0, samples=200, seed=0)
    >>> cert.verdict, cert.certified, cert.vertices_alone_pass
    (<Verdict.CERTIFIED: 'certified'>, True, True)
    """
    alpha = exact(margin, "margin")
    if alpha < 0:
        raise VerifyError("margin", f"is {alpha}; the stability margin must be >= 0")
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 0:
        raise VerifyError("samples", f"must be an integer >= 0, got {samples!r}")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise VerifyError("seed", f"must be an integer >= 0, got {seed!r}")
    lmi = None if lmi_margin is None else exact(lmi_margin, "lmi_margin")
    if lmi is not None and lmi <= 0:
        raise VerifyError("lmi_margin", f"is {lmi}; it must be > 0")
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    loop = closed_loop(plant, controller, dob=dob)
    timings["closed_loop"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    falsification = falsify(loop, samples=samples, seed=seed, margin=alpha)
    timings["falsification"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    try:
        segments = decide_segments(loop, margin=alpha)
        method, seg_error = segments.method, None
    except ValueError as e:
        segments, method, seg_error = None, "edge theorem (not run)", str(e)
    timings["segments"] = time.perf_counter() - t0

    lyapunov = None
    if lmi is not None:
        t0 = time.perf_counter()
        lyapunov = _lyapunov(loop, lmi)
        timings["lyapunov"] = time.perf_counter() - t0
    lyapunov_certified = getattr(getattr(lyapunov, "verdict", None), "is_certified", False)

    counterexample = None
    if segments is not None and segments.counterexample is not None:
        counterexample = {**segments.counterexample, "source": f"segment {segments.counterexample['segment']}"}
    elif falsification.counterexample is not None:
        counterexample = {**falsification.counterexample, "lambda": None}

    if segments is not None and segments.verdict is Verdict.CERTIFIED and falsification.counterexample is not None:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            "internal inconsistency: the segments passed but sampling found an exactly confirmed "
            "unstable member; not certified")
        counterexample = None
    elif counterexample is not None and lyapunov_certified and alpha == 0:
        verdict, reason = Verdict.NOT_CERTIFIED, (
            "internal inconsistency: a Lyapunov certificate and a counterexample; not certified")
        counterexample = None
    elif counterexample is not None:
        verdict = Verdict.COUNTEREXAMPLE
        reason = (f"a plant inside the box ({counterexample['source']}) has a closed-loop root at "
                  f"{complex(counterexample['root']):.6g} (Re >= {-float(alpha):g})")
    elif segments is None:
        verdict, reason = Verdict.NOT_CERTIFIED, f"not decided: {seg_error}"
    elif segments.verdict is Verdict.CERTIFIED:
        verdict, reason = Verdict.CERTIFIED, segments.reason + " (exact)"
    else:
        verdict, reason = Verdict.NOT_CERTIFIED, segments.reason
    return Certificate(verdict, method, reason, loop, alpha, samples, seed, lmi, segments, falsification,
                       lyapunov, counterexample, dict(timings), name)
