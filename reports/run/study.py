"""The study runner: the whole flow of a study — summary, certificates, simulation — as one frozen result.

:func:`run_study` computes the :class:`~reports.result.study_result.StudyResult`
(nothing printed, nothing written) in one pass down the flow: load (the
caller's) → build (:func:`reports.study.builder.build_study`, once: every
runner below receives these values and verify's observer of the study's DOB,
:func:`reports.run.verify.observer_of`, built once too) → synthesize →
certify → simulate → the result, which also carries the report content that
is computed rather than written — the symbolic derivations rendered as
equations (:func:`reports.run.derivation_cache.study_derivation`, read from the cache
folder when the same study was derived by the same code) and the ``certificate.json``
document (:func:`reports.result.certificate_document.study_certificate_document`)
— so that writing and rendering only read the result. *Everything is validated first*: the
study file, every controller's closed loop (buildable DOB, degree
invariance) and every run of the simulation batch; bad input raises
:class:`~reports.study.errors.StudyError` (exit 2, one line). Every fully
specified controller is certified over the whole plant family
(:func:`reports.run.verify.verify_study`, the study's ``[verification]``
tolerances): its continuous-time loop and its digital loop at the study's
sample time, both proven for "certified"; every controller whose gains are all given and whose type the
simulator runs (pid, smc, msmc, pidsmc) is simulated on every Kharitonov
vertex plant under every disturbance
(:func:`reports.run.simulate.simulate_study`); the others are listed as
skipped, with the reason (:func:`simulated_controllers`).

Gains the study leaves out are synthesized first
(:func:`reports.run.synth.synthesize_study`); the flow then runs on the
synthesized study — what ``dobsmc synth`` writes as ``synthesized.toml`` —
and the result carries the synthesis (gains, costs per scenario, rounds). A
controller whose solver failed keeps its free gains: not certified, not
simulated, with the solver's status as the reason.

:func:`reports.output.study_files.write_study` writes the result's files;
:func:`reports.cli.commands.study_text` is what the command line prints.
"""

from __future__ import annotations

import dataclasses
import functools
import re
import time
from typing import Mapping

from design.errors import DobsmcError
from design.simulation.discretize import single_threaded_blas
from verify.verdict import NotApplicable

from reports.result.certificate_document import study_certificate_document
from reports.result.study_result import (
    Computed, ControllerResult, PlantFamily, SimulationResult, SkippedController, StudyInfo, StudyResult, Timings,
    freeze,
)
from reports.result.synthesis_json import synthesis_json
from reports.result.verification_json import verification_report
from reports.study.builder import StudyValues, build_study
from reports.study.specs import Study
from reports.study.summary import study_summary
from .beside import share
from .derivation_cache import study_derivation
from .sample_time import sample_time_limits
from .simulate import SIMULATED, simulate_study
from .synth import StudySynthesis, free_controllers, progress_display, synthesize_study, with_simulation
from .verify import ControllerVerification, digital_search, observer_of, verification_tasks, with_robustness

__all__ = ["simulated_controllers", "run_study"]


def simulated_controllers(study: Study, values: StudyValues, reasons: Mapping[str, str] | None = None
                          ) -> tuple[tuple[Study, StudyValues] | None, list[dict]]:
    """The study and its values restricted to the controllers that can be simulated, and the skipped ones.

    Parameters
    ----------
    study : Study
    values : reports.study.builder.StudyValues
        The study's design values (:func:`reports.study.builder.build_study`).
    reasons : mapping of str to str, optional
        Why a controller with free gains has none (by name; a synthesis that
        failed); default "gains not given".

    Returns
    -------
    ((Study, StudyValues) or None, list of dict)
        ``None`` when no controller can be simulated; each skipped controller
        as ``{"name", "type", "reason"}``.
    """
    keep, skipped = [], []
    reasons = reasons or {}
    for spec, c in zip(study.controllers, values.controllers):
        free = c.value.free_gains()
        if free:
            skipped.append({"name": c.name, "type": c.type,
                            "reason": reasons.get(c.name, f"gains not given ({', '.join(free)})")})
        elif not isinstance(c.value, SIMULATED):
            skipped.append({"name": c.name, "type": c.type,
                            "reason": f"type {c.type!r} is not simulated (pid, smc, msmc, pidsmc are)"})
        else:
            keep.append((spec, c))
    if not keep:
        return None, skipped
    return (dataclasses.replace(study, controllers=tuple(s for s, _ in keep)),
            dataclasses.replace(values, controllers=tuple(c for _, c in keep))), skipped


