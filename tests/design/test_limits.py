"""design.limits, the Q-filter limits and the simulation memory estimate."""

from __future__ import annotations

import pytest

from design import DesignError, TransferFunction, limits
from design.control.qfilter import umeno_hori_q
from design.simulation.simulate import ARRAYS_PER_RUN, memory_estimate, simulate


def test_magnitude_limits():
    assert limits.magnitude_problem(0) is None and limits.magnitude_problem(-0.0) is None
    assert limits.magnitude_problem(10**12) is None and limits.magnitude_problem(1e-12) is None
    for bad in (10**400, 10**12 + 1, 1e13, 5e-324, float("inf"), float("nan")):
        assert limits.magnitude_problem(bad) is not None


def test_q_order_bound_is_where_float_poles_drift():
    # numpy.roots of (s + 1)^N: the multiple pole moves by about eps^(1/N) (design.limits docstring)
    import numpy as np
    from math import comb

    drift = {n: np.max(np.abs(np.roots([comb(n, k) for k in range(n + 1)]) + 1)) for n in (12, 20)}
    assert drift[12] < 0.15 < drift[20]
    with pytest.raises(DesignError, match="q_order"):
        umeno_hori_q(limits.MAX_Q_ORDER + 1, 0.1, 1)


@pytest.mark.parametrize("order, tau", [(3, 1e300), (3, 1e-300), (12, 1e9), (12, 1e-9)])
def test_q_tau_whose_powers_leave_the_range_is_refused(order, tau):
    with pytest.raises(DesignError) as info:
        umeno_hori_q(order, tau, 1)
    assert info.value.field == "q_tau"


def test_memory_estimate_counts_every_array():
    e = memory_estimate(160, 2 * 10**9 + 1, profiles=5)
    assert e.bytes == 8 * (2 * 10**9 + 1) * (160 * ARRAYS_PER_RUN + 3 * 5 + 2)
    assert "TB" in e.describe()


def test_simulate_refuses_a_batch_beyond_its_budget_before_allocating():
    from design.control import PID, Strategy
    from design.simulation.simulate import Run

    plant = TransferFunction([1.0], [1.0, 1.0])
    run = Run(plant, Strategy(PID(1.0, 0.0, 0.0, n=100.0)), None, 1.0, None, plant)
    with pytest.raises(DesignError, match="memory budget"):
        simulate([run], horizon=1e6, sample_time=1e-3, memory_budget=10**6)


def _parsed_depth(value) -> int:
    # an independent count: the depth of the parsed JSON value, by recursion
    if isinstance(value, dict):
        return 1 + max((_parsed_depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((_parsed_depth(v) for v in value), default=0)
    return 0


@pytest.mark.parametrize("text", ['{"a": [1, [2, "]]]"]]}', '[[], {"b": {"c": ["[{"]}}]', '"\\"[["', "3",
                                  '{"x": [[[[[]]]]], "y": {}}'])
def test_one_nesting_scan_serves_studies_and_certificates(text):
    import json

    from verify.certificate import json_nesting_depth

    depth = _parsed_depth(json.loads(text))
    assert limits.scan_nesting(text, syntax="json").depth == json_nesting_depth(text) == depth
    limits.check_nesting(text, "t", limit=depth, syntax="json")
    if depth:
        with pytest.raises(limits.LimitError, match=f"nest {depth} deep"):
            limits.check_nesting(text, "t", limit=depth - 1, syntax="json")
        assert json_nesting_depth(text, limit=depth - 1) == depth


def test_unmatched_closing_brackets_cannot_hide_nesting():
    from verify.certificate import MAX_JSON_DEPTH, CertificateUnreadable, json_nesting_depth, parse_certificate

    text = "]" * 100 + "[" * 100
    assert json_nesting_depth(text) == MAX_JSON_DEPTH + 1
    with pytest.raises(CertificateUnreadable, match="nested deeper"):
        parse_certificate(text)
