"""Atomic files: written under a temporary name in their folder, fsynced, renamed into place.

If the writer raises (a full disk, a signal turned into an exception) the
temporary file (``.NAME.tmp-<pid>``) is removed and the previous complete
file — or none — stays.
"""

from __future__ import annotations

import os
from contextlib import suppress
from pathlib import Path
from typing import Any, BinaryIO, Callable

__all__ = ["temp_name", "atomic_write", "atomic_write_path"]


def temp_name(path: Path, pid: int) -> Path:
    """The temporary name process ``pid`` writes ``path`` under (``.NAME.tmp-<pid>``, same folder).

    Parameters
    ----------
    path : Path
    pid : int

    Returns
    -------
    Path
    """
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


def atomic_write_path(path: str | os.PathLike, write: Callable[[Path], Any], *,
                      before_replace: Callable[[], Any] | None = None) -> Path:
    """Write a file with a function that writes a whole file at a given path, then fsync and rename it.

    ``write(tmp)`` writes the complete content to the temporary path ``tmp``
    (in the same folder); it is then fsynced and renamed to ``path``. An
    exception before the rename removes ``tmp`` and leaves ``path`` as it was.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist.
    write : callable
        ``write(tmp)`` writes the file ``tmp``.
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
    def to_path(tmp: Path) -> None:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())

    return _install(Path(path), to_path, before_replace)


def _install(path: Path, fill: Callable[[Path], Any], before_replace: Callable[[], Any] | None) -> Path:
    """``fill(tmp)`` writes and fsyncs the temporary file; rename it to ``path``, or remove it on any exception."""
    tmp = temp_name(path, os.getpid())
    done = False
    try:
        fill(tmp)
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
    # the docstring repeats atomic_write_path's on purpose (each public function documents its own
    # arguments); the shared work is _install, the two differ in how ``write`` fills the file
    def to_path(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())

    return _install(Path(path), to_path, before_replace)
