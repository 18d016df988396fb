"""The paper's comparison matrix as a list of :class:`design.simulation.simulate.Run`.

16 vertex plants (8 Kharitonov vertices of the second-order family
``88.76/(s² + 24 s + 53.25)`` ±20 % and 8 of the third-order family
``24/(s³ + 9 s² + 26 s + 24)`` ±20 %; a constant numerator gives 2 × 4 = 8
vertices each) × 4 controllers (PID, SMC, M-SMC, PID-SMC) × LPF off/on ×
DOB off/on × 5 disturbances = 1,280 runs. Gains are hand-picked to be stable
on every vertex at h = 1 ms; they are not tuned.
"""

from __future__ import annotations

from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.simulation.disturbances import Sawtooth, Sine, Square, Staircase, Step
from design.plant.interval_plant import IntervalPlant
from design.control.qfilter import umeno_hori_q
from design.simulation.simulate import Run

FAMILIES = {
    "second-order": IntervalPlant.from_nominal([88.76], [1, 24, 53.25], 0.2),
    "third-order": IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2),
}

DISTURBANCES = {
    "step": Step(0.5, start=2.0),
    "sine": Sine(0.5, 1.0, start=2.0),
    "square": Square(0.5, 0.5, start=2.0),
    "sawtooth": Sawtooth(0.5, 0.5, start=2.0),
    "staircase": Staircase(1.0, step_height=0.1, start=2.0),
}


def controllers(family: str):
    """The four controllers for a family (relative degree 2 or 3)."""
    if family == "second-order":
        return {
            "PID": PID(1.0, 3.0, 0.05, n=100.0),
            "SMC": SMC((10.0,), 2.0),
            "M-SMC": MSMC((10.0,), 2.0, "sigmoid", 0.1),
            "PID-SMC": PIDSMC(10.0, 20.0, 1.0, 1.0, 0.1),
        }
    return {
        "PID": PID(2.0, 2.0, 0.5, n=100.0),
        "SMC": SMC((20.0, 100.0), 0.5),
        "M-SMC": MSMC((20.0, 100.0), 1.0, "tanh", 0.1),
        "PID-SMC": PIDSMC(10.0, 20.0, 1.0, 1.0, 0.1, omega=10.0),
    }


def paper_runs(families=("second-order", "third-order"), disturbances=None) -> list[Run]:
    """All runs of the matrix (optionally a subset of families / disturbances)."""
    runs = []
    for fam in families:
        family = FAMILIES[fam]
        nominal = family.nominal()
        r = family.relative_degree
        dob = DOB(nominal, umeno_hori_q(3, 0.02, max(r, 2)))
        for vertex in family.vertices():
            for cname, ctrl in controllers(fam).items():
                for lpf in (None, LowPass(0.005)):
                    for use_dob in (False, True):
                        strat = Strategy(ctrl, lpf, dob if use_dob else None)
                        for dname, dist in DISTURBANCES.items():
                            if disturbances is not None and dname not in disturbances:
                                continue
                            runs.append(Run(vertex.tf, strat, dist, 1.0, nominal=nominal, labels=(
                                ("family", fam), ("plant", vertex.label), ("controller", cname),
                                ("lpf", lpf is not None), ("dob", use_dob), ("disturbance", dname))))
    return runs
