"""Worst-case frequency-domain robustness over the interval box (verify.robust.margins).

Independent answers: hand derivations for a first-order and a second-order
interval plant; dense seeded sampling of the box (random plants and every
vertex, a log frequency grid refined by scipy's bounded scalar minimizer and
brentq) that must never beat the rigorous bound; numpy re-evaluation of the
reported worst plant at the reported frequency.
"""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from design.control.values import SMC
from design.plant.interval_plant import IntervalPlant
from verify.robust.closed_loop import closed_loop
from verify.robust.linear_controller import linear_controller, pid, transfer_function
from verify.robust.margins import GAIN_MARGIN_CAP, envelopes, robust_margins
from verify.robust.observer import disturbance_observer
from verify.robust.segments import generalized_kharitonov_segments

EXAMPLES = Path(__file__).resolve().parents[2] / "reports" / "examples"
PEAKS = ("ms", "mt", "s_dob", "t_dob")


# --- hand-derivable cases ---------------------------------------------------------------------


def test_first_order_p_controller_by_hand():
    # P = b/(s + a), C = k: S = (s + a)/(s + a + k b), T = k b/(s + a + k b), L = k b/(s + a).
    a1, a2, b1, b2, k = 1.0, 3.0, 1.0, 2.0, 2.0
    plant = IntervalPlant.from_bounds([[b1, b2]], [[1, 1], [a1, a2]])
    m = robust_margins(closed_loop(plant, transfer_function([k], [1])), rtol=1e-6)
    # |T|² = k²b²/(ω² + (a + k b)²) decreases in ω, increases in b, decreases in a: max k b2/(a1 + k b2) at ω = 0.
    assert m.mt.value == pytest.approx(k * b2 / (a1 + k * b2), abs=1e-6)
    assert m.mt.frequency == 0.0 and m.mt.num == (b2,) and m.mt.den == (1.0, a1)
    # |S|² = (ω² + a²)/(ω² + (a + k b)²) < 1, → 1 as ω → ∞: Ms = 1, a limit at ω = ∞.
    assert m.ms.value == pytest.approx(1.0, abs=1e-6) and m.ms.frequency == math.inf
    # L(jω) = k b/(jω + a) has phase in (−90°, 0]: it never meets the negative real axis.
    assert m.gain_margin.value == math.inf and m.gain_margin.bound >= GAIN_MARGIN_CAP / 2
    # |L| = 1 at ω² = k²b² − a²; PM = 180° − atan(ω/a), smallest for the largest ω/a: b = b2, a = a1.
    pm = 180 - math.degrees(math.atan(math.sqrt(k * k * b2 * b2 - a1 * a1) / a1))
    assert m.phase_margin.value == pytest.approx(pm, abs=1e-6)
    assert m.phase_margin.frequency == pytest.approx(math.sqrt(k * k * b2 * b2 - a1 * a1), abs=1e-6)
    # S − 1/2 = (s + a − k b)/(2(s + a + k b)); |s + a − kb| < |s + a + kb| (a, kb > 0), → 1/2 at ∞:
    # sup|S − 1/2| = 1/2, α = 2.
    assert m.disk_margin.value == pytest.approx(2.0, abs=1e-6) and m.disk_margin.frequency == math.inf
    for w in (m.ms, m.mt):
        assert w.value <= w.bound <= w.value * (1 + 1e-6) + 1e-15
    for w in (m.phase_margin, m.disk_margin):
        assert w.value * (1 - 1e-6) - 1e-15 <= w.bound <= w.value
    assert m.s_dob is None and m.t_dob is None


def test_second_order_resonance_by_hand():
    # P = 1/(s² + c s + 1), c ∈ [0.2, 0.4], C = k = 1: T = 1/(s² + c s + 2), a resonant peak.
    # |1/(2 − ω² + j c ω)|² is largest at ω² = 2 − c²/2 with value 1/(c²(2 − c²/4)) (for c² < 4),
    # which decreases in c: worst c = 0.2. S = (s² + c s + 1)/(s² + c s + 2); Ms over ω by the same
    # algebra: |S|² = ((1 − ω²)² + c²ω²)/((2 − ω²)² + c²ω²), maximized numerically below as a check.
    plant = IntervalPlant.from_bounds([[1, 1]], [[1, 1], [0.2, 0.4], [1, 1]])
    m = robust_margins(closed_loop(plant, transfer_function([1], [1])), rtol=1e-6)
    c = 0.2
    assert m.mt.value == pytest.approx(1 / math.sqrt(c * c * (2 - c * c / 4)), rel=1e-6)
    assert m.mt.frequency == pytest.approx(math.sqrt(2 - c * c / 2), rel=1e-3)
    assert m.mt.den == pytest.approx((1.0, c, 1.0))
    ms = -minimize_scalar(lambda w: -math.hypot(1 - w * w, c * w) / math.hypot(2 - w * w, c * w),
                          bounds=(1.0, 1.6), method="bounded", options={"xatol": 1e-10}).fun
    assert m.ms.value == pytest.approx(ms, rel=1e-6) and m.ms.bound >= ms


