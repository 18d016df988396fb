"""Rendering: the study's results as text, LaTeX, JSON (and, next, HTML and PDF).

Renderers only render: each takes values computed elsewhere and returns
text. :mod:`.derivation` renders the symbolic derivations of
:mod:`reports.run.derive` (:class:`~.derivation.Section` of
:class:`~.derivation.Entry`) as text, LaTeX or JSON.
"""

from .derivation import Entry, Section, render_json, render_latex, render_text, to_latex, to_text

__all__ = ["Entry", "Section", "render_json", "render_latex", "render_text", "to_latex", "to_text"]
