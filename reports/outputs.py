"""Output folders: one rule for every command that writes files.

Every command that writes (``dobsmc study``, ``simulate``, ``verify``) writes
into ``--out DIR`` or, without it, into :data:`DEFAULT_OUT` (``./dobsmc-out``,
relative to the current directory), and names the folder it wrote.

An :class:`OutputFolder` is opened *after* everything has been validated and
computed (bad input creates nothing). Opening it

1. creates the folder if needed;
2. removes the files the previous dobsmc run listed in the folder's manifest
   (:data:`MANIFEST`, ``.dobsmc-manifest.json``) — only those, and only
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
from contextlib import suppress
from pathlib import Path
from typing import Any, BinaryIO, Callable

__all__ = ["DEFAULT_OUT", "MANIFEST", "MANIFEST_FORMAT", "OutputFolder", "output_dir", "atomic_write",
           "read_manifest", "manifest_entries"]

#: The folder a command writes into without ``--out`` (relative to the current directory).
DEFAULT_OUT = Path("dobsmc-out")

#: Name of the manifest file inside an output folder.
MANIFEST = ".dobsmc-manifest.json"

#: The manifest's format tag; a manifest without it is not dobsmc's and lists nothing.
MANIFEST_FORMAT = "dobsmc-manifest/1"

#: A manifest larger than this is not dobsmc's (it lists a few file names) and is ignored.
MANIFEST_MAX_BYTES = 1 << 20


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


def _temp_name(path: Path, pid: int) -> Path:
    return path.with_name(f".{path.name}.tmp-{pid}")


def _fsync_dir(folder: Path) -> None:
    """Make a rename durable (best effort: not every platform can open a directory)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path: str | os.PathLike, write: Callable[[BinaryIO], Any], *,
                 before_replace: Callable[[], Any] | None = None) -> Path:
    """Write a file under a temporary name in its folder, fsync it and rename it into place.

    An exception in ``write`` (or any exception, including a signal turned into
    one, before the rename) removes the temporary file and leaves ``path`` as
    it was: the previous complete file, or none.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.
    write : callable
        ``write(fh)`` writes the whole content into the binary file object ``fh``.
    before_replace : callable, optional
        Called after the content is on disk and before the rename (the output
        folder adds the name to its manifest here).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OSError
        If the file cannot be written (the temporary file is removed).
    """
    path = Path(path)
    tmp = _temp_name(path, os.getpid())
    done = False
    try:
        with open(tmp, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        if before_replace is not None:
            before_replace()
        os.replace(tmp, path)
        done = True
    finally:
        if not done:
            with suppress(FileNotFoundError):
                tmp.unlink()
    _fsync_dir(path.parent)
    return path


def _plain_name(entry: object) -> str | None:
    """``entry`` if it is a plain file name (no folder part, not special), else None."""
    if not isinstance(entry, str) or not entry or entry in (".", "..", MANIFEST) or "\0" in entry:
        return None
    if "/" in entry or "\\" in entry or (os.altsep and os.altsep in entry) or os.sep in entry:
        return None
    if Path(entry).is_absolute() or Path(entry).name != entry or Path(entry).drive:
        return None
    return entry


def read_manifest(folder: str | os.PathLike) -> dict | None:
    """The manifest an earlier dobsmc run left in ``folder``, or None.

    A missing, oversized, unreadable or malformed manifest, or one without the
    format tag :data:`MANIFEST_FORMAT`, is None: it lists nothing.

    Parameters
    ----------
    folder : str or path-like

    Returns
    -------
    dict or None
    """
    path = Path(folder) / MANIFEST
    try:
        if not path.is_file() or path.stat().st_size > MANIFEST_MAX_BYTES:
            return None
        data = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.get("format") != MANIFEST_FORMAT:
        return None
    return data


def manifest_entries(manifest: dict | None) -> list[str]:
    """The plain file names a manifest lists; every other entry is ignored.

    Parameters
    ----------
    manifest : dict or None
        From :func:`read_manifest`.

    Returns
    -------
    list of str
    """
    files = manifest.get("files") if isinstance(manifest, dict) else None
    if not isinstance(files, list):
        return []
    names = []
    for entry in files:
        name = _plain_name(entry)
        if name is not None and name not in names:
            names.append(name)
    return names


def _version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover - Python < 3.8
        return "unknown"
    try:
        return version("dobsmc")
    except PackageNotFoundError:
        return "unknown"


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
                _remove_file(_temp_name(self.path / name, pid))
        if isinstance(pid, int) and not isinstance(pid, bool):
            _remove_file(_temp_name(self.path / MANIFEST, pid))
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
                "dobsmc_version": _version(), "pid": os.getpid(), "complete": bool(complete),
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
        if _plain_name(name) is None:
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
        tmp = _temp_name(target, os.getpid())
        done = False
        try:
            write(tmp)
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            self._record(name)
            os.replace(tmp, target)
            done = True
        finally:
            if not done:
                with suppress(FileNotFoundError):
                    tmp.unlink()
        _fsync_dir(self.path)
        return target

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
