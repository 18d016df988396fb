"""The enclosure's remainder does the proof's work: a prover that drops it certifies an unstable family.

The mutant decides each sub-box on the midpoint model alone (the radii of the enclosure dropped: the
first-order model's vertices contract). On a PI loop whose family reaches past its stability limit
(``b/(s + a)``, ``a`` down to ``−37/58``: some members are open-loop unstable, at ``h = 0.1 s``) the
mutant certifies the whole box with one form. An independent computation of the digital loop
(:mod:`tests.verify.digital_truth`: scipy's ZOH and its own discrete PI) refutes that claim at an exact
member, the real checker refuses the mutant's form on its sub-box, and the real prover ends with a
counterexample. Without the remainder the proof would be wrong; with it, it is not.
"""

from __future__ import annotations

from fractions import Fraction

from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly
from verify.digital import enclosure, subdivision
from verify.digital.loop import DigitalLaw
from verify.verdict import Verdict

from tests.verify import digital_truth

B = (Fraction(117, 71), Fraction(47, 23))
A = (Fraction(-37, 58), Fraction(391, 78))
KP, KI, H = Fraction(4, 9), Fraction(143, 86), Fraction(1, 10)
PLANT = IntervalPlant.from_bounds([list(B)], [[1, 1], list(A)])
LAW = DigitalLaw("pid", (KP, KI, Fraction(0), Fraction(100)))


def _mutant(flow, lower, upper, S, precision=enclosure.PRECISION):
    real = enclosure.contraction(flow, lower, upper, S, precision=precision)
    return enclosure.Contraction(None if real.gap > 0 else "the midpoint model does not contract", real.gap, 0.0,
                                 tuple(0.0 for _ in real.shares), real.effects)


def _worst_member():
    """The member of the family with the largest |z| on a 25 × 25 grid, by the independent model."""
    law = digital_truth.Law(float(KP), float(KI))
    best = (0.0, None)
    grid = lambda lo, hi: [lo + (hi - lo) * Fraction(i, 24) for i in range(25)]  # exact members
    for b in grid(*B):
        for a in grid(*A):
            z = digital_truth.spectral_radius([float(b)], [1.0, float(a)], float(H), law)
            best = max(best, (z, (b, a)), key=lambda t: t[0])
    return best


def test_a_prover_without_the_remainder_certifies_an_unstable_family(monkeypatch):
    flow = enclosure.affine_flow(LAW, PLANT, H)
    monkeypatch.setattr(subdivision, "contraction", _mutant)
    claim = subdivision.prove_subdivision(flow, PLANT, max_boxes=3, time_limit=30, balancing_sweeps=20)
    monkeypatch.undo()
    assert claim.certified  # the mutant's claim

    z, (b, a) = _worst_member()
    assert z > 1.005, "the independent model refutes it: a member's digital loop is unstable"
    assert PLANT.num.contains(Poly([b])) and PLANT.den.contains(Poly([1, a]))

    for leaf in claim.leaves:  # the real proof refuses the mutant's forms on their own sub-boxes
        assert leaf.form is not None
        assert enclosure.contraction_failure(flow, leaf.lower, leaf.upper, leaf.form) is not None

    real = subdivision.prove_subdivision(flow, PLANT, max_boxes=50, time_limit=60, balancing_sweeps=20)
    assert not real.certified and real.counterexample is not None
    cx = real.counterexample
    assert cx.modulus > 1
    independent = digital_truth.spectral_radius([float(x) for x in cx.num], [float(x) for x in cx.den], float(H),
                                                digital_truth.Law(float(KP), float(KI)))
    assert abs(independent - cx.modulus) < 1e-9 * cx.modulus


def test_the_real_verdict_is_a_counterexample():
    from verify.digital.certify import certify_digital
    cert = certify_digital(PLANT, LAW, H, samples=20, seed=0, balancing_sweeps=20)
    assert cert.verdict is Verdict.COUNTEREXAMPLE
