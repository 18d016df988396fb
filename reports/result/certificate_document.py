"""The ``certificate.json`` document of a study's verification (what ``verify`` and ``study`` write)."""

from __future__ import annotations

from verify.certificate import certificate_document, certificate_entry, not_verified_entry

from reports.run.verify import ControllerVerification
from reports.study.specs import Study

__all__ = ["study_certificate_document"]


def study_certificate_document(study: Study, results: tuple[ControllerVerification, ...]) -> dict:
    """The ``certificate.json`` document of a study's verification (what ``verify`` writes).

    Parameters
    ----------
    study : Study
    results : tuple of ControllerVerification
        From :func:`verify_study`.

    Returns
    -------
    dict
        :func:`verify.certificate.certificate_document` of every controller: the
        continuous-time loop's entry, with the digital loop's block when it was decided.
    """
    entries = []
    for r in results:
        if r.certificate is None:
            entries.append(not_verified_entry(r.spec.name, r.spec.type, r.reason, digital=r.digital))
        else:
            entries.append(certificate_entry(r.certificate, kind=r.spec.type, digital=r.digital,
                                             controller=r.controller.value, lpf=r.controller.lpf))
    return certificate_document(entries, study=study.name)
