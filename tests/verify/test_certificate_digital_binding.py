"""A certificate's digital block is bound to its own entry, and no unproved sentence passes as proven.

Real files written by ``dobsmc verify`` on a small study (PI loops on ``1/(s + 1)`` ±10 % at
``h = 0.5 s``: a slow PI whose digital loop the whole-box search certifies, a fast PI and the slow PI
inside a DOB with a mismatched nominal model ``Pn = 8/(s + 1)``, whose digital loops are unstable at a
vertex). Every forgery recomputes both digests (:mod:`tests.verify.forger`), so only the re-check can
refuse it; the moved-block forgeries use a target entry whose own loop is shown unstable here, with the
monodromy's spectral radius computed independently of the file.
"""

from __future__ import annotations

import copy
import json
from fractions import Fraction

import pytest
from typer.testing import CliRunner

from design.plant.polynomial import Poly
from reports.cli import app
from verify.certificate import check_certificate, sha256_of
from verify.digital.loop import DigitalLaw, hybrid_loop, spectral_radius
from verify.robust.observer import DisturbanceObserver

from tests.verify.forger import rehash

runner = CliRunner()

STUDY = '''
name = "PI loops at a slow sample time"

[plant]
num = [1.0]
den = [1.0, 1.0]
tolerance = 0.1

[dob]
q_order = 1
q_tau = 0.1
pn_num = [8.0]
pn_den = [1.0, 1.0]

[[controller]]
name = "slow PI"
type = "pid"
kp = 2.0
ki = 2.0
kd = 0.0
dob = false

[[controller]]
name = "fast PI"
type = "pid"
kp = 6.0
ki = 6.0
kd = 0.0
dob = false

[[controller]]
name = "slow PI+DOB"
type = "pid"
kp = 2.0
ki = 2.0
kd = 0.0

[simulation]
horizon = 10.0
sample_time = 0.5
'''

#: The box's vertex plants (numerator 9/10 or 11/10, denominator s + 9/10 or s + 11/10).
VERTICES = [(Poly([n]), Poly([1, d])) for n in (Fraction(9, 10), Fraction(11, 10))
            for d in (Fraction(9, 10), Fraction(11, 10))]


