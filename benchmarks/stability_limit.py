"""An independent finder of a digital loop's stability limit in ``h``: a scan over ``h`` and an optimizer over the box.

Used by ``benchmarks/sample_time.py`` (and its tests) to judge the product's
``--max-sample-time`` search; it shares nothing with that search but the
exact loop model (:func:`verify.digital.loop.hybrid_loop` and
:func:`verify.digital.loop.spectral_radius`, the same ``J·e^{F(p)h}`` the
certificates are about).

For each ``h`` of a scan, :func:`worst_modulus` maximizes the largest
``|z|`` of the monodromy over the plant box's members (every coefficient in
its interval) with ``scipy.optimize.minimize`` (L-BFGS-B, bounded) from the
box's vertices and seeded random starts. :func:`stability_limit` is the
smallest ``h`` of the scan whose maximum reaches ``|z| >= 1``: a coarse
geometric scan upward, then a dense one (ratio :data:`DENSE_RATIO`) inside the
first bracket. An optimizer can miss the worst plant, so the limit found is
an upper bound of the true one (up to the scan's resolution); it is not a
proof of anything.

Run by hand: ``.venv/bin/python benchmarks/stability_limit.py STUDY.toml``.
"""

from __future__ import annotations

import itertools
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: Ratio of consecutive ``h`` of the coarse scan.
COARSE_RATIO = 1.15

#: Ratio of consecutive ``h`` of the dense scan inside the coarse bracket.
DENSE_RATIO = 1.01

#: Random starts of the optimizer besides the best vertices.
RANDOM_STARTS = 3

#: Best vertices the optimizer starts from.
VERTEX_STARTS = 3


@dataclass(frozen=True, slots=True)
class WorstPlant:
    """The largest ``|z|`` found over the box at one ``h``, and where.

    Attributes
    ----------
    h : float
        Sample time [s].
    modulus : float
        The largest ``|z|`` found.
    num, den : tuple of float
        The plant it was found at (descending powers of s).
    evaluations : int
    """

    h: float
    modulus: float
    num: tuple[float, ...]
    den: tuple[float, ...]
    evaluations: int


@dataclass(frozen=True, slots=True)
class StabilityLimit:
    """The smallest ``h`` of the scan at which some plant of the box has ``|z| >= 1``.

    Attributes
    ----------
    h_limit : float or None
        None when every ``h`` scanned up to ``h_end`` is stable at every plant found.
    h_stable : float or None
        The largest ``h`` of the scan below ``h_limit`` (every scanned ``h`` up to it stable).
    worst : WorstPlant or None
        The unstable plant at ``h_limit``.
    scanned : tuple of WorstPlant
        Every ``h`` scanned, increasing.
    """

    h_limit: float | None
    h_stable: float | None
    worst: WorstPlant | None
    scanned: tuple[WorstPlant, ...]


def worst_modulus(law, plant, h: float, *, dob=None, seed: int = 0, stop_at: float = 1.0) -> WorstPlant:
    """Maximize the digital loop's largest ``|z|`` over the box's members at ``h``.

    Parameters
    ----------
    law : verify.digital.loop.DigitalLaw
    plant : design.plant.interval_plant.IntervalPlant
    h : float
        Sample time [s].
    dob : verify.robust.observer.DisturbanceObserver, optional
    seed : int
        Seed of the random starts.
    stop_at : float
        Stop as soon as a plant with ``|z| >= stop_at`` is found.

    Returns
    -------
    WorstPlant
    """
    from scipy.optimize import minimize

    from design.plant.polynomial import Poly
    from verify.digital.loop import hybrid_loop, spectral_radius

    lo = np.array([float(x) for x in (*plant.num.lower, *plant.den.lower)])
    hi = np.array([float(x) for x in (*plant.num.upper, *plant.den.upper)])
    n_num = len(plant.num.lower)
    num_degree = n_num - 1
    varying = np.flatnonzero(hi > lo)
    best = [-np.inf, None]
    count = [0]

    class Found(Exception):
        pass

    def plant_at(t: np.ndarray) -> np.ndarray:
        p = lo.copy()
        p[varying] = lo[varying] + np.clip(t, 0.0, 1.0) * (hi[varying] - lo[varying])
        return p

    def modulus(t: np.ndarray) -> float:
        p = plant_at(t)
        count[0] += 1
        try:
            rho, _ = spectral_radius(hybrid_loop(law, Poly(list(p[:n_num])), Poly(list(p[n_num:])), h, dob=dob,
                                                 num_degree=num_degree))
        except (ValueError, ArithmeticError, np.linalg.LinAlgError):
            return -np.inf  # a member the loop model refuses (e.g. a vanishing leading numerator coefficient)
        if rho > best[0]:
            best[0], best[1] = rho, p
        if rho >= stop_at:
            raise Found
        return rho

    rng = np.random.default_rng(seed)
    try:
        corners = [np.array(bits, dtype=float) for bits in itertools.product((0.0, 1.0), repeat=len(varying))]
        values = [modulus(t) for t in corners]
        order = np.argsort(values)[::-1]
        starts = [corners[i] for i in order[:VERTEX_STARTS]]
        starts += [rng.uniform(0.0, 1.0, len(varying)) for _ in range(RANDOM_STARTS)]
        for t in starts:
            minimize(lambda t: -modulus(t), t, method="L-BFGS-B", bounds=[(0.0, 1.0)] * len(varying),
                     options={"maxiter": 30, "eps": 1e-6})
    except Found:
        pass
    p = best[1]
    return WorstPlant(h, float(best[0]), tuple(p[:n_num]), tuple(p[n_num:]), count[0])


