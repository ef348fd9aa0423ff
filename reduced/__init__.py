"""Reduced-order model of an elongate legged robot: morphology, URDF, kinematics, gait, roll.

Its rooms: :mod:`reduced.model` (the robot: morphology, URDF, Pinocchio model, kinematics,
roll, limits, units), :mod:`reduced.gait` and :mod:`reduced.joint_waves` (the gaits),
:mod:`reduced.protocol` (the experiment both sides run), :mod:`reduced.diagram` (the
behaviour diagram and its one file format), :mod:`reduced.schema` (the one typed loader),
:mod:`reduced.experiment` (the studies: parameters, sensitivity, robustness),
:mod:`reduced.run` (executors, folder lock, journal) and :mod:`reduced.cli` (the command-line
kit every console script shares).
"""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "Diagram": "reduced.diagram.table",
    "FolderLocked": "reduced.errors",
    "InvalidMorphology": "reduced.errors",
    "InvalidRobot": "reduced.errors",
    "InvalidValue": "reduced.errors",
    "SelfRightError": "reduced.errors",
    "DEFAULT_PERIOD": "reduced.gait",
    "Gait": "reduced.gait",
    "GaitLike": "reduced.gait",
    "one_shot": "reduced.gait",
    "rolling": "reduced.gait",
    "sequential": "reduced.gait",
    "GRAVITY": "reduced.model.floor",
    "RobotModel": "reduced.model.robot",
    "Legs": "reduced.model.morphology",
    "Morphology": "reduced.model.morphology",
    "ServoModule": "reduced.model.morphology",
    "FULL_GRID": "reduced.protocol",
    "STANDARD": "reduced.protocol",
    "Cell": "reduced.protocol",
    "Grid": "reduced.protocol",
    "Perturbation": "reduced.protocol",
    "Protocol": "reduced.protocol",
    "RollCount": "reduced.protocol",
    "count_rolls": "reduced.protocol",
    "p_sr": "reduced.protocol",
    "perturbation": "reduced.protocol",
    "trial_seed": "reduced.protocol",
    "load_robot": "reduced.model.loading",
    "first_turned": "reduced.model.roll",
    "link_rolls": "reduced.model.roll",
    "roll_angles": "reduced.model.roll",
    "roll_frame": "reduced.model.roll",
    "roll_series": "reduced.model.roll",
    "unwrap_roll": "reduced.model.roll",
    "write_urdf": "reduced.model.urdf",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
