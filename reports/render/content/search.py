"""The worst plants found beyond the vertices: the interior search's cases above the vertex worst case.

Part of :mod:`reports.render.content`. Read from ``results.json``'s
``simulation.search`` (:func:`reports.run.simulate.search_payload`): per
controller × disturbance × metric, the worst case over the vertex plants
("vertices") and the worst found by the search of the box interior ("search",
a lower bound on the true worst case).
"""

from __future__ import annotations

from dataclasses import dataclass

from design.simulation.metrics import UNITS

from reports.result.study_result import StudyResult

from .formatting import format_number

__all__ = ["SearchRow", "SearchTable", "search_table", "SHOWN"]

#: Rows shown (the largest relative increases); every case is in results.json.
SHOWN = 12

_TITLES = {"itae": "ITAE", "overshoot": "overshoot", "peak_u": "peak |u|", "tv_u": "TV(u)", "iae": "IAE",
           "ise": "ISE", "itse": "ITSE", "energy_u": "∫u²", "peak_dev": "dev", "settling_time": "settling",
           "recovery_time": "recovery"}


@dataclass(frozen=True, slots=True)
class SearchRow:
    """One case where the search found a plant worse than every vertex.

    Attributes
    ----------
    controller, disturbance, metric : str
        ``metric`` as titled in the tables, with its unit.
    vertex, search, increase : str
        The vertex worst case (and its vertex), the search's worst, and the relative increase.
    plant : str
        The plant the search found.
    """

    controller: str
    disturbance: str
    metric: str
    vertex: str
    search: str
    increase: str
    plant: str


@dataclass(frozen=True, slots=True)
class SearchTable:
    """The cases above the vertex worst case, largest increase first, and what the table is."""

    rows: tuple[SearchRow, ...]
    labels: tuple[str, str]
    note: str


def _poly(coeffs) -> str:
    return "[" + ", ".join(format_number(c, 4) for c in coeffs) + "]"


def search_table(result: StudyResult) -> SearchTable | None:
    """The table; None without a search.

    Parameters
    ----------
    result : StudyResult
    """
    sim = result.simulation
    search = None if sim is None else sim.search
    if search is None:
        return None
    cases = search["cases"]
    improved = [c for c in cases if c["improved"]]

    def increase(c) -> float:
        v = c["vertex"]["value"]
        return (c["search"]["value"] - v) / abs(v) if v else float("inf")

    improved.sort(key=increase, reverse=True)
    rows = []
    for c in improved[:SHOWN]:
        unit = UNITS.get(c["metric"], "")
        title = _TITLES.get(c["metric"], c["metric"]) + (f" [{unit}]" if unit and unit != "—" else "")
        p = c["search"]["plant"]
        rows.append(SearchRow(c["controller"], c["disturbance"], title,
                              f"{format_number(c['vertex']['value'])} ({c['vertex']['plant']})",
                              format_number(c["search"]["value"]), f"+{format_number(100 * increase(c), 2)} %",
                              f"num {_poly(p['num'])}, den {_poly(p['den'])}"))
    labels = search["labels"]
    s = search["settings"]
    note = (f"The time-domain worst cases above are over the vertex plants. A search of the box interior "
            f"({s['samples']} seeded space-filling samples and {s['rounds']} round(s) of pattern steps from the "
            f"worst vertex, the same plants for every controller) found a worse plant in {len(improved)} of "
            f"{len(cases)} cases (controller × disturbance × metric: {', '.join(s['metrics'])}); "
            + (f"the {len(rows)} largest increases are listed, " if len(improved) > len(rows) else "")
            + "every case is in results.json (simulation.search). The search's value is a lower bound on the "
            "true worst case over the box, not a bound on it.")
    return SearchTable(tuple(rows), (labels["vertex"], labels["search"]), note)
