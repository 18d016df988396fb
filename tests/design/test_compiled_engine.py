"""The compiled engine against the numpy reference engine: every law, with and without DOB and LPF, every disturbance.

The numpy engine (:mod:`design.simulation.engine`) is the reference: it is
checked against ``solve_ivp`` on the same sampled-data loop in
``tests/design/test_simulate.py`` and ``tests/design/test_laws.py``. The
compiled engine (:mod:`design.simulation.compiled`) evaluates the same laws,
traced into C, and the same sampled maps in another order of summation, so
the two agree to round-off: here to 1e-12 relative to each signal's size;
the DOB's estimate d̂, which is y through the inverse model ``Q/Pn`` (a gain
of 5208 at high frequency on the third-order family), to that plus what the
engines' differences in y and u explain.
"""

import numpy as np
import pytest

from design.codegen import compiler
from design.control import DOB, MSMC, PID, PIDSMC, SMC, LowPass, Strategy
from design.control.qfilter import umeno_hori_q
from design.errors import DesignError
from design.plant.interval_plant import IntervalPlant
from design.simulation import compiled
from design.simulation.disturbances import BandLimitedNoise, Sawtooth, Sine, Square, Staircase, Step
from design.simulation.metrics import compute_metrics
from design.simulation.simulate import Run, simulate

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler: the compiled engine falls back to numpy")

SECOND = IntervalPlant.from_nominal([88.76], [1, 24, 53.25], 0.2)
THIRD = IntervalPlant.from_nominal([24], [1, 9, 26, 24], 0.2)
DISTURBANCES = (None, Step(0.5, start=0.1), Sine(0.5, 5.0, start=0.1), Square(0.5, 10.0, start=0.1),
                Sawtooth(0.5, 10.0, start=0.1), Staircase(0.05, step_height=0.2, start=0.1))
SIGNALS = ("y", "u", "u_c", "d", "d_hat", "s", "noise")


def _laws(r: int) -> dict:
    """Every law and option the engine has, for relative degree ``r``."""
    c = (10.0,) if r == 2 else (20.0, 100.0)
    return {
        "PID clamping": PID(2.0, 2.0, 0.5, n=100.0),
        "PID clamping limited": PID(2.0, 6.0, 0.5, n=100.0, u_max=1.5),
        "PID back-calculation limited": PID(2.0, 6.0, 0.5, n=100.0, u_max=1.5, anti_windup="back_calculation"),
        "PID no anti-windup limited": PID(2.0, 6.0, 0.5, n=100.0, u_max=1.5, anti_windup="none"),
        "SMC sign": SMC(c, 2.0),
        "SMC sign limited": SMC(c, 2.0, u_max=5.0),
        "M-SMC sigmoid": MSMC(c, 2.0, "sigmoid", 0.5),
        "M-SMC tanh limited": MSMC(c, 2.0, "tanh", 0.5, u_max=5.0),
        "PID-SMC sat": PIDSMC(10.0, 20.0, 1.0, 2.0, 0.5, omega=10.0),
    }


def _batch():
    """Every law × {plain, LPF, DOB, LPF + DOB} × every disturbance, on vertex plants of two families."""
    runs = []
    for family in (SECOND, THIRD):
        nominal = family.nominal()
        dob = DOB(nominal, umeno_hori_q(3, 0.02, family.relative_degree))
        vertices = family.vertices()
        for i, (name, law) in enumerate(_laws(family.relative_degree).items()):
            for j, strategy in enumerate((Strategy(law), Strategy(law, LowPass(0.01)), Strategy(law, None, dob),
                                          Strategy(law, LowPass(0.01), dob))):
                for k, dist in enumerate(DISTURBANCES):
                    if (i + j + k) % 2:  # half the grid: every law, filter and disturbance still occurs
                        continue
                    runs.append(Run(vertices[(i + j + k) % len(vertices)].tf, strategy, dist, 1.0, nominal=nominal,
                                    labels=(("law", name),)))
    return runs


@pytest.fixture(scope="module")
def both():
    runs = _batch()
    return runs, simulate(runs, horizon=0.6, engine="numpy"), simulate(runs, horizon=0.6, engine="compiled")