def _write(tmp_path, *flags):
    study = tmp_path / "study.toml"
    study.write_text(STUDY, encoding="utf-8")
    out = tmp_path / ("o" + "".join(flags).replace("-", ""))
    result = runner.invoke(app, ["verify", str(study), "--json", "--out", str(out), *flags])
    assert result.exit_code == 1, result.stdout  # the fast PI's and the DOB loop's digital counterexamples
    return json.loads((out / "certificate.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    """The file of ``dobsmc verify`` (the digital proof is the default)."""
    return _write(tmp_path_factory.mktemp("searched"))


@pytest.fixture(scope="module")
def falsified(tmp_path_factory):
    """The file of ``dobsmc verify --no-digital-proof`` (digital falsification only)."""
    return _write(tmp_path_factory.mktemp("falsified"), "--no-digital-proof")


def entry(doc, name):
    return next(e for e in doc["certificates"] if e["name"] == name)


def refused(doc, *words):
    result = check_certificate(rehash(doc))
    assert not result.valid, "forgery accepted"
    text = " ".join(result.problems)
    for w in words:
        assert w in text, result.problems
    return result


def worst_modulus(kp, ki, dob=None):
    """The largest |z| of the digital PI loop at the box's vertices, at h = 1/2 (built here, not read)."""
    law = DigitalLaw("pid", (Fraction(kp), Fraction(ki), Fraction(0), Fraction(100)))
    return max(spectral_radius(hybrid_loop(law, n, d, Fraction(1, 2), dob=dob))[0] for n, d in VERTICES)


def test_the_untouched_files_are_valid_and_the_summary_says_what_was_re_proved(searched, falsified):
    for doc in (searched, falsified):
        result = check_certificate(copy.deepcopy(doc))
        assert result.valid, result.problems
    assert entry(searched, "slow PI")["digital"]["verdict"] == "certified"
    assert entry(searched, "fast PI")["digital"]["verdict"] == "counterexample"
    assert entry(searched, "slow PI+DOB")["digital"]["verdict"] == "counterexample"
    line = check_certificate(copy.deepcopy(searched)).checked[0]
    assert line.startswith("slow PI: certified (continuous-time loop; re-proved: closed loop")
    assert ("digital loop at h = 500 ms: certified (re-proved: law and DOB rebuilt from the entry's controller"
            in line) and "subdivision proof re-proved in ball arithmetic on every sub-box" in line
    assert line.endswith("informative figures not checked)")
    # the entry records the controller parameters its two loops are rebuilt from
    params = entry(searched, "slow PI")["inputs"]["controller"]["parameters"]
    assert params == {"kp": "2", "ki": "2", "kd": "0", "n": params["n"], "form": "parallel", "ti": None,
                      "td": None, "lpf_tau": None}
    # the search's own sentence and figures are informative, labelled so
    info = entry(falsified, "slow PI")["digital"]["informative"]
    assert info["note"] == "informative figures of the search; not part of the proof"
    assert "plants tested" in info["search_reason"]
    assert "plants tested" not in entry(falsified, "slow PI")["digital"]["reason"]


def test_a_certified_slow_pi_block_moved_onto_the_unstable_fast_pi_is_refused(searched):
    assert worst_modulus(2, 2) < 1 < worst_modulus(6, 6)  # independent: the target's own loop is unstable
    doc = copy.deepcopy(searched)
    entry(doc, "fast PI")["digital"] = copy.deepcopy(entry(doc, "slow PI")["digital"])
    refused(doc, "fast PI", "digital.inputs.law differs from the law rebuilt from the entry's controller",
            "gains")


def test_a_no_dob_block_moved_onto_the_unstable_dob_entry_is_refused(searched):
    d = entry(searched, "slow PI+DOB")["inputs"]["dob"]
    dob = DisturbanceObserver(*(Poly([Fraction(c) for c in d[k]]) for k in ("pn_num", "pn_den", "q_num", "q_den")))
    assert worst_modulus(2, 2) < 1 < worst_modulus(2, 2, dob)  # same law; with the DOB the loop is unstable
    doc = copy.deepcopy(searched)
    entry(doc, "slow PI+DOB")["digital"] = copy.deepcopy(entry(doc, "slow PI")["digital"])
    refused(doc, "slow PI+DOB", "digital.inputs.dob is not the entry's DOB", "(the block has none)")


def test_moving_the_block_and_editing_the_entrys_parameters_to_match_is_refused(searched):
    # the forger also rewrites the target entry's parameters: they no longer give its Nc/Dc
    doc = copy.deepcopy(searched)
    fast, slow = entry(doc, "fast PI"), entry(doc, "slow PI")
    fast["digital"] = copy.deepcopy(slow["digital"])
    fast["inputs"]["controller"]["parameters"] = copy.deepcopy(slow["inputs"]["controller"]["parameters"])
    refused(doc, "fast PI", "inputs.controller.parameters do not give the entry's controller")


def test_a_counterexample_behind_a_reason_that_says_every_plant_is_stable_is_refused(falsified):
    doc = copy.deepcopy(falsified)
    block = entry(doc, "fast PI")["digital"]
    assert block["verdict"] == "counterexample"
    block["reason"] = entry(doc, "slow PI")["digital"]["informative"]["search_reason"]
    refused(doc, "fast PI", "digital.reason is not what the block proves", "is unstable at this plant")


def test_a_forged_count_of_plants_tested_is_refused(falsified):
    doc = copy.deepcopy(falsified)
    info = entry(doc, "slow PI")["digital"]["informative"]
    # the count of the inputs: 8 vertex plants, 3 points on each of the 12 segments that are not points, 200 draws
    assert info["members_tested"] == 244
    info["members_tested"] = 100000
    refused(doc, "slow PI", "digital.informative.members_tested must be 244")


def test_a_certified_reason_on_a_not_certified_verdict_is_refused(searched, falsified):
    doc = copy.deepcopy(falsified)
    block = entry(doc, "slow PI")["digital"]
    assert block["verdict"] == "not_certified"
    block["reason"] = entry(searched, "slow PI")["digital"]["reason"]
    assert " certified: " in block["reason"]
    refused(doc, "slow PI", "digital.reason is not what the block proves", "not certified")


def test_a_law_description_with_other_gains_is_refused(searched):
    doc = copy.deepcopy(searched)
    law = entry(doc, "slow PI")["digital"]["inputs"]["law"]
    law["description"] = law["description"].replace("Kp=2, Ki=2", "Kp=20, Ki=20")
    assert "Kp=20" in law["description"]
    block = entry(doc, "slow PI")["digital"]
    block["inputs_sha256"] = sha256_of(block["inputs"])  # the block's own digest too
    refused(doc, "slow PI", "digital.inputs.law differs", "description")


@pytest.mark.parametrize("field, value, words", [
    ("method", "digital loop falsification (vertices, segment points, box samples: |z| of J·e^{Fh})",
     "does not go with verdict certified"),
    ("scope", "digital loop at h = 1 ms", "digital.scope must be"),
])
def test_text_fields_that_do_not_follow_from_the_proof_are_refused(searched, field, value, words):
    doc = copy.deepcopy(searched)
    entry(doc, "slow PI")["digital"][field] = value
    refused(doc, "slow PI", words)


def test_a_digital_law_on_an_entry_that_records_no_parameters_is_refused(searched):
    doc = copy.deepcopy(searched)
    entry(doc, "slow PI")["inputs"]["controller"]["parameters"] = None
    refused(doc, "slow PI", "digital.inputs.law is recorded, but the entry's controller has none")


def test_digital_blocks_at_two_sample_times_in_one_file_are_refused(searched, tmp_path):
    # the same study at another sample time: its fast PI's block is of the same law, DOB and box
    (tmp_path / "study.toml").write_text(STUDY.replace("sample_time = 0.5", "sample_time = 0.25"))
    out = tmp_path / "h"
    runner.invoke(app, ["verify", str(tmp_path / "study.toml"), "--json", "--out", str(out)])
    other = json.loads((out / "certificate.json").read_text())
    doc = copy.deepcopy(searched)
    entry(doc, "fast PI")["digital"] = copy.deepcopy(entry(other, "fast PI")["digital"])
    refused(doc, "digital blocks at different sample times")