def run_study(study: Study, *, progress: bool = False, lyapunov: bool = False, digital: str = "certify",
              max_sample_time: bool = False) -> StudyResult:
    """Run the whole flow of a loaded study once: build, synthesize, certify, simulate; nothing printed or written.

    The study's design values are built once and passed to every runner
    (the synthesis's filled controllers are those values with their gains
    filled in); the result carries everything the files and reports need.

    Parameters
    ----------
    study : Study
    progress : bool
        Show the synthesis's progress and a progress bar on stderr while simulating.
    lyapunov : bool
        Also search common quadratic Lyapunov functions (:func:`reports.run.verify.verify_study`).
    digital : {"certify", "falsify"}
        How the digital loop at the study's sample time is decided, for the
        synthesis's certifier and the verification alike
        (:func:`reports.run.verify.verify_study`): ``"certify"`` (default)
        falsifies it and proves it over the whole box; ``"falsify"`` skips the
        proof (``dobsmc study --no-digital-proof``), so no controller is then
        certified — its continuous-time loop at best
        (:attr:`reports.run.verify.Status.CONTINUOUS_ONLY`).
    max_sample_time : bool
        Also bracket every controller's digital loop in ``h``
        (:func:`reports.run.sample_time.sample_time_limits`: the largest
        certified and the smallest refuted sample time), carried in its
        verification row's ``digital.max_sample_time``; it implies
        ``digital="certify"`` (the search's probe at the study's ``h`` is the
        verdict table's proof).

    Returns
    -------
    StudyResult
        With :attr:`~reports.result.study_result.StudyResult.computed` (the certificates,
        trajectories, derivations and certificate document
        :func:`reports.output.study_files.write_study` writes); ``out`` None, no files.

    Raises
    ------
    StudyError
        Bad input (exit 2).

    Examples
    --------
    >>> from reports import load_study, run_study  # doctest: +SKIP
    >>> result = run_study(load_study("examples/paper-third-order.toml"))  # doctest: +SKIP
    >>> [(c.name, c.certified) for c in result.controllers]  # doctest: +SKIP
    [('PID', True), ('SMC', False), ('M-SMC', True), ('PID-SMC', True)]
    >>> [c.row["status"] for c in result.controllers]  # doctest: +SKIP
    ['certified', 'not_certified', 'certified', 'certified']
    """
    with single_threaded_blas():  # small matrices only: more BLAS threads would only contend with the worker
        return _run_study(study, progress=progress, lyapunov=lyapunov, digital=digital,
                          max_sample_time=max_sample_time)


def _run_study(study: Study, *, progress: bool, lyapunov: bool, digital: str, max_sample_time: bool) -> StudyResult:
    start = time.perf_counter()
    proof = digital_search(digital)
    values = build_study(study)
    observer = observer_of(values.dob)
    synthesis, failed = None, {}
    if free_controllers(values):
        if progress:
            with progress_display(f"synthesizing {study.name}") as say:
                synthesis = synthesize_study(study, values, progress=say, simulate=False, observer=observer,
                                             digital_proof=proof)
        else:
            synthesis = synthesize_study(study, values, simulate=False, observer=observer, digital_proof=proof)
        study, values, failed = _designed(synthesis, values)
    synthesized = time.perf_counter()
    if max_sample_time:  # the search takes the verdict table's whole-box proof at the study's h as its first probe
        digital = "certify"
    to_simulate, skipped = simulated_controllers(study, values, failed)

    verifications, expected = _verification_tasks(study, values, observer, synthesis, failed, lyapunov, digital)
    # the longest verification first (as long as the last run's), so that the processes sharing them end together
    order = sorted(range(len(verifications)), key=lambda i: -expected[i])
    tasks = (lambda: study_derivation(study, values),  # the report's equations: derived (or read) here, written later
             *(verifications[i] for i in order))

    def simulate():
        if to_simulate is None:
            return None, 0.0
        t = time.perf_counter()
        sim_study, sim_values = to_simulate
        return simulate_study(sim_study, values=sim_values, progress=progress), time.perf_counter() - t

    # the certificates shared with a second core; after a synthesis (its verdicts mostly reused) or without a
    # simulation, in sequence
    results, seconds, (simulation, t_simulate), worker = share(tasks, simulate,
                                                               fork=synthesis is None and to_simulate is not None)
    verified = dict(zip(order, results[1:]))
    derivation, verification = results[0], tuple(verified[i] for i in range(len(verifications)))
    t_derive, t_verify = seconds[0], sum(seconds[1:])
    limits = {}
    if max_sample_time:
        t = time.perf_counter()
        limits = sample_time_limits(study, verification, values=values, observer=observer)
        t_verify += time.perf_counter() - t
    if synthesis is not None:  # the synthesized controllers' ITAE from this simulation, not a second one
        synthesis = with_simulation(synthesis, simulation)
    certificate = study_certificate_document(study, verification)
    done = time.perf_counter()
    report = verification_report(study, verification, {k: v.json() for k, v in limits.items()} or None)
    controllers = tuple(ControllerResult(freeze(row)) for row in report["controllers"])
    return StudyResult(
        study=StudyInfo(study.name, study.source, freeze(study_summary(study, values))),
        family=PlantFamily.of(study.plant.family),
        controllers=controllers,
        notes=tuple(report["notes"]),
        simulation=None if simulation is None else SimulationResult.from_json(simulation.payload()).ranked(controllers),
        skipped=tuple(SkippedController(s["name"], s["type"], s["reason"]) for s in skipped),
        timings=Timings(t_verify, None if simulation is None else t_simulate, done - start,
                        None if synthesis is None else synthesized - start, derive=t_derive, run=done - start,
                        worker=worker),
        synthesis=None if synthesis is None else freeze(synthesis_json(synthesis)),
        computed=Computed(study, verification, simulation, synthesis, derivation, certificate),
    )