# --- dense sampling never beats the rigorous bound ----------------------------------------------


def _members(plant, n, seed):
    rng = np.random.default_rng(seed)
    N, D = plant.sample(rng, n)
    nums = [np.array([float(v) for v in pair]) for pair in itertools.product(*zip(plant.num.lower, plant.num.upper))]
    dens = [np.array([float(v) for v in pair]) for pair in itertools.product(*zip(plant.den.lower, plant.den.upper))]
    vn = np.array([a for a in nums for _ in dens])
    vd = np.array([b for _ in nums for b in dens])
    # and 11 points on every generalized Kharitonov segment (where the extremes are)
    sn, sd = [], []
    for seg in generalized_kharitonov_segments(plant):
        n0, n1 = (np.pad(p.to_float(), (N.shape[1] - len(p.coeffs), 0)) for p in (seg.num0, seg.num1))
        d0, d1 = seg.den0.to_float(), seg.den1.to_float()
        for lam in np.linspace(0, 1, 11):
            sn.append((1 - lam) * n0 + lam * n1)
            sd.append((1 - lam) * d0 + lam * d1)
    return np.vstack([N, vn, sn]), np.vstack([D, vd, sd])


def _functions(loop):
    """(a, b, c, d) polynomials of (a·N + b·D)/(c·N + d·D) for each peak, as float arrays."""
    f1, f2 = loop.F1.to_float(), loop.F2.to_float()
    out = {"ms": ([0.0], f1, f2, f1), "mt": (f2, [0.0], f2, f1), "disk": (-f2, f1, 2 * f2, 2 * f1)}
    if loop.dob is not None:
        o = loop.dob
        c, d = (o.pn_den * o.q_num).to_float(), (o.pn_num * (o.q_den - o.q_num)).to_float()
        out.update(s_dob=(d, [0.0], c, d), t_dob=(c, [0.0], c, d))
    return out


def _sampled(loop, n, seed):
    """Sampled sup of each peak, sampled inf of GM and PM (grid + local refinement), one pass."""
    N, D = _members(loop.plant, n, seed)
    w = np.concatenate([[0.0], np.geomspace(1e-3, 1e4, 2000)])
    s = 1j * w
    Nw = N @ (s[None, :] ** np.arange(N.shape[1] - 1, -1, -1)[:, None])
    Dw = D @ (s[None, :] ** np.arange(D.shape[1] - 1, -1, -1)[:, None])
    out = {}
    for name, (a, b, c, d) in _functions(loop).items():
        pa, pb, pc, pd = (np.polyval(np.asarray(p, float), s) for p in (a, b, c, d))
        F = np.abs((pa * Nw + pb * Dw) / (pc * Nw + pd * Dw))
        i, j = np.unravel_index(np.argmax(F), F.shape)

        def neg(x, i=i):
            z = 1j * x
            num, den = np.polyval(N[i], z), np.polyval(D[i], z)
            return -abs((np.polyval(a, z) * num + np.polyval(b, z) * den)
                        / (np.polyval(c, z) * num + np.polyval(d, z) * den))
        lo, hi = w[max(j - 1, 0)], w[min(j + 1, len(w) - 1)]
        best = max(F[i, j], -minimize_scalar(neg, bounds=(lo, hi), method="bounded").fun)
        out[name] = max(best, float(np.max(F[:, -1])))
    f1, f2 = loop.F1.to_float(), loop.F2.to_float()
    with np.errstate(divide="ignore", invalid="ignore"):
        L = np.polyval(f2, s) * Nw / (np.polyval(f1, s) * Dw)
    row = L[:, 1:]

    def Lat(x, i):
        z = 1j * x
        return np.polyval(f2, z) * np.polyval(N[i], z) / (np.polyval(f1, z) * np.polyval(D[i], z))

    def refined(g, estimate, crossing, value):
        """brentq on the 30 most critical grid crossings (sign changes of g between grid points)."""
        i, j = np.nonzero(np.sign(g[:, :-1]) != np.sign(g[:, 1:]))
        est = estimate(i, j)
        keep = np.isfinite(est)
        i, j, est = i[keep], j[keep], est[keep]
        best = math.inf
        for k in np.argsort(est)[:30]:
            x = brentq(lambda x: crossing(Lat(x, i[k])), w[j[k] + 1], w[j[k] + 2])
            best = min(best, value(Lat(x, i[k])))
        return best

    def gm_estimate(i, j):
        re = row.real[i, j]
        return np.where((re > -1) & (re < 0), -1 / re, np.inf)

    def pm_estimate(i, j):
        return 180 - np.degrees(np.abs(np.angle(row[i, j])))

    gm = refined(row.imag, gm_estimate, lambda v: v.imag,
                 lambda v: -1 / v.real if -1 < v.real < 0 else math.inf)
    pm = refined(np.abs(row) - 1, pm_estimate, lambda v: abs(v) - 1,
                 lambda v: 180 - math.degrees(abs(np.angle(v))))
    out["gain_margin"], out["phase_margin"] = gm, pm
    return out


