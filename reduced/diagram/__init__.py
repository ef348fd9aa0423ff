"""The behaviour diagram: P_sr over (leg, A, ξ), its one file format and its heatmap."""

from reduced.diagram.codec import (
    COMMON_COLUMNS,
    DIAGRAM_CSV,
    MATCH_DIGITS,
    REQUIRED,
    TRIAL_MEASURES,
    read_cells,
    write_diagram_csv,
)
from reduced.diagram.table import CSV_HEADER, Diagram, cell_median, first_righting

__all__ = [
    "COMMON_COLUMNS",
    "CSV_HEADER",
    "DIAGRAM_CSV",
    "MATCH_DIGITS",
    "REQUIRED",
    "TRIAL_MEASURES",
    "Diagram",
    "cell_median",
    "first_righting",
    "read_cells",
    "write_diagram_csv",
]
