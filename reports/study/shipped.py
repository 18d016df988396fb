"""The studies shipped with dobsmc: the paper's systems, installed as package data.

The files live in ``reports/examples/*.toml`` (``examples/`` at the top of a
checkout is a link to them) and are installed with the package, so
``dobsmc study NAME`` works from any folder after ``pip install``. A shipped
study's *name* is its file name without ``.toml`` (``paper-third-order``);
its description is the study's ``name`` key.

- :func:`shipped_studies` lists them;
- :func:`shipped_study_path` finds one by name;
- :func:`resolve_study` turns a command-line argument (nothing, a name or a
  path) into the file to load;
- :data:`DEFAULT_STUDY` is what ``dobsmc study`` runs without an argument.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import StudyError

__all__ = ["DEFAULT_STUDY", "ShippedStudy", "shipped_studies", "shipped_study_path", "resolve_study"]

#: The shipped study ``dobsmc study`` runs without an argument: the paper's third-order interval plant.
DEFAULT_STUDY = "paper-third-order"


@dataclass(frozen=True, slots=True)
class ShippedStudy:
    """One shipped study.

    Parameters
    ----------
    name : str
        The file name without ``.toml`` (``paper-third-order``).
    description : str
        The study's ``name`` key (``third-order interval plant``).
    path : Path
        The installed file.
    """

    name: str
    description: str
    path: Path


def _folder() -> Path:
    return Path(str(resources.files("reports") / "examples"))


def _description(path: Path) -> str:
    try:
        name = tomllib.loads(path.read_text(encoding="utf-8")).get("name", "")
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return ""
    return name if isinstance(name, str) else ""


def shipped_studies() -> tuple[ShippedStudy, ...]:
    """The shipped studies, sorted by name.

    Returns
    -------
    tuple of ShippedStudy

    Examples
    --------
    >>> DEFAULT_STUDY in [s.name for s in shipped_studies()]
    True
    """
    return tuple(ShippedStudy(p.stem, _description(p), p) for p in sorted(_folder().glob("*.toml")))


def shipped_study_path(name: str) -> Path:
    """The file of the shipped study ``name``.

    Parameters
    ----------
    name : str
        A name from :func:`shipped_studies` (``paper-dc-motor``).

    Returns
    -------
    Path

    Raises
    ------
    StudyError
        Naming ``study`` and every shipped name, when ``name`` is not one.
    """
    studies = shipped_studies()
    for s in studies:
        if s.name == name:
            return s.path
    raise StudyError("study", f"no shipped study named {name!r}; shipped: {', '.join(s.name for s in studies)} "
                              "(or give the path of a .toml file)")


def resolve_study(argument: str | None) -> Path:
    """The study file a command-line argument means.

    Nothing is :data:`DEFAULT_STUDY`. An argument with a path separator or
    ending in ``.toml`` is a path (read later; a missing file is reported by
    the loader); otherwise a shipped study's name, else an existing file.

    Parameters
    ----------
    argument : str or None
        What the user typed: nothing, a shipped study's name, or a path.

    Returns
    -------
    Path

    Raises
    ------
    StudyError
        An argument that is neither a shipped name nor a file.

    Examples
    --------
    >>> resolve_study(None).name
    'paper-third-order.toml'
    >>> resolve_study("my/study.toml").as_posix()
    'my/study.toml'
    """
    # alike in docstring only: shipped_study_path looks up a name, this decides what an argument means
    if argument is None:
        return shipped_study_path(DEFAULT_STUDY)
    if "/" in argument or "\\" in argument or argument.endswith(".toml"):
        return Path(argument)
    names = {s.name: s.path for s in shipped_studies()}
    if argument in names:
        return names[argument]
    if Path(argument).is_file():
        return Path(argument)
    return shipped_study_path(argument)
