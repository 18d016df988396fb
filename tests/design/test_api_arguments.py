"""Public functions of design and verify refuse malformed arguments with an
error naming the argument and what is allowed — never numpy's or Python's own
message (``iteration over a 0-d array``, ``'NoneType' object is not iterable``)."""

import re

import numpy as np
import pytest

from design import IntervalPlant, IntervalPoly, Poly, TransferFunction, exact
from design.plant.polynomial import coefficient_sequence, exact_tuple
from reports.study.schema import FALSIFICATION_EDGE_FRACTION
from verify import (
    closed_loop, decide_segments, falsify, interval_hurwitz, is_hurwitz, max_real_root, pid,
    routh_hurwitz, routh_table, segment_hurwitz, transfer_function,
)
from verify.robust.roots import imaginary_axis_roots
from verify.robust.routh import coefficients

#: Values that are not a 1-d sequence of numbers.
NOT_A_SEQUENCE = {
    "0-d array": np.array(3.0),
    "None": None,
    "scalar": 3.0,
    "int": 3,
    "bool": True,
    "2-d array": np.ones((2, 2)),
    "string": "1 2 3",
    "bytes": b"123",
    "dict": {"a": 1},
    "set": {1, 2},
    "nested list": [[1, 2], [3, 4]],
}

SEQUENCE_FUNCTIONS = {
    "Poly": (lambda v: Poly(v, "coeffs"), "coeffs"),
    "TransferFunction num": (lambda v: TransferFunction(v, [1, 1]), "num"),
    "TransferFunction den": (lambda v: TransferFunction([1], v), "den"),
    "IntervalPoly lower": (lambda v: IntervalPoly(v, [1, 2]), "bounds.lower"),
    "IntervalPoly upper": (lambda v: IntervalPoly([1, 2], v), "bounds.upper"),
    "IntervalPoly.from_nominal": (lambda v: IntervalPoly.from_nominal(v, 0.1, "den"), "den"),
    "IntervalPlant.from_nominal": (lambda v: IntervalPlant.from_nominal([1], v, 0.1), "plant.den"),
    "IntervalPlant.fixed": (lambda v: IntervalPlant.fixed(v, [1, 1]), "plant.num"),
    "exact_tuple": (lambda v: exact_tuple(v, "values"), "values"),
    "is_hurwitz": (lambda v: is_hurwitz(v), "coeffs"),
    "routh_hurwitz": (lambda v: routh_hurwitz(v), "coeffs"),
    "routh_table": (lambda v: routh_table(v), "coeffs"),
    "coefficients": (lambda v: coefficients(v), "coeffs"),
    "max_real_root": (lambda v: max_real_root(v), "coeffs"),
    "imaginary_axis_roots": (lambda v: imaginary_axis_roots(v), "coeffs"),
    "interval_hurwitz lower": (lambda v: interval_hurwitz(v, [1, 2]), "bounds.lower"),
    "interval_hurwitz upper": (lambda v: interval_hurwitz([1, 2], v), "bounds.upper"),
    "segment_hurwitz": (lambda v: segment_hurwitz(v, Poly([1, 1])), "p0"),
    "transfer_function": (lambda v: transfer_function(v, [1, 1]), "controller.num"),
}

FOREIGN_MESSAGES = re.compile(r"iteration over a 0-d array|object is not iterable|has no attribute|unhashable")


def check_refused(call, field):
    with pytest.raises((ValueError, TypeError)) as info:
        call()
    message = str(info.value)
    assert not FOREIGN_MESSAGES.search(message), message
    assert message.startswith(field), message
    return message


@pytest.mark.parametrize("value", NOT_A_SEQUENCE.values(), ids=NOT_A_SEQUENCE.keys())
@pytest.mark.parametrize("function", SEQUENCE_FUNCTIONS, ids=SEQUENCE_FUNCTIONS.keys())
def test_sequence_arguments_refuse_non_sequences(function, value):
    call, field = SEQUENCE_FUNCTIONS[function]
    if value is None and function == "interval_hurwitz upper":
        field = "upper"
    if value is None and function == "interval_hurwitz lower":
        field = "lower"
    message = check_refused(lambda: call(value), field)
    if not isinstance(value, (dict, set)) and function not in ("segment_hurwitz",):
        assert "1-d sequence" in message or "must be a number" in message or "required" in message, message


