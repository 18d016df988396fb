"""The result of a whole study, as a value: :class:`StudyResult` and its JSON form ``results.json``.

:func:`reports.run.study.run_study` computes a :class:`StudyResult` (nothing
printed, nothing written); :func:`reports.output.study_files.write_study` writes its
files; the command line prints it; the report renderers read it. Its JSON
form (:meth:`StudyResult.to_json`) is ``results.json``, tagged
``"format": "dobsmc-results/1"`` (:data:`RESULTS_FORMAT`) and described by
the JSON Schema shipped in the package (:func:`results_schema`,
``reports/schemas/results-1.schema.json``).

In ``results.json`` exact rationals are strings (``"96/5"``), measured
metrics are floats, a metric that does not exist (never settled, no DOB) is
``null``, booleans are JSON booleans.

:meth:`StudyResult.from_json` reads the JSON form back:
``StudyResult.from_json(r.to_json()) == r``. The in-memory values behind a
fresh result — the :class:`~reports.study.specs.Study`, verify's
``ControllerVerification`` per controller (with the certificates) and the
:class:`~reports.run.simulate.StudySimulation` (with the trajectories) — are
in :attr:`StudyResult.computed`, which is not serialized (``certificate.json``
and ``trajectories.npz`` hold them), not compared, and None after
:meth:`~StudyResult.from_json`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from fractions import Fraction
from importlib import resources
from typing import Any, Mapping

from design.plant.interval_plant import IntervalPlant

from reports.study.errors import StudyError
from .json_values import exact_strings, fractions, freeze, thaw
from .simulation_result import RunMetrics, SimulationResult, SkippedController, WorstCase

__all__ = ["RESULTS_FORMAT", "RESULTS_SCHEMA", "REPORTS_NOTE", "StudyResult", "StudyInfo", "PlantFamily",
           "VertexPlantResult", "ControllerResult", "SimulationResult", "RunMetrics", "WorstCase",
           "SkippedController", "Timings", "Computed", "results_schema"]

#: The format tag of ``results.json``.
RESULTS_FORMAT = "dobsmc-results/1"

#: The JSON Schema of :data:`RESULTS_FORMAT`, a resource of the ``reports`` package.
RESULTS_SCHEMA = "schemas/results-1.schema.json"

#: What ``results.json`` says of the HTML and PDF reports until they are rendered.
REPORTS_NOTE = "HTML and PDF rendering are not built yet"


@dataclass(frozen=True, slots=True)
class StudyInfo:
    """Which study was run: its name, where it came from, and its summary.

    Attributes
    ----------
    name : str
    source : str
        The study file's path as given, or ``"<string>"``.
    summary : mapping
        :func:`reports.study.summary.study_summary` (frozen JSON data): every
        setting of the study, enough to identify and re-create it.
    """

    name: str
    source: str
    summary: Mapping[str, Any]

    def to_json(self) -> dict:
        """The JSON data (the summary, which holds ``name`` and ``source``)."""
        return thaw(self.summary)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "StudyInfo":
        """Read :meth:`to_json`'s data.

        Parameters
        ----------
        data : mapping
        """
        return cls(data["name"], data["source"], freeze(data))


@dataclass(frozen=True, slots=True)
class VertexPlantResult:
    """One Kharitonov vertex plant, exact (coefficients in descending powers of s).

    Attributes
    ----------
    label : str
        ``"N:K1=K3/D:K2"``.
    num, den : tuple of Fraction
    """

    label: str
    num: tuple[Fraction, ...]
    den: tuple[Fraction, ...]


@dataclass(frozen=True, slots=True)
class PlantFamily:
    """The interval plant family, exact: bounds, Kharitonov polynomials and vertex plants.

    Coefficients are in descending powers of s; JSON holds them as exact
    strings.

    Attributes
    ----------
    num_bounds, den_bounds : tuple of (Fraction, Fraction)
        ``[lower, upper]`` per coefficient.
    kharitonov_num, kharitonov_den : tuple of (str, tuple of Fraction)
        ``("K1", coefficients)`` … ``("K4", …)``.
    vertices : tuple of VertexPlantResult
        The distinct vertex plants.
    """

    num_bounds: tuple[tuple[Fraction, Fraction], ...]
    den_bounds: tuple[tuple[Fraction, Fraction], ...]
    kharitonov_num: tuple[tuple[str, tuple[Fraction, ...]], ...]
    kharitonov_den: tuple[tuple[str, tuple[Fraction, ...]], ...]
    vertices: tuple[VertexPlantResult, ...]

    @classmethod
    def of(cls, plant: IntervalPlant) -> "PlantFamily":
        """The family of an interval plant.

        Parameters
        ----------
        plant : design.plant.interval_plant.IntervalPlant
        """
        bounds = lambda poly: tuple((Fraction(a), Fraction(b)) for a, b in zip(poly.lower, poly.upper))
        kh = lambda poly: tuple((name, fractions(p.coeffs)) for name, p in poly.kharitonov().items())
        return cls(bounds(plant.num), bounds(plant.den), kh(plant.num), kh(plant.den),
                   tuple(VertexPlantResult(v.label, fractions(v.tf.num.coeffs), fractions(v.tf.den.coeffs))
                         for v in plant.vertices()))

    def to_json(self) -> dict:
        """The JSON data (exact strings)."""
        return {
            "num_bounds": [exact_strings(b) for b in self.num_bounds],
            "den_bounds": [exact_strings(b) for b in self.den_bounds],
            "kharitonov": {"num": {k: exact_strings(c) for k, c in self.kharitonov_num},
                           "den": {k: exact_strings(c) for k, c in self.kharitonov_den}},
            "vertices": [{"label": v.label, "num": exact_strings(v.num), "den": exact_strings(v.den)} for v in self.vertices],
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "PlantFamily":
        """Read :meth:`to_json`'s data.

        Parameters
        ----------
        data : mapping
        """
        pairs = lambda rows: tuple((Fraction(a), Fraction(b)) for a, b in rows)
        kh = lambda table: tuple((k, fractions(c)) for k, c in table.items())
        return cls(pairs(data["num_bounds"]), pairs(data["den_bounds"]), kh(data["kharitonov"]["num"]),
                   kh(data["kharitonov"]["den"]),
                   tuple(VertexPlantResult(v["label"], fractions(v["num"]), fractions(v["den"]))
                         for v in data["vertices"]))


@dataclass(frozen=True, slots=True)
class ControllerResult:
    """The verification of one controller, as ``dobsmc verify --json`` reports it.

    Attributes
    ----------
    row : mapping
        The controller's object of ``verify --json``
        (:func:`reports.result.verification_json.verify_json`; frozen JSON data). The
        properties read it.
    """

    row: Mapping[str, Any]

    name = property(lambda self: self.row["name"], doc="The controller's name.")
    type = property(lambda self: self.row["type"], doc="Its type (pid, smc, msmc, pidsmc, tf).")
    certified = property(lambda self: self.row["certified"],
                         doc="True iff both loops are proven (the continuous-time loop and the digital loop at h).")
    verdict = property(lambda self: self.row["verdict"], doc="certified, counterexample or not_certified.")

    @property
    def status(self) -> str:
        """``certified``, ``counterexample``, ``continuous_only`` or ``not_certified``
        (:class:`reports.run.verify.Status`; a row written before the field existed: from its verdict)."""
        status = self.row.get("status")
        if status is not None:
            return status
        continuous = (self.row.get("continuous") or {}).get("certified", self.verdict == "certified")
        digital = (self.row.get("digital") or {}).get("verdict")
        if self.verdict == "counterexample" or digital == "counterexample":
            return "counterexample"
        if not continuous:
            return "not_certified"
        return "certified" if digital == "certified" else "continuous_only"

    @property
    def status_text(self) -> str:
        """The status in words (``status_text``; the status with underscores as spaces for an older row)."""
        return self.row.get("status_text") or self.status.replace("_", " ")
    method = property(lambda self: self.row["method"], doc="The method that decided it (None: not verified).")
    scope = property(lambda self: self.row["scope"], doc="What a certified verdict covers.")
    reason = property(lambda self: self.row["reason"], doc="Why: the verdict's reason.")
    counterexample = property(lambda self: self.row["counterexample"],
                              doc="A plant of the box with an unstable closed loop, or None.")
    lyapunov = property(lambda self: self.row.get("lyapunov"), doc="The Lyapunov search's verdict, or None.")
    reaching = property(lambda self: self.row.get("reaching"), doc="The reaching condition's numbers, or None.")


@dataclass(frozen=True, slots=True)
class Timings:
    """Wall-clock seconds per stage of the study.

    Attributes
    ----------
    verify : float
    simulate : float or None
        None when nothing was simulated.
    total : float
        The whole run: :func:`reports.run.study.run_study` and, once written,
        :func:`reports.output.study_files.write_study` too (every file and both
        reports), from the command's start when the caller gives it (``dobsmc
        study``: from before the study file is read).
    synthesize : float or None
        None when nothing was synthesized.
    derive : float or None
        The derivation rendered as equations (or read from the cache).
    run : float or None
        :func:`reports.run.study.run_study` alone (``total`` before writing).
    write : float or None
        :func:`reports.output.study_files.write_study`: every file, the reports
        included (None before writing).
    render_html, render_pdf : float or None
        Drawing and writing ``report.html`` (with ``derivation.json``) and
        ``report.pdf``, parts of ``write``.
    imports : float or None
        Before ``total``: from the process's start to the command's (the
        interpreter and the imports), when the platform tells the process's
        start (Linux); None otherwise or outside the command line.
    worker : float or None
        When ``verify`` and ``derive`` were shared between a second process
        and this one (:func:`reports.run.beside.share`: the second starts on
        them at once, this one joins once ``simulate`` is done): that
        process's wall time, which overlaps ``simulate``; None when every
        stage ran in sequence. ``verify`` and ``derive`` are then the sums of
        their calls' wall times, wherever each ran.
    """

    verify: float
    simulate: float | None
    total: float
    synthesize: float | None = None
    derive: float | None = None
    run: float | None = None
    write: float | None = None
    render_html: float | None = None
    render_pdf: float | None = None
    imports: float | None = None
    worker: float | None = None

    def to_json(self) -> dict:
        """``results.json``'s ``timings``: every stage, None when it did not run."""
        return {k: getattr(self, k) for k in TIMING_STAGES}


