"""The measured block a benchmark writes into ``benchmarks/README.md`` (``--write-readme``).

A library of the benchmark scripts, not a benchmark itself: each script owns
one block between its own ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->``
markers, replaced in place on every run, or appended when it is not there yet.
"""

from __future__ import annotations

from pathlib import Path


def write_block(path: Path, start: str, end: str, block: str) -> None:
    """Put ``block`` (which begins with ``start`` and ends with ``end``) into the file ``path``.

    Parameters
    ----------
    path : Path
        The README; created when missing.
    start, end : str
        The markers of the block.
    block : str
        The new block, markers included.
    """
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    if start in text and end in text:
        text = text[: text.index(start)] + block + text[text.index(end) + len(end):]
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    path.write_text(text, encoding="utf-8")
    print(f"wrote {path}")
