"""Certify robust stability of a fixed linear controller on an interval plant.

:func:`certify` recomputes the closed-loop family exactly
(:mod:`verify.robust.closed_loop`), falsifies it by seeded sampling
(:mod:`verify.robust.falsify`), decides it exactly with the generalized Kharitonov
theorem or, for a margin, the edge theorem (:mod:`verify.robust.segments`), and
optionally looks for a common quadratic Lyapunov function
(:mod:`verify.lyapunov.quadratic`, supplementary: sufficient, not necessary). It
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

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import exact, exact_tuple

from verify.lyapunov.quadratic import LyapunovOutcome, closed_loop_vertex_matrices, quadratic_stability
from verify.robust.closed_loop import ClosedLoop, DisturbanceObserver, LinearController, closed_loop
from verify.robust.falsify import Falsification, falsify
from verify.robust.kharitonov import Counterexample
from verify.robust.segments import SegmentAnalysis, decide_segments
from .errors import EdgeTheoremLimit, VerifyError
from .verdict import NotApplicable, Verdict

__all__ = ["ReachingSpec", "Certificate", "certify", "NotApplicable", "EDGE_THEOREM_NOT_RUN"]

#: The method of a certificate whose edge theorem was not run (:class:`verify.errors.EdgeTheoremLimit`).
EDGE_THEOREM_NOT_RUN = "edge theorem (not run)"


@dataclass(frozen=True, slots=True)
class ReachingSpec:
    """Inputs of the sliding-mode reaching-condition certificate (:mod:`verify.sliding.reaching`).

    The nominal model of ``u_eq`` is the box centre.

    Parameters
    ----------
    surface : sequence of numbers
        ``(c_{r−1}, …, c_0)``: coefficients of ``e^(r−1), …, e`` (descending).
    integral : number
        Coefficient of ``∫e`` (0 for SMC and M-SMC).
    switching_gain : number
        ``K >= 0``.
    d_max : number
        Bound of the matched disturbance ``|d|``.
    eta : number
        Reaching rate ``η > 0``.
    output_bounds : sequence of numbers
        Declared operating region ``|y^(i)| <= Y_i``, ascending derivative order.
    error_bound : number, optional
        ``|e| <= E``; required with an integral term.
    switching : {"sign", "sat"}
    boundary_layer : number, optional
        ``φ`` for ``"sat"``.
    initial_surface : number, optional
        ``|S(0)|`` for the reaching-time bound.
    u_max : number, optional
        The controller's actuator limit ``|u| <= u_max``.
    lpf_tau : number, optional
        The controller's low-pass filter time constant on ``u``.
    """

    surface: tuple[Fraction, ...]
    integral: Fraction
    switching_gain: Fraction
    d_max: Fraction
    eta: Fraction
    output_bounds: tuple[Fraction, ...]
    error_bound: Fraction | None = None
    switching: str = "sign"
    boundary_layer: Fraction | None = None
    initial_surface: Fraction | None = None
    u_max: Fraction | None = None
    lpf_tau: Fraction | None = None

    def __init__(self, surface, integral, switching_gain, d_max, eta, output_bounds, error_bound=None,
                 switching="sign", boundary_layer=None, initial_surface=None, u_max=None, lpf_tau=None):
        opt = lambda v, f: None if v is None else exact(v, f)
        object.__setattr__(self, "surface", exact_tuple(surface, "reaching.surface"))
        object.__setattr__(self, "integral", exact(integral, "reaching.integral"))
        object.__setattr__(self, "switching_gain", exact(switching_gain, "reaching.switching_gain"))
        object.__setattr__(self, "d_max", exact(d_max, "reaching.d_max"))
        object.__setattr__(self, "eta", exact(eta, "reaching.eta"))
        object.__setattr__(self, "output_bounds", exact_tuple(output_bounds, "reaching.output_bounds"))
        object.__setattr__(self, "error_bound", opt(error_bound, "reaching.error_bound"))
        if switching not in ("sign", "sat"):
            raise VerifyError("reaching.switching", f'must be "sign" or "sat", got {switching!r}')
        object.__setattr__(self, "switching", switching)
        object.__setattr__(self, "boundary_layer", opt(boundary_layer, "reaching.boundary_layer"))
        object.__setattr__(self, "initial_surface", opt(initial_surface, "reaching.initial_surface"))
        object.__setattr__(self, "u_max", opt(u_max, "reaching.u_max"))
        object.__setattr__(self, "lpf_tau", opt(lpf_tau, "reaching.lpf_tau"))

    def decide(self, plant: IntervalPlant):
        """Run :func:`verify.sliding.reaching.reaching_condition` on ``plant``.

        Parameters
        ----------
        plant : IntervalPlant

        Returns
        -------
        verify.sliding.reaching.ReachingCertificate
        """
        from verify.sliding.reaching import OperatingRegion, SlidingSurface, reaching_condition

        return reaching_condition(
            plant, SlidingSurface(self.surface, self.integral), switching_gain=self.switching_gain,
            d_max=self.d_max, eta=self.eta, region=OperatingRegion(self.output_bounds, self.error_bound),
            initial_surface=self.initial_surface, switching=self.switching, boundary_layer=self.boundary_layer,
            u_max=self.u_max, lpf_tau=self.lpf_tau)


@dataclass(frozen=True, slots=True)
class Certificate:
    """The outcome of :func:`certify`, with everything needed to re-check it.

    Attributes
    ----------
    plant : IntervalPlant
        The family.
    verdict : Verdict
        ``CERTIFIED``, ``COUNTEREXAMPLE`` or ``NOT_CERTIFIED``.
    method : str
        The theorem used for the verdict.
    reason : str
        One sentence: why this verdict.
    loop : ClosedLoop or None
        The recomputed family ``F1·D + F2·N`` (plant, controller, DOB); None
        for a sliding-mode law certified by its reaching condition alone.
    margin : Fraction
        Required stability margin ``α``: certified means every root has
        ``Re < −α``.
    samples, seed : int
        Falsification settings.
    lmi_margin : Fraction or None
        Margin of the Lyapunov LMIs; None if no Lyapunov search was asked for.
    segments : SegmentAnalysis or None
        Per-vertex and per-segment exact results (None if not run).
    falsification : Falsification or None
    lyapunov : LyapunovOutcome or None
        The Lyapunov search's result, or why it did not apply; None if no
        search was asked for.
    counterexample : Counterexample or None
        A plant inside the box (``num``, ``den``, ``source``; ``segment`` and
        ``lam`` when from a segment) whose closed loop has a root with
        ``Re >= −margin``.
    timings : mapping of str to float
        Seconds per stage.
    name : str
        The controller's label.
    reaching_spec : ReachingSpec or None
    reaching : verify.sliding.reaching.ReachingCertificate or None
        When a reaching condition was checked.
    """

    plant: IntervalPlant
    verdict: Verdict
    method: str
    reason: str
    loop: ClosedLoop | None
    margin: Fraction
    samples: int
    seed: int
    lmi_margin: Fraction | None
    segments: SegmentAnalysis | None
    falsification: Falsification | None
    lyapunov: LyapunovOutcome | None
    counterexample: Counterexample | None
    timings: Mapping[str, float] = field(default_factory=dict)
    name: str = ""
    reaching_spec: ReachingSpec | None = None
    reaching: object | None = None

    @property
    def certified(self) -> bool:
        """True only for :attr:`Verdict.CERTIFIED`."""
        return self.verdict.is_certified

    @property
    def scope(self) -> str:
        """The loop this verdict is about: ``"continuous-time loop"`` (the digital loop is :mod:`verify.digital.certify`'s)."""
        return "continuous-time loop"

    @property
    def vertices_alone_pass(self) -> bool | None:
        """Whether checking the Kharitonov vertex plants alone would have passed."""
        return None if self.segments is None else self.segments.vertices_alone_pass


def _lyapunov(loop: ClosedLoop, lmi_margin: Fraction, balancing_sweeps: int) -> LyapunovOutcome:
    try:
        vertices = closed_loop_vertex_matrices(loop.plant, loop.F2.coeffs, loop.F1.coeffs)
    except VerifyError as e:  # the realization's documented refusal: improper plant or controller
        return LyapunovOutcome.not_applicable(str(e))
    return LyapunovOutcome.of(quadratic_stability(vertices, margin=lmi_margin, balancing_sweeps=balancing_sweeps))


def certify(plant: IntervalPlant, controller: LinearController | None, *, dob: DisturbanceObserver | None = None,
            margin: object, samples: int, seed: int, edge_fraction: float, balancing_sweeps: int,
            lmi_margin: object | None = None, reaching: ReachingSpec | None = None, name: str = "") -> Certificate:
    """Decide whether ``controller`` stabilizes every plant of the box.

    Parameters
    ----------
    plant : IntervalPlant
        The family; coefficients in descending powers of s.
    controller : LinearController or None
        ``C = Nc/Dc`` on ``e = r − y`` (build with :func:`verify.robust.closed_loop.pid`,
        :func:`~verify.robust.closed_loop.transfer_function`,
        :func:`~verify.robust.closed_loop.controller_from_params`, …). For a
        sliding-mode law this is its linear loop inside the boundary layer;
        None for a law without one (``sign``), then ``reaching`` is required.
    dob : DisturbanceObserver, optional
        Wrap the loop in the disturbance observer.
    margin : number
        ``α >= 0``; certified means every closed-loop root has ``Re < −α``.
        Recorded in the certificate. No default: it can change the verdict.
    samples : int
        Random members drawn for falsification (``>= 0``).
    seed : int
        Seed of those draws.
    edge_fraction : float
        Share of those draws taken on Kharitonov edges (``0..1``;
        :func:`verify.robust.falsify.falsify`).
    balancing_sweeps : int
        Passes of the balancing before the Lyapunov search
        (:func:`verify.lyapunov.realization.balancing_scale`'s ``sweeps``).
        Like ``margin``, ``samples`` and ``seed`` they have no default; the
        study schema (:mod:`reports.study.schema`) holds the values the
        study runner passes.
    lmi_margin : number, optional
        If given (``> 0``), also search a common quadratic Lyapunov function
        with ``P ≽ lmi_margin·I`` (supplementary; needs a strictly proper
        plant and a proper ``F2/F1``). The LMI is homogeneous, so this is the
        search's tolerance, not a margin; the certificate reports the
        scale-free decay rate (:mod:`verify.lyapunov.quadratic`).
    reaching : ReachingSpec, optional
        Also check the sliding-mode reaching condition over the box and the
        declared region; certified then needs both the linear loop (if any)
        and the reaching condition.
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
    >>> from verify import pid
    >>> P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    >>> cert = certify(P, pid(2, 1.5, 0.3, n=100), margin=0, samples=200, seed=0,
    ...                edge_fraction=0.25, balancing_sweeps=20)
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
    reaching_result = None
    if reaching is not None:
        t0 = time.perf_counter()
        reaching_result = reaching.decide(plant)
        timings["reaching"] = time.perf_counter() - t0
    if controller is None:
        if reaching is None:
            raise VerifyError("controller", "is None; give a linear controller or a reaching-condition spec")
        return Certificate(plant, reaching_result.verdict, "sliding-mode reaching condition (verify.reaching)",
                           reaching_result.reason, None, alpha, samples, seed, lmi, None, None, None, None,
                           dict(timings), name, reaching, reaching_result)
    t0 = time.perf_counter()
    loop = closed_loop(plant, controller, dob=dob)
    timings["closed_loop"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    falsification = falsify(loop, samples=samples, seed=seed, margin=alpha, edge_fraction=edge_fraction)
    timings["falsification"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    try:
        segments = decide_segments(loop, margin=alpha)
        method, seg_error = segments.method, None
    except EdgeTheoremLimit as e:  # only this: any other error is a bug or bad input, not a verdict
        segments, method, seg_error = None, EDGE_THEOREM_NOT_RUN, str(e)
    timings["segments"] = time.perf_counter() - t0

    lyapunov = None
    if lmi is not None:
        t0 = time.perf_counter()
        lyapunov = _lyapunov(loop, lmi, balancing_sweeps)
        timings["lyapunov"] = time.perf_counter() - t0
    lyapunov_certified = lyapunov is not None and lyapunov.is_certified

    counterexample = None
    if segments is not None and segments.counterexample is not None:
        counterexample = segments.counterexample
    elif falsification.counterexample is not None:
        counterexample = falsification.counterexample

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
        reason = (f"a plant inside the box ({counterexample.source}) has a closed-loop root at "
                  f"{counterexample.root:.6g} (Re >= {-float(alpha) if alpha else 0:g})")
    elif segments is None:
        verdict, reason = Verdict.NOT_CERTIFIED, f"not decided: {seg_error}"
    elif segments.verdict is Verdict.CERTIFIED:
        verdict, reason = Verdict.CERTIFIED, segments.reason + " (exact)"
    else:
        verdict, reason = Verdict.NOT_CERTIFIED, segments.reason
    if reaching_result is not None:
        method += " + sliding-mode reaching condition outside the layer"
        if verdict is Verdict.CERTIFIED and not reaching_result.verdict.is_certified:
            verdict, reason = Verdict.NOT_CERTIFIED, f"linear loop certified, but the reaching condition is not: {reaching_result.reason}"
        elif verdict is Verdict.CERTIFIED:
            reason += f"; reaching: {reaching_result.reason}"
    return Certificate(plant, verdict, method, reason, loop, alpha, samples, seed, lmi, segments, falsification,
                       lyapunov, counterexample, dict(timings), name, reaching, reaching_result)
