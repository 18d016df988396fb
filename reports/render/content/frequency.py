"""Figure data over frequency: the DOB loop's |S_DOB(jω)|, |T_DOB(jω)| per vertex plant, and the Kharitonov value sets of δ(jω).

Part of :mod:`reports.render.content` (see its docstring for the whole model).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Mapping, Sequence

import numpy as np

from reports.result.study_result import StudyResult

from .formatting import format_poly
from .equations import _slug
from .robustness import dob_bands


@dataclass(frozen=True, slots=True)
class FrequencyFigure:
    """|S_DOB(jω)| and |T_DOB(jω)| [dB] for every vertex plant.

    Attributes
    ----------
    id : str
        ``"fig-dob-frequency"``.
    omega : numpy.ndarray
        [rad/s], log-spaced.
    labels : tuple of str
        Vertex plant labels.
    s_db, t_db : numpy.ndarray
        Shape ``(vertices, frequencies)``: 20·log10 of S_DOB = P·Pn·(1−Q)/(Pn + Q·(P − Pn))
        (disturbance to output) and T_DOB = P·Q/(Pn + Q·(P − Pn)) (sensor noise to output).
        With bands, shape ``(2, frequencies)``: the min and the max over the box.
    q_text : str
        Q(s) as text.
    caption : str
    banded : bool
        True: ``s_db``/``t_db`` are the band over the whole box (``labels`` empty);
        False: one line per vertex plant.
    """

    id: str
    omega: np.ndarray
    labels: tuple[str, ...]
    s_db: np.ndarray
    t_db: np.ndarray
    q_text: str
    caption: str
    banded: bool = False


def _polyval(coeffs: Sequence[Fraction], x: np.ndarray) -> np.ndarray:
    return np.polyval([float(c) for c in coeffs], x)


def _q_filter(result: StudyResult, certificate: Mapping[str, Any] | None) -> tuple[list[Fraction], list[Fraction]] | None:
    dob = result.study.summary.get("dob")
    if not dob:
        return None
    for c in (certificate or {}).get("certificates", []):
        cd = c.get("inputs", {}).get("dob")
        if cd and cd.get("q_num"):
            return [Fraction(x) for x in cd["q_num"]], [Fraction(x) for x in cd["q_den"]]
    if dob.get("q_num"):
        return [Fraction(str(x)) for x in dob["q_num"]], [Fraction(str(x)) for x in dob["q_den"]]
    from design.symbolic import umeno_hori_q
    q = umeno_hori_q(int(dob["q_order"]), Fraction(str(dob["q_tau"])), int(dob["q_relative_degree"]),
                     dob.get("q_coefficients") or "binomial")
    return [Fraction(x) for x in q.tf.num.coeffs], [Fraction(x) for x in q.tf.den.coeffs]


def _frequency(result: StudyResult, certificate: Mapping[str, Any] | None) -> FrequencyFigure | None:
    q = _q_filter(result, certificate)
    dob = result.study.summary.get("dob")
    if q is None or not dob:
        return None
    nq, dq = q
    q_text = f"({format_poly(nq)}) / ({format_poly(dq)})"
    bands = dob_bands(result)
    if bands is not None:
        omega, s_band, t_band = bands
        db = lambda band: 20 * np.log10(np.maximum(np.asarray([band["min"], band["max"]], dtype=float), 1e-12))  # noqa: E731
        cap = (f"|S_DOB(jω)| (disturbance d to output y) and |T_DOB(jω)| (sensor noise to y) of the DOB loop alone "
               f"(eq. 2–3, Q = {q_text}): the band is the min and max over the whole plant box (the generalized "
               "Kharitonov segment plants, on which the box's extremes lie). The DOB loop does not contain the outer "
               "controller, so this holds for every controller with the DOB; the outer loops' |S| and |T| are in "
               "the robustness margins section.")
        return FrequencyFigure("fig-dob-frequency", omega.astype(np.float32), (), db(s_band).astype(np.float32),
                               db(t_band).astype(np.float32), q_text, cap, banded=True)
    pn_num = [Fraction(str(x)) for x in dob["pn_num"]]
    pn_den = [Fraction(str(x)) for x in dob["pn_den"]]
    omega = np.logspace(-2, 4, 240)
    jw = 1j * omega
    Q = _polyval(nq, jw) / _polyval(dq, jw)
    Pn = _polyval(pn_num, jw) / _polyval(pn_den, jw)
    s_db, t_db = [], []
    for v in result.family.vertices:
        P = _polyval(v.num, jw) / _polyval(v.den, jw)
        den = Pn + Q * (P - Pn)
        s_db.append(20 * np.log10(np.abs(P * Pn * (1 - Q) / den)))
        t_db.append(20 * np.log10(np.abs(P * Q / den)))
    cap = (f"|S_DOB(jω)| (disturbance d to output y) and |T_DOB(jω)| (sensor noise to y) of the DOB loop "
           f"(eq. 2–3), Q = {q_text}, for each of the {len(result.family.vertices)} vertex plants.")
    return FrequencyFigure("fig-dob-frequency", omega.astype(np.float32), tuple(v.label for v in result.family.vertices),
                           np.array(s_db, dtype=np.float32), np.array(t_db, dtype=np.float32), q_text, cap)


@dataclass(frozen=True, slots=True)
class ValueSetFigure:
    """The value set of δ(jω) = F1(jω)·D(jω) + F2(jω)·N(jω) over the family, at a few frequencies.

    D(jω) and N(jω) range over the Kharitonov rectangles (corners: the four
    Kharitonov polynomials at jω); the value set is their images' Minkowski
    sum, a convex polygon. Each polygon is divided by the modulus of its centre
    (a positive scale: it keeps the origin's position relative to the polygon).

    Attributes
    ----------
    id : str
        ``"fig-value-set-<controller>"``.
    controller : str
    omegas : tuple of float
        [rad/s].
    polygons : tuple of numpy.ndarray
        Per frequency, the polygon's vertices ``(k, 2)`` (re, im), normalized, closed.
    distances : tuple of float
        Per frequency, the normalized distance from the origin to the polygon
        (0: the origin is inside, the family would have a root at jω).
    caption : str
    """

    id: str
    controller: str
    omegas: tuple[float, ...]
    polygons: tuple[np.ndarray, ...]
    distances: tuple[float, ...]
    caption: str


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (monotone chain) of 2-D points, counter-clockwise, closed."""
    pts = sorted(set(map(tuple, np.round(points, 12))))
    if len(pts) < 3:
        return np.array(pts + pts[:1])
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])  # noqa: E731
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull + hull[:1])


