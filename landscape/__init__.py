"""Quasi-static energy landscapes: rest states, mountain-pass barriers, rollouts, diagrams."""

from landscape.barrier import (
    Barrier,
    GaitBarriers,
    ShapeAnalysis,
    analyse,
    analyse_all,
    barrier_path,
    gait_barriers,
    straight,
)
from landscape.compute import LandscapeReport, compute
from landscape.descent import RolloutError, descend
from landscape.diagram import (
    DesignChart,
    design_chart,
    minimal_righting_amplitude,
    one_shot_minimal_amplitude,
    predict_diagram,
)
from landscape.energy import Shapes, energy, height
from landscape.hull import HullGraph, hull_graph, hull_graphs
from landscape.maps import (
    EnergyMap,
    RollProfile,
    energy_map,
    roll_barrier,
    roll_grid,
    roll_profile,
)
from landscape.outputs import write_outputs
from landscape.predicted_margins import cell_margins, margin_map
from landscape.rest import RestState
from landscape.rollout import Rollout, rollouts
from landscape.sphere import GridPass, grid_pass

__all__ = [
    "Barrier",
    "DesignChart",
    "EnergyMap",
    "GaitBarriers",
    "GridPass",
    "HullGraph",
    "LandscapeReport",
    "RestState",
    "RollProfile",
    "Rollout",
    "RolloutError",
    "ShapeAnalysis",
    "Shapes",
    "analyse",
    "analyse_all",
    "barrier_path",
    "cell_margins",
    "compute",
    "descend",
    "design_chart",
    "energy",
    "energy_map",
    "gait_barriers",
    "grid_pass",
    "height",
    "hull_graph",
    "hull_graphs",
    "margin_map",
    "minimal_righting_amplitude",
    "one_shot_minimal_amplitude",
    "predict_diagram",
    "roll_barrier",
    "roll_grid",
    "roll_profile",
    "rollouts",
    "straight",
    "write_outputs",
]
