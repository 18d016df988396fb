"""One JSON file per key in the cache folder: what the proof hints, the derivation's equations and the
synthesis' characteristic polynomials share.

Files live in :func:`design.codegen.cache_folder` (``$DOBSMC_CACHE``,
else ``~/.cache/dobsmc``) under ``KIND/KEY.json``. A cache never fails a
run: :func:`read_cached` gives None for a missing, unreadable or foreign file
(another ``format``), and :func:`write_cached` writes atomically (a
temporary file renamed into place) and gives up silently when the folder
cannot be written.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import os
import tempfile
from importlib.metadata import version
from pathlib import Path

from design.codegen import cache_folder

__all__ = ["read_cached", "write_cached", "source_digest"]


def _path(kind: str, key: str) -> Path:
    return cache_folder() / kind / f"{key}.json"


def read_cached(kind: str, key: str, fmt: str) -> dict | None:
    """The object kept under ``kind/key`` when its ``format`` is ``fmt``; None otherwise."""
    try:
        data = json.loads(_path(kind, key).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("format") == fmt else None


def write_cached(kind: str, key: str, text: str) -> None:
    """Keep ``text`` (a JSON object) under ``kind/key``, atomically; nothing when the folder is not writable."""
    path = _path(kind, key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{kind}-", suffix=".json")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except OSError:
        return


@functools.lru_cache(maxsize=None)
def source_digest(packages: tuple[str, ...]) -> str:
    """SHA-256 of every Python file of ``packages`` (paths and contents) and of the sympy version.

    The key of what sympy derived from this code: any edit of these packages,
    or another sympy, derives it again. sympy is not imported here (its
    version is read from its metadata).
    """
    digest = hashlib.sha256()
    for name in packages:
        root = Path(importlib.import_module(name).__file__).parent
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root.parent)).encode())
            digest.update(path.read_bytes())
    digest.update(f"sympy {version('sympy')}".encode())
    return digest.hexdigest()