def _origin_distance(poly: np.ndarray) -> float:
    """Distance from 0 to a closed convex polygon (0 if inside)."""
    a, b = poly[:-1], poly[1:]
    inside = np.all((b[:, 0] - a[:, 0]) * (-a[:, 1]) - (b[:, 1] - a[:, 1]) * (-a[:, 0]) >= 0)
    if inside:
        return 0.0
    ab = b - a
    t = np.clip(-(a * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    return float(np.min(np.hypot(*(a + t[:, None] * ab).T)))


def _value_sets(result: StudyResult, certificate: Mapping[str, Any] | None) -> tuple[ValueSetFigure, ...]:
    if not certificate:
        return ()
    kd = [[float(c) for c in cs] for _, cs in result.family.kharitonov_den]
    kn = [[float(c) for c in cs] for _, cs in result.family.kharitonov_num]
    figures = []
    for c in certificate.get("certificates", []):
        cl = c.get("closed_loop")
        if not cl or not cl.get("F1"):
            continue
        F1 = [float(Fraction(x)) for x in cl["F1"]]
        F2 = [float(Fraction(x)) for x in cl["F2"]]
        nominal = np.polyadd(np.polymul(F1, np.mean(kd, 0)), np.polymul(F2, np.mean(kn, 0)))
        roots = np.abs(np.roots(nominal))
        roots = roots[roots > 1e-9]
        lo, hi = (float(roots.min()), float(roots.max())) if roots.size else (0.1, 10.0)
        omegas = tuple(float(f"{w:.2g}") for w in np.geomspace(max(lo / 3, 1e-3), hi * 3, 6))
        polys, dists = [], []
        for w in omegas:
            jw = 1j * w
            f1, f2 = np.polyval(F1, jw), np.polyval(F2, jw)
            Dv = [np.polyval(k, jw) for k in kd]
            Nv = [np.polyval(k, jw) for k in kn]
            pts = np.array([f1 * d + f2 * n for d in Dv for n in Nv])
            centre = abs(np.mean(pts)) or 1.0
            pts = pts / centre
            hull = _hull(np.column_stack([pts.real, pts.imag]))
            polys.append(hull.astype(np.float32))
            dists.append(_origin_distance(hull))
        cap = (f"{c['name']}: value set of δ(jω) = F1·D + F2·N over the box at ω = "
               f"{', '.join(f'{w:g}' for w in omegas)} rad/s, each scaled by 1/|its centre|; "
               f"the origin (cross) lies outside every polygon (distance {min(dists):.3g} at these "
               f"{len(omegas)} frequencies only: the zero-exclusion distance at every frequency is in the "
               "robustness margins section).")
        figures.append(ValueSetFigure(f"fig-value-set-{_slug(c['name'])}", c["name"], omegas, tuple(polys),
                                      tuple(dists), cap))
    return tuple(figures)
