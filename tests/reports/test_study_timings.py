"""The study's timings add up: every stage is in results.json, the reports' rendering and writing included.

Timings are measured, so nothing here bounds a duration; what is checked is
their arithmetic — the parts of a stage are within it, the total is the run
plus the writing (or measured from the command's start, which is earlier) —
and that the command line reports the time before the command.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from reports import load_study, run_study, write_study
from reports.cli.commands import timing_line
from reports.cli.timing import process_age
from reports.result.study_result import TIMING_STAGES, StudyResult

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    result = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))
    return result, write_study(result, tmp_path_factory.mktemp("out") / "out")


def test_the_written_timings_hold_every_stage_and_add_up(written):
    result, final = written
    t = final.timings
    assert result.timings.write is None and result.timings.run == result.timings.total  # before writing
    assert t.run == result.timings.run and t.verify == result.timings.verify
    assert None not in (t.derive, t.run, t.render_html, t.render_pdf, t.write)
    # the PDF is typeset in a worker process while the other files are written (reports.run.beside), in sequence
    # where there is no second CPU: each within the writing, and both in sequence
    from reports.run.beside import can_fork

    assert max(t.render_html, t.render_pdf) <= t.write
    assert can_fork() or t.render_html + t.render_pdf <= t.write
    if t.worker is None:  # in sequence: the stages are parts of the run
        assert t.derive + t.verify + (t.simulate or 0) <= t.run
    else:  # verify and derive shared by a second process and this one after the simulation: within both
        assert t.worker <= t.run and (t.simulate or 0) <= t.run
        assert t.derive + t.verify <= t.worker + t.run - (t.simulate or 0)
    assert t.total == t.run + t.write  # no command start given: the run, then the writing
    data = json.loads(Path(final.out, "results.json").read_text(encoding="utf-8"))
    assert list(data["timings"]) == list(TIMING_STAGES)
    assert data["timings"]["total"] == t.total and data["timings"]["imports"] is None
    assert StudyResult.from_json(data).timings == t


def test_a_command_start_before_the_run_is_the_totals_origin(tmp_path):
    started = time.perf_counter()
    result = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))
    final = write_study(result, tmp_path / "out", started=started, imports=0.5)
    assert final.timings.total >= final.timings.run + final.timings.write
    assert final.timings.imports == 0.5


def test_the_time_line_names_every_stage_that_ran(written):
    _, final = written
    line = timing_line(final.timings)
    for word in ("verify", "derive", "report.html", "report.pdf", "all files", "total"):
        assert f"{word} " in line
    assert "synthesize" not in line and "before it" not in line


def test_the_process_age_counts_the_time_before_it_was_asked():
    if process_age() is None:
        pytest.skip("the platform does not tell a process's start (no /proc)")
    code = "import time; time.sleep(0.3); from reports.cli.timing import process_age; print(process_age())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[2]).stdout
    assert float(out) >= 0.3 - 0.02  # one clock tick of /proc's start time


def test_the_time_before_the_command_is_the_interpreters_not_the_shells_that_execd_it():
    # `bash -c "... && dobsmc study"` execs its last command: the process then started when bash did, 5 s
    # before this interpreter; its time before the command is counted from the imports instead
    if process_age() is None:
        pytest.skip("the platform does not tell a process's start (no /proc)")
    code = ("import time; time.sleep(0.3); from reports.cli.timing import time_before_command; "
            "print(time_before_command(time.perf_counter()))")
    root = Path(__file__).resolve().parents[2]
    direct = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root)
    assert float(direct.stdout) >= 0.3 - 0.02  # the interpreter's own start counts (the sleep too)
    execd = subprocess.run(["bash", "-c", f'sleep 5 && exec "{sys.executable}" -c "{code}"'], capture_output=True,
                           text=True, check=True, cwd=root)
    assert 0 < float(execd.stdout) < 4.0  # the imports of reports (about 1 s under load), not bash's 5 s


def test_the_stages_beside_the_simulation_give_what_they_give_in_sequence(tmp_path, monkeypatch):
    # the worker process is an acceleration: the same study run in sequence (DOBSMC_SERIAL) has the same results
    from reports.run.beside import can_fork

    def normalized(result):
        data = result.to_json()
        data.pop("timings")
        data["simulation"].pop("timing", None)
        (data["simulation"].get("search") or {}).pop("timing", None)  # the search's measured wall time
        return data

    parallel = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))
    monkeypatch.setenv("DOBSMC_SERIAL", "1")
    assert not can_fork()
    serial = run_study(load_study(EXAMPLES / "paper-smc-motor.toml"))
    assert serial.timings.worker is None
    assert normalized(parallel) == normalized(serial)
    assert _without_times(parallel.computed.certificate) == _without_times(serial.computed.certificate)


def _without_times(document):
    """A certificate document without its informative timings (measured, so never equal twice) and the digest
    over them."""
    if isinstance(document, dict):
        return {k: _without_times(v) for k, v in document.items() if k not in ("timings_s", "sha256")}
    if isinstance(document, (list, tuple)):
        return [_without_times(v) for v in document]
    return document


def test_a_worker_that_stalls_is_stopped_and_its_stage_runs_here(monkeypatch):
    # a forked child that waits forever (here: on a lock no thread will release) gives way to the stage run here
    import threading

    from reports.run import beside as module

    if not module.can_fork():
        pytest.skip("no fork or a single CPU: the stages run in sequence")
    monkeypatch.setattr(module, "STALL", 1.0)
    held = threading.Lock()
    held.acquire()
    calls = []

    def worker():
        calls.append(os.getpid())
        if os.getpid() != parent:
            held.acquire()  # the child: blocks, using no CPU
        return 42

    parent = os.getpid()
    value, seconds, mine, forked = module.beside(worker, lambda: "here")
    assert (value, mine, forked) == (42, "here", False)
    assert calls == [parent]  # the child's call is not seen here: only the stage run here after the stall
    held.release()


def test_a_signal_while_the_worker_runs_stops_the_worker_at_once():
    # SIGTERM's handler raises while this process waits for the child's result: the child is stopped with it,
    # not waited for (it would compute on, for nothing, while the command does not end)
    import signal
    import time

    from reports.run import beside as module

    if not module.can_fork():
        pytest.skip("no fork or a single CPU: the stages run in sequence")

    class Stopped(Exception):
        pass

    def interrupted(signum, frame):
        raise Stopped

    previous = signal.signal(signal.SIGALRM, interrupted)
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    start = time.perf_counter()
    try:
        with pytest.raises(Stopped):
            module.beside(lambda: time.sleep(20) or 1, lambda: "here")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.perf_counter() - start < 5


def test_a_signal_during_the_fork_is_raised_once_the_fork_returns_and_the_child_is_stopped(monkeypatch):
    # a termination signal that lands while os.fork runs has its handler run in the at-fork callbacks
    # (logging's), which print its exception and drop it: the command line's handler only requests the
    # stop inside design.stop.deferred, and beside raises it when the fork returns, the child killed
    import signal

    from design import stop
    from reports.run import beside as module

    if not module.can_fork():
        pytest.skip("no fork or a single CPU: the stages run in sequence")

    class Stopped(BaseException):
        pass

    def handler(signum, frame):  # as reports.cli.entry's
        stop.request(Stopped())
        if not stop.deferring():
            raise Stopped

    children, real_fork = [], os.fork

    def fork_signalled():
        os.kill(os.getpid(), signal.SIGUSR1)  # its Python handler runs before this call returns
        pid = real_fork()
        if pid:
            children.append(pid)
        return pid

    monkeypatch.setattr(module.os, "fork", fork_signalled)
    previous = signal.signal(signal.SIGUSR1, handler)
    ran_here = []
    try:
        with pytest.raises(Stopped):
            module.beside(lambda: time.sleep(20) or 1, lambda: ran_here.append(1))
    finally:
        signal.signal(signal.SIGUSR1, previous)
        stop.clear()
    assert len(children) == 1 and not ran_here  # forked, then stopped before the stage here began
    with pytest.raises(ChildProcessError):  # killed and reaped
        os.waitpid(children[0], os.WNOHANG)


def test_shared_tasks_each_run_once_and_come_back_in_order(tmp_path):
    # every call appends its index to one file (O_APPEND: whole lines), in whichever process it runs
    from reports.run import beside as module

    log = tmp_path / "calls"

    def task(i):
        def call():
            with open(log, "a", encoding="ascii") as f:
                f.write(f"{i} {os.getpid()}\n")
            time.sleep(0.01)
            return i * i
        return call

    n = 40
    results, seconds, mine, worker = module.share([task(i) for i in range(n)], lambda: time.sleep(0.1) or "here")
    assert results == [i * i for i in range(n)] and mine == "here" and len(seconds) == n
    calls = [line.split() for line in log.read_text(encoding="ascii").splitlines()]
    assert sorted(int(i) for i, _ in calls) == list(range(n))  # each exactly once
    if module.can_fork():
        assert worker is not None
        assert len({pid for _, pid in calls}) == 2  # the worker ran some while here slept, and here the rest
    else:
        assert worker is None


def test_a_task_whose_worker_fails_runs_here_and_its_own_error_is_raised_here():
    from reports.run import beside as module

    parent = os.getpid()

    def fails_in_the_worker():
        if os.getpid() != parent:
            raise RuntimeError("only in the worker")
        return "here"

    tasks = [lambda: 1, fails_in_the_worker, lambda: 3]
    results, _, _, _ = module.share(tasks, lambda: time.sleep(0.2))
    assert results == [1, "here", 3]  # what the worker claimed and lost is computed here

    def always_fails():
        raise ValueError("a genuine error")

    with pytest.raises(ValueError, match="a genuine error"):
        module.share([lambda: 1, always_fails], lambda: None)


def test_results_json_encoded_ahead_is_the_same_text(written):
    # write_study encodes results.json but for what the writing adds while the PDF is typeset, then splices
    result, final = written
    text = Path(final.out, "results.json").read_text(encoding="utf-8")
    assert text == final.to_text()
    assert final.to_text(head=result.head_text()) == text == final.to_text(head=final.head_text(final.to_json()))
    assert json.loads(text) == final.to_json()
