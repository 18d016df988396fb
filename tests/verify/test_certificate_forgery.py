"""``dobsmc check`` re-proves every claim it accepts (issue 8).

Every forgery starts from a real certificate that dobsmc writes for a shipped example
(``examples/*.toml``, verified in-process, with and without ``--lyapunov``), edits a claim, and
recomputes both SHA-256 digests exactly as :mod:`verify.certificate` does — so the digest alone
cannot catch it; the recomputation must.
"""

import copy
import json
import time
from pathlib import Path

import pytest

from reports.study import load_study
from reports.result.certificate_document import study_certificate_document
from reports.run.verify import verify_study
from verify.certificate import (
    MAX_JSON_DEPTH, CertificateUnreadable, check_certificate, json_nesting_depth, parse_certificate, sha256_of,
)

from tests.verify.forger import rehash

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.toml"))


@pytest.fixture(scope="module")
def written():
    """``{(example stem, lyapunov): document}`` for every shipped example."""
    out = {}
    for path in EXAMPLES:
        study = load_study(path)
        for lyapunov in (False, True):
            out[(path.stem, lyapunov)] = study_certificate_document(study, verify_study(study, lyapunov=lyapunov, digital="falsify"))
    return out


def entry_of(doc, predicate):
    for i, entry in enumerate(doc["certificates"]):
        if predicate(entry):
            return i, entry
    pytest.skip("no such entry in the shipped examples")


def reaching_doc(written):
    doc = copy.deepcopy(written[("paper-smc-motor", False)])
    i, entry = entry_of(doc, lambda e: e.get("reaching") is not None)
    return doc, entry


def lyapunov_doc(written, size=None):
    for (stem, lyap), doc in sorted(written.items()):
        if not lyap:
            continue
        for i, entry in enumerate(doc["certificates"]):
            block = entry.get("lyapunov")
            if block and block.get("verdict") == "certified" and (size is None or len(block["P"]) == size):
                doc = copy.deepcopy(doc)
                return doc, doc["certificates"][i]
    pytest.skip("no certified Lyapunov entry among the shipped examples")


def invalid(doc, *words):
    result = check_certificate(rehash(doc))
    assert not result.valid, "forgery accepted"
    text = " ".join(result.problems)
    for w in words:
        assert w in text, result.problems
    return result


def test_every_certificate_dobsmc_writes_for_the_shipped_examples_is_accepted(written):
    assert len(written) == 2 * len(EXAMPLES) >= 8
    for key, doc in written.items():
        result = check_certificate(json.loads(json.dumps(doc)))
        assert result.valid, (key, result.problems)
    smc = written[("paper-smc-motor", False)]
    assert any(e.get("reaching", {}) and e["reaching"]["reaching_time_bound"] == "10" for e in smc["certificates"])
    assert any((e.get("lyapunov") or {}).get("verdict") == "certified"
               for (stem, lyap), doc in written.items() if lyap for e in doc["certificates"])


def test_reaching_time_bound_shortened(written):
    doc, entry = reaching_doc(written)
    assert entry["reaching"]["reaching_time_bound"] == "10" and entry["inputs"]["reaching"]["eta"] == "1"
    entry["reaching"]["reaching_time_bound"] = "1/100"
    invalid(doc, "reaching", "reaching_time_bound")


def test_gain_mismatch_and_unstable_surface_polynomial(written):
    doc, entry = reaching_doc(written)
    entry["reaching"].update(k_given="100", max_mismatch="0", surface_polynomial=["1", "-10"])
    invalid(doc, "k_given", "max_mismatch", "surface_polynomial")


def test_initial_surface_raised_with_the_time_bound_unchanged(written):
    doc, entry = reaching_doc(written)
    entry["inputs"]["reaching"]["initial_surface"] = "1000"
    invalid(doc, "reaching_time_bound")


@pytest.mark.parametrize("field, value", [
    ("k_needed", "1"), ("surface_hurwitz", False), ("vertex_count", 4), ("command_bound", "0"),
    ("saturation_level_needed", "0"), ("reason", "certified by hand"), ("verdict", "not_certified"),
])
def test_any_reaching_field_edited(written, field, value):
    doc, entry = reaching_doc(written)
    entry["reaching"][field] = value
    invalid(doc, field)


