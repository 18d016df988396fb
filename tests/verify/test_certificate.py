"""Certificate files (verify.certificate): written, re-checked from the file alone,
and rejected when altered in any number — even when the attacker recomputes the
digests, the exact recomputation of the decisions catches a changed result."""

import copy
import json
import warnings
from fractions import Fraction

import pytest

from design.plant.interval_plant import IntervalPlant
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify.certificate import (
    certificate_document, certificate_entry, check_certificate, not_verified_entry,
    write_certificate_file,
)
from verify.certify import certify
from verify import disturbance_observer, pid, transfer_function
from verify.verdict import Verdict

from tests.verify.forger import rehash

#: The verifier settings the study schema fixes for every study (not [verification] keys).
FIXED = {"edge_fraction": FALSIFICATION_EDGE_FRACTION, "balancing_sweeps": BALANCING_SWEEPS}


@pytest.fixture(scope="module")
def documents():
    third = IntervalPlant.from_nominal([24], [1, 9, 26, 24], "0.2")
    dob = disturbance_observer(third, q_order=3, q_tau="0.02")
    certified = certify(third, pid(2, "1.5", "0.3", n=100), dob=dob, margin=0, samples=200, seed=1, name="PID+DOB", **FIXED)
    fooling = IntervalPlant.from_bounds([[4.8, 11.2], [0.8, 3.2]], [[1, 1], [2.4, 5.6], [4, 16], [1.6, 2.4]])
    refuted = certify(fooling, transfer_function([1, 1, 6], [1, 1, 9, 3]), margin=0, samples=200, seed=1, name="TF", **FIXED)
    small = IntervalPlant.from_bounds([[1, 2]], [[1, 1], [2, 3], [1, 2]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lyap = certify(small, pid(2, 1, n=100), margin=0, samples=100, seed=0, lmi_margin="1/1000000", name="PI", **FIXED)
    assert certified.verdict is Verdict.CERTIFIED
    assert refuted.verdict is Verdict.COUNTEREXAMPLE
    assert lyap.lyapunov.verdict is Verdict.CERTIFIED
    entries = [certificate_entry(certified, kind="pid"), certificate_entry(refuted, kind="tf"),
               certificate_entry(lyap, kind="pid"), not_verified_entry("SMC", "smc", "gains not given")]
    return certificate_document(entries, study="test")


def test_written_file_checks_valid(documents, tmp_path):
    path = write_certificate_file(tmp_path / "certificate.json", documents)
    result = check_certificate(path)
    assert result.valid, result.problems
    assert tuple(c.split(" (")[0] for c in result.checked) == (
        "PID+DOB: certified", "TF: counterexample", "PI: certified", "SMC: not certified")
    assert "re-proved: closed loop, vertex and segment decisions exact" in result.checked[0]
    assert result.checked[3].endswith("(continuous-time loop; not verified; nothing claimed)")


def test_file_holds_exact_inputs_and_results(documents):
    entry = documents["certificates"][0]
    assert entry["inputs"]["plant"]["den_upper"] == ["6/5", "54/5", "156/5", "144/5"]
    assert entry["inputs"]["dob"]["q_den"] == ["1/125000", "3/2500", "3/50", "1"]
    assert entry["closed_loop"]["degree"] == 8
    assert all(s["hurwitz"] is True for s in entry["segments"])
    assert entry["vertices_alone_pass"] is True
    assert documents["dobsmc_version"] not in ("", "unknown")
    lyap = documents["certificates"][2]["lyapunov"]
    assert lyap["verdict"] == "certified" and all("/" in x or x.lstrip("-").isdigit() for row in lyap["P"] for x in row)


@pytest.mark.parametrize("path", [
    ("certificates", 0, "inputs", "plant", "den_upper", 1),
    ("certificates", 0, "inputs", "controller", "num", 0),
    ("certificates", 0, "inputs", "margin"),
    ("certificates", 0, "closed_loop", "F1", 0),
    ("certificates", 0, "informative", "falsification_max_real_part"),
    ("certificates", 1, "counterexample", "den", 2),
    ("certificates", 2, "lyapunov", "P", 0, 0),
])
def test_any_altered_number_fails(documents, path):
    doc = copy.deepcopy(documents)
    node = doc
    for key in path[:-1]:
        node = node[key]
    old = node[path[-1]]
    node[path[-1]] = (str(Fraction(old) + Fraction(1, 7)) if isinstance(old, str) else old + 0.125)
    assert not check_certificate(doc).valid


def test_forged_results_fail_even_with_recomputed_digests(documents):
    # flip one segment result of the refuted family to "Hurwitz" and claim "certified"
    doc = copy.deepcopy(documents)
    entry = doc["certificates"][1]
    for seg in entry["segments"]:
        seg["hurwitz"] = True
    entry["verdict"], entry["certified"], entry["counterexample"] = "certified", True, None
    result = check_certificate(rehash(doc))
    assert not result.valid
    assert any("per-segment" in p for p in result.problems)


def test_forged_plant_with_recomputed_digests_fails(documents):
    # enlarge the box until it is no longer robustly stable: the recorded "certified" and
    # segment results no longer follow from the inputs
    doc = copy.deepcopy(documents)
    doc["certificates"][0]["inputs"]["plant"]["num_upper"][0] = "100000"
    result = check_certificate(rehash(doc))
    assert not result.valid


def test_rehashed_edit_that_stays_true_is_a_valid_certificate_of_the_new_claim(documents):
    # digests catch accidents; soundness rests on the recomputation: an edited file whose
    # claims are all true of its (edited) inputs checks valid — it certifies what it says
    # (issue 8: an entry's name must match its inputs' controller, so renaming one of them is invalid
    # even with both digests recomputed; renaming both consistently is a true certificate of the label)
    doc = copy.deepcopy(documents)
    doc["certificates"][0]["inputs"]["controller"]["name"] = "renamed"
    assert not check_certificate(doc).valid
    assert not check_certificate(rehash(doc)).valid
    doc["certificates"][0]["name"] = "renamed"
    assert check_certificate(rehash(doc)).valid


def test_forged_lyapunov_matrix_with_recomputed_digests_fails(documents):
    doc = copy.deepcopy(documents)
    doc["certificates"][2]["lyapunov"]["P"][0][0] = "-1"
    result = check_certificate(rehash(doc))
    assert not result.valid and any("Lyapunov" in p for p in result.problems)


def test_counterexample_outside_the_box_fails(documents):
    doc = copy.deepcopy(documents)
    doc["certificates"][1]["counterexample"]["num"] = ["100", "1"]
    result = check_certificate(rehash(doc))
    assert not result.valid and any("not inside the box" in p for p in result.problems)


def test_malformed_documents_are_invalid_not_crashes():
    assert not check_certificate({}).valid
    assert not check_certificate({"format": "dobsmc-certificates/1", "certificates": [{"verdict": "nope"}]}).valid
    assert not check_certificate(json.loads('{"certificates": [1, 2]}')).valid


def test_sliding_mode_reaching_condition_is_recorded_and_rechecked(tmp_path):
    from verify.certify import ReachingSpec
    from design.control.values import PIDSMC
    from verify import linear_controller

    # the paper's §IX plant ±20 %; gain needed computed by verify.sliding.reaching (exact, vertex maximum)
    plant = IntervalPlant.from_nominal([88.76], [1, 24, 53.25], "0.2")
    sign = certify(plant, None, margin=0, samples=0, seed=0, name="SMC",
                   reaching=ReachingSpec([1, 10], 0, 25, 1, 1, [5, 50]), **FIXED)
    assert sign.verdict is Verdict.CERTIFIED and sign.loop is None
    weak = certify(plant, None, margin=0, samples=0, seed=0, name="weak SMC",
                   reaching=ReachingSpec([1, 10], 0, 5, 1, 1, [5, 50]), **FIXED)
    assert weak.verdict is Verdict.NOT_CERTIFIED and "switching gain" in weak.reason
    law = linear_controller(PIDSMC(5.0, 2.0, 1.0, 40.0, 0.05), plant)
    both = certify(plant, law, margin=0, samples=100, seed=0, name="PID-SMC",
                   reaching=ReachingSpec([1, 5], 2, 40, 1, 1, [5, 50], error_bound=2, switching="sat",
                                         boundary_layer="0.05", initial_surface=3), **FIXED)
    assert both.verdict is Verdict.CERTIFIED and "reaching" in both.method
    doc = certificate_document([certificate_entry(c, kind=k) for c, k in
                                ((sign, "smc"), (weak, "smc"), (both, "pidsmc"))])
    assert check_certificate(doc).valid
    forged = copy.deepcopy(doc)
    forged["certificates"][1]["inputs"]["reaching"]["switching_gain"] = "30"  # gain raised, result kept
    result = check_certificate(rehash(forged))
    assert not result.valid and any("reaching" in p for p in result.problems)