def _verification_tasks(study: Study, values: StudyValues, observer, synthesis: StudySynthesis | None,
                        failed: Mapping[str, str], lyapunov: bool, digital: str) -> tuple[list, list[float]]:
    """Every controller's verification as a call of its own, in the study's order, and the seconds each is expected
    to take (:attr:`reports.run.verify.VerificationTask.expected`); a synthesized one's is the synthesis's final
    verdict (not decided twice: the synthesis decides the digital loop as ``digital`` asks) unless more is asked
    (a Lyapunov search). Every loop to verify is validated here, before any call runs."""
    again = synthesis is None or lyapunov
    done = {} if again else {c.index: c.verification for c in synthesis.controllers if c.success}
    others = [i for i in range(len(study.controllers)) if i not in done]
    decided, expected = {}, {}
    if others:
        subset = _rebased(others, lambda: verification_tasks(
            dataclasses.replace(study, controllers=tuple(study.controllers[i] for i in others)),
            values=dataclasses.replace(values, controllers=tuple(values.controllers[i] for i in others)),
            observer=observer, lyapunov=lyapunov, digital=digital))
        decided = {i: functools.partial(_rebased, others, task) for i, task in zip(others, subset)}
        expected = {i: task.expected for i, task in zip(others, subset)}

    def verification(i: int) -> ControllerVerification:
        v = done[i] if i in done else decided[i]()
        if v.spec.name in failed:
            v = ControllerVerification.not_verified(v.spec, v.controller, NotApplicable(failed[v.spec.name]))
        return with_robustness(v)  # the synthesis's verdicts come without it

    n = len(study.controllers)
    return [functools.partial(verification, i) for i in range(n)], [expected.get(i, 0.0) for i in range(n)]


def _rebased(others: list[int], call):
    """``call()``, an error located in the subset of the study's controllers ``others`` located in the study."""
    try:
        return call()
    except DobsmcError as e:
        match = re.match(r"controller\[(\d+)\]", e.field)
        if match is None:
            raise
        raise e.rebase(match.group(0), f"controller[{others[int(match.group(1))]}]") from e


def _designed(synthesis: StudySynthesis, values: StudyValues) -> tuple[Study, StudyValues, dict[str, str]]:
    """The synthesized study for verification and simulation: every gain filled in where the solver succeeded.

    A controller whose synthesis failed keeps its free gains (no design to
    certify or simulate): its table as written and its value as built,
    ``values`` (the study's, with the free gains); the mapping names it with the reason.
    """
    failed = {c.name: f"synthesis failed: the solver did not converge (IPOPT: {c.synthesis.status}); "
                      "no design to certify or simulate" for c in synthesis.controllers if not c.success}
    if not failed:
        return synthesis.filled, synthesis.values, {}
    keep = {c.index for c in synthesis.controllers if not c.success}
    specs = tuple(synthesis.study.controllers[i] if i in keep else s for i, s in enumerate(synthesis.filled.controllers))
    controllers = tuple(values.controllers[i] if i in keep else v for i, v in enumerate(synthesis.values.controllers))
    return (dataclasses.replace(synthesis.filled, controllers=specs),
            dataclasses.replace(synthesis.values, controllers=controllers), failed)

