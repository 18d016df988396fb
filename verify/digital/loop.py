"""The digital loop: the controller's discrete law, the held command and the analog parts, exactly.

The loop that runs is sampled-data (:mod:`design.simulation.simulate` describes the
model; the verifier re-derives it here from the controller *value*, read as
data, and never imports the simulator):

* the analog part — plant ``N/D``, the optional low-pass filter
  ``1/(τ s + 1)`` on the held command, the optional DOB
  ``d̂ = Q/Pn·y − Q·u``, ``u = u_r − d̂`` — is continuous and linear,
  ``ẋ = A x + B u_c``;
* the command ``u_c`` is held constant over each sample ``[t_k, t_k + h)``
  (zero-order hold);
* at ``t_k`` the controller reads ``y(t_k)`` (and, for the sliding laws, the
  output derivatives ``y^(i)(t_k)``, ``i < r``, and the model's drift, as
  the simulator does: an ideal state measurement) and runs its law:

  - PID (:func:`design.control.laws.pid_step`): ``D_k = (D_{k−1} + Kd·N·(e_k −
    e_{k−1}))/(1 + N h)`` (backward Euler), ``u_k = Kp e_k + I_k + D_k``,
    ``I_{k+1} = I_k + h·Ki·e_k`` (forward Euler);
  - the sliding laws (:func:`design.control.laws.sliding_step`) inside the boundary
    layer: ``S_k = λ_I I_k + Σ c_i e^(i)_k``, ``u_k = u_eq,k + sgn(b)(K/w)·S_k``
    (the switching function replaced by its slope ``1/w`` at ``S = 0``:
    ``sat(S/φ)``, ``tanh(S/φ)``, ``S/(|S| + ε)``), ``I_{k+1} = I_k + h·e_k``.

The sampled-data loop is the hybrid system (state ``χ = (x, u_c, c)``, ``c``
the controller's discrete state)

    flow  ``χ̇ = F χ``,  ``F = [[A, B, 0], [0, 0, 0], [0, 0, 0]]`` over each sample,
    jump  ``χ⁺ = J χ + j_r·r`` at every sample instant,

so one sample maps ``χ⁺_k`` to ``χ⁺_{k+1} = J e^{F h} χ⁺_k + j_r r``. The
loop is stable iff the *monodromy* ``M = J e^{F h}`` is Schur (every
eigenvalue ``|z| < 1``). :func:`hybrid_loop` builds ``F``, ``J``, ``j_r``
and the output row in exact rationals for one plant member;
:func:`monodromy` evaluates ``M`` in floating point (a scaling-and-squaring
Taylor exponential, :func:`expm`).

Realization (eigenvalues do not depend on it): for a constant numerator
``b`` the plant state is the output and its derivatives ``(y, ẏ, …,
y^(n−1))`` (so the sliding laws' measurements are fixed rows and ``F`` is
affine in ``a_i/a_n`` and ``b/a_n``, which :mod:`verify.digital.clock_dependent`
uses); otherwise observable canonical form. The DOB's filter ``[Q/Pn, −Q]``
is realized in observable canonical form over ``DQ·Nn``, as the simulator
does.

Not covered: the ``tf`` controller (the simulator has no discrete law for
it) and the plain SMC's ``sign`` switching (not a linear loop);
:func:`digital_law` returns the reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

from design.control.values import MSMC, PID, PIDSMC, SMC, LowPass
from design.plant.interval_plant import IntervalPlant
from design.plant.polynomial import Poly, exact

from verify.errors import VerifyError
from verify.robust.linear_controller import _pid_surface
from verify.robust.observer import DisturbanceObserver
from verify.verdict import NotApplicable

__all__ = ["DigitalLaw", "digital_law", "HybridLoop", "hybrid_loop", "monodromy", "expm", "expm_batch",
           "spectral_radius", "spectral_radii"]


@dataclass(frozen=True, slots=True)
class DigitalLaw:
    """A controller's discrete law as the simulator runs it, exact.

    Attributes
    ----------
    kind : {"pid", "sliding"}
    gains : tuple of Fraction
        PID: ``(Kp, Ki, Kd, N)``. Sliding: ``(λ_I, c_0, …, c_{r−1})``, the
        weights of ``∫e, e, ė, …, e^(r−1)`` in ``S``.
    slope : Fraction
        Sliding: ``sgn(b)·K/w``, the switching term's gain inside the layer
        (0 for PID).
    model_num, model_den : Poly or None
        Sliding: the model of ``u_eq`` (the controller's or the box centre).
    lpf_tau : Fraction or None
        Low-pass filter on the held command.
    description : str
        The law in one sentence, for certificates.
    """

    kind: str
    gains: tuple[Fraction, ...]
    slope: Fraction = Fraction(0)
    model_num: Poly | None = None
    model_den: Poly | None = None
    lpf_tau: Fraction | None = None
    description: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("pid", "sliding"):
            raise VerifyError("law.kind", f'must be "pid" or "sliding", got {self.kind!r}')
        if self.lpf_tau is not None and self.lpf_tau <= 0:
            raise VerifyError("controller.lpf_tau", f"must be > 0, got {self.lpf_tau}")

    @property
    def relative_degree(self) -> int:
        """Sliding: the number of surface terms ``r``; PID: 0."""
        return len(self.gains) - 1 if self.kind == "sliding" else 0


def digital_law(value: object, plant: IntervalPlant, *, lpf: LowPass | None = None) -> DigitalLaw | NotApplicable:
    """The discrete law of a controller value, or why its digital loop is not linear (or not run).

    Parameters
    ----------
    value : design.control.values.Controller
        With every gain fixed.
    plant : IntervalPlant
        Its box centre is the sliding laws' model when the value has none.
    lpf : design.control.values.LowPass, optional

    Returns
    -------
    DigitalLaw or NotApplicable
    """
    tau = None if lpf is None else exact(lpf.tau, "controller.lpf_tau")
    if value.free_gains():
        return NotApplicable("gains not given")
    if isinstance(value, PID):
        kp, ki, kd = (exact(v) for v in (value.kp, value.ki, value.kd)) if value.form == "parallel" else \
            (exact(value.kp), exact(value.kp) / exact(value.ti), exact(value.kp) * exact(value.td or 0))
        n = exact(value.n)
        text = (f"discrete PID: u_k = Kp e_k + I_k + D_k, I_(k+1) = I_k + h Ki e_k (forward Euler), D_k = (D_(k-1) + "
                f"Kd N (e_k - e_(k-1)))/(1 + N h) (backward Euler); Kp={kp}, Ki={ki}, Kd={kd}, N={n}")
        return DigitalLaw("pid", (kp, ki, kd, n), lpf_tau=tau, description=text)
    if isinstance(value, SMC):
        return NotApplicable("sign switching (plain SMC) is not a linear loop; at sample time h its discrete "
                             "sign law chatters with an amplitude of order K·b·h")
    if isinstance(value, (MSMC, PIDSMC)):
        model = value.model if value.model is not None else plant.nominal()
        if model.num.degree != 0:
            return NotApplicable(f"the digital sliding loop is derived for a constant model numerator (relative "
                                 f"degree = order); the model's numerator has degree {model.num.degree}")
        r = model.den.degree
        if isinstance(value, PIDSMC):
            if r < 2:
                return NotApplicable("the PID surface weights ė, which needs relative degree >= 2")
            sigma = _pid_surface(value, r).ascending()  # S = (σ/s)·e: ∫e weight σ_0, e^(i) weight σ_(i+1)
            gains = tuple(sigma)
            k, w = exact(value.k_sw), exact(value.phi)
            switching = "sat"
        else:
            sigma = Poly([1, *value.c]).ascending()  # S = σ·e
            if len(sigma) != r:
                return NotApplicable(f"the surface has {len(sigma) - 1} coefficients, the model's relative degree "
                                     f"is {r}")
            gains = (Fraction(0), *sigma)
            k, w = exact(value.k), exact(value.width)
            switching = value.switching
        b = model.num.leading / model.den.leading
        slope = (k / w) * (1 if b > 0 else -1)
        text = (f"discrete sliding law inside the layer: S_k = λ_I I_k + Σ c_i e^(i)_k, u_k = u_eq,k + "
                f"sgn(b)(K/w) S_k ({switching} switching linearized at S = 0, slope 1/w; K={k}, w={w}), "
                f"I_(k+1) = I_k + h e_k; u_eq from the model {model.num}/({model.den}); the output derivatives "
                f"measured at t_k")
        return DigitalLaw("sliding", gains, slope, model.num, model.den, tau, text)
    return NotApplicable(f"the simulator has no discrete law for a {type(value).__name__} controller, so there "
                         "is no digital loop to certify")


@dataclass(frozen=True, slots=True)
class HybridLoop:
    """The sampled-data loop of one plant member: flow ``F``, jump ``J``, exact.

    Attributes
    ----------
    F : tuple of tuple of Fraction
        ``(N_a + 1 + n_c)²``: ``χ̇ = F χ`` between samples.
    J : tuple of tuple of Fraction
        The sample instant's map ``χ⁺ = J χ + j_r r``.
    j_r : tuple of Fraction
        The reference's column of the jump.
    output : tuple of Fraction
        ``y = output·χ``.
    analog : int
        ``N_a``, the analog states (plant, LPF, DOB filter).
    h : Fraction
        The sample time [s] (the PID's and the integrators' updates use it).
    """

    F: tuple
    J: tuple
    j_r: tuple
    output: tuple
    analog: int
    h: Fraction

    @property
    def size(self) -> int:
        """Dimension of ``χ``."""
        return len(self.F)

    def float_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``(F, J)`` as float arrays."""
        return (np.array(self.F, dtype=float), np.array(self.J, dtype=float))


def _realize_plant(num: Poly, den: Poly, num_degree: int):
    """``(A, B, C)`` of ``num/den`` (lists of Fractions): phase variables for a constant numerator (formal
    degree ``num_degree`` 0), else observable canonical form."""
    n = den.degree
    a = [c / den.leading for c in den.ascending()]  # a_0 … a_n = 1
    A = [[Fraction(0)] * n for _ in range(n)]
    B = [Fraction(0)] * n
    C = [Fraction(0)] * n
    if num_degree == 0:
        for i in range(n - 1):
            A[i][i + 1] = Fraction(1)
        for j in range(n):
            A[n - 1][j] = -a[j]
        B[n - 1] = num.leading / den.leading
        C[0] = Fraction(1)
        return A, B, C, True
    if num_degree >= n:
        raise VerifyError("plant.num", "the plant must be strictly proper to be sampled")
    beta = [c / den.leading for c in num.ascending()] + [Fraction(0)] * (n - num.degree - 1)
    # observable canonical: x_i' = -a_(n-1-i) x_0 + x_(i+1) + β_(n-1-i) u, y = x_0
    for i in range(n):
        A[i][0] = -a[n - 1 - i]
        if i + 1 < n:
            A[i][i + 1] = Fraction(1)
        B[i] = beta[n - 1 - i]
    C[0] = Fraction(1)
    return A, B, C, False


def _observable_miso(nums: Sequence[Poly], den: Poly):
    """Observable canonical realization of ``Σ_j nums[j]/den · u_j``: ``(A, Bs, C, Ds)``."""
    n = den.degree
    a = [c / den.leading for c in den.ascending()]
    A = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        A[i][0] = -a[n - 1 - i]
        if i + 1 < n:
            A[i][i + 1] = Fraction(1)
    Bs, Ds = [], []
    for p in nums:
        coeffs = [c / den.leading for c in p.ascending()] + [Fraction(0)] * (n + 1 - len(p.ascending()))
        d = coeffs[n]
        rem = [coeffs[i] - d * a[i] for i in range(n)]  # numerator minus d·den, degree < n
        Bs.append([rem[n - 1 - i] for i in range(n)])
        Ds.append(d)
    C = [Fraction(1)] + [Fraction(0)] * (n - 1)
    return A, Bs, C, Ds


def hybrid_loop(law: DigitalLaw, num: Poly, den: Poly, h: object, *,
                dob: DisturbanceObserver | None = None, num_degree: int | None = None) -> HybridLoop:
    """The exact flow and jump of the digital loop of ``law`` on the plant ``num/den`` at sample time ``h``.

    Parameters
    ----------
    law : DigitalLaw
    num, den : Poly
        The plant member, descending powers of s, strictly proper.
    h : number
        Sample time [s], > 0 (converted exactly: ``0.001`` is ``1/1000``).
    dob : DisturbanceObserver, optional
    num_degree : int, optional
        The numerator's formal degree, which chooses the realization (phase
        variables for 0, else observable canonical form); default
        ``num.degree``. :func:`verify.digital.clock_dependent.box_flows` passes the
        box's, so that a corner whose leading numerator coefficient is 0 is
        realized in the same coordinates as the others.

    Returns
    -------
    HybridLoop

    Examples
    --------
    >>> law = DigitalLaw("pid", (Fraction(2), Fraction(0), Fraction(0), Fraction(100)))
    >>> L = hybrid_loop(law, Poly([1]), Poly([1, 1]), "0.1")
    >>> L.F, L.J[1]
    (((Fraction(-1, 1), Fraction(1, 1)), (Fraction(0, 1), Fraction(0, 1))), (Fraction(-2, 1), Fraction(0, 1)))
    """
    hq = exact(h, "sample_time")
    if hq <= 0:
        raise VerifyError("sample_time", f"must be > 0, got {h!r}")
    if num_degree is None:
        num_degree = num.degree
    elif not isinstance(num_degree, int) or isinstance(num_degree, bool) or num_degree < num.degree:
        raise VerifyError("num_degree", f"must be an integer >= the numerator's degree {num.degree}, "
                                        f"got {num_degree!r}")
    Ap, Bp, Cp, phase = _realize_plant(num, den, num_degree)
    n = len(Ap)
    nf = 1 if law.lpf_tau is not None else 0
    if dob is not None:
        dq_nn = dob.q_den * dob.pn_num
        Aq, (Bq1, Bq2), Cq, (Dq1, Dq2) = _observable_miso(
            [dob.q_num * dob.pn_den, -(dob.q_num * dob.pn_num)], dq_nn)
        m = len(Aq)
    else:
        m = 0
    Na = n + nf + m
    Z = Fraction(0)
    # linear forms over χ = (x [Na], u_c) for the analog part
    y_row = list(Cp) + [Z] * (nf + m)
    ur = [Z] * (Na + 1)
    if nf:
        ur[n] = Fraction(1)
    else:
        ur[Na] = Fraction(1)
    dhat = [Z] * (Na + 1)
    if m:
        for j in range(n):
            dhat[j] += Dq1 * Cp[j]
        for j in range(m):
            dhat[n + nf + j] += Cq[j]
    u = [ur[j] - dhat[j] for j in range(Na + 1)]
    Fa = [[Z] * (Na + 1) for _ in range(Na)]  # rows of ẋ over (x, u_c)
    for i in range(n):
        for j in range(n):
            Fa[i][j] += Ap[i][j]
        for j in range(Na + 1):
            Fa[i][j] += Bp[i] * u[j]
    if nf:
        Fa[n][n] -= 1 / law.lpf_tau
        Fa[n][Na] += 1 / law.lpf_tau
    for i in range(m):
        row = Fa[n + nf + i]
        for j in range(m):
            row[n + nf + j] += Aq[i][j]
        for j in range(n):
            row[j] += Bq1[i] * Cp[j]
        for j in range(Na + 1):
            row[j] += Bq2[i] * u[j]
    # the controller: state c, and its jump as linear forms over (x, u_c, c, r)
    if law.kind == "pid":
        kp, ki, kd, nN = law.gains
        states = (["I"] if ki != 0 else []) + (["D", "e_prev"] if kd != 0 else [])
    else:
        states = ["I"] if law.gains[0] != 0 else []
    nc = len(states)
    W = Na + 1 + nc + 1  # (x, u_c, c, r)
    idx = {s: Na + 1 + i for i, s in enumerate(states)}
    form = lambda: [Z] * W
    e = form()
    e[W - 1] = Fraction(1)
    for j in range(Na):
        e[j] -= y_row[j]
    add = lambda *terms: [sum((c * f[j] for c, f in terms), Z) for j in range(W)]
    unit = lambda k: [Fraction(1) if j == k else Z for j in range(W)]
    new: dict[str, list] = {}
    if law.kind == "pid":
        if kd != 0:
            d_now = add((1 / (1 + nN * hq), unit(idx["D"])), (kd * nN / (1 + nN * hq), e),
                        (-kd * nN / (1 + nN * hq), unit(idx["e_prev"])))
            new["D"], new["e_prev"] = d_now, e
        else:
            d_now = form()
        terms = [(kp, e), (Fraction(1), d_now)]
        if ki != 0:
            terms.append((Fraction(1), unit(idx["I"])))
            new["I"] = add((Fraction(1), unit(idx["I"])), (hq * ki, e))
        u_new = add(*terms)
    else:
        if not phase:
            raise VerifyError("plant.num", "the sliding laws need a constant numerator (relative degree = order)")
        lam_i, c = law.gains[0], law.gains[1:]
        r = len(c)
        if r != n:
            raise VerifyError("plant.den", f"the model has relative degree {r}, the plant order {n}")
        derivs = [e] + [[-Fraction(1) if j == i else Z for j in range(W)] for i in range(1, r)]  # e^(i) = −y^(i)
        md = [x / law.model_den.leading for x in law.model_den.ascending()]
        drift = form()
        for i in range(n):
            drift[i] = -md[i]  # y^(n) of the model without u, from the measured (y, …, y^(n−1))
        b = law.model_num.leading / law.model_den.leading
        s_terms = [(c[i], derivs[i]) for i in range(r)]
        eq_terms = [(lam_i / (c[r - 1] * b), e)] + [(c[i] / (c[r - 1] * b), derivs[i + 1]) for i in range(r - 1)]
        eq_terms.append((-1 / b, drift))
        if lam_i != 0:
            s_terms.append((lam_i, unit(idx["I"])))
            new["I"] = add((Fraction(1), unit(idx["I"])), (hq, e))
        surface = add(*s_terms)
        u_new = add(*eq_terms, (law.slope, surface))
    size = Na + 1 + nc
    F = [[Z] * size for _ in range(size)]
    for i in range(Na):
        F[i][:Na + 1] = Fa[i]
    J = [[Z] * size for _ in range(size)]
    for i in range(Na):
        J[i][i] = Fraction(1)
    rows = {Na: u_new, **{idx[s]: new[s] for s in states}}
    j_r = [Z] * size
    for i, f in rows.items():
        J[i] = list(f[:size])
        j_r[i] = f[W - 1]
    out = list(y_row) + [Z] * (1 + nc)
    return HybridLoop(tuple(map(tuple, F)), tuple(map(tuple, J)), tuple(j_r), tuple(out), Na, hq)


def expm(X: np.ndarray) -> np.ndarray:
    """The matrix exponential ``e^X`` (float): scaling and squaring with a degree-18 Taylor polynomial.

    Parameters
    ----------
    X : ndarray (n, n)

    Returns
    -------
    ndarray (n, n)
        Relative accuracy about ``1e−15·e^{‖X‖}`` after the squarings.

    Examples
    --------
    >>> float(expm(np.array([[0.0, 1.0], [-1.0, 0.0]]))[0, 1])  # sin(1)
    0.8414709848078965
    """
    X = np.asarray(X, dtype=float)
    norm = np.abs(X).sum(axis=0).max() if X.size else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.25))) if norm > 0.25 else 0)
    Y = X / (2.0 ** s)
    E = np.eye(X.shape[0])
    term = np.eye(X.shape[0])
    for k in range(1, 19):
        term = term @ Y / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def expm_batch(X: np.ndarray) -> np.ndarray:
    """:func:`expm` of every matrix of a stack, with the same operations (so the same floats) as one at a time.

    Each matrix keeps its own number of squarings (from its own 1-norm); the
    matrices that share it are stepped together with one stacked product.

    Parameters
    ----------
    X : ndarray (P, n, n)

    Returns
    -------
    ndarray (P, n, n)

    Examples
    --------
    >>> X = np.array([[[0.0, 1.0], [-1.0, 0.0]], [[0.0, 2.0], [-2.0, 0.0]]])
    >>> bool(np.array_equal(expm_batch(X)[1], expm(X[1])))
    True
    """
    X = np.asarray(X, dtype=float)
    out = np.empty_like(X)
    if X.shape[0] == 0:
        return out
    n = X.shape[-1]
    norms = np.abs(X).sum(axis=-2).max(axis=-1) if n else np.zeros(X.shape[0])
    squarings = np.array([max(0, int(np.ceil(np.log2(v / 0.25))) if v > 0.25 else 0) for v in norms])
    for s in np.unique(squarings):
        rows = np.flatnonzero(squarings == s)
        Y = X[rows] / (2.0 ** int(s))
        E = np.broadcast_to(np.eye(n), Y.shape).copy()
        term = E.copy()
        for k in range(1, 19):
            term = term @ Y / k
            E = E + term
        for _ in range(int(s)):
            E = E @ E
        out[rows] = E
    return out


