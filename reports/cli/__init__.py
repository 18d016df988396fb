"""The ``dobsmc`` command line: parse, call a runner, print.

- :mod:`~reports.cli.app` — the typer app, one command per step of the flow;
- :mod:`~reports.cli.entry` — :func:`main` (signals, usage errors) and :func:`console`, the console script's entry point;
- :mod:`~reports.cli.commands` — each command's glue: run, write the output folder, the text or JSON to print;
- :mod:`~reports.cli.text` — the plain-text forms of a study's summary, verification and simulation;
- :mod:`~reports.cli.exit_codes` — the exit codes, defined once.
"""

from .app import app
from .entry import Interrupted, console, main

__all__ = ["app", "main", "console", "Interrupted"]
