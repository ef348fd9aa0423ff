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

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "reduced.diagram.table": ("Diagram",),
    "reduced.errors": (
        "FolderLocked",
        "InvalidMorphology",
        "InvalidRobot",
        "InvalidValue",
        "SelfRightError",
    ),
    "reduced.gait": ("DEFAULT_PERIOD", "Gait", "GaitLike", "one_shot", "rolling", "sequential"),
    "reduced.model.floor": ("GRAVITY",),
    "reduced.model.loading": ("load_robot",),
    "reduced.model.morphology": ("Legs", "Morphology", "ServoModule"),
    "reduced.model.robot": ("RobotModel",),
    "reduced.model.roll": (
        "first_turned",
        "link_rolls",
        "roll_angles",
        "roll_frame",
        "roll_series",
        "unwrap_roll",
    ),
    "reduced.model.urdf": ("write_urdf",),
    "reduced.protocol": (
        "Cell",
        "FULL_GRID",
        "Grid",
        "Perturbation",
        "Protocol",
        "RollCount",
        "STANDARD",
        "count_rolls",
        "p_sr",
        "perturbation",
        "trial_seed",
    ),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
