"""Rendering: the study's results as text, LaTeX, JSON (and, next, HTML and PDF).

Renderers only render: each takes values computed elsewhere and returns
text. :mod:`.derivation` renders the symbolic derivations of
:mod:`reports.run.derive` (:class:`~.derivation.Section` of
:class:`~.derivation.Entry`) as text, LaTeX or JSON.
"""

__all__ = ["Entry", "Section", "render_json", "render_latex", "render_text", "to_latex", "to_text"]


def __getattr__(name: str):
    """The derivation's renderers, imported on first use: they need sympy, which the HTML and PDF reports of a
    cached derivation do not."""
    if name in __all__:
        from . import derivation

        return getattr(derivation, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