def _third_order():
    return IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)


def _loops():
    P3 = _third_order()
    C = pid(3, 2, 0.5, n=100)
    motor = IntervalPlant.from_nominal([0.6], [0.00676, 0.1622, 0.36], 0.2)
    Cm = pid(2, 1.5, 0.05, n=100)
    return {
        "third-order PID": closed_loop(P3, C),
        "third-order PID + DOB": closed_loop(P3, C, dob=disturbance_observer(P3, q_order=3, q_tau=0.02)),
        "DC motor PID + DOB": closed_loop(motor, Cm, dob=disturbance_observer(motor, q_order=2, q_tau=0.01)),
        # a type-1 plant b/(s² + a s): D(0) = 0 for every member, L → ∞ at ω = 0 (the 1/L enclosures)
        "integrator plant PID": closed_loop(IntervalPlant.from_bounds([[0.8, 1.2]], [[1, 1], [1, 2], [0, 0]]),
                                            pid(2, 0.5, 1, n=50)),
    }


@pytest.mark.parametrize("name", list(_loops()))
def test_dense_sampling_never_beats_the_bound(name):
    loop = _loops()[name]
    m = robust_margins(loop)
    sampled = _sampled(loop, 1500, seed=7)
    for key, wc in (("ms", m.ms), ("mt", m.mt), ("s_dob", m.s_dob), ("t_dob", m.t_dob)):
        if wc is None:
            assert key not in sampled
            continue
        assert wc.bounded, wc.reason
        assert sampled[key] <= wc.bound, (key, sampled[key], wc.bound)
        assert wc.value <= wc.bound <= wc.value * (1 + 1e-3) * (1 + 1e-12)
        # the sampled worst case is close to the reported one (the bound is not loose)
        assert sampled[key] >= wc.value * (1 - 1e-2), (key, sampled[key], wc.value)
    assert m.disk_margin.bounded
    assert 1 / sampled["disk"] >= m.disk_margin.bound
    assert m.disk_margin.bound <= m.disk_margin.value <= m.disk_margin.bound * (1 + 2e-3)
    for key in ("gain_margin", "phase_margin"):
        wc = getattr(m, key)
        assert wc.bounded, wc.reason
        assert sampled[key] >= wc.bound, (key, sampled[key], wc.bound)
        assert wc.bound <= wc.value
        if math.isfinite(sampled[key]):
            assert sampled[key] <= wc.value * (1 + 1e-2), (key, sampled[key], wc.value)


# --- the reported worst plant attains the value ------------------------------------------------


