"""What ``validate compare`` writes: per leg the side-by-side heatmaps, the efficiency scatter
where both sides measured efforts, and ``agreement.json`` (the folder held while written)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from reduced.run.files import write_json
from reduced.run.folder import writing
from validation.compare import compare, invalid_cells
from validation.simulated_plots import plot_comparison, plot_efficiency_comparison


def write_comparison(predicted: str | Path, simulated: str | Path, out: Path) -> dict[str, Any]:
    """Compare the two folders' diagrams; write the plots and ``agreement.json`` into ``out``
    and return the agreement per leg (same class, boundary offset per ξ, the efficiency
    correlations, the files) as plain data."""
    agreements = compare(predicted, simulated)
    invalid = invalid_cells(simulated)
    legs = []
    with writing(out):
        for agr in agreements:
            png = plot_comparison(agr, out / f"compare_leg{agr.leg_cm:g}cm.png")
            leg = {
                "leg_cm": agr.leg_cm,
                "cells": agr.cells,
                "same_class": agr.same_class,
                "boundary_offset_steps": agr.boundary_offset,
                "xi": agr.xis,
                "mean_abs_offset_steps": agr.mean_abs_offset(),
                "invalid_by_state": invalid.get(agr.leg_cm, {}),
                "plot": str(png),
            }
            if agr.efficiency:
                scatter = out / f"efficiency_leg{agr.leg_cm:g}cm.png"
                leg["efficiency"] = {
                    c.measure: {
                        "cells": len(c.predicted),
                        "pearson_r": c.pearson_r,
                        "spearman_rho": c.spearman_rho,
                    }
                    for c in agr.efficiency
                }
                leg["efficiency_plot"] = str(plot_efficiency_comparison(agr, scatter))
            legs.append(leg)
        result = {"predicted": str(predicted), "simulated": str(simulated), "legs": legs}
        write_json(out / "agreement.json", result)
    return result
