"""The block diagrams: well-formed SVG, the blocks each structure needs, junction signs that give the loop's equations.

The sign check is independent of the drawing code: the loop is read back
from the SVG alone (its ``data-*`` attributes), solved as a signal-flow graph
with sympy, and compared with the closed loop :mod:`design.symbolic.loops`
derives from its own equations (``y = P (u + d)``, ``d̂ = Q (Pn⁻¹ y − u)``,
``u = u_r − d̂``, ``u_r = C (r − y)``), the low-pass filter in series with C
as :mod:`design.symbolic.characteristic` folds it (``C/(τs + 1)``).
"""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET
from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp

from design.control.laws import NUMPY, equivalent_control, sliding_coefficients, sliding_step, switching
from design.symbolic.loops import SYMBOLS, solve_block_diagram
from reports.render.content.diagrams import diagram_of
from reports.render.content.family import PAPER_PLANTS, _paper_plant
from reports.render.diagrams import diagram_svg

SVG = "{http://www.w3.org/2000/svg}"
TYPES = ("pid", "tf", "smc", "msmc", "pidsmc")
STRUCTURES = list(itertools.product(TYPES, (True, False), (None, 0.01)))
DOB = {"q_order": 3, "q_tau": 0.02, "q_relative_degree": 3, "q_coefficients": "binomial"}


def _svg(type_, dob, tau, **kw):
    return diagram_svg(diagram_of(type_, dob, tau, relative_degree=3, dob_settings=DOB, **kw))


def _read(svg: str):
    """The drawn loop from the SVG alone: nodes ``{id: (kind, label, texts)}`` and signals."""
    root = ET.fromstring(svg)
    nodes = {g.get("data-id"): (g.get("data-kind"), g.get("data-label"), [t.text for t in g.iter(f"{SVG}text")])
             for g in root.iter(f"{SVG}g") if g.get("class") == "node"}
    signals = [(g.get("data-source"), g.get("data-target"), g.get("data-sign"), g.get("data-kind"),
                [t.text for t in g.iter(f"{SVG}text") if t.get("class") == "sign"])
               for g in root.iter(f"{SVG}g") if g.get("class") == "signal"]
    return root, nodes, signals


#: the transfer function each drawn block stands for, in design.symbolic.loops' symbols (F: the LPF)
F = sp.Symbol("F")
BLOCK_TF = {"controller": SYMBOLS["C"], "lpf": F, "plant": SYMBOLS["P"], "inverse-model": 1 / SYMBOLS["P_n"],
            "q-filter": SYMBOLS["Q"]}


def _solve_drawn(nodes, signals):
    """Solve the drawn graph: y and u (the plant input before d adds) as functions of r and d."""
    r, d = sp.symbols("r d")
    out = {n: sp.Symbol(f"x_{n.replace('-', '_')}") for n in nodes}
    eqs = []
    inputs = {n: [] for n in nodes}
    for src, dst, sign, kind, shown in signals:
        if kind == "state":  # the sliding law's state measurement: not a transfer-function input
            continue
        if sign:  # the drawn sign is the sign attribute
            assert shown == [sign], (src, dst)
        inputs[dst].append((-1 if sign == "−" else 1) * out[src])
    for n, (kind, _, _) in nodes.items():
        if kind == "input":
            eqs.append(sp.Eq(out[n], {"r": r, "d": d}[n]))
        elif kind == "junction":
            eqs.append(sp.Eq(out[n], sum(inputs[n])))
        elif kind == "block":
            assert len(inputs[n]) == 1, n
            eqs.append(sp.Eq(out[n], BLOCK_TF[n] * inputs[n][0]))
        else:  # branch or output: passes its one input on
            assert len(inputs[n]) == 1, n
            eqs.append(sp.Eq(out[n], inputs[n][0]))
    sol = sp.solve(eqs, list(out.values()), dict=True)[0]
    (u_source,) = [s for s, t, _, k, _ in signals if t == "sum-d" and s != "d"]
    y, u = sol[out["plant"]], sol[out[u_source]]
    return {"y/r": y.diff(r), "y/d": y.diff(d), "u/r": u.diff(r), "u/d": u.diff(d)}


@pytest.mark.parametrize("type_,dob,tau", STRUCTURES)
def test_diagram_is_svg_with_title_and_stable_id(type_, dob, tau):
    root, _, _ = _read(_svg(type_, dob, tau))
    structure = f"{type_}-{'dob' if dob else 'nodob'}" + ("-lpf" if tau else "")
    fid = f"fig-diagram-{structure}"
    assert root.tag == f"{SVG}svg" and root.get("id") == fid and root.get("role") == "img"
    title, desc = root.find(f"{SVG}title"), root.find(f"{SVG}desc")
    assert root.get("aria-labelledby") == f"{title.get('id')} {desc.get('id')}"
    assert title.text.startswith("Block diagram: ") and desc.text
    assert len(root.findall(f".//{SVG}path")) > 10


