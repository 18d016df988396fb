"""One error base, and a bug is a bug.

dobsmc's input errors share one base (:class:`design.errors.DobsmcError`, a
``ValueError`` with ``field``, ``detail`` and ``.at(prefix)``); the command
line maps exactly that base to exit code 2. Any other exception raised inside
a kernel — a plain ``ValueError``, ``ZeroDivisionError`` or numpy's
``LinAlgError`` (itself a ``ValueError``) — must surface as a failure: it
propagates out of :func:`verify.certify.certify`, out of
:func:`reports.verify_cmd.verify_study` and out of the command line, and is
never reported as "not certified" or as bad input.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np
import pytest
from design.errors import DesignError, DobsmcError, ImproperPlantError, join_path
from design.limits import LimitError
from design.plant.interval_plant import IntervalPlant
from reports.study.errors import StudyError
from reports.study.schema import BALANCING_SWEEPS, FALSIFICATION_EDGE_FRACTION
from verify.certify import EDGE_THEOREM_NOT_RUN, certify
from verify.errors import EdgeTheoremLimit, VerifyError
from verify.robust.segments import MAX_EDGE_PARAMETERS, box_edges
from verify.verdict import Verdict

#: The verifier settings the study schema fixes for every study (not [verification] keys).
FIXED = {"edge_fraction": FALSIFICATION_EDGE_FRACTION, "balancing_sweeps": BALANCING_SWEEPS}

# the modules themselves (``verify.certify`` the attribute is the function re-exported by ``verify``)
CERTIFY = importlib.import_module("verify.certify")
FALSIFY = importlib.import_module("verify.robust.falsify")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper-third-order.toml"
PLANT = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
BUGS = [ValueError("an injected bug"), ZeroDivisionError("an injected bug"),
        np.linalg.LinAlgError("an injected bug")]


def _controller():
    from verify import transfer_function

    # C = (0.3 s^2 + 2 s + 1.5) / s: the PID of DESIGN.md's example, as a transfer function
    return transfer_function([0.3, 2, 1.5], [1, 0])


# --- the error base -------------------------------------------------------------------


@pytest.mark.parametrize("cls", [DobsmcError, DesignError, ImproperPlantError, VerifyError, EdgeTheoremLimit,
                                 StudyError, LimitError])
def test_every_error_class_shares_the_base_and_at_keeps_the_class(cls):
    error = cls("kp", "must be a finite number >= 0, got nan")
    assert isinstance(error, DobsmcError) and isinstance(error, ValueError)
    moved = error.at("controller[2]")
    assert type(moved) is cls
    assert moved.field == "controller[2].kp" and moved.detail == error.detail
    assert str(moved) == "controller[2].kp: must be a finite number >= 0, got nan"
    assert error.field == "kp"  # the original is unchanged


@pytest.mark.parametrize("prefix, field, joined", [
    ("controller[2]", "kp", "controller[2].kp"),
    ("plant", "den_bounds[0]", "plant.den_bounds[0]"),
    ("den_bounds", "[0]", "den_bounds[0]"),
    ("controller", "[1].kp", "controller[1].kp"),
    ("dob", "", "dob"),
    ("", "kp", "kp"),
    ("a.b", "c.d", "a.b.c.d"),
])
def test_at_joins_key_paths(prefix, field, joined):
    # expected values written by hand from the key-path convention of DESIGN.md
    assert join_path(prefix, field) == joined
    assert DobsmcError(field, "x").at(prefix).field == joined


def test_at_on_an_empty_field_names_the_prefix_alone():
    error = StudyError("", "not  a\nstudy").at("plant")
    assert str(error) == "plant: not a study" and error.detail == "not a study"


def test_at_chains_from_inside_out():
    assert DesignError("[0]", "is nan").at("den_bounds").at("plant").field == "plant.den_bounds[0]"


@pytest.mark.parametrize("field, expected", [
    ("controller", "controller[2]"),
    ("controller.kp", "controller[2].kp"),
    ("controller[0]", "controller[2][0]"),
    ("controllers.kp", "controllers.kp"),     # only a whole leading key matches
    ("plant.num_bounds[0]", "plant.num_bounds[0]"),
    ("", ""),
])
def test_rebase_replaces_only_a_whole_leading_key(field, expected):
    error = VerifyError(field, "x").rebase("controller", "controller[2]")
    assert type(error) is VerifyError and error.field == expected


# --- too many edges is its own error, and only it is "not run" ------------------------


def test_too_many_edges_is_its_own_error_and_certify_reports_it_as_not_run():
    from verify import transfer_function

    # den = (s + 1)(s + 2)…(s + 9): 9 uncertain coefficients besides the leading one, plus the numerator's
    den = [float(c) for c in np.poly(-np.arange(1, 10))]
    wide = IntervalPlant.from_nominal([1.0], den, 1e-6)
    assert MAX_EDGE_PARAMETERS < 10
    with pytest.raises(EdgeTheoremLimit, match="edge theorem is limited"):
        box_edges(wide)
    # the zero controller: δ = D, stable for every plant, so nothing but the limit decides
    cert = certify(wide, transfer_function([0], [1]), margin="1/100", samples=0, seed=0, **FIXED)
    assert cert.method == EDGE_THEOREM_NOT_RUN and cert.verdict is Verdict.NOT_CERTIFIED
    assert "edge theorem is limited" in cert.reason


# --- an injected bug surfaces ---------------------------------------------------------


@pytest.mark.parametrize("bug", BUGS, ids=lambda e: type(e).__name__)
def test_a_bug_in_the_segment_decision_propagates_from_certify(monkeypatch, bug):
    def broken(*args, **kwargs):
        raise bug

    monkeypatch.setattr(CERTIFY, "decide_segments", broken)
    with pytest.raises(type(bug), match="an injected bug"):
        certify(PLANT, _controller(), margin=0, samples=10, seed=0, **FIXED)


@pytest.mark.parametrize("bug", BUGS, ids=lambda e: type(e).__name__)
def test_a_bug_in_the_batched_roots_propagates_from_certify(monkeypatch, bug):
    def broken(coeffs):
        raise bug

    monkeypatch.setattr(FALSIFY, "batch_max_real_part", broken)
    with pytest.raises(type(bug), match="an injected bug"):
        certify(PLANT, _controller(), margin=0, samples=10, seed=0, **FIXED)


def test_a_bug_propagates_from_verify_study(monkeypatch):
    from reports.study import load_study
    from reports.run.verify import verify_study

    study = load_study(EXAMPLE)

    def broken(*args, **kwargs):
        raise ZeroDivisionError("an injected bug")

    monkeypatch.setattr(CERTIFY, "decide_segments", broken)
    with pytest.raises(ZeroDivisionError, match="an injected bug"):
        verify_study(study)


@pytest.mark.parametrize("bug", BUGS, ids=lambda e: type(e).__name__)
def test_a_bug_through_the_command_line_is_neither_exit_2_nor_not_certified(monkeypatch, tmp_path, capsys, bug):
    from reports.cli import main

    def broken(*args, **kwargs):
        raise bug

    monkeypatch.setattr(CERTIFY, "decide_segments", broken)
    # in-process: a SystemExit (2 = bad input, 1 = not certified) would be an answer; the bug must escape instead
    with pytest.raises(type(bug), match="an injected bug"):
        main(["verify", str(EXAMPLE), "--out", str(tmp_path / "out"), "--json"])
    captured = capsys.readouterr()
    assert "error:" not in captured.err and "not_certified" not in captured.out


def test_bad_input_through_the_command_line_is_still_exit_2(tmp_path, capsys):
    from reports.cli import main

    study = tmp_path / "bad.toml"
    study.write_text(EXAMPLE.read_text(encoding="utf-8").replace("[plant]", "[plant]\nbogus_key = 1", 1),
                     encoding="utf-8")
    with pytest.raises(SystemExit) as info:
        main(["verify", str(study), "--out", str(tmp_path / "out")])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "bogus_key" in err[0]