def test_reaching_result_with_a_forged_extra_claim(written):
    doc, entry = reaching_doc(written)
    entry["reaching"]["reaching_time_bound_to_zero"] = "1"
    invalid(doc)


def test_u_max_added_to_the_inputs_of_a_certified_entry(written):
    doc, entry = reaching_doc(written)
    entry["inputs"]["reaching"]["u_max"] = "1/2"
    invalid(doc, "verdict")


def test_method_null_entry_carrying_a_certified_lyapunov_result(written):
    doc, entry = lyapunov_doc(written)
    i = doc["certificates"].index(entry)
    forged = {"name": entry["name"], "type": entry["type"],
              "inputs": {"controller": {"name": entry["name"], "type": entry["type"]}},
              "verdict": "not_certified", "certified": False, "method": None, "reason": "gains not given",
              "counterexample": None,
              "lyapunov": {"verdict": "certified", "reason": "verified", "P": [["1", "0"], ["0", "1"]]}}
    doc["certificates"][i] = forged
    invalid(doc, "lyapunov")


def test_certified_lyapunov_with_a_2x2_identity_for_a_larger_loop(written):
    doc, entry = lyapunov_doc(written)
    assert len(entry["lyapunov"]["P"]) > 2
    entry["lyapunov"]["P"] = [["1", "0"], ["0", "1"]]
    invalid(doc, "Lyapunov P is 2×2")


def test_certified_lyapunov_with_P_null(written):
    doc, entry = lyapunov_doc(written)
    entry["lyapunov"]["P"] = None
    invalid(doc, "without P")


def test_certified_lyapunov_with_P_removed(written):
    doc, entry = lyapunov_doc(written)
    del entry["lyapunov"]["P"]
    invalid(doc, "missing keys ['P']")


def test_lyapunov_decay_rate_raised(written):
    doc, entry = lyapunov_doc(written)
    assert entry["lyapunov"]["decay_rate"] is not None
    entry["lyapunov"]["decay_rate"] = "1000000"
    invalid(doc, "decay rate")


def test_lyapunov_vertex_count_and_reason_edited(written):
    doc, entry = lyapunov_doc(written)
    entry["lyapunov"]["vertex_count"] = 64
    invalid(doc, "vertex_count")
    doc, entry = lyapunov_doc(written)
    entry["lyapunov"]["reason"] = entry["lyapunov"]["reason"].replace("normalized", "plant's own")
    invalid(doc, "Lyapunov reason")


def test_lyapunov_result_added_where_no_search_was_run(written):
    doc, entry = lyapunov_doc(written)
    i = doc["certificates"].index(entry)
    plain = copy.deepcopy(written[next(k for k in written if not k[1] and written[(k[0], True)]["certificates"][i:i + 1]
                                       and written[(k[0], True)]["certificates"][i]["name"] == entry["name"])])
    plain["certificates"][i]["lyapunov"] = entry["lyapunov"]
    invalid(plain, "Lyapunov")


