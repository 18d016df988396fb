"""The study's derivation is derived and rendered once: later runs read its equations from the cache folder.

The second method is the derivation computed directly, without the cache:
:func:`reports.render.content.equations_of` of :func:`reports.run.derive.derive_sections`.
A cached read must give exactly those equations, must not derive anything,
and must never be offered for another study or other code.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import pytest

from reports.render.content import equations_of, equations_to_json
from reports.run import derivation_cache
from reports.run.derivation_cache import study_derivation
from reports.run.derive import derive_sections
from reports.study import load_study
from reports.study.builder import build_study

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("DOBSMC_CACHE", str(folder))
    return folder


def _third():
    study = load_study(EXAMPLES / "paper-third-order.toml")
    return study, build_study(study)


def test_a_second_derivation_reads_the_first_ones_equations_and_derives_nothing(cache, monkeypatch):
    study, values = _third()
    direct = equations_to_json(equations_of(derive_sections(study, values).sections))
    first = study_derivation(study, values)
    assert not first.cached and first.sections is not None
    assert equations_to_json(first.equations) == direct
    assert len(list((cache / "derivation").glob("*.json"))) == 1

    import reports.run.derive as derive

    def boom(*args, **kwargs):
        raise AssertionError("derived again")

    monkeypatch.setattr(derive, "derive_sections", boom)
    second = study_derivation(study, values)
    assert second.cached and second.sections is None
    assert equations_to_json(second.equations) == direct


def test_another_gain_or_other_code_is_another_key(cache, monkeypatch):
    study, values = _third()
    key = derivation_key_of(study, values)
    pid = values.controllers[0]
    changed = dataclasses.replace(values, controllers=(
        dataclasses.replace(pid, value=dataclasses.replace(pid.value, kp=pid.value.kp + Fraction(1, 1000))),
        *values.controllers[1:]))
    assert derivation_key_of(study, changed) != key
    for other in (dataclasses.replace(pid, dob=not pid.dob), dataclasses.replace(pid, name="another name")):
        assert derivation_key_of(study, dataclasses.replace(values, controllers=(other, *values.controllers[1:]))) \
            != key
    monkeypatch.setattr(derivation_cache, "_source_digest", lambda: "other code")
    assert derivation_key_of(study, values) != key


def derivation_key_of(study, values):
    return derivation_cache.derivation_key(study, values.controllers)


@pytest.mark.parametrize("content", ["{not json", '{"format": "dobsmc-derivation-cache/1", "key": "other"}',
                                     '{"format": "dobsmc-derivation-cache/1", "key": "KEY", "equations": 3}'])
def test_an_unreadable_or_foreign_cache_file_is_a_miss(cache, content):
    study, values = _third()
    key = derivation_key_of(study, values)
    path = cache / "derivation" / f"{key}.json"
    path.parent.mkdir(parents=True)
    path.write_text(content.replace("KEY", key), encoding="utf-8")
    assert derivation_cache.cached_equations(key) is None
    result = study_derivation(study, values)
    assert not result.cached
    assert derivation_cache.cached_equations(key) is not None  # rewritten by the fresh derivation


def test_a_value_without_a_stable_text_form_is_never_cached(cache):
    class Opaque:
        pass

    study, values = _third()
    odd = dataclasses.replace(values, controllers=(dataclasses.replace(values.controllers[0], lpf=Opaque()),))
    assert derivation_cache.derivation_key(study, odd.controllers) is None
    assert derivation_cache.cached_equations(None) is None
    derivation_cache.remember_equations(None, ())
    assert not (cache / "derivation").exists()


def test_the_cache_files_are_read_only_in_their_own_format(cache):
    from design.cache_file import read_cached, write_cached

    write_cached("demo", "k", '{"format": "f/1", "x": 1}')
    assert read_cached("demo", "k", "f/1") == {"format": "f/1", "x": 1}
    assert read_cached("demo", "k", "f/2") is None and read_cached("demo", "none", "f/1") is None
    write_cached("demo", "list", "[1, 2]")  # valid JSON, but not an object: foreign
    assert read_cached("demo", "list", "f/1") is None
