"""``synthesized.toml``: the study file as written, with every synthesized gain filled in.

:func:`synthesized_toml` edits the original TOML *text* — the user's
comments, order and layout stay — for each synthesized controller:

- a comment records the objective, the worst case of the re-simulation and
  the certificate's verdict, followed by one line per gain as an exact
  decimal (:func:`reports.result.synthesis_json.gain_text`), inserted after
  the last key of the controller's ``[[controller]]`` table;
- its ``bounds`` and ``start`` (a key, dotted keys, or a
  ``[controller.bounds]`` sub-table) are commented out: they apply only to
  gains left free, and they are kept as a record.

The result is checked by loading it: it must be a valid study whose
controllers are exactly the synthesized ones (the same tables with the
gains given). A study whose controllers are not written as ``[[controller]]``
tables (an inline array) is written out in full from its parsed tables
instead, with a note that its comments could not be kept.
:func:`write_synthesized` writes the file atomically into an open output
folder (:mod:`reports.output.folder`).
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from design import exact

from reports.result.synthesis_json import gain_text
from reports.result.synthesis_phrases import joined_phrase
from .folder import OutputFolder

__all__ = ["SYNTHESIZED_TOML", "synthesized_toml", "write_synthesized", "toml_value"]

#: The file name ``dobsmc synth`` writes into its output folder.
SYNTHESIZED_TOML = "synthesized.toml"


# --------------------------------------------------------------------------- a TOML statement scanner


@dataclass(frozen=True, slots=True)
class _Statement:
    """One statement of a TOML text: a table header or a key/value pair, and its lines."""

    kind: str            # "table", "array" ([[...]]) or "key"
    key: tuple[str, ...]  # the header's name or the key, split at the dots, unquoted
    first: int           # its first line (0-based)
    last: int            # its last line (a value may span lines)


_BARE = re.compile(r"[A-Za-z0-9_-]+")


class _Scanner:
    """Splits TOML text into statements; strings, arrays and comments are skipped as TOML reads them."""

    def __init__(self, text: str) -> None:
        self.text, self.i, self.line = text, 0, 0

    def peek(self, k: int = 0) -> str:
        j = self.i + k
        return self.text[j] if j < len(self.text) else ""

    def advance(self, n: int = 1) -> None:
        for _ in range(n):
            if self.i < len(self.text):
                if self.text[self.i] == "\n":
                    self.line += 1
                self.i += 1

    def skip_comment(self) -> None:
        while self.peek() not in ("", "\n"):
            self.advance()

    def string(self) -> str:
        """Skip the string at the cursor; return its raw content (escapes kept)."""
        quote = self.peek()
        if self.text.startswith(quote * 3, self.i):
            self.advance(3)
            start = self.i
            while self.i < len(self.text):
                if quote == '"' and self.peek() == "\\":
                    self.advance(2)
                    continue
                if self.text.startswith(quote * 3, self.i):
                    end = self.i
                    self.advance(3)
                    while self.peek() == quote:  # up to two quotes may close the content
                        self.advance()
                    return self.text[start:end]
                self.advance()
            raise ValueError("unterminated multi-line string")
        self.advance()
        start = self.i
        while self.peek() not in ("", quote, "\n"):
            if quote == '"' and self.peek() == "\\":
                self.advance()
            self.advance()
        end = self.i
        self.advance()
        return self.text[start:end]

    def key(self, closing: str) -> tuple[str, ...]:
        """A (dotted) key up to ``closing`` (``=``, ``]``), split and unquoted."""
        parts = []
        while True:
            while self.peek() in (" ", "\t"):
                self.advance()
            c = self.peek()
            if c in ('"', "'"):
                raw = self.string()
                parts.append(json.loads(f'"{raw}"') if c == '"' else raw)
            else:
                m = _BARE.match(self.text, self.i)
                if not m:
                    raise ValueError(f"unexpected {c!r} in a key")
                parts.append(m.group(0))
                self.advance(len(m.group(0)))
            while self.peek() in (" ", "\t"):
                self.advance()
            if self.peek() == ".":
                self.advance()
                continue
            if not self.text.startswith(closing, self.i):
                raise ValueError(f"expected {closing!r} after a key")
            self.advance(len(closing))
            return tuple(parts)

    def value(self) -> None:
        """Skip a value (arrays and inline tables may span lines)."""
        depth = 0
        while self.i < len(self.text):
            c = self.peek()
            if c in ('"', "'"):
                self.string()
            elif c in "[{":
                depth += 1
                self.advance()
            elif c in "]}":
                depth -= 1
                self.advance()
            elif c == "#":
                self.skip_comment()
            elif c == "\n" and depth <= 0:
                return
            else:
                self.advance()

    def statements(self) -> list[_Statement]:
        out = []
        while self.i < len(self.text):
            c = self.peek()
            if c in (" ", "\t", "\r", "\n"):
                self.advance()
            elif c == "#":
                self.skip_comment()
            elif c == "[":
                first = self.line
                array = self.peek(1) == "["
                self.advance(2 if array else 1)
                key = self.key("]]" if array else "]")
                self.skip_comment()
                out.append(_Statement("array" if array else "table", key, first, self.line))
            else:
                first = self.line
                key = self.key("=")
                self.value()
                out.append(_Statement("key", key, first, self.line))
        return out


# --------------------------------------------------------------------------- values as TOML text


def toml_value(value: Any) -> str:
    """A value as TOML text: strings quoted, booleans, numbers (exact decimals for Fractions), arrays, tables.

    Parameters
    ----------
    value : object
        str, bool, int, float, Fraction, list/tuple or dict.

    Returns
    -------
    str

    Examples
    --------
    >>> toml_value({"kp": [0, 50.5]}), toml_value(Fraction(3, 4))
    ('{ kp = [0, 50.5] }', '0.75')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Fraction):
        return _decimal(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r} has no place in a study")
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(v)}" for k, v in value.items()) + " }" if value else "{}"
    raise TypeError(f"cannot write a {type(value).__name__} as TOML")