def _agree(a: np.ndarray, b: np.ndarray, what: str) -> None:
    assert a.shape == b.shape, what
    assert np.array_equal(np.isnan(a), np.isnan(b)), what
    finite = ~np.isnan(a)
    scale = max(1.0, float(np.max(np.abs(a[finite]), initial=0.0)))
    gap = float(np.max(np.abs(a[finite] - b[finite]), initial=0.0))
    assert gap <= 1e-12 * scale, f"{what}: {gap:.3g} > 1e-12 × {scale:.3g}"


def test_both_engines_ran_what_they_say(both):
    runs, ref, fast = both
    assert ref.engine == "numpy" and fast.engine == "compiled"
    assert fast.input_index == tuple(range(len(runs)))  # rows in the order passed in
    assert fast.runs == tuple(runs)
    laws = {r.describe()["law"] for r in runs}
    assert len(laws) == 9


@pytest.mark.parametrize("signal", ("y", "u", "u_c", "d", "s"))
def test_compiled_engine_equals_the_numpy_reference_on_every_law(both, signal):
    runs, ref, fast = both
    order = np.argsort(ref.input_index)  # the numpy engine's rows back into the order passed in
    a, b = getattr(ref, signal)[order], getattr(fast, signal)
    for name in sorted({r.describe()["law"] for r in runs}):
        rows = [i for i, r in enumerate(runs) if r.describe()["law"] == name]
        _agree(a[rows], b[rows], f"{signal} of {name}")


def _inverse_gain(dob) -> float:
    """The largest ``|Q/Pn|`` on the imaginary axis: the DOB's gain from y to d̂ (dense ω grid)."""
    s = 1j * np.logspace(-3, 7, 4001)
    q, pn = dob.q, dob.pn
    ratio = (np.polyval(q.num.to_float(), s) * np.polyval(pn.den.to_float(), s)
             / (np.polyval(q.den.to_float(), s) * np.polyval(pn.num.to_float(), s)))
    return float(np.max(np.abs(ratio)))


def test_compiled_engine_equals_the_numpy_reference_on_the_dob_estimate(both):
    # d̂ = Q·Pn⁻¹·y − Q·u: the engines' round-off in y reaches d̂ multiplied by |Q/Pn| (5208 at high
    # frequency for Q = 1/(0.02 s + 1)³ on 24/(s³ + …): 1/(24·0.02³)), in u by |Q| <= 1. So d̂ agrees to
    # 1e-12 of its size plus what y's and u's own differences (each within 1e-12, above) explain.
    runs, ref, fast = both
    order = np.argsort(ref.input_index)
    (ya, yb), (ua, ub), (da, db) = ((getattr(ref, k)[order], getattr(fast, k)) for k in ("y", "u", "d_hat"))
    assert _inverse_gain(DOB(THIRD.nominal(), umeno_hori_q(3, 0.02, 3))) == pytest.approx(1 / (24 * 0.02 ** 3),
                                                                                          rel=1e-3)
    for name in sorted({r.describe()["law"] for r in runs}):
        rows = [i for i, r in enumerate(runs) if r.describe()["law"] == name]
        scale = max(1.0, float(np.nanmax(np.abs(da[rows]), initial=0.0)))
        assert np.array_equal(np.isnan(da[rows]), np.isnan(db[rows])), name
        for i in rows:
            dob = runs[i].strategy.dob
            gap = float(np.nanmax(np.abs(da[i] - db[i]), initial=0.0))
            if dob is None:
                assert gap <= 1e-12 * scale, f"d_hat of {name} without DOB: {gap:.3g}"
                continue
            explained = (_inverse_gain(dob) * float(np.max(np.abs(ya[i] - yb[i])))
                         + float(np.max(np.abs(ua[i] - ub[i]))))
            assert gap <= 1e-12 * scale + explained, \
                f"d_hat of {name}: {gap:.3g} > 1e-12 × {scale:.3g} + {explained:.3g}"