def spectral_radii(F: np.ndarray, J: np.ndarray, h: Fraction) -> tuple[np.ndarray, np.ndarray]:
    """:func:`spectral_radius` of many loops with one jump: the largest ``|z|`` of every ``J e^{F_p h}``.

    Parameters
    ----------
    F : ndarray (P, n, n)
        The flows (:meth:`HybridLoop.float_matrices` of each loop).
    J : ndarray (n, n)
        The jump they share.
    h : Fraction
        The sample time [s].

    Returns
    -------
    (ndarray of float, ndarray of complex)
        Per loop, the spectral radius and the eigenvalue that has it: the
        same numbers as :func:`spectral_radius` of each loop; NaN for a loop
        whose monodromy is not finite (where :func:`spectral_radius` raises).
    """
    with np.errstate(all="ignore"):
        M = J @ expm_batch(F * float(h))
    finite = np.isfinite(M).all(axis=(-2, -1))
    rho = np.full(M.shape[0], np.nan)
    top = np.full(M.shape[0], np.nan, dtype=complex)
    if finite.any():
        rows = np.flatnonzero(finite)
        for r, z in zip(rows, np.linalg.eigvals(M[rows])):
            # one loop's eigenvalues at a time, as spectral_radius does: numpy's vectorized |z| may differ by an
            # ulp from Python's abs, and the same floats are wanted
            i = int(np.argmax(np.abs(np.ascontiguousarray(z))))
            top[r] = z[i]
            rho[r] = float(abs(z[i]))
    return rho, top


def monodromy(loop: HybridLoop) -> np.ndarray:
    """``M = J e^{F h}``: one sample of the digital loop (float).

    Parameters
    ----------
    loop : HybridLoop

    Returns
    -------
    ndarray
    """
    F, J = loop.float_matrices()
    return J @ expm(F * float(loop.h))


def spectral_radius(loop: HybridLoop) -> tuple[float, complex]:
    """The largest ``|z|`` of the monodromy's eigenvalues, and that eigenvalue.

    Parameters
    ----------
    loop : HybridLoop

    Returns
    -------
    (float, complex)
    """
    z = np.linalg.eigvals(monodromy(loop))
    i = int(np.argmax(np.abs(z)))
    return float(abs(z[i])), complex(z[i])