def stability_limit(law, plant, *, dob=None, start: float, end: float = 0.3, seed: int = 0) -> StabilityLimit:
    """The smallest scanned ``h`` at which :func:`worst_modulus` finds ``|z| >= 1``.

    The scan is geometric from ``start`` (halved first until stable, at
    most ten times) with ratio :data:`COARSE_RATIO` up to the first unstable
    ``h`` (or ``end``), then with ratio :data:`DENSE_RATIO` between the last
    stable and that one.

    Parameters
    ----------
    law : verify.digital.loop.DigitalLaw
    plant : design.plant.interval_plant.IntervalPlant
    dob : verify.robust.observer.DisturbanceObserver, optional
    start, end : float
        The scanned range [s].
    seed : int

    Returns
    -------
    StabilityLimit
    """
    scanned: list[WorstPlant] = []

    def unstable(h: float) -> WorstPlant | None:
        w = worst_modulus(law, plant, h, dob=dob, seed=seed)
        scanned.append(w)
        return w if w.modulus >= 1 else None

    h, last = start, None
    for _ in range(10):  # unstable at the start: halve it until stable (at most 1/1024 of it)
        if unstable(h) is None:
            last, h = h, h * COARSE_RATIO
            break
        h /= 2
    else:
        return StabilityLimit(h * 2, None, scanned[-1], tuple(sorted(scanned, key=lambda x: x.h)))
    while h <= end:
        w = unstable(h)
        if w is not None:
            if last is None:
                return StabilityLimit(h, None, w, tuple(scanned))
            for g in np.geomspace(last, h, int(np.ceil(np.log(h / last) / np.log(DENSE_RATIO))) + 1)[1:-1]:
                wg = unstable(float(g))
                if wg is not None:
                    return StabilityLimit(float(g), last, wg, tuple(sorted(scanned, key=lambda x: x.h)))
                last = float(g)
            return StabilityLimit(h, last, w, tuple(sorted(scanned, key=lambda x: x.h)))
        last, h = h, h * COARSE_RATIO
    return StabilityLimit(None, last, None, tuple(scanned))


def main(paths: list[str]) -> None:
    """Print the limit of every controller of the given studies."""
    from reports.run.verify import observer_of
    from reports.study.builder import build_controllers, build_dob
    from reports.study.loader import load_study
    from verify.digital.loop import digital_law
    from verify.verdict import NotApplicable

    for path in paths:
        study = load_study(path)
        plant, dob = study.plant.family, observer_of(build_dob(study))
        for spec, built in zip(study.controllers, build_controllers(study)):
            law = digital_law(built.value, plant, lpf=built.lpf)
            if isinstance(law, NotApplicable):
                print(f"{spec.name}: {law.reason}")
                continue
            lim = stability_limit(law, plant, dob=dob if spec.dob else None,
                                  start=study.simulation.sample_time / 2)
            print(f"{spec.name}: limit {lim.h_limit}, stable up to {lim.h_stable}, "
                  f"{sum(w.evaluations for w in lim.scanned)} evaluations")


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main(sys.argv[1:])
