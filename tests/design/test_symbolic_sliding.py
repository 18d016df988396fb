"""Sliding surfaces and equivalent controls: the paper's §IX u_eq, the corrected §XI u_eq,
and Ṡ = 0 / the mismatch identity checked numerically on state-space realizations
(:func:`design.plant.transfer.controllable_canonical`, numpy), independent of the derivation."""

import numpy as np
import pytest
import sympy as sp

from design.errors import DesignError
from design.symbolic import conventional_surface, derive_sliding, pid_surface
from design.plant.transfer import TransferFunction, controllable_canonical

RNG = np.random.default_rng(424242)
W = TransferFunction([88.76], [1, 24, 53.25])  # paper §IX
P3 = TransferFunction([24], [1, 9, 26, 24])
P3_TRUE = TransferFunction([26.0], [1.1, 8.0, 28.0, 22.0])  # inside the ±20 % box


def sym(name):
    return sp.Symbol(name)


def test_paper_equivalent_control_section_ix():
    C = sym("C")
    d = derive_sliding(2, 2, conventional_surface(2, [C]), W)
    w, wdot = d.variables["v"]
    k = sp.Rational("88.76")
    paper = (1 / k) * (sp.Rational("53.25") * w + wdot * (24 - C))
    assert sp.simplify(d.u_eq_constant - paper) == 0
    # and the paper's Ṡ (before setting the reference derivatives to 0)
    r, r1, r2 = d.variables["r"]
    u = d.variables["u"]
    paper_sdot = C * (r1 - wdot) + r2 + 24 * wdot + sp.Rational("53.25") * w - k * u
    assert sp.simplify(d.S_dot_nominal - paper_sdot) == 0


def test_pid_surface_u_eq_corrects_the_paper():
    l1, l2, l3 = sym("lambda_1"), sym("lambda_2"), sym("lambda_3")
    d = derive_sliding(2, 2, pid_surface(2, l1, l2, l3), W)
    w, wdot = d.variables["v"]
    r, r1, r2 = d.variables["r"]
    A, B, c = 24, sp.Rational("53.25"), sp.Rational("88.76")
    e, edot = r - w, r1 - wdot
    correct = (l1 * edot + l2 * e + l3 * r2 + l3 * A * wdot + l3 * B * w) / (l3 * c)
    assert sp.simplify(d.u_eq - correct) == 0
    # the paper's u_eq = 1/(λ3 c)[λ1 ė + λ2 e + λ3 ẇ_d + λ3 A ẇ] leaves Ṡ = λ3 B w (constant reference)
    paper = (l1 * edot + l2 * e + l3 * r1 + l3 * A * wdot) / (l3 * c)
    residual = d.constant_reference(d.S_dot_nominal.subs(d.variables["u"], paper))
    assert sp.simplify(residual - l3 * B * w) == 0


def _output_derivatives(ss, x, r):
    """y^(i) = C A^i x for i < r (C A^(i-1) B = 0), and the affine y^(r) = a + b·u."""
    A, B, C = ss.A, ss.B, ss.C
    ys = [float((C @ np.linalg.matrix_power(A, i) @ x)[0]) for i in range(r)]
    a = float((C @ np.linalg.matrix_power(A, r) @ x)[0])
    b = float((C @ np.linalg.matrix_power(A, r - 1) @ B)[0, 0])
    return ys, a, b


def _numeric_sdot(surface_c, k_i, ys, yr_a, yr_b, ref, u):
    """Ṡ = Σ c_i (r^(i+1) − y^(i+1)) + k_I (r − y), numerically."""
    r = len(surface_c)
    ydots = ys[1:] + [yr_a + yr_b * u]
    return sum(float(ci) * (ref[i + 1] - ydots[i]) for i, ci in enumerate(surface_c)) + float(k_i) * (ref[0] - ys[0])


SURFACES_3 = [
    ("conventional", conventional_surface(3, [10, 25])),
    ("pid", pid_surface(3, 5, 2, 1, [sp.Rational(1, 2)])),
    ("pid-omega", pid_surface(3, 5, 2, 1, omega=5)),
]


@pytest.mark.parametrize("name, surface", SURFACES_3, ids=[n for n, _ in SURFACES_3])
def test_general_u_eq_makes_sdot_zero_on_third_order_plant(name, surface):
    d = derive_sliding(3, 3, surface, P3)
    ss = controllable_canonical(P3)
    v, ref_syms = d.variables["v"], d.variables["r"]
    f = sp.lambdify([*v, *ref_syms, d.variables["int_e"]], d.u_eq, "numpy")
    for _ in range(5):
        x = RNG.normal(size=3)
        ref = list(RNG.normal(size=4))
        ys, a, b = _output_derivatives(ss, x, 3)
        u = f(*ys, *ref, RNG.normal())
        assert _numeric_sdot(surface.c, surface.k_integral, ys, a, b, ref, u) == pytest.approx(0, abs=1e-9)


