"""The digital loop's whole-box proof by subdivision: its exact bookkeeping, and its certificate attacked.

The bisection paths, the covering check and the membership test are exact and are checked against
values worked out by hand. The certificate is a real file of ``dobsmc verify`` on a small study (a PI
on ``1/(s + 1)`` ±30 % at ``h = 0.2 s``, whose digital loop the proof covers with two sub-boxes); every
forgery recomputes both digests (:mod:`tests.verify.forger`), so only the re-proof can refuse it.
"""

from __future__ import annotations

import copy
import json
from fractions import Fraction

import pytest
from typer.testing import CliRunner

from design.plant.interval_plant import IntervalPlant
from reports.cli import app
from verify.certificate import check_certificate
from verify.digital.subdivision import box_of_path, covering_failure, member_scale

from tests.verify.forger import rehash

runner = CliRunner()

STUDY = '''
name = "a PI at a slow sample time"

[plant]
num = [1.0]
den = [1.0, 1.0]
tolerance = 0.3

[[controller]]
name = "PI"
type = "pid"
kp = 2.0
ki = 2.0
kd = 0.0

[simulation]
horizon = 10.0
sample_time = 0.2
'''


def test_a_path_names_the_sub_box_its_bisections_reach():
    lo, hi = box_of_path([Fraction(0), Fraction(-4)], [Fraction(8), Fraction(4)], "0+.1-.0-")
    assert (lo, hi) == ((Fraction(4), Fraction(-4)), (Fraction(6), Fraction(0)))
    assert box_of_path([Fraction(1)], [Fraction(3)], "") == ((Fraction(1),), (Fraction(3),))


def test_the_covering_check_accepts_a_tiling_and_names_what_is_wrong():
    assert covering_failure([""]) is None
    assert covering_failure(["1-", "1+.0-", "1+.0+"]) is None
    assert "missing" in covering_failure(["1-", "1+.0-"])
    assert "twice" in covering_failure(["1-", "1-", "1+"])
    assert "overlap" in covering_failure(["", "1-", "1+"])  # the whole box and its halves
    assert "two coordinates" in covering_failure(["1-", "0+"])


def test_membership_of_a_normalized_sub_box_is_decided_exactly():
    # den = a1·s + a0 with a1 ∈ [4/5, 6/5] (the leading coefficient), a0 ∈ [4/5, 6/5]; num b ∈ [9/10, 11/10]
    plant = IntervalPlant.from_bounds([[Fraction(9, 10), Fraction(11, 10)]],
                                      [[Fraction(4, 5), Fraction(6, 5)], [Fraction(4, 5), Fraction(6, 5)]])
    # a0/a1 = 1 and b/a1 = 1: every a1 in [9/10, 11/10] gives a member (b = a1 must be in [9/10, 11/10])
    assert member_scale(plant, 1, [Fraction(1), Fraction(1)], [Fraction(1), Fraction(1)]) == \
        (Fraction(9, 10), Fraction(11, 10))
    # a0/a1 = 3/2 needs a1 <= (6/5)/(3/2) = 4/5, so a1 = 4/5, and then b = (3/2)(4/5) = 6/5 is outside [9/10, 11/10]
    assert member_scale(plant, 1, [Fraction(3, 2), Fraction(3, 2)], [Fraction(3, 2), Fraction(3, 2)]) is None
    # ... but with b/a1 = 9/8, b = 9/10 at a1 = 4/5: a single member
    assert member_scale(plant, 1, [Fraction(3, 2), Fraction(9, 8)], [Fraction(3, 2), Fraction(9, 8)]) == \
        (Fraction(4, 5), Fraction(4, 5))
    # the normalized box over-bounds the family: its corner (3/2, 3/4) (largest a0/a1, smallest b/a1) holds no
    # member (a1 = 4/5 gives b = 3/5), while the sub-box [1, 3/2] × [3/4, 1] does (a0 = a1 = b = 9/10)
    assert member_scale(plant, 1, [Fraction(3, 2), Fraction(3, 4)], [Fraction(3, 2), Fraction(3, 4)]) is None
    assert member_scale(plant, 1, [Fraction(1), Fraction(3, 4)], [Fraction(3, 2), Fraction(1)]) is not None


