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
- :func:`locate_study` does the same for :func:`reports.load_study` and
  names the study as reports show it (:func:`study_source`);
- :data:`DEFAULT_STUDY` is what ``dobsmc study`` runs without an argument.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import StudyError

__all__ = ["DEFAULT_STUDY", "ShippedStudy", "StudyLocation", "shipped_studies", "shipped_study_path",
           "resolve_study", "locate_study", "study_source"]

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
    if _is_path(argument):
        return Path(argument)
    names = {s.name: s.path for s in shipped_studies()}
    if argument in names:
        return names[argument]
    if Path(argument).is_file():
        return Path(argument)
    return shipped_study_path(argument)


@dataclass(frozen=True, slots=True)
class StudyLocation:
    """Where a study argument points and how reports name it.

    Parameters
    ----------
    path : Path
        The file to read.
    source : str
        The study as reports and ``results.json`` name it: a shipped study's
        name, or the path relative to the current folder (never an absolute
        install path).
    """

    path: Path
    source: str


def _is_path(argument: str) -> bool:
    return "/" in argument or "\\" in argument or argument.endswith(".toml")


def _in_shipped_folder(path: Path) -> bool:
    try:
        return path.suffix == ".toml" and path.resolve().parent == _folder().resolve()
    except OSError:
        return False


def study_source(path: str | Path, cwd: str | Path | None = None) -> str:
    """How reports name the study file ``path``: relative to ``cwd``, or a shipped study's name.

    A file inside ``cwd`` is named by its path relative to it (as typed:
    symbolic links are not followed); a shipped file elsewhere by its shipped
    name; any other file by its path relative to ``cwd`` (``../…``).

    Parameters
    ----------
    path : str or Path
        The study file.
    cwd : str or Path, optional
        The folder names are relative to; default the current folder.

    Returns
    -------
    str
        A POSIX-style relative path, or a shipped name.

    Examples
    --------
    >>> study_source("/home/me/studies/motor.toml", cwd="/home/me")
    'studies/motor.toml'
    >>> study_source(shipped_study_path("paper-dc-motor"), cwd="/nowhere")
    'paper-dc-motor'
    >>> study_source("/data/s.toml", cwd="/home/me")
    '../../data/s.toml'
    """
    try:
        base = Path(os.path.abspath(cwd if cwd is not None else os.getcwd()))
    except OSError:  # the current folder was removed: no folder to be relative to
        base = None
    full = Path(os.path.abspath(path)) if base is not None or Path(path).is_absolute() else Path(path)
    if base is None:
        return full.stem if _in_shipped_folder(full) else Path(path).as_posix()
    if full.is_relative_to(base):
        return full.relative_to(base).as_posix()
    if _in_shipped_folder(full):
        return full.stem
    return Path(os.path.relpath(full, base)).as_posix()


def locate_study(study: str | Path) -> StudyLocation:
    """The file a study argument of :func:`reports.load_study` means, and its name in reports.

    A :class:`~pathlib.Path`, or a string with a path separator or ending in
    ``.toml``, is a path; any other string is a shipped study's name
    (:func:`shipped_studies`), else the path of an existing file.

    Parameters
    ----------
    study : str or Path
        A shipped study's name (``"paper-smc-motor"``) or the path of a study
        file.

    Returns
    -------
    StudyLocation

    Raises
    ------
    StudyError
        A string that is neither a shipped name nor a file, naming the
        shipped studies.

    Examples
    --------
    >>> location = locate_study("paper-smc-motor")
    >>> location.source, location.path.name
    ('paper-smc-motor', 'paper-smc-motor.toml')
    """
    if isinstance(study, str) and not _is_path(study):
        names = {s.name: s.path for s in shipped_studies()}
        if study in names:
            return StudyLocation(names[study], study)
        if not Path(study).is_file():
            shipped_study_path(study)  # raises, naming the shipped studies
    return StudyLocation(Path(study), study_source(study))