def test_compiled_engine_equals_the_numpy_reference_with_noise():
    # the noise enters e, u and d̂ and z's noise columns (first-order hold): a PID with LPF + DOB and an M-SMC
    nominal = THIRD.nominal()
    dob = DOB(nominal, umeno_hori_q(3, 0.02, 3))
    noise = BandLimitedNoise(0.01, 50.0, seed=3)
    runs = [Run(THIRD.vertices()[1].tf, Strategy(PID(2.0, 2.0, 0.5, n=100.0), LowPass(0.01), dob), Step(0.5, 0.1),
                noise=noise),
            Run(THIRD.vertices()[2].tf, Strategy(MSMC((20.0, 100.0), 2.0, "sigmoid", 0.5)), Sine(0.5, 5.0, 0.1),
                noise=noise, nominal=nominal)]
    ref, fast = (simulate(runs, horizon=0.5, engine=e) for e in ("numpy", "compiled"))
    order = np.argsort(ref.input_index)
    for signal in SIGNALS:
        _agree(getattr(ref, signal)[order], getattr(fast, signal), signal)


def test_compiled_engine_records_only_what_is_asked_and_no_padding():
    runs = _batch()[:7]
    tr = simulate(runs, horizon=0.2, record=("y", "u"), engine="compiled")
    assert tr.u_c is None and tr.d is None and tr.d_hat is None and tr.s is None and tr.noise is None
    assert tr.y.shape == (7, 201) and tr.y.flags.c_contiguous and tr.u.flags.c_contiguous  # no copies, no dummies
    assert not tr.y.flags.writeable


def test_without_a_compiler_auto_falls_back_to_numpy_with_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("DOBSMC_CACHE", str(tmp_path))  # no cached library
    monkeypatch.setenv("PATH", str(tmp_path))  # no cc, gcc, clang
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(compiled, "_loaded", {})
    runs = _batch()[:3]
    tr = simulate(runs, horizon=0.1)
    assert tr.engine == "numpy"
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "numpy engine" in err[0] and "no C compiler" in err[0]
    simulate(runs, horizon=0.1)
    assert capsys.readouterr().err == ""  # once per process and reason
    with pytest.raises(DesignError) as info:
        simulate(runs, horizon=0.1, engine="compiled")
    assert info.value.field == "engine" and "no C compiler" in str(info.value)


def test_an_unknown_engine_is_refused():
    with pytest.raises(DesignError) as info:
        simulate(_batch()[:1], horizon=0.1, engine="fortran")
    assert info.value.field == "engine" and "auto, compiled, numpy" in str(info.value)


@pytest.mark.parametrize("engine", ("numpy", "compiled"))
def test_every_records_the_same_samples_decimated(engine):
    # the plant is stepped at h either way: the decimated signals are the full ones' every 10th sample
    runs = _batch()[:6]
    full = simulate(runs, horizon=0.2, engine=engine)
    thin = simulate(runs, horizon=0.2, engine=engine, every=10)
    assert thin.every == 10 and thin.time.shape == (21,)
    assert np.array_equal(thin.time, full.time[::10])
    for signal in ("y", "u", "u_c", "d", "d_hat", "s"):
        assert np.array_equal(getattr(thin, signal), getattr(full, signal)[:, ::10], equal_nan=True), signal
    with pytest.raises(DesignError) as info:
        compute_metrics(thin)
    assert info.value.field == "traj" and "every sample" in str(info.value)


def test_every_must_divide_the_horizon():
    with pytest.raises(DesignError) as info:
        simulate(_batch()[:1], horizon=0.2, every=3)
    assert info.value.field == "every" and "multiple" in str(info.value)
    with pytest.raises(DesignError) as info:
        simulate(_batch()[:1], horizon=0.2, every=0)
    assert info.value.field == "every"


@pytest.mark.parametrize("every", (1, 10))
def test_chunks_carry_each_runs_state_exactly(monkeypatch, every):
    # the horizon a chunk of samples at a time (the exogenous inputs tabulated per chunk): a chunk of 37
    # samples, which no recording stride divides, gives the same numbers as one chunk for the whole horizon
    runs = _batch()[::9]
    whole = simulate(runs, horizon=0.4, engine="compiled", every=every)
    monkeypatch.setattr(compiled, "CHUNK", 37)
    chunked = simulate(runs, horizon=0.4, engine="compiled", every=every)
    for signal in ("y", "u", "u_c", "d_hat", "s"):
        assert np.array_equal(getattr(chunked, signal), getattr(whole, signal), equal_nan=True), signal
