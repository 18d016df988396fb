"""The study result as a value and its JSON forms.

- :mod:`~reports.result.study_result` — :class:`StudyResult`, ``results.json`` and its shipped JSON Schema;
- :mod:`~reports.result.simulation_result` — the simulation's metrics, worst cases and skipped controllers in it;
- :mod:`~reports.result.json_values` — frozen JSON values and exact strings;
- :mod:`~reports.result.verification_json` — ``verify --json`` and the controller rows of ``results.json``;
- :mod:`~reports.result.certificate_document` — the ``certificate.json`` document of a study;
- :mod:`~reports.result.synthesis_json` — ``synthesis.json`` and the synthesis part of ``results.json``;
- :mod:`~reports.result.synthesis_phrases` — the gains, bounds and round verdicts as the text and the report
  both print them.

:mod:`~reports.result.verification_json` and :mod:`~reports.result.certificate_document` need verify and
are imported on first use. May import: :mod:`design`, :mod:`verify`, :mod:`reports.study` and
the runners' result values (:mod:`reports.run`); never rendering, output folders or the command line.
"""

from .study_result import RESULTS_FORMAT, RESULTS_SCHEMA, StudyResult, results_schema

__all__ = ["RESULTS_FORMAT", "RESULTS_SCHEMA", "StudyResult", "results_schema"]