def _key(key: str) -> str:
    return key if _BARE.fullmatch(key) else json.dumps(key, ensure_ascii=False)


def _decimal(x: Fraction) -> str:
    """The exact decimal of ``x`` when reading it back gives ``x`` (the study reads floats as typed), else its float."""
    text = gain_text(x)
    if "/" not in text and exact(float(text)) == x:
        return text
    return repr(float(x))


def _study_form(value: Any, relative_degree: int) -> Any:
    """A synthesized gain as the study writes it: S = c·e + ė (relative degree 2) takes c as one number."""
    if isinstance(value, tuple) and relative_degree == 2 and len(value) == 1:
        return value[0]
    return value


def _gain_lines(gains: dict[str, Any], relative_degree: int) -> list[str]:
    return [f"{_key(name)} = {toml_value(_study_form(value, relative_degree))}" for name, value in gains.items()]


# --------------------------------------------------------------------------- the edit


def _comment_lines(lines: list[str], first: int, last: int) -> None:
    for j in range(first, last + 1):
        lines[j] = "# " + lines[j] if lines[j].strip() else lines[j]


def _controller_regions(statements: list[_Statement]) -> list[tuple[int, int]]:
    """Per ``[[controller]]`` table: (index of its header statement, index after its last statement)."""
    regions = []
    for k, st in enumerate(statements):
        if st.kind == "array" and st.key == ("controller",):
            end = k + 1
            while end < len(statements) and not (
                    statements[end].kind in ("table", "array") and not (
                    statements[end].kind == "table" and statements[end].key[0] == "controller"
                    and len(statements[end].key) > 1)):
                end += 1
            regions.append((k, end))
    return regions


def _edited(text: str, fills: dict[int, tuple[list[str], dict[str, Any]]], relative_degree: int) -> str | None:
    """The text with the gains of each controller index filled in, or None when its layout is not understood."""
    try:
        statements = _Scanner(text).statements()
    except (ValueError, json.JSONDecodeError):
        return None
    regions = _controller_regions(statements)
    parsed = tomllib.loads(text)
    if len(regions) != len(parsed.get("controller", ())):
        return None
    lines = text.split("\n")
    inserts: dict[int, list[str]] = {}
    for index, (comment, gains) in fills.items():
        head, end = regions[index]
        own_last = statements[head].last
        sub = None
        for st in statements[head + 1:end]:
            if st.kind == "table":
                sub = st.key[1:]
                if sub[0] in ("bounds", "start"):
                    _comment_lines(lines, st.first, st.last)
                continue
            if sub is None:
                own_last = st.last
                if st.key[0] in ("bounds", "start"):
                    _comment_lines(lines, st.first, st.last)
            elif sub[0] in ("bounds", "start"):
                _comment_lines(lines, st.first, st.last)
        indent = re.match(r"[ \t]*", lines[statements[head].first]).group(0)
        inserts[own_last] = [indent + line for line in comment + _gain_lines(gains, relative_degree)]
    out = []
    for j, line in enumerate(lines):
        out.append(line)
        out.extend(inserts.get(j, ()))
    return "\n".join(out)


