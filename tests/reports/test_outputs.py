"""Output folders: one rule for every command that writes (``reports.output``).

Atomic files (a temporary name, fsync, rename), a manifest of what a run
wrote, removal of the previous run's files only, the default folder
``./dobsmc-out`` named on stdout, and a ``study`` stopped by SIGTERM/SIGINT at
several moments leaving complete files only.
"""

from __future__ import annotations

import csv
import errno
import json
import os
import re
import shutil
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from reports.cli import app
from reports.output import DEFAULT_OUT, MANIFEST, MANIFEST_FORMAT, OutputFolder, atomic_write, read_manifest

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
THIRD_ORDER = EXAMPLES / "paper-third-order.toml"
SMC_MOTOR = EXAMPLES / "paper-smc-motor.toml"
DC_MOTOR = EXAMPLES / "paper-dc-motor.toml"
TEMP = re.compile(r"^\..+\.tmp-\d+$")


def temp_files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if TEMP.match(p.name))


def assert_complete(folder: Path) -> None:
    """Every file in ``folder`` is complete: JSON parses, NPZ arrays load, CSV rows have one width; no temp files."""
    assert temp_files(folder) == []
    for path in folder.iterdir():
        if path.suffix == ".json":
            json.loads(path.read_text(encoding="utf-8"))
        elif path.suffix == ".npz":
            with np.load(path) as data:
                assert data.files, path
                arrays = {name: data[name] for name in data.files}   # reads (and CRC-checks) every array
                assert all(a.size > 0 for a in arrays.values()), path
        elif path.suffix == ".csv":
            with path.open(newline="", encoding="utf-8") as fh:
                rows = list(csv.reader(fh))
            assert rows and len({len(r) for r in rows}) == 1, f"{path.name}: rows of different widths"
            assert path.read_bytes().endswith(b"\n"), f"{path.name}: no final newline"
    manifest = read_manifest(folder)
    if manifest is not None and manifest["complete"]:
        assert all((folder / name).is_file() for name in manifest["files"])


