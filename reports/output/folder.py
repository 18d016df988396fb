"""Output folders: one rule for every command that writes files.

Every command that writes (``dobsmc study``, ``simulate``, ``verify``) writes
into ``--out DIR`` or, without it, into :data:`DEFAULT_OUT` (``./dobsmc-out``,
relative to the current directory), and names the folder it wrote.

An :class:`OutputFolder` is opened *after* everything has been validated and
computed (bad input creates nothing). Opening it

1. creates the folder if needed;
2. removes the files the previous dobsmc run listed in the folder's manifest
   (:data:`~reports.output.manifest.MANIFEST`, ``.dobsmc-manifest.json``) — only those, and only
   entries that are plain file names: an entry with a path separator, ``..``,
   an absolute path or anything else is ignored, so nothing outside the folder
   and nothing dobsmc did not write is ever removed — together with the
   temporary files an interrupted earlier run may have left;
3. writes a new manifest (``"complete": false``, no files yet).

Each file is then written to a temporary name in the same folder
(``.NAME.tmp-<pid>``), flushed and fsynced, added to the manifest, and
``os.replace``-d into place; if the writer raises (a full disk, a signal
turned into an exception) the temporary file is removed and the previous
complete file — or none — stays. Leaving the ``with`` block without an
exception marks the manifest ``"complete": true``. At every moment each file
dobsmc wrote into the folder is listed in the manifest, and each file in the
folder is complete.

Examples
--------
>>> import tempfile, pathlib
>>> with tempfile.TemporaryDirectory() as tmp:
...     with OutputFolder(pathlib.Path(tmp) / "out", command="doc", study="example") as folder:
...         _ = folder.write_json("numbers.json", {"x": 1})
...     sorted(p.name for p in (pathlib.Path(tmp) / "out").iterdir())
['.dobsmc-manifest.json', 'numbers.json']
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any, BinaryIO, Callable

from .atomic import atomic_write, atomic_write_path, temp_name
from .manifest import MANIFEST, MANIFEST_FORMAT, dobsmc_version, manifest_entries, plain_name, read_manifest

__all__ = ["DEFAULT_OUT", "OutputFolder", "output_dir"]

#: The folder a command writes into without ``--out`` (relative to the current directory).
DEFAULT_OUT = Path("dobsmc-out")


def output_dir(out: str | os.PathLike | None) -> Path:
    """The folder a command writes into: ``out``, or :data:`DEFAULT_OUT` when None.

    Parameters
    ----------
    out : str, path-like or None
        The ``--out`` option.

    Returns
    -------
    Path
    """
    return DEFAULT_OUT if out is None else Path(out)


def _remove_file(path: Path) -> None:
    """Remove a regular file or a symbolic link (never a folder, never a link's target)."""
    try:
        if path.is_dir() and not path.is_symlink():
            return
        path.unlink()
    except FileNotFoundError:
        pass


class OutputFolder:
    """The output folder of one run, as a context manager (see the module docstring).

    Like an open file it is a resource with state — the names written so far —
    not a value; every method writes a file and records it in the manifest.

    Parameters
    ----------
    path : str or path-like
        The folder (created with its parents when the ``with`` block opens).
    command : str
        The command writing (``"study"``, ``"simulate"``, ``"verify"``),
        recorded in the manifest.
    study : str
        The study's name, recorded in the manifest.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     with OutputFolder(pathlib.Path(tmp), command="doc", study="one") as folder:
    ...         _ = folder.write_text("a.txt", "first")
    ...     with OutputFolder(pathlib.Path(tmp), command="doc", study="two") as folder:
    ...         _ = folder.write_text("b.txt", "second")
    ...     sorted(p.name for p in pathlib.Path(tmp).iterdir())
    ['.dobsmc-manifest.json', 'b.txt']
    """

    __slots__ = ("path", "command", "study", "_names", "_open")

    def __init__(self, path: str | os.PathLike, *, command: str, study: str) -> None:
        self.path = Path(path)
        self.command = str(command)
        self.study = str(study)
        self._names: list[str] = []
        self._open = False

    # ----------------------------------------------------------------- lifecycle

    def __enter__(self) -> "OutputFolder":
        self.path.mkdir(parents=True, exist_ok=True)
        previous = read_manifest(self.path)
        pid = previous.get("pid") if previous is not None else None
        for name in manifest_entries(previous):
            _remove_file(self.path / name)
            if isinstance(pid, int) and not isinstance(pid, bool):
                _remove_file(temp_name(self.path / name, pid))
        if isinstance(pid, int) and not isinstance(pid, bool):
            _remove_file(temp_name(self.path / MANIFEST, pid))
        self._names = []
        self._open = True
        self._write_manifest(complete=False)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self._open = False
        if exc_type is None:
            self._write_manifest(complete=True)

    @property
    def files(self) -> tuple[Path, ...]:
        """The paths written so far, in order."""
        return tuple(self.path / name for name in self._names)

    @property
    def names(self) -> tuple[str, ...]:
        """The file names written so far, in order."""
        return tuple(self._names)

    def manifest(self, *, complete: bool) -> dict:
        """The manifest of this run.

        Parameters
        ----------
        complete : bool
            Whether every file of the run has been written.

        Returns
        -------
        dict
        """
        return {"format": MANIFEST_FORMAT, "command": self.command, "study": self.study,
                "dobsmc_version": dobsmc_version(), "pid": os.getpid(), "complete": bool(complete),
                "files": list(self._names)}

    def _write_manifest(self, *, complete: bool) -> None:
        text = json.dumps(self.manifest(complete=complete), indent=1) + "\n"
        atomic_write(self.path / MANIFEST, lambda fh: fh.write(text.encode("utf-8")))

    def _record(self, name: str) -> None:
        if name not in self._names:
            self._names.append(name)
            self._write_manifest(complete=False)

    def _target(self, name: str) -> Path:
        if not self._open:
            raise RuntimeError("OutputFolder: write inside its `with` block")
        if plain_name(name) is None:
            raise ValueError(f"name: {name!r} is not a plain file name; output files live in the folder itself")
        return self.path / name

    # ----------------------------------------------------------------- writers

    def write_with(self, name: str, write: Callable[[BinaryIO], Any]) -> Path:
        """Write ``name`` atomically with ``write(fh)`` on a binary file object.

        Parameters
        ----------
        name : str
            A plain file name inside the folder.
        write : callable
            Writes the whole content into ``fh``.

        Returns
        -------
        Path
        """
        target = self._target(name)
        return atomic_write(target, write, before_replace=lambda: self._record(name))

    def write_path(self, name: str, write: Callable[[Path], Any]) -> Path:
        """Write ``name`` atomically with a function that writes a whole file at a given path.

        ``write(tmp)`` writes the complete content to the temporary path
        ``tmp`` (in the same folder); it is then fsynced and renamed to
        ``name``. For writers that take a path, not a file object.

        Parameters
        ----------
        name : str
            A plain file name inside the folder.
        write : callable
            ``write(tmp)`` writes the file ``tmp``.

        Returns
        -------
        Path
        """
        target = self._target(name)
        return atomic_write_path(target, write, before_replace=lambda: self._record(name))

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write ``data`` to ``name`` atomically.

        Parameters
        ----------
        name : str
        data : bytes

        Returns
        -------
        Path
        """
        return self.write_with(name, lambda fh: fh.write(data))

    def write_text(self, name: str, text: str) -> Path:
        """Write ``text`` (UTF-8) to ``name`` atomically.

        Parameters
        ----------
        name : str
        text : str

        Returns
        -------
        Path
        """
        return self.write_bytes(name, text.encode("utf-8"))

    def write_json(self, name: str, data: Any, *, indent: int = 1) -> Path:
        """Write ``data`` as JSON (no NaN or infinity; a final newline) to ``name`` atomically.

        Parameters
        ----------
        name : str
        data : object
            JSON-serializable.
        indent : int
            Indentation of the JSON text.

        Returns
        -------
        Path
        """
        return self.write_text(name, json.dumps(data, indent=indent, allow_nan=False) + "\n")

    def write_csv(self, name: str, write: Callable[[io.TextIOBase], Any]) -> Path:
        """Write a CSV (or any text) file atomically with ``write(text_fh)``.

        Parameters
        ----------
        name : str
        write : callable
            Writes the whole content into the text file object (UTF-8,
            ``newline=""`` as the :mod:`csv` module wants).

        Returns
        -------
        Path
        """
        def binary(fh: BinaryIO) -> None:
            text = io.TextIOWrapper(fh, encoding="utf-8", newline="")
            try:
                write(text)
                text.flush()
            finally:
                text.detach()
        return self.write_with(name, binary)

    def save_npz(self, name: str, **arrays: Any) -> Path:
        """Write the keyword ``arrays`` as a compressed ``.npz`` (``numpy.savez_compressed``) atomically.

        Parameters
        ----------
        name : str

        Returns
        -------
        Path
        """
        import numpy as np

        return self.write_with(name, lambda fh: np.savez_compressed(fh, **arrays))