def test_edited_leading_bounds(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    i, entry = entry_of(doc, lambda e: e.get("closed_loop") is not None)
    lb = entry["closed_loop"]["leading_bounds"]
    entry["closed_loop"]["leading_bounds"] = [lb[0], "1000000"]
    invalid(doc, "leading_bounds")


def test_duplicated_entry(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["certificates"].append(copy.deepcopy(doc["certificates"][0]))
    invalid(doc, "duplicate name")


def test_renamed_entry(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["certificates"][0]["name"] = "something else"
    invalid(doc, "name or type differs")
    doc = copy.deepcopy(written[("paper-third-order", False)])
    if len(doc["certificates"]) < 2:
        pytest.skip("one controller")
    other = doc["certificates"][1]["name"]
    doc["certificates"][0]["name"] = other
    doc["certificates"][0]["inputs"]["controller"]["name"] = other
    invalid(doc, "duplicate name")


# spelled out, not looped: each forgery edits one claim of a fresh copy and names the refusal it expects
def test_unknown_fields_are_not_allowed(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["certificates"][0]["robust_margin"] = "10"
    invalid(doc, "unknown keys")
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["claims"] = ["everything is stable"]
    invalid(doc, "unknown top-level keys")


def test_method_and_reason_of_a_certified_entry(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    i, entry = entry_of(doc, lambda e: e.get("verdict") == "certified")
    entry["method"] = "Lyapunov (quadratic stability)"
    invalid(doc, "method")
    doc = copy.deepcopy(written[("paper-third-order", False)])
    i, entry = entry_of(doc, lambda e: e.get("verdict") == "certified")
    entry["reason"] = "certified with margin 10 (exact)"
    invalid(doc, "reason")


def test_segment_reason_and_lambda_edited(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    i, entry = entry_of(doc, lambda e: e.get("segments"))
    entry["segments"][0]["reason"] = "trivially Hurwitz"
    invalid(doc, "per-segment")


# --------------------------------------------------------------------------- malformed numbers and structure


def test_a_bound_of_1e400_is_invalid_not_a_crash(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["certificates"][0]["inputs"]["plant"]["den_upper"][0] = "1e400"
    invalid(doc, "den_upper[0]", "not a rational string")


def test_a_million_digit_rational_is_refused_quickly(written):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    doc["certificates"][0]["inputs"]["plant"]["den_upper"][1] = "1" * 10**6 + "/3"
    start = time.perf_counter()
    invalid(doc, "characters")
    assert time.perf_counter() - start < 10


@pytest.mark.parametrize("text", ["[NaN]", '{"a": Infinity}', '{"a": -Infinity}', '{"x": 1e400}',
                                  "[" * 100000 + "]" * 100000, '{"a": ' + "9" * 5000 + "}", "{"])
def test_unparseable_text_is_unreadable(text):
    with pytest.raises(CertificateUnreadable):
        parse_certificate(text)


def test_nesting_depth_is_counted_without_recursion_and_ignores_strings():
    assert json_nesting_depth('["[[[[", {"a": ["{"]}]') == 3
    assert json_nesting_depth('"\\"[[["') == 0
    assert json_nesting_depth("{" * 10**6) == MAX_JSON_DEPTH + 1


@pytest.mark.parametrize("edit", [
    lambda d: d["certificates"].__setitem__(0, "not an object"),
    lambda d: d["certificates"][0].__setitem__("inputs", [1, 2]),
    lambda d: d["certificates"][0]["inputs"].__setitem__("plant", {"num_lower": 5}),
    lambda d: d["certificates"][0]["inputs"]["plant"].__setitem__("den_lower", ["1", None, "2", "3"]),
    lambda d: d["certificates"][0]["inputs"]["plant"].__setitem__("den_lower", ["0", "1", "2", "3"]),
    lambda d: d["certificates"][0]["inputs"].__setitem__("margin", 0),
    lambda d: d["certificates"][0]["inputs"].__setitem__("samples", "many"),
    lambda d: d["certificates"][0].__setitem__("segments", {"a": 1}),
    lambda d: d["certificates"][0].__setitem__("closed_loop", "x"),
    lambda d: d["certificates"][0].__setitem__("verdict", ["certified"]),
    lambda d: d["certificates"][0]["informative"].__setitem__("timings_s", [1]),
    lambda d: d["certificates"][0]["informative"].__setitem__("stability_margin_estimate", "NaN"),
    lambda d: d["certificates"][0].__setitem__("name", {"n": 1}),
    lambda d: d.__setitem__("certificates", {"0": 1}),
    lambda d: d.__setitem__("study", 5),
])
def test_wrong_types_anywhere_are_invalid_with_one_line_problems(written, edit):
    doc = copy.deepcopy(written[("paper-third-order", False)])
    edit(doc)
    result = check_certificate(rehash(doc) if isinstance(doc["certificates"], list) else doc)
    assert not result.valid
    assert all("\n" not in p for p in result.problems)


def test_digital_block_about_another_plant_box(written):
    # the digital verdict is re-proved for the box its block names; that box must be the entry's own
    doc = copy.deepcopy(written[("paper-third-order", False)])
    i, entry = entry_of(doc, lambda e: isinstance(e.get("digital"), dict) and "plant" in e["inputs"])
    plant = entry["digital"]["inputs"]["plant"]
    plant["den_upper"] = list(plant["den_lower"])
    entry["digital"]["inputs_sha256"] = sha256_of(entry["digital"]["inputs"])
    result = check_certificate(rehash(doc))
    assert not result.valid and any("not the entry's plant box" in p for p in result.problems), result.problems
