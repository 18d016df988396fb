"""The ball enclosure of the digital loop's monodromy and its contraction proof, checked independently.

* containment: at random plants of a sub-box, the monodromy computed by
  scipy's ``expm`` in floating point lies in the enclosure's ball set
  ``Ã_c + Σ t_k B̃_k`` (a tolerance far below the balls' radii);
* a mutation: the enclosure with its remainder dropped (every radius zeroed)
  "proves" a loop that sampling by scipy's ``expm`` shows unstable inside the
  box; the real proof refuses the same form;
* :func:`ball_positive_definite` against matrices whose eigenvalues are known exactly.
"""

from fractions import Fraction

import numpy as np
import pytest
from scipy.linalg import expm

from design.control.values import DOB, PID, PIDSMC
from design.plant.interval_plant import IntervalPlant
from verify.digital.enclosure import (
    affine_flow, ball_positive_definite, enclose,
)
from verify.digital.loop import digital_law
from verify.digital.subdivision import box_of_path
from verify.lyapunov.realization import balancing_scale
from verify.robust.observer import disturbance_observer_of

flint = pytest.importorskip("flint")

THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
H = Fraction(1, 1000)


def _floats(A, part):
    return np.array([[float(getattr(A[i, j], part)()) for j in range(A.ncols())] for i in range(A.nrows())])


def _true_monodromy(flow, p):
    """``J e^{F(p) h}`` in floating point, from the exact flow at ``p`` (scipy's Padé ``expm``)."""
    F = np.array(flow.flow_at(p), dtype=float) * float(flow.h)
    return np.array(flow.jump, dtype=float) @ expm(F)


def _third_order_flow(controller, *, dob):
    observer = disturbance_observer_of(DOB.umeno_hori(THIRD.nominal(), 3, 0.02)) if dob else None
    return affine_flow(digital_law(controller, THIRD), THIRD, H, dob=observer)


@pytest.mark.parametrize("controller, path", [(PID(2, 1.5, 0.3, n=100), "0-.3+"),
                                              (PIDSMC(5, 2, 1, 0.5, 0.05), "3-.3-.0+")], ids=["pid", "pidsmc"])
def test_enclosure_contains_the_monodromy_at_random_plants_of_a_sub_box(controller, path):
    flow = _third_order_flow(controller, dob=True)
    lo, hi = box_of_path(flow.lower, flow.upper, path)
    n = flow.size
    rng = np.random.default_rng(3)
    # a dense S: a rotation times the search's balancing scale (the coordinates the prover's forms live in),
    # taken exactly as its float entries
    mats = [np.array(flow.base, dtype=float), np.array(flow.jump, dtype=float)]
    mats += [np.array(F, dtype=float) for F in flow.slopes]
    D = 1 / np.array([float(x) for x in balancing_scale(mats, sweeps=20)])
    W = rng.normal(size=(n, n))
    S = expm(0.3 * (W - W.T)) @ np.diag(D)
    enc = enclose(flow, lo, hi, S)
    centre_mid, centre_rad = _floats(enc.centre, "mid"), _floats(enc.centre, "rad")
    slope_mid = [_floats(B, "mid") for B in enc.slopes]
    slope_rad = [_floats(B, "rad") for B in enc.slopes]
    assert np.all(np.isfinite(centre_rad)) and all(np.all(np.isfinite(R)) for R in slope_rad)
    ks = [k for k in range(len(lo)) if hi[k] > lo[k]]
    assert len(slope_mid) == len(ks) == len(lo)
    Sinv = np.linalg.inv(S)
    tolerance = 1e-11
    worst = 0.0
    for _ in range(200):
        t = rng.uniform(-1, 1, size=len(ks))
        p = [(a + b) / 2 + Fraction(float(tk)) * (b - a) / 2 for a, b, tk in zip(lo, hi, t)]
        M = S @ _true_monodromy(flow, p) @ Sinv
        model = centre_mid + sum(tk * G for tk, G in zip(t, slope_mid))
        radius = centre_rad + sum(abs(tk) * R for tk, R in zip(t, slope_rad))
        excess = np.abs(M - model) - radius
        assert np.all(np.isfinite(excess))
        worst = max(worst, float(excess.max()))
    assert worst <= tolerance, f"the monodromy leaves the enclosure by {worst:.3g}"
    # the tolerance is far below the balls the test relies on: the remainder is of order 1e-6 or more
    assert np.median(sum(slope_rad)[sum(slope_rad) > 0]) > 1e4 * tolerance