@pytest.mark.parametrize("name", list(_loops()))
def test_reported_value_is_attained(name):
    loop = _loops()[name]
    m = robust_margins(loop)
    funcs = _functions(loop)
    f1, f2 = loop.F1.to_float(), loop.F2.to_float()
    for key in ("ms", "mt", "disk_margin", "s_dob", "t_dob", "gain_margin", "phase_margin"):
        wc = getattr(m, key)
        if wc is None or not math.isfinite(wc.value):
            continue
        num, den = np.array(wc.num), np.array(wc.den)
        if wc.frequency == math.inf:
            z = 1j * 1e9
        else:
            z = 1j * wc.frequency
        N, D = np.polyval(num, z), np.polyval(den, z)
        if key in ("gain_margin", "phase_margin"):
            L = np.polyval(f2, z) * N / (np.polyval(f1, z) * D)
            got = -1 / L.real if key == "gain_margin" else 180 - math.degrees(abs(np.angle(L)))
            if key == "gain_margin":
                assert abs(L.imag) <= 1e-6 * abs(L)
            else:
                assert abs(L) == pytest.approx(1, rel=1e-6)
        else:
            a, b, c, d = funcs["disk" if key == "disk_margin" else key]
            v = abs((np.polyval(a, z) * N + np.polyval(b, z) * D) / (np.polyval(c, z) * N + np.polyval(d, z) * D))
            got = 1 / v if key == "disk_margin" else v
        assert got == pytest.approx(wc.value, rel=1e-2), (key, got, wc.value)
        # the plant lies in the box
        assert all(float(lo) - 1e-9 <= v <= float(hi) + 1e-9 for v, lo, hi in
                   zip(wc.den, loop.plant.den.lower, loop.plant.den.upper))


# --- no bound when the family is not robustly stable --------------------------------------------


def test_not_robustly_stable_family_is_not_bounded():
    # P = 24/(s³ + 9s² + 26s + 24) ±20 %, C = 7.5: the centre's δ = s³ + 9s² + 26s + 204 is Hurwitz
    # (9·26 = 234 > 204), the vertex s³·1.2 + 7.2 s² + 20.8 s + (19.2 + 28.8·7.5) is not
    # (7.2·20.8 = 149.76 < 1.2·235.2 = 282.24): some member has a closed-loop pole on the jω axis.
    m = robust_margins(closed_loop(_third_order(), transfer_function([7.5], [1])))
    for key in ("ms", "mt", "gain_margin", "phase_margin", "disk_margin"):
        wc = getattr(m, key)
        assert wc.bounded is False and math.isnan(wc.value) and math.isnan(wc.bound)
        assert "contains 0" in wc.reason


def test_unstable_family_without_axis_crossing_is_not_bounded():
    # C = −2 (positive feedback): δ(0) = D(0) − 48·N(0) ∈ [19.2 − 48·28.8, 28.8 − 48·19.2] < 0 for every member,
    # so every member has a real root in s > 0 (δ(0) < 0 < δ(+∞)); the enclosures alone cannot tell, the exact
    # Routh test of the segment ends does.
    m = robust_margins(closed_loop(_third_order(), transfer_function([-2], [1])))
    for key in ("ms", "mt", "gain_margin", "phase_margin", "disk_margin"):
        wc = getattr(m, key)
        assert not wc.bounded and "not Hurwitz" in wc.reason and "segment" in wc.reason


def test_bad_rtol_names_the_field():
    loop = closed_loop(_third_order(), pid(3, 2, 0.5, n=100))
    with pytest.raises(ValueError, match="rtol"):
        robust_margins(loop, rtol=0)


# --- envelopes ---------------------------------------------------------------------------------


def test_envelope_brackets_the_nominal_and_the_worst_case():
    loop = _loops()["third-order PID + DOB"]
    m = robust_margins(loop)
    w = np.geomspace(0.1, 1000, 400)
    e = envelopes(loop, np.append(w, m.ms.frequency))
    assert np.all(e.s_min <= e.s_nominal + 1e-12) and np.all(e.s_nominal <= e.s_max + 1e-12)
    assert np.all(e.t_min <= e.t_nominal + 1e-12) and np.all(e.t_nominal <= e.t_max + 1e-12)
    assert np.max(e.s_max) <= m.ms.bound and e.s_max[-1] >= m.ms.value * (1 - 1e-2)
    assert np.max(e.s_dob_max) <= m.s_dob.bound and np.max(e.t_dob_max) <= m.t_dob.bound
    e0 = envelopes(_loops()["third-order PID"], w)
    assert e0.s_dob_max is None


# --- the paper's example: all controllers, timing ----------------------------------------------