@pytest.mark.parametrize("name, surface", SURFACES_3, ids=[n for n, _ in SURFACES_3])
def test_mismatch_identity_on_a_true_plant(name, surface):
    """On a family member ≠ nominal: Ṡ_true = b·u_sw + Δ(u_eq + u_sw), and V̇ = S·Ṡ."""
    d = derive_sliding(3, 3, surface, P3)
    ss = controllable_canonical(P3_TRUE)
    var = d.variables
    args = [*var["v"], *var["r"], var["int_e"], var["u_sw"]]
    reaching = sp.lambdify(args, d.at_plant(d.reaching, P3_TRUE), "numpy")
    S = sp.lambdify(args, d.S, "numpy")
    u_eq = sp.lambdify(args, d.u_eq, "numpy")
    sdot_sym = sp.lambdify(args + [var["u"]], d.at_plant(d.S_dot, P3_TRUE), "numpy")
    for _ in range(5):
        x = RNG.normal(size=3)
        ref = list(RNG.normal(size=4))
        ys, a, b = _output_derivatives(ss, x, 3)
        point = [*ys, *ref, RNG.normal(), RNG.normal()]
        u = u_eq(*point) + point[-1]
        sdot = _numeric_sdot(surface.c, surface.k_integral, ys, a, b, ref, u)
        assert sdot_sym(*point, u) == pytest.approx(sdot, rel=1e-9, abs=1e-9)
        assert reaching(*point) == pytest.approx(S(*point) * sdot, rel=1e-9, abs=1e-9)
    # Δ vanishes at the nominal plant
    assert sp.simplify(d.at_plant(d.mismatch, P3)) == 0


def test_mismatch_is_explicit_in_interval_coefficients():
    d = derive_sliding(2, 2, conventional_surface(2, [5]), W)
    (q0,), (p0, p1, p2) = d.true_coefficients
    y, y1 = d.variables["v"]
    u = d.variables["u"]
    # Δ = c_{r−1}[(q̂0/p̂n − q0/pn) u + Σ (p_k/p_n − p̂_k/p̂_n) y^(k)]
    expected = (sp.Rational("88.76") - q0 / p2) * u + (p0 / p2 - sp.Rational("53.25")) * y + (p1 / p2 - 24) * y1
    assert sp.simplify(d.mismatch - expected) == 0
    assert d.control_gain == -sp.Rational("88.76")


def test_state_coordinates_for_relative_degree_below_order():
    P = TransferFunction([1, 2], [1, 9, 26, 24])  # order 3, relative degree 2
    d = derive_sliding(3, 2, conventional_surface(2, [5]), P)
    assert d.coordinates == "state"
    ss = controllable_canonical(P)
    var = d.variables
    f = sp.lambdify([*var["v"], *var["r"]], d.u_eq, "numpy")
    for _ in range(5):
        x = RNG.normal(size=3)
        ref = list(RNG.normal(size=3))
        ys, a, b = _output_derivatives(ss, x, 2)
        u = f(*x, *ref)
        assert _numeric_sdot((5, 1), 0, ys, a, b, ref, u) == pytest.approx(0, abs=1e-9)


def test_symbolic_nominal_and_lyapunov_derivative():
    d = derive_sliding(2, 2, conventional_surface(2), None)
    assert sp.expand(d.lyapunov_derivative - d.S * d.S_dot) == 0
    # V = S²/2 along the true plant, differentiated independently with sympy's chain rule in t
    t = sp.Symbol("t")
    yt = sp.Function("y")(t)
    rt = sp.Function("r")(t)
    (q0,), (p0, p1, p2) = d.true_coefficients
    c0 = sp.Symbol("c_0")
    u = d.variables["u"]
    S_t = c0 * (rt - yt) + sp.diff(rt - yt, t)
    ydd = (q0 * u - p0 * yt - p1 * sp.diff(yt, t)) / p2
    vdot = sp.diff(S_t**2 / 2, t).subs(sp.diff(yt, t, 2), ydd)
    y, y1 = d.variables["v"]
    r, r1, r2 = d.variables["r"]
    vdot = vdot.subs({sp.diff(rt, t, 2): r2}).subs({sp.diff(rt, t): r1, sp.diff(yt, t): y1}).subs({rt: r, yt: y})
    assert sp.simplify(vdot - d.lyapunov_derivative) == 0


def test_omega_generalization_factorizes_the_sliding_polynomial():
    l1, l2, l3, w, x = sp.symbols("lambda_1 lambda_2 lambda_3 omega x")
    for r in (2, 3, 4):
        surf = pid_surface(r, l1, l2, l3, omega=w)
        poly = surf.k_integral + sum(ci * x ** (i + 1) for i, ci in enumerate(surf.c))
        assert sp.expand(poly - (x + w) ** (r - 2) * (l3 * x**2 + l1 * x + l2)) == 0
    # the weights of design.control.PIDSMC for λ = (5, 2, 1), ω = λ1/λ3 = 5: c = (27, 10, 1), λ_I = 10
    surf = pid_surface(3, 5, 2, 1, omega=5)
    assert surf.c == (27, 10, 1) and surf.k_integral == 10


def test_errors():
    with pytest.raises(DesignError, match="relative degree"):
        derive_sliding(3, 3, conventional_surface(2), P3)
    with pytest.raises(DesignError, match="r − 1 = 2"):
        conventional_surface(3, [1])
    with pytest.raises(DesignError, match="relative degree >= 2"):
        pid_surface(1)
    with pytest.raises(DesignError, match="order"):
        derive_sliding(2, 2, conventional_surface(2), P3)
    with pytest.raises(DesignError, match="order"):
        derive_sliding(1, 2, conventional_surface(2))
    with pytest.raises(DesignError, match="not both"):
        pid_surface(3, 1, 1, 1, [1], omega=2)
    with pytest.raises(DesignError, match="r − 2 = 1"):
        pid_surface(3, 1, 1, 1, [1, 2])