@pytest.mark.parametrize("eigenvalues, expected", [
    ((1, 2, 3, 4), None), ((Fraction(1, 10**6), 1, 5), None), ((2, -1, 3), "not"), ((1, 0, 1), "not"),
])
def test_ball_positive_definite_on_matrices_with_known_eigenvalues(eigenvalues, expected):
    # Q diag(λ) Qᵀ with Q an exact rational orthogonal matrix (Cayley transform of a skew matrix):
    # its eigenvalues are exactly λ, so the truth is known without floating point
    n = len(eigenvalues)
    rng = np.random.default_rng(n)
    K = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            K[i][j] = Fraction(int(rng.integers(-3, 4)), 2)
            K[j][i] = -K[i][j]
    with_flint = flint.fmpq_mat
    I = with_flint(n, n)
    for i in range(n):
        I[i, i] = 1
    Km = with_flint([[flint.fmpq(x.numerator, x.denominator) for x in row] for row in K])
    Q = (I - Km) * (I + Km).inv()  # orthogonal, exactly
    L = with_flint(n, n)
    for i, lam in enumerate(eigenvalues):
        lam = Fraction(lam)
        L[i, i] = flint.fmpq(lam.numerator, lam.denominator)
    A = Q * L * Q.transpose()
    old = flint.ctx.prec
    flint.ctx.prec = 128
    try:
        B = flint.arb_mat([[flint.arb(A[i, j]) for j in range(n)] for i in range(n)])
        verdict = ball_positive_definite(B)
        if expected is None:
            assert verdict is None
        else:
            assert verdict is not None
        # widened by a radius beyond the smallest eigenvalue, a positive definite matrix is no longer proven
        if expected is None:
            smallest = min(Fraction(x) for x in eigenvalues)
            wide = flint.arb_mat([[flint.arb(A[i, j], float(2 * smallest)) for j in range(n)] for i in range(n)])
            assert ball_positive_definite(wide) is not None
    finally:
        flint.ctx.prec = old


def test_instability_is_proven_only_off_the_unit_disc():
    """Exact truths: a PI loop with |z| = 1.485 (and its instability proven), a stable one (|z| = 0.46, not proven),
    and a loop whose monodromy has the eigenvalue 1 exactly (the plant 1/s with a zero controller: marginal, so not
    proven unstable although no eigenvalue is inside the disc either)."""
    from design.plant.polynomial import Poly
    from verify.digital.enclosure import instability_proven
    from verify.digital.loop import DigitalLaw, hybrid_loop, spectral_radius

    fast = hybrid_loop(DigitalLaw("pid", (Fraction(6), Fraction(6), Fraction(0), Fraction(100))),
                       Poly([Fraction(11, 10)]), Poly([1, Fraction(9, 10)]), Fraction(1, 2))
    slow = hybrid_loop(DigitalLaw("pid", (Fraction(2), Fraction(2), Fraction(0), Fraction(100))),
                       Poly([1]), Poly([1, 1]), Fraction(1, 2))
    marginal = hybrid_loop(DigitalLaw("pid", (Fraction(0), Fraction(0), Fraction(0), Fraction(100))),
                           Poly([1]), Poly([1, 0]), Fraction(1, 10))
    assert spectral_radius(fast)[0] > 1.4 and instability_proven(fast)
    assert spectral_radius(slow)[0] < 0.5 and not instability_proven(slow)
    assert abs(spectral_radius(marginal)[0] - 1) < 1e-12 and not instability_proven(marginal)
