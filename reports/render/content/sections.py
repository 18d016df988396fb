"""The report's section ids and titles, and the plot resolution.

Part of :mod:`reports.render.content`.
"""

#: The report's sections in order: ``(id, title)``. Renderers use the ids as anchors.
SECTIONS = (
    ("verdicts", "Verdicts"),
    ("robustness", "Robustness margins"),
    ("synthesis", "Synthesized gains"),
    ("family", "The plant family"),
    ("diagrams", "Block diagrams"),
    ("equations", "Derived equations"),
    ("responses", "Time responses"),
    ("frequency", "DOB sensitivity over frequency"),
    ("value-sets", "Kharitonov value sets"),
    ("certificate", "Certificate"),
    ("paper-differences", "Where the paper differs"),
    ("metrics", "Worst case per disturbance"),
    ("legend", "Metric legend"),
)

#: Points per plotted time series (min/max per bin: chattering stays visible as a band).
PLOT_POINTS = 120
