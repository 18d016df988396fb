"""Proof that no gain within a PID's declared bounds stabilizes every vertex plant.

When the synthesis finds no candidate stable on every vertex plant, that is
a fact about the points it tried, not about the bounds. :func:`prove_unstabilizable`
decides the bounds as a whole, for the continuous closed loop of linear
loops (PID, with or without DOB and low-pass filter): a branch and bound over
boxes of the free gains, in which a box is *refuted* when some vertex plant's
characteristic polynomial ``δ`` fails its Routh test for every gain of the
box. The coefficients of ``δ`` are computed in ball arithmetic (python-flint's
Arb, 128 bits) from the box's gains as balls and the plant's exact
coefficients, and the Routh array with them:

- Hurwitz with a positive leading coefficient implies every coefficient and
  every entry of the Routh array's first column positive; so a box is refuted
  when, for one vertex plant, the leading coefficient is certainly positive
  and a coefficient or a first-column entry is certainly ``<= 0``.
- A division by a first-column entry that is not certainly positive is not
  carried out (its sign is then undecided over the box, which is split).

A box that is not refuted is split in two along its widest side (relative to
the declared bound; breadth first); before that, the gains at its centre are
decided the same way (balls of the exact rational gains): a centre whose
loop is certainly Hurwitz at every vertex plant ends the search, since the
bounds then hold a stabilizing gain. The search is deterministic and stops
after a budget of boxes, undecided. A proof therefore covers the whole box of
bounds with refuted boxes, and only then does the synthesis say that no gain
within the bounds stabilizes the family.

Every vertex plant belongs to the family, so a gain that stabilizes the
whole family stabilizes each of them: a refuted box holds no gain that could
be certified.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from fractions import Fraction

import flint

from design.control.gains import FreeGain
from design.control.linear import PID
from .closed_form import closed_form_reason
from .stability import Poly, characteristic, pid_polynomials, routh_column

__all__ = ["Unstabilizable", "prove_unstabilizable", "BOX_BUDGET", "PRECISION"]

#: The boxes a search examines at most before it stops undecided.
BOX_BUDGET = 1024
#: Bits of the ball arithmetic.
PRECISION = 128


@dataclass(frozen=True, slots=True)
class Unstabilizable:
    """Outcome of :func:`prove_unstabilizable`.

    Attributes
    ----------
    proven : bool
        True when every gain within the bounds leaves some vertex plant's continuous loop unstable.
    boxes : int
        The boxes examined; with ``proven``, the refuted boxes that cover the bounds.
    stabilizing : dict or None
        A gain vector (exact decimals, by name) found stable on every vertex plant, when the search met one.
    reason : str
        Why it is not proven (one line; empty when proven).
    """

    proven: bool
    boxes: int
    stabilizing: dict | None
    reason: str


def _ball(x: Fraction):
    return flint.arb(flint.fmpq(x.numerator, x.denominator))


def _range(lo: Fraction, hi: Fraction):
    return _ball(lo) if lo == hi else _ball(lo).union(_ball(hi))


def _routh(coeffs) -> bool | None:
    """The Routh test of the ball coefficients ``coeffs`` (descending) for every polynomial they hold: False when
    it certainly fails (see the module), True when every coefficient and first-column entry is certainly
    positive (each polynomial is Hurwitz), None when neither.

    The column is :func:`design.synthesis.stability.routh_column`'s, in balls: a division by a ball that holds
    0 gives an indeterminate ball, which is neither certainly positive nor certainly ``<= 0``.
    """
    c = list(coeffs)
    if not c[0] > 0:
        return None
    if any(a <= 0 for a in c):
        return False
    column = routh_column(Poly(c))
    if any(a <= 0 for a in column):
        return False
    return True if all(a > 0 for a in c) and all(a > 0 for a in column) else None


def _decided(problem, controller: PID, free: list[str], lower: list[Fraction], upper: list[Fraction], plants
             ) -> bool | None:
    """False when some vertex plant's loop certainly fails its Routh test for every gain of the box; True when
    every vertex plant's loop is certainly Hurwitz for every gain of it; None otherwise."""
    values = {}
    for name in controller.gain_names():
        value = getattr(controller, name)
        values[name] = _ball(Fraction(value)) if not isinstance(value, FreeGain) else None
    for name, lo, hi in zip(free, lower, upper):
        values[name] = _range(lo, hi)
    nc, dc = pid_polynomials(values, controller, convert=_ball)
    stable = True
    for _, tf in plants:
        delta = characteristic(problem, tf, nc, dc, convert=_ball).c
        while len(delta) > 1 and delta[0] == 0:  # an exactly zero leading ball (a dropped factor)
            delta = delta[1:]
        verdict = _routh(delta)
        if verdict is False:
            return False
        stable = stable and verdict is True
    return True if stable else None


def prove_unstabilizable(problem, entries, *, budget: int = BOX_BUDGET) -> Unstabilizable | None:
    """Whether no gain within the bounds of a PID problem stabilizes the continuous loop of every vertex plant.

    Parameters
    ----------
    problem : SynthesisProblem
        A linear loop (PID without actuator limit, with or without DOB and low-pass filter).
    entries : sequence of design.synthesis.laws_of.Entry
        Its decision vector (scalar gains).
    budget : int
        Boxes examined at most.

    Returns
    -------
    Unstabilizable or None
        None when the problem is not such a loop, or a free gain's bounds are ``[0, 0]``.
    """
    controller = problem.controller
    if not isinstance(controller, PID) or closed_form_reason(problem) is not None or any(
            e.index is not None for e in entries):
        return None
    free = [e.name for e in entries]
    lower0 = [Fraction(e.free.lower) for e in entries]
    upper0 = [Fraction(e.free.upper) for e in entries]
    if any(lo == hi == 0 for lo, hi in zip(lower0, upper0)):
        # a free gain bounded to 0 keeps its factor here (δ then has a root at 0), while the loop that runs,
        # and the verifier, drop it: not decided by this search
        return None
    span = [u - l for l, u in zip(lower0, upper0)]
    plants = problem.vertex_plants()
    queue = deque([(lower0, upper0)])  # breadth first: the centres of the large boxes are decided first
    boxes = 0
    old = flint.ctx.prec
    flint.ctx.prec = PRECISION
    try:
        while queue:
            lower, upper = queue.popleft()
            boxes += 1
            if boxes > budget:
                return Unstabilizable(False, boxes - 1, None,
                                      f"{boxes - 1} boxes examined, {len(queue) + 1} left undecided")
            verdict = _decided(problem, controller, free, lower, upper, plants)
            if verdict is False:
                continue
            centre = [(l + u) / 2 for l, u in zip(lower, upper)]
            if verdict is True or _decided(problem, controller, free, centre, centre, plants) is True:
                return Unstabilizable(False, boxes, dict(zip(free, lower if verdict else centre)),
                                      "a gain within the bounds stabilizes every vertex plant")
            widths = [(u - l) / s if s else Fraction(0) for l, u, s in zip(lower, upper, span)]
            k = max(range(len(widths)), key=lambda i: widths[i])
            if widths[k] == 0:  # a point that is not refuted: undecided
                return Unstabilizable(False, boxes, None, "a gain vector of the bounds is undecided")
            middle = (lower[k] + upper[k]) / 2
            queue.append((lower, upper[:k] + [middle] + upper[k + 1:]))
            queue.append((lower[:k] + [middle] + lower[k + 1:], upper))
    finally:
        flint.ctx.prec = old
    return Unstabilizable(True, boxes, None, "")
