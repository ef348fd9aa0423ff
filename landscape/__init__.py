"""Quasi-static energy landscapes: rest states, mountain-pass barriers, rollouts, diagrams."""

from landscape.barrier import (
    Barrier,
    GaitBarriers,
    RestState,
    ShapeAnalysis,
    analyse,
    barrier_path,
    gait_barriers,
    straight,
)
from landscape.compute import LandscapeReport, compute, write_outputs
from landscape.energy import Shapes, energy, height
from landscape.hull import HullGraph, hull_graph
from landscape.maps import EnergyMap, RollProfile, energy_map, roll_barrier, roll_profile
from landscape.sphere import GridPass, grid_pass

__all__ = [
    "Barrier",
    "EnergyMap",
    "GaitBarriers",
    "GridPass",
    "HullGraph",
    "LandscapeReport",
    "RestState",
    "RollProfile",
    "ShapeAnalysis",
    "Shapes",
    "analyse",
    "barrier_path",
    "compute",
    "energy",
    "energy_map",
    "gait_barriers",
    "grid_pass",
    "height",
    "hull_graph",
    "roll_barrier",
    "roll_profile",
    "straight",
    "write_outputs",
]
