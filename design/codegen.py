"""Generated C, compiled once and cached on disk: the folder, the compiler and the build.

Both compiled paths of :mod:`design` — gain synthesis' traced horizons
(:mod:`design.synthesis.compiled`) and the batch simulator's sample loop
(:mod:`design.simulation.compiled`) — generate C from CasADi functions traced
from :mod:`design.control.laws` and compile it here. :func:`build_library`
names the shared library after the SHA-256 of its source and flags (so a
changed loop can never load a stale library), compiles it once into
:func:`cache_folder` (written under a temporary name and renamed, so
concurrent processes never load half a file) and returns its path, or why it
could not be built: no C compiler (``$CC``, ``cc``, ``gcc``, ``clang``), or the
compiler failed.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["cache_folder", "compiler", "Library", "build_library", "library_path", "FLAGS"]

#: The compiler flags of every library (part of its name's digest).
FLAGS = ("-O2", "-ffp-contract=off", "-fPIC", "-shared")


def cache_folder() -> Path:
    """The folder of the compiled libraries: ``$DOBSMC_CACHE``, else ``$XDG_CACHE_HOME/dobsmc``, else
    ``~/.cache/dobsmc``."""
    if os.environ.get("DOBSMC_CACHE"):
        return Path(os.environ["DOBSMC_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dobsmc"


def compiler() -> str | None:
    """The C compiler used: ``$CC`` or the first of ``cc``, ``gcc``, ``clang`` on the path; None if none."""
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass(frozen=True, slots=True)
class Library:
    """A shared library built from generated C, or why not.

    Attributes
    ----------
    path : Path or None
        The library, or None when it could not be built.
    detail : str
        The library's path, or why it could not be built (one line).
    """

    path: Path | None
    detail: str


def library_path(name: str, digest: str) -> Path:
    """The cached library ``<name>-<digest>.so`` in :func:`cache_folder` (it may not exist yet)."""
    return cache_folder() / f"{name}-{digest}.so"


def build_library(source: str, name: str, *, digest: str | None = None) -> Library:
    """``source`` compiled into a cached shared library named ``<name>-<digest>.so`` (see the module docstring).

    Parameters
    ----------
    source : str
        The C source (self-contained; linked with ``-lm``).
    name : str
        A prefix for the library's name.
    digest : str, optional
        The name's digest; default the SHA-256 of ``source`` and :data:`FLAGS`. A caller that can
        name its library without generating the source (a digest of everything the source is
        generated from) finds a cached library with :func:`library_path` first.

    Returns
    -------
    Library
    """
    if digest is None:
        digest = hashlib.sha256((source + " ".join(FLAGS)).encode()).hexdigest()[:20]
    library = library_path(name, digest)
    folder = library.parent
    if library.exists():
        return Library(library, str(library))
    cc = compiler()
    if cc is None:
        return Library(None, "no C compiler found ($CC, cc, gcc, clang)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            c_file = Path(tmp) / f"{name}.c"
            c_file.write_text(source)
            out = Path(tmp) / library.name
            done = subprocess.run([cc, *FLAGS, str(c_file), "-o", str(out), "-lm"], capture_output=True,
                                  text=True, timeout=300)
            if done.returncode != 0:
                first = (done.stderr.strip().splitlines() or ["no message"])[0]
                return Library(None, f"the C compiler failed: {first}")
            os.replace(out, library)
    except (OSError, subprocess.SubprocessError) as e:
        return Library(None, f"compiling failed: {e}")
    return Library(library, str(library))
