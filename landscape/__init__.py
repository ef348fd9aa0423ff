"""Quasi-static energy landscapes: rest states, mountain-pass barriers, rollouts, diagrams."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "landscape.barrier": (
        "Barrier",
        "GaitBarriers",
        "ShapeAnalysis",
        "analyse",
        "analyse_all",
        "barrier_path",
        "gait_barriers",
        "straight",
    ),
    "landscape.compute": ("LandscapeReport", "compute"),
    "landscape.descent": ("RolloutError", "descend"),
    "landscape.diagram": (
        "DesignChart",
        "design_chart",
        "minimal_righting_amplitude",
        "one_shot_minimal_amplitude",
        "predict_diagram",
    ),
    "landscape.energy": ("Shapes", "energy", "height"),
    "landscape.hull": ("HullGraph", "hull_graph", "hull_graphs"),
    "landscape.maps": (
        "EnergyMap",
        "RollProfile",
        "energy_map",
        "roll_barrier",
        "roll_grid",
        "roll_profile",
    ),
    "landscape.outputs": ("write_outputs",),
    "landscape.predicted_margins": ("cell_margins", "margin_map"),
    "landscape.rest": ("RestState",),
    "landscape.rollout": ("Rollout", "rollouts"),
    "landscape.sphere": ("GridPass", "grid_pass"),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
