"""Output folders and the files written into them.

- :mod:`~reports.output.atomic` — one file, written atomically;
- :mod:`~reports.output.manifest` — the manifest naming the files of the last run in a folder;
- :mod:`~reports.output.folder` — :class:`OutputFolder`, the one rule for every command that writes;
- :mod:`~reports.output.study_files` — a study's result files (trajectories, metrics,
  ``certificate.json``, ``results.json``); imported on first use.
"""

from .atomic import atomic_write, atomic_write_path
from .folder import DEFAULT_OUT, OutputFolder, output_dir
from .manifest import MANIFEST, MANIFEST_FORMAT, manifest_entries, read_manifest

__all__ = ["DEFAULT_OUT", "MANIFEST", "MANIFEST_FORMAT", "OutputFolder", "output_dir", "atomic_write",
           "atomic_write_path", "read_manifest", "manifest_entries"]
