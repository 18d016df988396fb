"""The installed ``dobsmc check`` on malformed certificate files: exit 1 (invalid) or 2
(unreadable), at most one line on stderr, never a traceback (issue 8)."""

import copy
import json
from pathlib import Path

import pytest

from reports.study import load_study
from reports.result.certificate_document import study_certificate_document
from reports.run.verify import verify_study

from tests.verify.forger import rehash

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "paper-smc-motor.toml"


@pytest.fixture(scope="module")
def document():
    study = load_study(EXAMPLE)
    return study_certificate_document(study, verify_study(study, digital="falsify"))


def run(installed_dobsmc, tmp_path, text: str, name="certificate.json"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return installed_dobsmc.run("check", path)


def clean(result):
    assert "Traceback" not in result.stderr and "Traceback" not in result.stdout
    assert len(result.stderr.splitlines()) <= 1, result.stderr


def test_a_written_certificate_is_valid(installed_dobsmc, tmp_path, document):
    result = run(installed_dobsmc, tmp_path, json.dumps(document))
    clean(result)
    assert result.returncode == 0 and "valid" in result.stdout


@pytest.mark.parametrize("text, words", [
    ('{"format": "dobsmc-certificates/1", "x": NaN}', "NaN"),
    ('{"a": Infinity}', "Infinity"),
    ('{"a": 1e400}', "finite"),
    ("[" * 100000 + "]" * 100000, "nested deeper"),
    ('{"a": ' + "7" * 100000 + "}", "characters"),
    ("{not json", "not JSON"),
    ("[1, 2]", "JSON object"),
    ("\udcff", None),
])
def test_unreadable_files_exit_2_with_one_line(installed_dobsmc, tmp_path, text, words):
    path = tmp_path / "certificate.json"
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    result = installed_dobsmc.run("check", path)
    clean(result)
    assert result.returncode == 2 and result.stderr.startswith("error: ")
    if words:
        assert words in result.stderr


def test_missing_file_exits_2(installed_dobsmc, tmp_path):
    result = installed_dobsmc.run("check", tmp_path / "nope.json")
    clean(result)
    assert result.returncode == 2


@pytest.mark.parametrize("edit", [
    lambda d: d["certificates"][0]["inputs"]["plant"]["den_upper"].__setitem__(0, "1e400"),
    lambda d: d["certificates"][0]["inputs"]["plant"]["den_upper"].__setitem__(0, "1" * 10**6),
    lambda d: d["certificates"][0]["informative"].__setitem__("timings_s", {"reaching": "NaN"}),
    lambda d: d["certificates"][0].__setitem__("inputs", {"plant": [[[]]]}),
    lambda d: d["certificates"][0].__setitem__("reaching", 7),
    lambda d: d["certificates"][0]["reaching"].__setitem__("reaching_time_bound", "1/100"),
    lambda d: d["certificates"].append(copy.deepcopy(d["certificates"][0])),
])
def test_invalid_files_exit_1_without_a_traceback(installed_dobsmc, tmp_path, document, edit):
    doc = copy.deepcopy(document)
    edit(doc)
    result = run(installed_dobsmc, tmp_path, json.dumps(rehash(doc)))
    clean(result)
    assert result.returncode == 1 and "INVALID" in result.stdout and result.stderr == ""


def test_json_output_of_an_invalid_file(installed_dobsmc, tmp_path, document):
    doc = copy.deepcopy(document)
    doc["certificates"][0]["reaching"]["k_needed"] = "0"
    path = tmp_path / "certificate.json"
    path.write_text(json.dumps(rehash(doc)))
    result = installed_dobsmc.run("check", path, "--json")
    clean(result)
    data = json.loads(result.stdout)
    assert result.returncode == 1 and data["valid"] is False and any("k_needed" in p for p in data["problems"])
