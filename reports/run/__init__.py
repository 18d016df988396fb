"""The runners: one step of the flow each, a study and its design values in, a frozen result out, nothing printed.

- :mod:`.derive` — the symbolic derivations of a study, as data;
- :mod:`.synth` — every free gain synthesized (:mod:`design.synthesis`) with verify's certifier;
- :mod:`.verify` — every fully specified controller certified (:mod:`verify`), continuous and digital loop;
- :mod:`.sample_time` — the sample times a digital loop is certified and refuted at;
- :mod:`.simulate` — the batch simulation of every controller, vertex plant and disturbance;
- :mod:`.study` — :func:`~reports.run.study.run_study`, the whole flow as one
  :class:`~reports.result.study_result.StudyResult`.

May import: :mod:`design`, :mod:`verify`, :mod:`reports.study`,
:mod:`reports.result` and the section values of :mod:`reports.render` (a
derivation is data of that shape); never the output folders or the command line.
"""
