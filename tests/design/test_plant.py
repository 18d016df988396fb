"""Interval plants, vertex plants, DC motor family and interop."""

from fractions import Fraction as F

import numpy as np
import pytest

from design import (
    DCMotor, DesignError, ImproperPlantError, IntervalPlant, IntervalPoly, TransferFunction,
    dc_motor, dc_motor_family, from_control, from_scipy, to_control, to_scipy,
)


def test_third_order_paper_plant_has_eight_vertex_plants():
    # Constant numerator 24 ± 20 %: its Kharitonov polynomials are only its two bounds
    # (K1 = K3 = lower, K2 = K4 = upper), so 2 × 4 = 8 distinct vertex plants.
    P = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
    vertices = P.vertices()
    assert len(vertices) == 8
    assert {v.tf.num.coeffs for v in vertices} == {(F(96, 5),), (F(144, 5),)}
    assert len({v.tf.den.coeffs for v in vertices}) == 4
    assert "8 vertex plants" in P.vertex_count_reason()


def test_general_family_has_sixteen_vertex_plants():
    P = IntervalPlant.from_nominal([1, 2], [1, 3, 5], 0.1)
    assert len(P.vertices()) == 16


def test_fixed_numerator_family_has_four():
    P = IntervalPlant(IntervalPoly.point([8]), IntervalPoly.from_nominal([1, 4, 8], 0.2))
    assert len(P.vertices()) == 4


def test_nominal_and_membership():
    P = IntervalPlant.from_nominal([8], [1, 4, 8], 0.2)
    assert P.nominal() == TransferFunction([8], [1, 4, 8])
    assert P.contains(TransferFunction([9], ["1.1", 4, 7]))
    assert not P.contains(TransferFunction([10], [1, 4, 8]))
    with pytest.raises(DesignError, match="not a member"):
        P.member([10], [1, 4, 8])


def test_improper_plant_rejected():
    with pytest.raises(ImproperPlantError, match="plant.num: has degree 2 but the denominator has degree 1"):
        IntervalPlant.from_nominal([1, 0, 1], [1, 1], 0.1)


def test_bounds_form_names_pair():
    with pytest.raises(DesignError, match=r"plant.den_bounds\[1\]: must be a \[lower, upper\] pair"):
        IntervalPlant.from_bounds([[1, 2]], [[1, 1], [3]])
    with pytest.raises(DesignError, match=r"plant.den_bounds\[0\]: interval \[-1, 2\] contains 0"):
        IntervalPlant.from_bounds([[1, 2]], [[-1, 2], [3, 4]])


def test_paper_dc_motor_transfer_function():
    # The paper's motor 0.6/(0.00676 s^2 + 0.1622 s + 0.36) has K = 0.6 and
    # bR + K^2 = 0.36, so b = 0; JL = 0.00676 and JR = 0.1622 with J = 0.0104 give
    # L = 0.65, R = 0.1622/0.0104 (solved by hand).
    P = dc_motor(R=F("0.1622") / F("0.0104"), L="0.65", J="0.0104", b=0, K="0.6")
    assert P.num.coeffs == (F(3, 5),)
    assert P.den.coeffs == (F("0.00676"), F("0.1622"), F("0.36"))


def test_dc_motor_box_is_tight_and_contains_every_motor():
    nominal = dict(R=2, L="0.5", J="0.02", b="0.2", K="0.1")
    family = dc_motor_family(**nominal, tolerance="0.1")
    # Each coefficient is increasing in every parameter, so the box is spanned by the
    # all-low and all-high motors (independent reasoning, not the code's corner search).
    low = DCMotor(**{k: F(v) * F(9, 10) for k, v in nominal.items()}).coefficients()
    high = DCMotor(**{k: F(v) * F(11, 10) for k, v in nominal.items()}).coefficients()
    assert family.den.lower == low[1] and family.den.upper == high[1]
    assert family.num.lower == low[0] and family.num.upper == high[0]
    # Random physical motors all lie in the box.
    rng = np.random.default_rng(3)
    for _ in range(200):
        params = {k: F(v) * F(str(round(0.9 + 0.2 * rng.random(), 6))) for k, v in nominal.items()}
        assert family.contains(DCMotor(**params).transfer_function())


def test_dc_motor_rejects_nonpositive_parameters():
    with pytest.raises(DesignError, match="plant.dc_motor.R: must be > 0"):
        dc_motor(R=0, L=1, J=1, b=0, K=1)
    with pytest.raises(DesignError, match=r"plant.dc_motor.tolerance: must be in \[0, 1\)"):
        dc_motor_family(1, 1, 1, 0, 1, tolerance=1.5)


def test_control_interop_round_trip():
    control = pytest.importorskip("control")
    P = TransferFunction([24], [1, 9, 26, 24])
    sys = to_control(P)
    # python-control's own DC gain is an independent evaluation.
    assert control.dcgain(sys) == pytest.approx(1.0)
    assert from_control(sys) == P
    assert from_control(control.tf2ss(sys)).normalized().den.to_float() == pytest.approx([1, 9, 26, 24])


def test_scipy_interop_round_trip():
    P = TransferFunction([8], [1, 4, 8])
    sys = to_scipy(P)
    w, h = sys.freqresp([1.0])
    assert h[0] == pytest.approx(8 / (8 - 1 + 4j))
    assert from_scipy(sys) == P
