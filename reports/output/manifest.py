"""The manifest of an output folder: which files the last dobsmc run wrote there.

A manifest (:data:`MANIFEST`, ``.dobsmc-manifest.json``) lists plain file
names only; an entry with a path separator, ``..``, an absolute path or
anything else is ignored, so nothing outside the folder and nothing dobsmc
did not write is ever removed. A manifest without the format tag
:data:`MANIFEST_FORMAT` is not dobsmc's and lists nothing.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["MANIFEST", "MANIFEST_FORMAT", "MANIFEST_MAX_BYTES", "plain_name", "read_manifest", "manifest_entries",
           "dobsmc_version"]

#: Name of the manifest file inside an output folder.
MANIFEST = ".dobsmc-manifest.json"

#: The manifest's format tag; a manifest without it is not dobsmc's and lists nothing.
MANIFEST_FORMAT = "dobsmc-manifest/1"

#: A manifest larger than this is not dobsmc's (it lists a few file names) and is ignored.
MANIFEST_MAX_BYTES = 1 << 20

def plain_name(entry: object) -> str | None:
    """``entry`` if it is a plain file name (no folder part, not special), else None.

    Parameters
    ----------
    entry : object
        A manifest entry or a requested output name.

    Returns
    -------
    str or None
    """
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
        name = plain_name(entry)
        if name is not None and name not in names:
            names.append(name)
    return names


def dobsmc_version() -> str:
    """The installed dobsmc's version, ``"unknown"`` when it is not installed (recorded in manifests)."""
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover - Python < 3.8
        return "unknown"
    try:
        return version("dobsmc")
    except PackageNotFoundError:
        return "unknown"
