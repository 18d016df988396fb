"""The HTML report: one self-contained file (inline CSS, inline SVG figures, MathML equations; no network).

:func:`render_html` renders a :class:`~reports.render.content.ReportContent`
through the package template ``templates/report.html.j2`` (jinja2,
autoescaped); :func:`html_from_folder` renders it from a study's saved files
(``results.json``, ``certificate.json``, ``trajectories.npz``,
``derivation.json``) without re-running anything. Rendering only: every
number comes from the content model.

Element ids a reader or test can rely on: each section has the id of
:data:`reports.render.content.SECTIONS`; each figure's ``<svg>`` has the
figure's id (``fig-responses-<disturbance>``, ``fig-overlay-<disturbance>``,
``fig-dob-frequency``, ``fig-value-set-<controller>``, ``fig-diagram-<structure>``) inside a
``<figure id="<figure id>-figure">``; tables ``verdict-table``,
``bounds-table``, ``kharitonov-table``, ``vertex-table``,
``paper-plants-table``, ``certificate-table``, ``differences-table``,
``metrics-table``, ``legend-table``.
"""

from __future__ import annotations

import json
from pathlib import Path

import jinja2

from reports.result.study_result import StudyResult
from .content import ReportContent, _slug, equations_from_json, read_trajectories, report_content
from .figures import figure_svgs as draw_figures

__all__ = ["render_html", "html_from_folder", "TEMPLATE"]

#: The template, a resource of the ``reports.render`` package.
TEMPLATE = "report.html.j2"


class _BytecodeCache(jinja2.FileSystemBytecodeCache):
    """jinja2's compiled templates kept in the cache folder (``jinja2/``; compiling the report's template takes
    about 0.2 s a process); jinja2 checks each entry against the template's source. A folder that cannot be
    read or written only costs the compile."""

    def load_bytecode(self, bucket) -> None:
        try:
            super().load_bytecode(bucket)
        except (OSError, ValueError, EOFError):
            bucket.reset()

    def dump_bytecode(self, bucket) -> None:
        try:
            Path(self.directory).mkdir(parents=True, exist_ok=True)
            super().dump_bytecode(bucket)
        except OSError:
            pass


def _environment() -> jinja2.Environment:
    from design.codegen import cache_folder

    env = jinja2.Environment(loader=jinja2.PackageLoader("reports.render", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True,
                             bytecode_cache=_BytecodeCache(str(cache_folder() / "jinja2")))
    env.globals.update(zip=zip, slug=_slug)
    return env


def figure_svgs(content: ReportContent) -> dict[str, str]:
    """Every figure of the content as an ``<svg>`` string, keyed by figure id.

    The same drawings as :func:`reports.render.figures.figure_svgs`.

    Parameters
    ----------
    content : ReportContent
    """
    return draw_figures(content)


def render_html(content: ReportContent, svgs: dict[str, str] | None = None) -> str:
    """The report as one self-contained HTML document.

    Parameters
    ----------
    content : ReportContent
        From :func:`reports.render.content.report_content`.
    svgs : dict of str to str or None
        The figures (:func:`figure_svgs`); None draws them.

    Returns
    -------
    str
    """
    svgs = figure_svgs(content) if svgs is None else svgs
    reference = dict(content.settings).get("reference r", "")
    return _environment().get_template(TEMPLATE).render(
        c=content, svgs=svgs, reference=reference)


def html_from_folder(folder: str | Path) -> str:
    """The HTML report from a study's saved files only (nothing is re-run).

    Parameters
    ----------
    folder : str or Path
        Holds ``results.json`` and, when present, ``certificate.json``,
        ``trajectories.npz`` and ``derivation.json`` (each missing one leaves
        its sections out).

    Returns
    -------
    str
    """
    folder = Path(folder)
    result = StudyResult.from_json(json.loads((folder / "results.json").read_text(encoding="utf-8")))
    cert_path, traj_path, eq_path = folder / "certificate.json", folder / "trajectories.npz", folder / "derivation.json"
    certificate = json.loads(cert_path.read_text(encoding="utf-8")) if cert_path.exists() else None
    trajectories = read_trajectories(traj_path) if traj_path.exists() else None
    equations = equations_from_json(json.loads(eq_path.read_text(encoding="utf-8"))) if eq_path.exists() else ()
    return render_html(report_content(result, trajectories=trajectories, certificate=certificate, equations=equations))
