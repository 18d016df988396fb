"""Certificate files: everything needed to re-check a verdict, and the re-check.

A certificate file (``certificate.json``, format ``dobsmc-certificates/1``)
holds one or more certificates, each with its exact inputs as rational
strings, their SHA-256, and the results (layout in
:mod:`verify.certificate.writer`).

:func:`check_certificate` re-verifies from the file alone, with verify's own
exact code and no design synthesis: it checks both digests (so a file altered
in any number fails), rebuilds the loop from the inputs, recomputes ``F1``,
``F2`` and every vertex and segment decision exactly and compares them with
the file, re-checks a counterexample (inside the box, exact Routh of
``δ(s − margin)`` fails) and a Lyapunov ``P`` (exact LDLᵀ), and checks that the
verdict follows from the results. Canonical JSON: ``sort_keys``, separators
``(",", ":")``, UTF-8, ``ensure_ascii=False``.

Every recorded field is re-proved or the file is invalid: the key sets are
exact (a field check cannot re-prove may not be recorded), every derived
field is compared with its recomputation (closed loop with
``leading_bounds``, vertex and segment results, method, the reason of a
certified entry, the whole reaching result, the Lyapunov ``P`` with its
dimension, vertex count, decay rate and reason), entry names are unique and
match their inputs. Only the ``informative`` block (labelled so) and the
solver's provenance strings are not claims; they are type-checked.
Reading is bounded (:func:`parse_certificate`): nesting depth, no
``NaN``/``Infinity``, finite floats, and number lengths are checked before
any conversion; malformed content is reported as one-line problems, never
an exception.

This package's ``__init__`` is the public face; each job lives in its own module:

- :mod:`verify.certificate.writer` — the document: entries, inputs, digests, the file;
- :mod:`verify.certificate.reader` — bounded, finite JSON reading;
- :mod:`verify.certificate.fields` — exact key sets and rational fields;
- :mod:`verify.certificate.check` — the re-check of an entry and a document;
- :mod:`verify.certificate.lyapunov` — the exact re-check of a Lyapunov block;
- :mod:`verify.certificate.controller` — an entry's controller parameters, from which both loops are rebuilt;
- :mod:`verify.certificate.digital` — the digital-loop block, bound to its entry, and its re-check.

May import: numpy, sympy, the standard library, every other part of
:mod:`verify` (it records and re-proves their results) and :mod:`design`'s
plant and controller values; never :mod:`reports`.
"""

from __future__ import annotations

from .check import REACHING_METHOD, CheckResult, check_certificate
from .reader import (
    MAX_CERTIFICATE_BYTES, MAX_JSON_DEPTH, MAX_NUMBER_CHARS, CertificateUnreadable, json_nesting_depth,
    load_certificate, parse_certificate,
)
from .writer import (
    FORMAT, INFORMATIVE_NOTE, canonical_json, certificate_document, certificate_entry, counterexample_json,
    dobsmc_version, lyapunov_json, not_verified_entry, reaching_inputs_json, reaching_result_json, sha256_of,
    write_certificate_file,
)

__all__ = [
    "FORMAT", "CheckResult", "dobsmc_version", "canonical_json", "sha256_of",
    "certificate_entry", "not_verified_entry", "counterexample_json", "lyapunov_json", "reaching_inputs_json",
    "reaching_result_json", "certificate_document", "write_certificate_file",
    "check_certificate", "load_certificate", "parse_certificate", "json_nesting_depth", "CertificateUnreadable",
    "MAX_JSON_DEPTH", "MAX_NUMBER_CHARS", "MAX_CERTIFICATE_BYTES", "INFORMATIVE_NOTE", "REACHING_METHOD",
]
