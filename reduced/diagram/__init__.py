"""The behaviour diagram: P_sr over (leg, A, ξ), its one file format and its heatmap."""

from reduced.diagram.table import (
    CSV_HEADER,
    DIAGRAM_CSV,
    MATCH_DIGITS,
    REQUIRED,
    TRIAL_MEASURES,
    Diagram,
    cell_median,
    first_righting,
)

__all__ = [
    "CSV_HEADER",
    "DIAGRAM_CSV",
    "MATCH_DIGITS",
    "REQUIRED",
    "TRIAL_MEASURES",
    "Diagram",
    "cell_median",
    "first_righting",
]