def test_zero_d_array_message_names_the_argument_and_what_is_allowed():
    with pytest.raises(ValueError) as info:
        is_hurwitz(np.array(3.0))
    assert str(info.value) == (
        "coeffs: must be a 1-d sequence of numbers (a list, tuple or 1-d array, descending powers of s), "
        "got a 0-d array of shape ()")


def test_interval_hurwitz_without_bounds_names_lower():
    with pytest.raises(ValueError, match=r"^lower: is required: give an IntervalPoly, or lower and upper bounds"):
        interval_hurwitz(None, None)
    with pytest.raises(ValueError, match=r"^upper: is required when lower bounds are given"):
        interval_hurwitz([1, 2])


@pytest.mark.parametrize("value", [np.array([1.0, 3.0, 2.0]), [1, 3, 2], (1, 3, 2), range(1, 4), Poly([1, 3, 2])],
                         ids=["1-d array", "list", "tuple", "range", "Poly"])
def test_one_d_sequences_are_accepted(value):
    assert isinstance(coefficient_sequence(value), tuple)
    assert is_hurwitz(value) is True


def test_scalars_accept_zero_d_numeric_arrays_but_not_booleans():
    assert exact(np.array(2.5)) == exact("2.5")
    assert pid(np.array(2.0), n=100).num == Poly([2])
    for bad in (np.array(True), True, None, "x", 1j, [1.0]):
        with pytest.raises(ValueError, match="^kp: must be a finite real number"):
            exact(bad, "kp")


@pytest.mark.parametrize("value, shape", [(np.ones((2, 3)), r"\(2, 3\)"), (np.ones(4), r"\(4,\)"),
                                          (np.ones((0, 2)), r"\(0, 2\)")])
def test_bounds_arrays_must_have_shape_n_by_2(value, shape):
    with pytest.raises(ValueError, match=rf"^plant.num_bounds: .*shape {shape}"):
        IntervalPlant.from_bounds(value, [[1, 1], [2, 3]])
    assert IntervalPlant.from_bounds(np.array([[1.0, 2.0]]), np.array([[1, 1], [2, 3]])).order == 1


@pytest.mark.parametrize("plant, controller, field", [
    (None, pid(1, n=100), "plant"), ([1, 2], pid(1, n=100), "plant"),
    (IntervalPlant.fixed([1], [1, 1]), None, "controller"), (IntervalPlant.fixed([1], [1, 1]), (1, 2), "controller"),
])
def test_closed_loop_checks_its_arguments(plant, controller, field):
    check_refused(lambda: closed_loop(plant, controller), field)


def test_closed_loop_dob_and_loop_consumers_check_their_arguments():
    P = IntervalPlant.fixed([1], [1, 1])
    check_refused(lambda: closed_loop(P, pid(1, n=100), dob="yes"), "dob")
    check_refused(lambda: decide_segments(None, margin=0), "loop")
    check_refused(lambda: falsify(None, samples=1, seed=0, margin=0, edge_fraction=FALSIFICATION_EDGE_FRACTION), "loop")
    loop = closed_loop(P, pid(1, n=100))
    for name, kwargs in (("samples", dict(samples=-1, seed=0)), ("samples", dict(samples=1.5, seed=0)),
                         ("samples", dict(samples=True, seed=0)), ("seed", dict(samples=1, seed=None)),
                         ("edge_fraction", dict(samples=1, seed=0, edge_fraction=2))):
        check_refused(lambda: falsify(loop, margin=0, **{"edge_fraction": FALSIFICATION_EDGE_FRACTION, **kwargs}), name)
    check_refused(lambda: decide_segments(loop, margin=-1), "margin")
    check_refused(lambda: decide_segments(loop, margin=0, samples_per_segment=np.array(3)), "samples_per_segment")


def test_interval_plant_constructor_needs_interval_polynomials():
    check_refused(lambda: IntervalPlant([1], [1, 1]), "plant")
    check_refused(lambda: IntervalPoly([1, 2], [1, 2], leading_may_vanish="yes"), "leading_may_vanish")
