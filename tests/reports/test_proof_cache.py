"""The digital proof's cache: the leaves of a proof offered as hints, and how long the loop took to decide.

The seconds only order the work (the longest verification first when two
processes share them, :func:`reports.run.beside.share`); they decide nothing.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from reports import load_study
from reports.run.proof_cache import cached_hints, cached_seconds, remember_proof
from reports.run.verify import verification_tasks
from verify.digital.subdivision import SubBox

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DOBSMC_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_remembered_proof_gives_its_leaves_and_its_seconds(cache):
    leaf = SubBox("0", (), (), ((1.0, 0.0), (0.0, 2.0)), False)
    result = type("Proof", (), {"leaves": (leaf,), "open": ()})()
    assert cached_seconds("k" * 64) is None and cached_hints("k" * 64) == ()
    remember_proof("k" * 64, result, 1.23456)
    assert cached_seconds("k" * 64) == 1.235  # to the millisecond
    (hint,) = cached_hints("k" * 64)
    assert hint.path == "0" and hint.form == ((1.0, 0.0), (0.0, 2.0))
    remember_proof("j" * 64, result)  # no time given: none remembered
    assert cached_seconds("j" * 64) is None


def test_a_verification_is_expected_to_take_what_it_took_the_last_time(cache):
    study = load_study(EXAMPLES / "paper-third-order.toml")
    study = dataclasses.replace(study, controllers=tuple(c for c in study.controllers if c.name in ("PID", "SMC")),
                                simulation=dataclasses.replace(study.simulation, sample_time=0.0008))  # not shipped
    first = verification_tasks(study)
    assert [t.expected for t in first] == [0.0, 0.0]  # an empty cache: nothing known
    for task in first:
        task()
    again = {t.name: t.expected for t in verification_tasks(study)}
    assert again["PID"] > 0  # its proof was searched and remembered
    assert again["SMC"] == 0.0  # a sign law: no digital proof to remember


def test_the_shipped_studies_carry_their_proofs_leaves_under_the_current_keys():
    # the keys hold the prover's source digest: after a change to verify/digital/enclosure.py or
    # subdivision.py (or to a shipped study), make them again with `python -m reports.run.ship_hints`
    import json

    from design.plant.polynomial import exact
    from reports.run.proof_cache import INDEX, SHIPPED_HINTS, proof_key, shipped_hints
    from reports.run.verify import observer_of
    from reports.study.builder import build_study
    from reports.study.shipped import resolve_study
    from verify.digital.loop import digital_law

    index = json.loads((shipped_hints() / INDEX).read_text(encoding="utf-8"))
    assert set(index) == set(SHIPPED_HINTS) - {"paper-smc-motor"}  # its sliding laws prove no digital loop
    stale = []
    for name, keys in index.items():
        study = load_study(resolve_study(name))
        values = build_study(study)
        observer = observer_of(values.dob)
        for spec, built in zip(study.controllers, values.controllers):
            if spec.name not in keys:
                continue
            law = digital_law(built.value, study.plant.family, lpf=built.lpf)
            key = proof_key(law, study.plant.family, observer if spec.dob else None,
                            exact(study.simulation.sample_time, "sample_time"))
            if key != keys[spec.name] or not (shipped_hints() / f"{key}.json").is_file():
                stale.append(f"{name}: {spec.name}")
    assert not stale, f"stale shipped proof hints (run `python -m reports.run.ship_hints`): {', '.join(stale)}"
    assert sum(len(k) for k in index.values()) == len(list(shipped_hints().glob("*.json"))) - 1  # no strays


def test_a_first_run_reads_the_shipped_leaves(cache):
    study = load_study(EXAMPLES / "paper-third-order.toml")
    study = dataclasses.replace(study, controllers=tuple(c for c in study.controllers if c.name == "PID"))
    (task,) = verification_tasks(study)
    assert task.expected > 0  # an empty cache folder, the shipped file's time
    verified = task()
    assert verified.certified and verified.digital.subdivision is not None
    assert not verified.digital.subdivision.open  # the shipped partition proved again, every leaf
