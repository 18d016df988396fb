"""A cache of the digital loop's proofs: the sub-boxes and forms of an earlier run, offered as hints.

Proving the digital loop over the box (:mod:`verify.digital.subdivision`)
spends most of its time *finding* the sub-boxes and their quadratic forms;
proving a known partition again takes a fraction of it. So the runner keeps
the leaves of every proof in the cache folder
(:func:`design.codegen.cache_folder`: ``$DOBSMC_CACHE``, else
``~/.cache/dobsmc``), under the SHA-256 of what decides the loop (the
discrete law, the DOB, the plant box, ``h``, and the prover's own source,
so that a partition found by other code is not replayed), and offers them as
hints the next time. A hint only proposes: every sub-box is proven again, so a stale,
edited or foreign cache file can cost time, never a wrong verdict. Reading
or writing the cache never fails a run.

The shipped paper studies come with their proofs' leaves
(``reports/examples/proof-hints/KEY.json``, the cache's own files, under the
same keys), read when the cache folder has none: a first run searches no
more than a second one. They are made by ``python -m
reports.run.ship_hints`` (:func:`reports.run.ship_hints.ship_hints`) and
must be made again when the prover's source changes (its digest is part of
every key; a test says so).
"""

from __future__ import annotations

import functools
import json
from fractions import Fraction
from pathlib import Path

from verify.certificate.canonical import canonical_json, sha256_of
from verify.digital import enclosure, subdivision
from verify.digital.subdivision import Subdivision, SubBox

from design.cache_file import read_cached, write_cached

__all__ = ["proof_key", "cached_hints", "cached_seconds", "remember_proof", "shipped_hints", "SHIPPED_HINTS",
           "INDEX"]

_FORMAT = "dobsmc-digital-proof-cache/1"

#: The shipped studies whose proofs' leaves ship with the package (the synthesized ones' gains, hence their
#: keys, depend on the solver's last digits).
SHIPPED_HINTS = ("paper-third-order", "paper-dc-motor", "paper-second-order", "paper-smc-motor")


def shipped_hints() -> Path:
    """The folder of the shipped proofs' leaves, ``reports/examples/proof-hints``."""
    from importlib import resources

    return Path(str(resources.files("reports") / "examples" / "proof-hints"))


def _read(key: str) -> dict | None:
    """The cache folder's file of ``key``, else the shipped one, else None."""
    data = read_cached("digital", key, _FORMAT)
    if data is not None:
        return data
    try:
        data = json.loads((shipped_hints() / f"{key}.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("format") == _FORMAT else None


def _q(x) -> str:
    return str(Fraction(x))


@functools.lru_cache(maxsize=1)
def _prover_source() -> str:
    """SHA-256 of the prover's two modules: a partition found by other code is not offered."""
    import hashlib
    digest = hashlib.sha256()
    for module in (enclosure, subdivision):
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()


def proof_key(law, plant, dob, h) -> str:
    """The SHA-256 of the inputs that decide a digital loop.

    Parameters
    ----------
    law : verify.digital.loop.DigitalLaw
    plant : design.plant.interval_plant.IntervalPlant
    dob : verify.robust.observer.DisturbanceObserver or None
    h : number

    Returns
    -------
    str
    """
    poly = lambda p: None if p is None else [_q(c) for c in p.coeffs]
    return sha256_of({
        "format": _FORMAT,
        "prover": _prover_source(),
        "law": {"kind": law.kind, "gains": [_q(g) for g in law.gains], "slope": _q(law.slope),
                "model_num": poly(law.model_num), "model_den": poly(law.model_den),
                "lpf_tau": None if law.lpf_tau is None else _q(law.lpf_tau)},
        "dob": None if dob is None else [poly(p) for p in (dob.pn_num, dob.pn_den, dob.q_num, dob.q_den)],
        "plant": [[_q(c) for c in b] for b in (plant.num.lower, plant.num.upper, plant.den.lower, plant.den.upper)],
        "h": _q(h),
    })


def cached_hints(key: str) -> tuple[SubBox, ...]:
    """The leaves remembered under ``key`` (empty when there are none or the file is unreadable).

    Parameters
    ----------
    key : str

    Returns
    -------
    tuple of SubBox
    """
    data = _read(key)
    if data is None:
        return ()
    try:
        return tuple(SubBox(str(leaf["path"]), (), (), None if leaf["form"] is None else
                            tuple(tuple(float(x) for x in row) for row in leaf["form"]), bool(leaf["excluded"]))
                     for leaf in data["leaves"])
    except (OSError, ValueError, KeyError, TypeError):
        return ()


def cached_seconds(key: str) -> float | None:
    """How long the digital loop remembered under ``key`` took to decide last time [s], or None.

    A runner orders its work by it (the longest first); it decides nothing.

    Parameters
    ----------
    key : str

    Returns
    -------
    float or None
    """
    data = _read(key)
    try:
        return None if data is None or data.get("seconds") is None else float(data["seconds"])
    except (TypeError, ValueError):
        return None


def remember_proof(key: str, result: Subdivision | None, seconds: float | None = None) -> None:
    """Keep a proof's leaves (and its open sub-boxes, as leaves without a form) under ``key``.

    Parameters
    ----------
    key : str
    result : Subdivision or None
        Nothing is kept for None or a search that proved nothing.
    seconds : float, optional
        How long the loop took to decide (:func:`cached_seconds`).
    """
    if result is None or not result.leaves:
        return
    leaves = [{"path": b.path, "excluded": b.excluded, "form": None if b.form is None else [list(r) for r in b.form]}
              for b in (*result.leaves, *result.open)]
    data = {"format": _FORMAT, "leaves": leaves}
    if seconds is not None:
        data["seconds"] = round(float(seconds), 3)
    write_cached("digital", key, canonical_json(data))


#: The shipped folder's list of which study's controller each file proves (``{study: {controller: key}}``).
INDEX = "index.json"