def _study_loops(path):
    from reports.run.verify import observer_of
    from reports.study.builder import build_controllers, build_dob
    from reports.study.loader import load_study
    study = load_study(path)
    plant = study.plant.family
    dob = observer_of(build_dob(study))
    loops = []
    for spec, built in zip(study.controllers, build_controllers(study)):
        if isinstance(built.value, SMC) or built.value.free_gains():
            continue
        lin = linear_controller(built.value, plant, lpf=built.lpf)
        loops.append(closed_loop(plant, lin, dob=dob if spec.dob else None))
    return loops


def test_paper_third_order_all_controllers_bounded():
    loops = _study_loops(EXAMPLES / "paper-third-order.toml")
    assert loops
    for loop in loops:
        m = robust_margins(loop)
        for wc in (m.ms, m.mt, m.gain_margin, m.phase_margin, m.disk_margin, m.s_dob, m.t_dob):
            if wc is not None:
                assert wc.bounded, wc.reason
                assert (wc.value <= wc.bound) if wc.name in PEAKS else (wc.bound <= wc.value)


# --- the enclosures themselves hold inside every cell ---------------------------------------------


def _random_cells(nseg, W, rng, n):
    from verify.robust.enclosures import Cells
    g = rng.integers(0, 2 * nseg, n)
    tail = g % 2 == 1
    width = 10.0 ** rng.uniform(-4, 0, n)                     # relative cell sizes from 1e-4 to 1
    x = np.where(tail, rng.uniform(0, 1 / W, n), rng.uniform(0, W, n))
    r = np.where(tail, width / W, width * W) / 4
    x = np.maximum(x, r)                                      # keep ω, ν >= 0 inside the cell
    lr = rng.uniform(0, 0.5, n)
    lc = rng.uniform(lr, 1 - lr)
    return Cells(g, x, r, lc, lr)


def test_enclosures_contain_every_point_of_their_cell():
    # Rigour check of the branch and bound's building block, independent of its search: random cells of
    # every size, 40 random points in each, the function evaluated by numpy polyval on the segment plant.
    from verify.robust.enclosures import enclose, family, no_phase_crossing, phase_crossing
    from design.plant.polynomial import Poly
    loop = _loops()["third-order PID + DOB"]
    segments = generalized_kharitonov_segments(loop.plant)
    zero = Poly([0])
    W = 400.0
    rng = np.random.default_rng(3)
    fams = {"S": family(segments, zero, loop.F1, loop.F2, loop.F1),
            "L": family(segments, loop.F2, zero, zero, loop.F1)}
    cells = _random_cells(len(segments), W, rng, 300)
    t = rng.uniform(-1, 1, (300, 40))
    u = rng.uniform(-1, 1, (300, 40))
    xs = cells.x[:, None] + t * cells.r[:, None]
    lams = cells.lc[:, None] + u * cells.lr[:, None]
    omega = np.where(cells.g[:, None] % 2 == 0, xs, 1 / xs)
    values = {}
    for name, fam in fams.items():
        desc = fam.nums_desc[cells.g // 2]                   # (cells, 4, K): n0, n1, d0, d1
        s = 1j * omega
        ev = [np.array([np.polyval(desc[i, p], s[i]) for i in range(len(s))]) for p in range(4)]
        values[name] = (ev[0] + lams * ev[1]) / (ev[2] + lams * ev[3])
        enc = enclose(fam, cells)
        upper = enc.peak_upper()
        _, rad = enc.radius()
        f = values[name]
        assert np.all(np.abs(f) <= upper[:, None] * (1 + 1e-12)), name
        assert np.all(np.abs(f - enc.f0[:, None]) <= rad[:, None] * (1 + 1e-12)), name
        ci, radi = enc.inverse_radius()
        assert np.all(np.abs(1 / f - ci[:, None]) <= radi[:, None] * (1 + 1e-12)), name
        assert np.sum(np.isfinite(upper)) > 100                # most cells give a finite bound (not vacuous)
        assert np.sum(np.isfinite(radi)) > 100
    # where the phase-crossing polynomial is declared zero-free, Im L keeps one sign over the cell
    quiet = no_phase_crossing(phase_crossing(fams["L"]), cells)
    assert 20 < np.sum(quiet) < len(quiet)
    im = np.sign(values["L"].imag[quiet])
    assert np.all(im == im[:, :1])