#: ``results.json``'s keys that writing fills in, the last of :meth:`StudyResult.to_json` (its other keys come first).
_WRITTEN_KEYS = ("timings", "reports", "out", "files")

#: The stages of :class:`Timings`, in ``results.json``'s order.
TIMING_STAGES = ("synthesize", "verify", "simulate", "derive", "run", "render_html", "render_pdf", "write", "imports",
                 "total", "worker")


@dataclass(frozen=True, slots=True)
class Computed:
    """The in-memory values behind a fresh :class:`StudyResult` (not serialized).

    Attributes
    ----------
    study : reports.study.Study
    verification : tuple of reports.run.verify.ControllerVerification
        With the certificates (``certificate.json``).
    simulation : reports.run.simulate.StudySimulation or None
        With the trajectories (``trajectories.npz``).
    synthesis : reports.run.synth.StudySynthesis or None
        The synthesis of the gains the study left out (None: every gain given).
    derivation : reports.run.derivation.Derivation or None
        The study's symbolic derivations (the report's equations and
        ``derivation.json``); None: not derived.
    certificate : mapping or None
        The ``certificate.json`` document of :attr:`verification`
        (:func:`reports.result.certificate_document.study_certificate_document`);
        None: not made.
    """

    study: Any
    verification: tuple
    simulation: Any
    synthesis: Any = None
    derivation: Any = None
    certificate: Mapping[str, Any] | None = None


