"""What a careful forger does after editing a certificate: recompute both SHA-256 digests.

Shared by the certificate tests, so that an edited claim reaches the exact
re-check instead of being caught by a digest.
"""

from verify.certificate import sha256_of


def rehash(doc):
    """Recompute every entry's ``inputs_sha256`` and the document's ``sha256`` in place; return ``doc``.

    Entries that are not objects with ``inputs`` (a forgery of the list itself) are left as they are.
    """
    for entry in doc["certificates"]:
        if isinstance(entry, dict) and "inputs" in entry:
            entry["inputs_sha256"] = sha256_of(entry["inputs"])
    body = {k: v for k, v in doc.items() if k != "sha256"}
    doc["sha256"] = sha256_of(body)
    return doc