@pytest.mark.parametrize("type_,dob,tau", STRUCTURES)
def test_diagram_holds_the_blocks_of_its_structure_and_no_others(type_, dob, tau):
    _, nodes, signals = _read(_svg(type_, dob, tau))
    blocks = {n for n, (kind, _, _) in nodes.items() if kind == "block"}
    expected = {"controller", "plant"} | ({"lpf"} if tau else set()) | ({"inverse-model", "q-filter"} if dob else set())
    assert blocks == expected
    junctions = {n for n, (kind, _, _) in nodes.items() if kind == "junction"}
    assert junctions == {"sum-e", "sum-d"} | ({"sum-u", "sum-dob"} if dob else set())
    sliding = type_ in ("smc", "msmc", "pidsmc")
    assert nodes["controller"][1] == {"pid": "PID C(s)", "tf": "C(s)", "smc": "SMC sliding law", "msmc":
                                      "M-SMC sliding law", "pidsmc": "PID-SMC sliding law"}[type_]
    assert any(k == "state" for *_, k, _ in signals) == sliding  # a sliding law reads the plant state
    texts = " ".join(t for _, _, ts in nodes.values() for t in ts)
    assert ("Q(s)" in texts) == dob and ("LPF" in texts) == (tau is not None)
    if tau:
        assert "τ = 0.01 s" in texts
    if dob:
        assert "1/(0.02 s + 1)³" in texts  # Q = 1/(τ s + 1)^3 of the settings


@pytest.mark.parametrize("type_,dob,tau", STRUCTURES)
def test_junction_signs_give_the_symbolic_loop(type_, dob, tau):
    _, nodes, signals = _read(_svg(type_, dob, tau))
    drawn = _solve_drawn(nodes, signals)
    derived = solve_block_diagram(dob, True)
    C = SYMBOLS["C"]
    for key in ("y/r", "y/d", "u/r", "u/d"):
        expected = derived[key].subs(C, C * F) if tau else derived[key]
        assert sp.simplify(drawn[key] - expected) == 0, (type_, dob, tau, key)


def test_the_sign_check_fails_on_a_flipped_dob_sign():
    # the check above can fail: d̂ added instead of subtracted gives another loop
    _, nodes, signals = _read(_svg("pid", True, None))
    flipped = [(s, t, "+" if t == "sum-u" and s == "q-filter" else g, k, ["+"] if t == "sum-u" and s == "q-filter"
                else shown) for s, t, g, k, shown in signals]
    drawn = _solve_drawn(nodes, flipped)
    assert sp.simplify(drawn["y/d"] - solve_block_diagram(True, True)["y/d"]) != 0


@pytest.mark.parametrize("type_", ["smc", "msmc", "pidsmc"])
def test_sliding_block_shows_the_law_the_simulator_runs(type_):
    # u_c = u_eq + K·σ(S): the switching term is added (design.control.laws.sliding_step), as drawn
    _, nodes, _ = _read(_svg(type_, True, None, params={"switching": "sigmoid"}))
    law = [t for t in nodes["controller"][2] if t.startswith("u_c = ")]
    assert law and law[0].startswith("u_c = u_eq + K")
    kind = {"smc": "sign", "msmc": "sigmoid", "pidsmc": "sat"}[type_]
    coef = sliding_coefficients(NUMPY, {"c": (25.0, 10.0, 1.0), "ki": 0.0, "b": 24.0, "k": 2.0, "width": 0.05,
                                        "u_max": None}, 3)
    e = [np.array(0.3), np.array(-0.2), np.array(0.1)]
    drift = np.array(0.7)
    u, s, _ = sliding_step(NUMPY, e, drift, np.array(0.0), coef, 0.001, kind)
    assert float(u - equivalent_control(e, drift, coef)) == pytest.approx(2.0 * float(switching(NUMPY, kind, s, 0.05)))


def test_surface_of_relative_degree_three():
    d = diagram_of("smc", False, None, relative_degree=3)
    assert "S = ë + c0 ė + c1 e" in next(n for n in d.nodes if n.id == "controller").detail
    p = diagram_of("pidsmc", False, None, relative_degree=3)
    assert next(n for n in p.nodes if n.id == "controller").detail[:2] == ("S = (d/dt + ω)·", "(λ1 e + λ2 ∫e + λ3 ė)")


def test_unknown_type_is_refused():
    with pytest.raises(ValueError, match="type_"):
        diagram_of("lqr", True, None)


# ---- the DC motor's printed plant (paper §VI and Fig. 22), checked exactly against the study's box


def _box(num, den, tol):
    """A stand-in result: the ±tol box of a nominal plant, computed here by hand (no vertices listed)."""
    b = lambda cs: tuple((Fraction(c) * (1 - Fraction(tol)), Fraction(c) * (1 + Fraction(tol))) for c in cs)
    return SimpleNamespace(family=SimpleNamespace(num_bounds=b(num), den_bounds=b(den), vertices=()))