def names(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


# --------------------------------------------------------------------------- atomic files


class Boom(RuntimeError):
    pass


def test_atomic_write_keeps_the_previous_file_when_the_writer_raises(tmp_path):
    target = tmp_path / "data.bin"
    target.write_bytes(b"previous complete content\n")

    def half_then_raise(fh):
        fh.write(b"half of the new")
        raise Boom("interrupted mid-way")

    with pytest.raises(Boom):
        atomic_write(target, half_then_raise)
    assert target.read_bytes() == b"previous complete content\n"
    assert temp_files(tmp_path) == []


def test_output_folder_write_that_raises_leaves_no_file_and_no_temp(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(Boom):
        with OutputFolder(out, command="test", study="s") as folder:
            folder.write_json("a.json", {"x": 1})

            def partial(fh):
                fh.write(b"PK\x03\x04 partial archive")
                raise Boom("stop")
            folder.write_with("trajectories.npz", partial)
    assert names(out) == {MANIFEST, "a.json"}
    manifest = read_manifest(out)
    assert manifest["complete"] is False and manifest["files"] == ["a.json"]
    assert manifest["format"] == MANIFEST_FORMAT and manifest["command"] == "test" and manifest["study"] == "s"


def test_save_npz_and_csv_round_trip(tmp_path):
    with OutputFolder(tmp_path, command="test", study="s") as folder:
        folder.save_npz("t.npz", a=np.arange(5.0), b=np.eye(2))
        folder.write_csv("t.csv", lambda fh: csv.writer(fh).writerows([["x", "y"], [1, 2]]))
    with np.load(tmp_path / "t.npz") as data:
        assert data["a"].tolist() == [0, 1, 2, 3, 4] and data["b"].shape == (2, 2)
    assert (tmp_path / "t.csv").read_bytes() == b"x,y\r\n1,2\r\n"
    assert read_manifest(tmp_path)["complete"] is True
    assert read_manifest(tmp_path)["files"] == ["t.npz", "t.csv"]


def test_names_must_be_plain(tmp_path):
    with OutputFolder(tmp_path, command="test", study="s") as folder:
        for bad in ("../x", "/etc/x", "a/b", "", ".", "..", MANIFEST):
            with pytest.raises(ValueError, match="name"):
                folder.write_text(bad, "x")


def test_full_disk_is_one_line_exit_2_and_no_temp_file(tmp_path, monkeypatch):
    def full_disk(fh, **arrays):
        fh.write(b"PK\x03\x04" + b"\0" * 1000)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez_compressed", full_disk)
    out = tmp_path / "out"
    result = runner.invoke(app, ["simulate", str(SMC_MOTOR), "--out", str(out)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: cannot write ") and "No space left" in lines[0]
    assert "Traceback" not in result.stderr
    assert temp_files(out) == [] and not (out / "trajectories.npz").exists()


# --------------------------------------------------------------------------- one run's files


def test_second_run_leaves_only_its_own_files_and_the_users(tmp_path):
    out = tmp_path / "out"
    first = runner.invoke(app, ["study", str(SMC_MOTOR), "--no-digital-proof", "--out", str(out)])
    assert first.exit_code in (0, 1), first.stderr
    assert {"results.json", "certificate.json", "trajectories.npz", "metrics.csv", "metrics.json"} <= names(out)
    (out / "notes.txt").write_text("the user's own file\n")
    (out / "keep").mkdir()

    second = runner.invoke(app, ["verify", str(DC_MOTOR), "--no-digital-proof", "--out", str(out)])
    assert second.exit_code in (0, 1), second.stderr
    assert names(out) == {MANIFEST, "certificate.json", "notes.txt", "keep"}
    assert json.loads((out / "certificate.json").read_text())["study"] == read_manifest(out)["study"]
    assert read_manifest(out)["command"] == "verify" and read_manifest(out)["files"] == ["certificate.json"]
    assert (out / "notes.txt").read_text() == "the user's own file\n"

    third = runner.invoke(app, ["simulate", str(SMC_MOTOR), "--out", str(out), "--csv"])
    assert third.exit_code == 0, third.stderr
    assert names(out) == {MANIFEST, "trajectories.csv", "runs.json", "metrics.csv", "metrics.json", "notes.txt",
                          "keep"}
    assert_complete(out)


def test_study_of_another_example_replaces_the_first(tmp_path):
    out = tmp_path / "out"
    assert runner.invoke(app, ["simulate", str(SMC_MOTOR), "--out", str(out), "--csv"]).exit_code == 0
    assert "trajectories.csv" in names(out)
    result = runner.invoke(app, ["study", str(DC_MOTOR), "--no-digital-proof", "--out", str(out), "--json"])
    assert result.exit_code in (0, 1), result.stderr
    data = json.loads(result.stdout)
    assert data["out"] == str(out)
    assert sorted(Path(p).name for p in data["files"]) == sorted(names(out) - {MANIFEST})
    assert "trajectories.csv" not in names(out) and "runs.json" not in names(out)
    manifest = read_manifest(out)
    assert manifest["complete"] is True and manifest["study"] == data["study"]["name"]


def test_manifest_entries_outside_the_folder_are_ignored(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    outside = tmp_path / "outside.txt"
    outside.write_text("not dobsmc's")
    (out / "sub" / "x").write_text("nested")
    (out / "mine.txt").write_text("written by an earlier run")
    (out / "adir").mkdir()
    target = tmp_path / "target.txt"
    target.write_text("a link's target")
    (out / "link").symlink_to(target)
    entries = ["../outside.txt", str(outside), "sub/x", "sub\\x", "", ".", "..", None, 5, ["mine.txt"],
               {"name": "mine.txt"}, "mine.txt", "adir", "link", MANIFEST, "/", "./mine.txt"]
    (out / MANIFEST).write_text(json.dumps({"format": MANIFEST_FORMAT, "files": entries, "pid": os.getpid()}))
    with OutputFolder(out, command="test", study="s"):
        pass
    assert outside.read_text() == "not dobsmc's" and target.read_text() == "a link's target"
    assert (out / "sub" / "x").read_text() == "nested" and (out / "adir").is_dir()
    assert not (out / "mine.txt").exists() and not (out / "link").exists()   # plain names: removed (the link, not its target)


@pytest.mark.parametrize("text", [
    '{"files": ["mine.txt"]}',                                   # no format tag: not dobsmc's
    '{"format": "something-else/1", "files": ["mine.txt"]}',
    '{"format": "dobsmc-manifest/1", "files": "mine.txt"}',
    "[" * 100_000,
    "not json",
    '{"format": "dobsmc-manifest/1", "files": ["mine.txt"]',
])
def test_a_malformed_or_foreign_manifest_removes_nothing(tmp_path, text):
    (tmp_path / "mine.txt").write_text("kept")
    (tmp_path / MANIFEST).write_text(text)
    with OutputFolder(tmp_path, command="test", study="s") as folder:
        folder.write_text("new.txt", "new")
    assert (tmp_path / "mine.txt").read_text() == "kept"
    assert read_manifest(tmp_path)["files"] == ["new.txt"]


def test_stale_temp_files_of_an_interrupted_run_are_removed(tmp_path):
    (tmp_path / "results.json").write_text("{}")
    (tmp_path / ".trajectories.npz.tmp-999999").write_bytes(b"partial")
    (tmp_path / ".user.tmp-999999").write_text("not in the manifest: kept")
    (tmp_path / MANIFEST).write_text(json.dumps({"format": MANIFEST_FORMAT, "pid": 999999, "complete": False,
                                                 "files": ["results.json", "trajectories.npz"]}))
    with OutputFolder(tmp_path, command="test", study="s"):
        pass
    assert names(tmp_path) == {MANIFEST, ".user.tmp-999999"}


# --------------------------------------------------------------------------- the default folder


def test_help_names_the_default_folder():
    for command in ("study", "simulate", "verify"):
        result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
        assert result.exit_code == 0 and "dobsmc-out" in result.stdout, command


def test_default_folder_in_process(tmp_path):
    # tests/reports/conftest.py makes tmp_path the current directory.
    assert Path.cwd() == tmp_path
    result = runner.invoke(app, ["simulate", str(SMC_MOTOR), "--json"])
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["out"] == str(DEFAULT_OUT) == "dobsmc-out"
    assert {Path(p).name for p in data["files"]} == {"trajectories.npz", "metrics.csv", "metrics.json"}
    assert "runs" in data and "worst_case" in data                      # the existing keys stay
    text = runner.invoke(app, ["study", str(SMC_MOTOR), "--no-digital-proof"])
    assert text.exit_code in (0, 1), text.stderr
    last = text.stdout.strip().splitlines()[-1]
    assert last.startswith("wrote dobsmc-out: ") and "results.json" in last and "certificate.json" in last
    assert names(tmp_path / "dobsmc-out") == {MANIFEST, "results.json", "certificate.json", "trajectories.npz",
                                              "metrics.csv", "metrics.json", "derivation.json", "report.html",
                                              "report.pdf"}
    assert_complete(tmp_path / "dobsmc-out")


def test_bad_input_creates_no_default_folder(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[plant]\nnum = [1.0]\nden = [1.0, nan]\n')
    for command in ("study", "simulate", "verify"):
        result = runner.invoke(app, [command, str(bad)])
        assert result.exit_code == 2, (command, result.stdout)
        assert not (tmp_path / "dobsmc-out").exists(), command


def test_installed_verify_writes_the_default_folder_and_names_it(installed_dobsmc, tmp_path):
    result = installed_dobsmc.run("verify", str(SMC_MOTOR), cwd=tmp_path)
    assert result.returncode in (0, 1), result.stderr
    assert result.stdout.strip().splitlines()[-1] == "wrote dobsmc-out: certificate.json"
    assert names(tmp_path / "dobsmc-out") == {MANIFEST, "certificate.json"}
    check = installed_dobsmc.run("check", "dobsmc-out/certificate.json", cwd=tmp_path)
    assert check.returncode == 0, check.stdout + check.stderr
    js = installed_dobsmc.run("verify", str(SMC_MOTOR), "--json", cwd=tmp_path)
    data = json.loads(js.stdout)
    assert data["out"] == "dobsmc-out" and "controllers" in data
    assert data["files"] == [os.path.join("dobsmc-out", "certificate.json")]


# --------------------------------------------------------------------------- signals


def _wait_for(predicate, process, timeout: float = 60.0) -> bool:
    """Poll ``predicate`` every few milliseconds until true (True) or the process ends (False)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        if process.poll() is not None:
            return predicate()
        time.sleep(0.002)
    return False


def _stop(installed, out: Path, signum: int, *, after: float | None = None, when=None):
    """Start ``dobsmc study THIRD_ORDER --out out``; send ``signum`` a delay after its handlers are in place,
    or once ``when()`` holds."""
    process = installed.popen("study", str(THIRD_ORDER), "--out", str(out))
    try:
        if after is not None:
            installed.wait_until_catching(process, signum)
            time.sleep(after)
        else:
            assert _wait_for(when, process), "the moment to signal never came"
        if process.poll() is None:
            process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    return process.returncode, stdout, stderr


def _assert_clean_stop(code: int, stderr: str, signum: int) -> None:
    assert "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    if code == 128 + signum:
        assert lines == [f"error: interrupted by {signal.Signals(signum).name}"], stderr
    else:
        # Died before the handlers were installed (-signum, nothing written) or finished first (0/1).
        assert code in (-signum, 0, 1), (code, stderr)
        assert len(lines) <= 1, stderr


@pytest.fixture(scope="module")
def complete_run(installed_dobsmc, tmp_path_factory):
    """A complete ``study`` of the third-order example, and how long it took."""
    out = tmp_path_factory.mktemp("complete") / "out"
    start = time.monotonic()
    result = installed_dobsmc.run("study", str(THIRD_ORDER), "--out", str(out))
    elapsed = time.monotonic() - start
    assert result.returncode == 1, result.stderr      # the plain SMC gets no certificate
    assert_complete(out)
    assert read_manifest(out)["complete"] is True
    return out, elapsed


@pytest.mark.parametrize("fraction, previous", [(0.1, True), (0.45, False), (0.8, True)])
def test_sigterm_at_any_moment_leaves_complete_files(installed_dobsmc, complete_run, tmp_path, fraction, previous):
    source, elapsed = complete_run
    out = tmp_path / "out"
    if previous:
        shutil.copytree(source, out)
    code, _, stderr = _stop(installed_dobsmc, out, signal.SIGTERM, after=fraction * elapsed)
    _assert_clean_stop(code, stderr, signal.SIGTERM)
    print(f"SIGTERM at {fraction * elapsed:.2f} s of {elapsed:.2f} s: exit {code}")
    if out.exists():
        assert_complete(out)
    if previous:
        assert out.exists()


def test_sigterm_while_the_trajectories_are_written(installed_dobsmc, complete_run, tmp_path):
    """Signalled as soon as the temporary ``.trajectories.npz.tmp-PID`` appears: a write is under way.

    The write lasts a few tens of milliseconds; on a loaded machine the poll can miss it, or the
    process can end first. Such a run proves nothing either way, so it is tried again (5 times at
    most) until the signal lands while the file is being written.
    """
    for attempt in range(5):
        out = tmp_path / f"out{attempt}"
        shutil.copytree(complete_run[0], out)             # a previous complete run is there
        writing = lambda: out.is_dir() and any(n.startswith(".trajectories.npz.tmp-") for n in names(out))
        process = installed_dobsmc.popen("study", str(THIRD_ORDER), "--out", str(out))
        try:
            hit = _wait_for(writing, process)
            if hit and process.poll() is None:
                process.send_signal(signal.SIGTERM)
            _, stderr = process.communicate(timeout=120)
        finally:
            if process.poll() is None:
                process.kill()
                process.communicate()
        if hit and process.returncode == 128 + signal.SIGTERM:
            break
    else:
        pytest.fail("in 5 runs the signal never landed while trajectories.npz was being written")
    _assert_clean_stop(process.returncode, stderr, signal.SIGTERM)
    assert_complete(out)
    manifest = read_manifest(out)
    if "trajectories.npz" in names(out):
        # The handler runs between bytecodes: a signal that arrives during the last C call of the
        # write takes effect after the rename. Then the file there is the new, complete one, listed.
        assert "trajectories.npz" in manifest["files"]
    # Otherwise the previous one was removed first and the new one not finished: none is there.
    assert manifest["complete"] is False


def test_sigterm_after_the_first_file_landed(installed_dobsmc, tmp_path):
    out = tmp_path / "out"
    landed = lambda: (out / "trajectories.npz").is_file()
    code, _, stderr = _stop(installed_dobsmc, out, signal.SIGTERM, when=landed)
    _assert_clean_stop(code, stderr, signal.SIGTERM)
    assert_complete(out)
    manifest = read_manifest(out)
    present = names(out) - {MANIFEST}
    assert present <= set(manifest["files"])       # every file there is listed, so the next run removes it


def test_sigint_while_writing(installed_dobsmc, tmp_path):
    # As for SIGTERM above: a run in which the poll missed every write is tried again.
    for attempt in range(5):
        out = tmp_path / f"out{attempt}"
        writing = lambda: out.is_dir() and any(TEMP.match(n) and not n.startswith(f".{MANIFEST}")
                                               for n in names(out))
        process = installed_dobsmc.popen("study", str(THIRD_ORDER), "--out", str(out))
        hit = _wait_for(writing, process)
        if hit and process.poll() is None:
            process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=120)
        if hit and process.returncode == 128 + signal.SIGINT:
            break
    else:
        pytest.fail("in 5 runs SIGINT never landed while a file was being written")
    code = process.returncode
    assert stderr.strip().splitlines() == ["error: interrupted by SIGINT"]
    assert_complete(out)