@pytest.fixture(scope="module")
def proven(tmp_path_factory):
    """``certificate.json`` of ``dobsmc verify`` on the study (the digital proof is the default)."""
    folder = tmp_path_factory.mktemp("subdivision")
    study = folder / "study.toml"
    study.write_text(STUDY, encoding="utf-8")
    result = runner.invoke(app, ["verify", str(study), "--json", "--out", str(folder / "out")])
    assert result.exit_code == 0, result.stdout
    return json.loads((folder / "out" / "certificate.json").read_text(encoding="utf-8"))


def _block(doc):
    return doc["certificates"][0]["digital"]


def _refused(doc, *needles):
    result = check_certificate(rehash(doc))
    assert not result.valid
    text = " | ".join(result.problems)
    assert any(n in text for n in needles), text
    return text


def test_the_untouched_file_is_valid_and_records_every_sub_box(proven):
    block = _block(proven)
    assert block["verdict"] == "certified" and block["method"].startswith("branch and bound")
    proof = block["subdivision"]
    assert proof["open"] == [] and proof["uncovered"] == "0"
    assert len(proof["leaves"]) >= 2 and covering_failure([leaf["path"] for leaf in proof["leaves"]]) is None
    assert check_certificate(copy.deepcopy(proven)).valid


def test_a_dropped_sub_box_is_refused(proven):
    doc = copy.deepcopy(proven)
    _block(doc)["subdivision"]["leaves"].pop()
    _refused(doc, "do not cover the box")


def test_a_sub_box_listed_twice_is_refused(proven):
    doc = copy.deepcopy(proven)
    leaves = _block(doc)["subdivision"]["leaves"]
    leaves.append(copy.deepcopy(leaves[0]))
    _refused(doc, "listed twice")


def test_a_sub_box_moved_to_another_coordinate_is_refused(proven):
    doc = copy.deepcopy(proven)
    leaf = _block(doc)["subdivision"]["leaves"][0]
    axis = int(leaf["path"].split(".")[0][:-1])
    leaf["path"] = leaf["path"].replace(f"{axis}", f"{1 - axis}", 1)
    _refused(doc, "overlap", "cover")


def test_an_edited_form_is_refused(proven):
    doc = copy.deepcopy(proven)
    form = _block(doc)["subdivision"]["leaves"][0]["form"]
    form[0][0] = str(Fraction(form[0][0]) * 50)
    _refused(doc, "fails the ball-arithmetic re-proof")


def test_another_sample_time_is_refused(proven):
    doc = copy.deepcopy(proven)
    block = _block(doc)
    block["inputs"]["sample_time"] = "2"  # the PI's digital loop at 2 s is another loop
    from verify.certificate import sha256_of
    block["inputs_sha256"] = sha256_of(block["inputs"])
    _refused(doc, "scope", "re-proof")


def test_a_proven_sub_box_marked_empty_of_members_is_refused(proven):
    doc = copy.deepcopy(proven)
    leaf = _block(doc)["subdivision"]["leaves"][0]
    leaf["excluded"], leaf["form"] = True, None
    _refused(doc, "holds members of the family")


def test_a_certified_verdict_with_an_open_sub_box_is_refused(proven):
    doc = copy.deepcopy(proven)
    proof = _block(doc)["subdivision"]
    proof["open"].append(proof["leaves"].pop()["path"])
    _refused(doc, "left open", "uncovered")


def test_a_forged_uncovered_share_is_refused(proven):
    doc = copy.deepcopy(proven)
    _block(doc)["subdivision"]["uncovered"] = "1/2"
    _refused(doc, "uncovered must be 0")


def test_renamed_coordinates_are_refused(proven):
    doc = copy.deepcopy(proven)
    _block(doc)["subdivision"]["coordinates"].reverse()
    _refused(doc, "coordinates must be")


def test_a_certified_block_without_its_proof_is_refused(proven):
    doc = copy.deepcopy(proven)
    _block(doc)["subdivision"] = None
    _refused(doc, "needs its proof")
