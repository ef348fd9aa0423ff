"""Quasi-static energy landscapes: rest states, mountain-pass barriers, rollouts, diagrams."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "Barrier": "landscape.barrier",
    "DesignChart": "landscape.diagram",
    "EnergyMap": "landscape.maps",
    "GaitBarriers": "landscape.barrier",
    "GridPass": "landscape.sphere",
    "HullGraph": "landscape.hull",
    "LandscapeReport": "landscape.compute",
    "RestState": "landscape.rest",
    "RollProfile": "landscape.maps",
    "Rollout": "landscape.rollout",
    "RolloutError": "landscape.descent",
    "ShapeAnalysis": "landscape.barrier",
    "Shapes": "landscape.energy",
    "analyse": "landscape.barrier",
    "analyse_all": "landscape.barrier",
    "barrier_path": "landscape.barrier",
    "cell_margins": "landscape.predicted_margins",
    "compute": "landscape.compute",
    "descend": "landscape.descent",
    "design_chart": "landscape.diagram",
    "energy": "landscape.energy",
    "energy_map": "landscape.maps",
    "gait_barriers": "landscape.barrier",
    "grid_pass": "landscape.sphere",
    "height": "landscape.energy",
    "hull_graph": "landscape.hull",
    "hull_graphs": "landscape.hull",
    "margin_map": "landscape.predicted_margins",
    "minimal_righting_amplitude": "landscape.diagram",
    "one_shot_minimal_amplitude": "landscape.diagram",
    "predict_diagram": "landscape.diagram",
    "roll_barrier": "landscape.maps",
    "roll_grid": "landscape.maps",
    "roll_profile": "landscape.maps",
    "rollouts": "landscape.rollout",
    "straight": "landscape.barrier",
    "write_outputs": "landscape.outputs",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