def _regenerated(mapping: dict[str, Any], note: list[str]) -> str:
    """A whole study written from its parsed tables (a fallback: the comments are lost)."""
    lines = list(note)
    tables = []
    for key, value in mapping.items():
        if isinstance(value, dict):
            tables.append((key, value, False))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            tables.extend((key, v, True) for v in value)
        else:
            lines.append(f"{_key(key)} = {toml_value(value)}")
    for key, table, array in tables:
        lines += ["", f"[[{_key(key)}]]" if array else f"[{_key(key)}]"]
        lines += [f"{_key(k)} = {toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _filled_mapping(mapping: dict[str, Any], fills: dict[int, dict[str, Any]], relative_degree: int) -> dict:
    out = dict(mapping)
    controllers = [dict(c) for c in mapping["controller"]]
    for index, gains in fills.items():
        table = {k: v for k, v in controllers[index].items() if k not in ("bounds", "start")}
        for name, value in gains.items():  # the float the written decimal reads as (both correctly rounded)
            value = _study_form(value, relative_degree)
            table[name] = [float(v) for v in value] if isinstance(value, tuple) else float(value)
        controllers[index] = table
    out["controller"] = controllers
    return out


def _summary_comment(c) -> list[str]:
    syn = c.synthesis
    problem = syn.problem
    w = problem.weights
    terms = [f"{v:g}·{name}" for name, v in (("ITAE", w.itae), ("effort", w.effort), ("chattering", w.chattering))
             if v]
    worst = c.worst_scenario
    lines = [
        f"# dobsmc synth: {', '.join(problem.free_gains)} synthesized ({'solver succeeded' if syn.success else 'solver FAILED'}, "
        f"status {syn.status}; {len(syn.rounds)} round{'s' if len(syn.rounds) != 1 else ''}).",
        f"# objective: worst case over {len(syn.scenario_costs)} scenario runs of {' + '.join(terms)} = "
        f"{syn.worst_cost:.6g} (optimization at h = {problem.opt_sample_time:g} s).",
    ]
    if worst is not None:
        lines.append(f"# worst-case ITAE simulated at h = {problem.sample_time:g} s: {worst.itae:.6g} "
                     f"(plant {worst.plant}, disturbance {worst.disturbance}).")
    else:
        lines.append(f"# simulated at h = {problem.sample_time:g} s: a run diverged (no finite worst-case ITAE).")
    verdict = "certified" if c.certified else "NOT certified"
    lines.append(f"# {verdict}: {' '.join(c.verification.why.split())[:300]}")
    screening = getattr(syn, "screening", None)
    if screening is not None:
        lines.append(f"# search: {search_phrase(screening)}.")
    for nb in getattr(syn, "narrowed", ()):
        lines.append(f"# bound narrowed: {nb.line()}.")
    return lines


def search_phrase(screening) -> str:
    """One phrase on a synthesis's screened multistart (:class:`design.synthesis.Screening`)."""
    best = screening.scores[0] if screening.scores else float("inf")
    solved = len(screening.solved)
    return (f"{screening.points} candidates screened ({screening.scorer}, {screening.seconds:.2f} s), "
            f"{screening.feasible} feasible, best screened worst cost {best:.6g}; {solved} start"
            f"{'s' if solved != 1 else ''} solved ({', '.join(screening.origins)}), {screening.reached_best} "
            f"reached the best value (within {screening.tolerance:g} relative){joined_phrase(screening.joined)}")


def synthesized_toml(text: str, synthesis) -> str:
    """The study text with every synthesized gain filled in (see the module docstring).

    Parameters
    ----------
    text : str
        The study file's text, exactly as read.
    synthesis : reports.run.synth.StudySynthesis
        Its synthesis.

    Returns
    -------
    str
        A study that loads as :attr:`~reports.run.synth.StudySynthesis.filled`.

    Raises
    ------
    ValueError
        If neither the edit nor the regeneration loads as the synthesized study (a bug).
    """
    from reports.study.loader import loads_study

    r = synthesis.study.plant.relative_degree
    fills = {c.index: (_summary_comment(c), dict(c.synthesis.gains)) for c in synthesis.controllers}
    source = synthesis.study.source
    header = [f"# {SYNTHESIZED_TOML}: {source} with the gains `dobsmc synth` synthesized filled in; "
              "the bounds and starts it used are commented out."]
    expected = tuple(synthesis.filled.controllers)
    edited = _edited(text, fills, r)
    if edited is not None:
        candidate = "\n".join(header) + "\n" + edited
        if _loads_as(candidate, expected, loads_study):
            return candidate
    mapping = tomllib.loads(text)
    note = header + ["# (written from the parsed study: its comments and layout could not be kept)", ""]
    candidate = _regenerated(_filled_mapping(mapping, {i: g for i, (_, g) in fills.items()}, r), note)
    if _loads_as(candidate, expected, loads_study):
        return candidate
    raise ValueError("synthesized.toml: the filled study does not load as the synthesized study")


def _loads_as(candidate: str, expected: tuple, loads_study) -> bool:
    try:
        study = loads_study(candidate)
    except ValueError:
        return False
    return tuple(study.controllers) == expected


def write_synthesized(folder: OutputFolder, text: str, synthesis) -> Path:
    """Write ``synthesized.toml`` (:func:`synthesized_toml`) atomically into an open output folder.

    Parameters
    ----------
    folder : reports.output.folder.OutputFolder
        Inside its ``with`` block.
    text : str
        The study file's text.
    synthesis : reports.run.synth.StudySynthesis

    Returns
    -------
    Path
    """
    return folder.write_text(SYNTHESIZED_TOML, synthesized_toml(text, synthesis))
