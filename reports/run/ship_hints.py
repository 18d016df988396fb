"""The shipped paper studies' digital proofs, kept as hints: ``python -m reports.run.ship_hints`` makes them.

The files are the proof cache's own (:mod:`reports.run.proof_cache`), in
``reports/examples/proof-hints`` with ``index.json`` naming the study and
controller of each key. Make them again after a change to the prover
(``verify/digital/enclosure.py``, ``subdivision.py``) or to a shipped study:
the keys hold both, and a test compares them.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .proof_cache import INDEX, SHIPPED_HINTS, proof_key, shipped_hints

__all__ = ["ship_hints"]


def ship_hints(folder: Path | None = None) -> list[Path]:
    """Prove the digital loops of :data:`SHIPPED_HINTS` from no hints and keep their leaves in ``folder``.

    The earlier files of ``folder`` (default :func:`shipped_hints`) are
    removed first, and each study is verified with an empty cache folder of
    its own, so that every proof is searched afresh and only its own files
    are kept; the files it leaves are copied into ``folder``.

    Parameters
    ----------
    folder : Path, optional

    Returns
    -------
    list of Path
        The files written.
    """
    import shutil
    import tempfile

    from reports.study import load_study
    from reports.study.shipped import resolve_study

    from .verify import verify_study

    folder = shipped_hints() if folder is None else Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.json"):
        old.unlink()
    written, index = [], {}
    previous = os.environ.get("DOBSMC_CACHE")
    try:
        for name in SHIPPED_HINTS:
            with tempfile.TemporaryDirectory(prefix="dobsmc-hints-") as tmp:
                os.environ["DOBSMC_CACHE"] = tmp
                study = load_study(resolve_study(name))
                keys = {r.spec.name: _key_of(r) for r in verify_study(study)}
                for controller, key in keys.items():
                    path = Path(tmp) / "digital" / f"{key}.json"
                    if key is not None and path.is_file():
                        written.append(Path(shutil.copy(path, folder / path.name)))
                        index.setdefault(name, {})[controller] = key
    finally:
        if previous is None:
            os.environ.pop("DOBSMC_CACHE", None)
        else:
            os.environ["DOBSMC_CACHE"] = previous
    (folder / INDEX).write_text(json.dumps(index, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return [*written, folder / INDEX]


def _key_of(verification) -> str | None:
    """The proof cache's key of a verified controller's digital loop (None when no law was proven)."""
    d = verification.digital
    if d is None or d.law is None:
        return None
    return proof_key(d.law, d.plant, d.dob, d.sample_time)


if __name__ == "__main__":  # python -m reports.run.ship_hints: make the shipped proofs' leaves again
    for path in ship_hints():
        print(path)