def test_dc_motor_printed_plant_is_in_its_box():
    motor = next(p for p in PAPER_PLANTS if p[0].startswith("Sec. VI"))
    assert motor[1:] == (("0.6",), ("0.00676", "0.1622", "0.36"))  # paper §VI: 0.6/(0.00676 s² + 0.1622 s + 0.36)
    # K/((Js + b)(Ls + R) + K²) with the example's R = 16.22, L = 0.676, J = 0.01, b = 0, K = 0.6
    R, L, J, b, K = (Fraction(x) for x in ("16.22", "0.676", "0.01", "0", "0.6"))
    assert (J * L, J * R + b * L, b * R + K * K) == tuple(Fraction(x) for x in motor[2])
    box = _box(("0.6",), ("0.00676", "0.1622", "0.36"), "0.2")  # examples/paper-dc-motor.toml
    p = _paper_plant(*motor, box)
    assert p.applies and p.in_box and p.outside == () and p.verdict == "inside the box, not a vertex"


def test_smc_motor_is_the_dc_motor_divided_by_jl():
    smc = next(p for p in PAPER_PLANTS if p[0].startswith("Sec. IX"))
    p = _paper_plant(*smc, _box(("0.6",), ("0.00676", "0.1622", "0.36"), "0.2"))
    assert not p.in_box and "den s²: 1 > 0.008112" in p.outside
    # λ·(88.76, 1, 24, 53.25) in the box: λ within every coefficient's [lo/c, hi/c]
    coeffs = [Fraction(x) for x in ("88.76", "1", "24", "53.25")]
    nominal = [Fraction(x) for x in ("0.6", "0.00676", "0.1622", "0.36")]
    lo = max(Fraction(8, 10) * n / c for n, c in zip(nominal, coeffs))
    hi = min(Fraction(12, 10) * n / c for n, c in zip(nominal, coeffs))
    assert lo < Fraction(676, 100000) < hi  # 1/(J·L) scales it back to the printed DC motor
    assert p.scaled == f"λ ∈ [{float(lo):.4g}, {float(hi):.4g}]"
    # and in the SMC motor's own ±10 % box it is the nominal plant
    own = _paper_plant(*smc, _box(("88.76",), ("1", "24", "53.25"), "0.1"))
    assert own.in_box


@pytest.mark.parametrize("lpf_tau", [None, 0.01])
def test_drawn_dob_loop_is_the_simulators_linear_part(lpf_tau):
    # a second, numerical check against the loop as implemented: the simulator's continuous linear part
    # (design.simulation.discretize.closed_loop_matrices: plant, LPF, DOB filter [Q/Pn, −Q]) from the law's
    # command u_c and from d to y and u, on a vertex plant P ≠ Pn, equals the drawn graph with the law cut out
    from design.control.qfilter import umeno_hori_q
    from design.plant.transfer import TransferFunction
    from design.simulation.discretize import closed_loop_matrices

    P = TransferFunction([Fraction("28.8")], [Fraction(x) for x in ("1.2", "7.2", "20.8", "28.8")])  # Fig. 17, a vertex
    Pn = TransferFunction([24], [1, 9, 26, 24])
    Q = umeno_hori_q(3, Fraction(2, 100), 3)
    lin = closed_loop_matrices(P, lpf_tau, Pn, Q)
    _, nodes, signals = _read(_svg("pid", True, lpf_tau))
    u_c, d, s = sp.symbols("u_c d s")
    out = {n: sp.Symbol(f"x_{n.replace('-', '_')}") for n in nodes}
    tf = lambda t: sum(float(c) * s ** i for i, c in enumerate(reversed(t.num.coeffs))) / \
        sum(float(c) * s ** i for i, c in enumerate(reversed(t.den.coeffs)))
    blocks = {"lpf": 1 / (lpf_tau * s + 1) if lpf_tau else None, "plant": tf(P), "inverse-model": 1 / tf(Pn),
              "q-filter": tf(Q)}
    eqs = [sp.Eq(out["controller"], u_c), sp.Eq(out["d"], d)]
    inputs = {n: [] for n in nodes}
    for src, dst, sign, kind, _ in signals:
        if kind == "signal":
            inputs[dst].append((-1 if sign == "−" else 1) * out[src])
    for n, (kind, _, _) in nodes.items():
        if n in ("controller", "d", "r"):
            continue
        total = sum(inputs[n])
        eqs.append(sp.Eq(out[n], blocks[n] * total if kind == "block" else total))
    sol = sp.solve(eqs, [v for k, v in out.items() if k != "r"], dict=True)[0]
    y, u = sol[out["plant"]], sol[out["u-branch"]]
    for w in (0.3, 2.0, 40.0):
        z = 1j * w
        R = np.linalg.solve(z * np.eye(len(lin.A)) - lin.A, np.column_stack([lin.Bv, lin.Bw[:, 0]]))
        sim_y = lin.rows[0] @ R
        sim_u = lin.rows[2] @ R + np.array([lin.u_v, 0.0])
        drawn = [complex(e.subs(s, z)) for e in (y.diff(u_c), y.diff(d), u.diff(u_c), u.diff(d))]
        assert drawn == pytest.approx([*sim_y, *sim_u], rel=1e-9, abs=1e-12), w