@dataclass(frozen=True, slots=True)
class StudyResult:
    """The result of a whole study (see the module docstring).

    Attributes
    ----------
    study : StudyInfo
    family : PlantFamily
    controllers : tuple of ControllerResult
        The verification of every controller, in the study's order.
    notes : tuple of str
        Notes on the verification (the DC motor's conservative box).
    simulation : SimulationResult or None
        None when no controller could be simulated.
    skipped : tuple of SkippedController
        The controllers not simulated.
    timings : Timings
    out : str or None
        The folder the files were written into (None: not written yet).
    files : tuple of str
        The paths written (``results.json`` last).
    synthesis : mapping or None
        The synthesis of the gains the study left out, as JSON data
        (:func:`reports.result.synthesis_json.synthesis_json`: per controller
        the gains, costs per scenario, rounds, solver, verdict); None when
        every gain was given. :attr:`study` and :attr:`controllers` are then
        of the synthesized study.
    computed : Computed or None
        The values behind a fresh result; not serialized, not compared.
    """

    study: StudyInfo
    family: PlantFamily
    controllers: tuple[ControllerResult, ...]
    notes: tuple[str, ...]
    simulation: SimulationResult | None
    skipped: tuple[SkippedController, ...]
    timings: Timings
    out: str | None = None
    files: tuple[str, ...] = ()
    synthesis: Mapping[str, Any] | None = None
    computed: Computed | None = field(default=None, compare=False, repr=False)

    @property
    def certified(self) -> bool:
        """True iff every controller is certified (and every synthesis succeeded)."""
        synthesized = self.synthesis is None or self.synthesis["certified"]
        return synthesized and all(c.certified for c in self.controllers)

    def to_json(self) -> dict:
        """The ``results.json`` data (JSON-ready: no NaN, exact values as strings).

        Returns
        -------
        dict
        """
        return {**self._computed_json(), **self._written_json()}

    def _computed_json(self) -> dict:
        """:meth:`to_json`'s keys that the run decides, in order."""
        return {
            "format": RESULTS_FORMAT,
            "study": self.study.to_json(),
            "family": self.family.to_json(),
            "verification": {"controllers": [thaw(c.row) for c in self.controllers], "notes": list(self.notes)},
            "simulation": None if self.simulation is None else self.simulation.to_json(self.skipped),
            "skipped": [s.to_json() for s in self.skipped],
            "synthesis": None if self.synthesis is None else thaw(self.synthesis),
        }

    def _written_json(self) -> dict:
        """:meth:`to_json`'s keys that writing fills in (:data:`_WRITTEN_KEYS`), in order, after the others."""
        return {"timings": self.timings.to_json(), "reports": {"html": None, "pdf": None, "note": REPORTS_NOTE},
                "out": self.out, "files": list(self.files)}

    def to_text(self, *, head: str | None = None) -> str:
        """``results.json``'s text: :meth:`to_json` as indented JSON with a final newline.

        Parameters
        ----------
        head : str, optional
            :meth:`head_text` of a result that differs from this one only in
            what writing adds (timings, ``out``, ``files``), encoded ahead —
            :func:`reports.output.study_files.write_study` encodes it while the
            PDF is typeset; the text is the same.

        Raises
        ------
        ValueError
            If a value is not finite (never for a result built by
            :func:`reports.run.study.run_study`).
        """
        if head is None:
            return json.dumps(self.to_json(), indent=1, allow_nan=False) + "\n"
        tail = json.dumps(self._written_json(), indent=1, allow_nan=False)
        return head[:-2] + ",\n" + tail[2:] + "\n"  # the two objects' entries as one object's

    def head_text(self, data: dict | None = None) -> str:
        """The indented JSON of :meth:`to_json` but for the keys writing changes (for :meth:`to_text`'s ``head``).

        Parameters
        ----------
        data : dict, optional
            :meth:`to_json` of this result, when the caller has it.
        """
        head = self._computed_json() if data is None else {k: v for k, v in data.items() if k not in _WRITTEN_KEYS}
        return json.dumps(head, indent=1, allow_nan=False)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "StudyResult":
        """Read ``results.json``'s data (:meth:`to_json`); ``computed`` is None.

        Parameters
        ----------
        data : mapping
            Parsed JSON; validate it against :func:`results_schema` first
            when it comes from outside.

        Raises
        ------
        StudyError
            Naming ``format`` when the format tag is not :data:`RESULTS_FORMAT`.
        """
        if data.get("format") != RESULTS_FORMAT:
            raise StudyError("format", f"{data.get('format')!r} is not a results file's tag; expected {RESULTS_FORMAT!r}")
        sim, t, ver = data["simulation"], data["timings"], data["verification"]
        return cls(StudyInfo.from_json(data["study"]), PlantFamily.from_json(data["family"]),
                   tuple(ControllerResult(freeze(r)) for r in ver["controllers"]), tuple(ver["notes"]),
                   None if sim is None else SimulationResult.from_json(sim),
                   tuple(SkippedController(s["name"], s["type"], s["reason"]) for s in data["skipped"]),
                   Timings(**{k: t.get(k) for k in TIMING_STAGES}), data["out"],
                   tuple(data["files"]), None if data.get("synthesis") is None else freeze(data["synthesis"]))


def results_schema() -> dict:
    """The JSON Schema (draft 2020-12) of ``results.json``, as shipped in the package.

    Returns
    -------
    dict
    """
    return json.loads(resources.files("reports").joinpath(RESULTS_SCHEMA).read_text(encoding="utf-8"))
