"""Declared gain bounds that a rule of the synthesis narrows, stated rather than applied silently.

A boundary-layer sliding law (M-SMC, a smooth SMC, the PID-surface SMC) is
constrained inside its layer to the sampled gain
``c_{r−1}·|b|max·K·h/width <= SynthesisOptions.layer_gain``
(``design.synthesis.minimax``'s layer constraint; ``|b|max`` the largest
high-frequency gain of the vertex plants, ``h`` the optimization's sample
time). The constraint is linear in the switching gain ``K``, so its largest
admissible value over the box of the other gains is
``layer_gain / min(c_{r−1}·|b|max·h/width)``, the minimum taken at the corners
of that box (``c_{r−1}`` is a product of the surface entries, monotone in
each). When that is below ``K``'s declared upper bound, the bound is narrowed
and :func:`narrowed_bounds` says so.

Examples
--------
>>> from design.control.gains import FreeGain
>>> from design.control.sliding import MSMC
>>> from design.plant.interval_plant import IntervalPlant
>>> from design.synthesis.laws_of import decision_entries
>>> from design.synthesis.problem import SynthesisOptions, SynthesisProblem
>>> plant = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
>>> law = MSMC((10, 25), FreeGain(0, 20), "sigmoid", 0.05)
>>> problem = SynthesisProblem(plant, law, horizon=1.0, sample_time=1e-3)
>>> (nb,) = narrowed_bounds(problem, decision_entries(law), SynthesisOptions())
>>> nb.field, nb.declared, round(nb.effective[1], 4)  # 0.05/(36·1e-3) = 25/18, |b|max = 28.8/0.8
('k', (0.0, 20.0), 1.3889)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from design.control.linear import PID
from .laws_of import gain_values, law_parameters

__all__ = ["NarrowedBound", "narrowed_bounds"]


@dataclass(frozen=True, slots=True)
class NarrowedBound:
    """A declared bound of one free gain and the bound the synthesis can reach.

    Attributes
    ----------
    field : str
        The gain (``k``, ``k_sw``).
    declared : (float, float)
    effective : (float, float)
    reason : str
        The rule, with its numbers.
    """

    field: str
    declared: tuple
    effective: tuple
    reason: str

    def line(self) -> str:
        """One line: field, declared bound, effective bound, why."""
        return (f"{self.field}: declared bound [{self.declared[0]:g}, {self.declared[1]:g}] narrowed to "
                f"[{self.effective[0]:g}, {self.effective[1]:.6g}]: {self.reason}")

    def as_dict(self) -> dict:
        """JSON-ready fields."""
        return {"field": self.field, "declared": list(self.declared), "effective": list(self.effective),
                "reason": self.reason}


def narrowed_bounds(problem, entries, options) -> tuple[NarrowedBound, ...]:
    """The declared bounds narrowed by the in-layer gain rule (see the module docstring); ``()`` when none is."""
    c = problem.controller
    if isinstance(c, PID) or getattr(c, "switching", None) == "sign":
        return ()
    name = "k_sw" if "k_sw" in c.gain_names() else "k"
    k_entries = [e for e in entries if e.name == name]
    if not k_entries:
        return ()
    (k_entry,) = k_entries
    others = [e for e in entries if e is not k_entry]
    r = problem.model.relative_degree
    h = float(problem.opt_sample_time)
    b_max = max(abs(float(tf.num.to_float()[0]) / float(tf.den.to_float()[0])) for _, tf in problem.vertex_plants())
    least = None
    for corner in itertools.product(*[(float(e.free.lower), float(e.free.upper)) for e in others]):
        x = [1.0 if e is k_entry else corner[others.index(e)] for e in entries]
        params = law_parameters(c, gain_values(c, entries, x), r)
        g = abs(float(params["c"][r - 1])) * b_max * h / float(params["width"])
        least = g if least is None else min(least, g)
    lo, hi = float(k_entry.free.lower), float(k_entry.free.upper)
    if not least or least <= 0:
        return ()
    cap = options.layer_gain / least
    if cap >= hi:
        return ()
    reason = (f"the in-layer gain rule c_{{r-1}}·|b|max·{name}·h/width <= {options.layer_gain:g} "
              f"(SynthesisOptions.layer_gain; |b|max = {b_max:.6g}, h = {h:g} s, width = {float(params['width']):g}, "
              f"least c_{{r-1}} over the bounds) keeps the sampled law from chattering inside its layer")
    return (NarrowedBound(name, (lo, hi), (lo, max(lo, cap)), reason),)
