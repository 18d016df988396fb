"""What a reader of the report stumbles on: segment counts, the legend, formulas several screens wide."""

from __future__ import annotations

import sympy as sp

from design.symbolic.sliding import conventional_surface, derive_sliding
from reports import load_study
from reports.render.content.notes import _legend, _segments_text
from design.simulation.metrics import METRICS, UNITS
from reports.cli.text import TABLE_COLUMNS, legend_lines
from reports.render.content.verdicts import METRICS_COLUMNS, VERDICT_COLUMNS
from reports.run.derive import derive_sections
from reports.run.study import run_study
from reports.study.builder import build_study
from reports.study.shipped import resolve_study


def test_segment_count_names_the_theorems_32_when_some_coincide():
    # A constant numerator interval [l, u]: K1 = K3 = l and K2 = K4 = u, so N's edges K1-K4 and K2-K3 are one
    # segment, and D-edge × N:K1 equals D-edge × N:K3: 4 D-edges × 2 + 4 D-polynomials × 3 = 20 distinct of 4·4 + 4·4.
    segs = ([{"label": f"D:{e} / N:K1, D:{e} / N:K3", "hurwitz": True} for e in ("K1-K3", "K1-K4", "K2-K3", "K2-K4")]
            + [{"label": f"D:{e} / N:K2, D:{e} / N:K4", "hurwitz": True} for e in ("K1-K3", "K1-K4", "K2-K3", "K2-K4")]
            + [{"label": f"D:{k} / N:K1-K3", "hurwitz": True} for k in ("K1", "K2", "K3", "K4")]
            + [{"label": f"D:{k} / N:K1-K4, D:{k} / N:K2-K3", "hurwitz": k != "K4"} for k in ("K1", "K2", "K3", "K4")]
            + [{"label": f"D:{k} / N:K2-K4", "hurwitz": True} for k in ("K1", "K2", "K3", "K4")])
    text = _segments_text(segs)
    assert text.startswith("19 of 20 distinct segments Hurwitz") and "the theorem's 32" in text
    assert "checked once" in text
    distinct = [{"label": f"D:K{i} / N:K{j}-K{k}", "hurwitz": True} for i in range(1, 5) for j, k in ((1, 3), (1, 4))]
    assert _segments_text(distinct) == "8 of 8 distinct segments Hurwitz"
    assert _segments_text([]) == ""


def test_the_legend_defines_exactly_the_metrics_the_tables_show():
    result = run_study(load_study(resolve_study("paper-smc-motor")))
    keys = [m.key for m in _legend(result)]
    assert set(keys) == {c.key for c in VERDICT_COLUMNS + METRICS_COLUMNS} and len(keys) == len(set(keys))
    assert set(keys) == set(METRICS)  # the full metrics table shows every metric, rise time to HF share
    # one unit per metric: the HTML/PDF legend and the text legend print the same, from one table
    units = {m.key: m.unit for m in _legend(result)}
    assert units == {k: UNITS[k] or "—" for k in METRICS}
    text = legend_lines(result.study.to_json(), result.simulation.settings)
    for key, header, _ in TABLE_COLUMNS:
        (line,) = [t for t in text if t.split()[0] == header]
        assert f"[{UNITS[key] or '—'}]" in line, key
    assert units["iae"] == "y·s"  # once "s" in the HTML and "y·s" in the text


def test_the_verdict_words_are_the_same_everywhere():
    from reports.run.verify import Status
    from verify.verdict import Verdict

    assert {Verdict(s.value).text for s in Status if s is not Status.CONTINUOUS_ONLY} == {
        "certified", "counterexample", "not certified"}
    assert all(Status(v.value).text == v.text for v in Verdict)


def test_s_ds_dt_is_written_with_b_and_delta_and_equals_the_derived_reaching_term():
    study = load_study(resolve_study(None))
    values = build_study(study)
    sections = {sec.title: sec for sec in derive_sections(study).sections}
    rows = {e.label: e.value for e in sections["M-SMC (msmc)"].entries}
    shown = rows["S*dS/dt"]
    assert sp.count_ops(shown) < 6  # S·(b·u_sw + Δ), not Δ expanded in place
    msmc = next(c for c in values.controllers if c.name == "M-SMC").value
    d = derive_sliding(3, 3, conventional_surface(3, list(msmc.c)), values.plant.nominal())
    u, u_sw = d.variables["u"], d.variables["u_sw"]
    # the rows above it: Delta at u = u_eq + u_sw, S and u_eq as shown
    delta = rows["Delta"].subs(u, rows["u_eq (time-varying r)"] + u_sw)
    full = shown.subs({sp.Symbol("Delta"): delta, sp.Symbol("S"): rows["S"]})
    assert sp.simplify(full - d.reaching) == 0
