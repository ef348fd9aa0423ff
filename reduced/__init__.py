"""Reduced-order model of an elongate legged robot: morphology, URDF, kinematics, gait, roll."""

from reduced.diagram import Diagram
from reduced.errors import (
    FolderLocked,
    InvalidMorphology,
    InvalidRobot,
    InvalidValue,
    SelfRightError,
)
from reduced.gait import DEFAULT_PERIOD, Gait, GaitLike, one_shot, rolling, sequential
from reduced.model import GRAVITY, RobotModel
from reduced.morphology import Legs, Morphology, ServoModule
from reduced.protocol import (
    FULL_GRID,
    STANDARD,
    Cell,
    Grid,
    Perturbation,
    Protocol,
    RollCount,
    count_rolls,
    p_sr,
    perturbation,
    trial_seed,
)
from reduced.robot import load_robot
from reduced.roll import first_turned, link_rolls, roll_angles, roll_frame, roll_series, unwrap_roll
from reduced.urdf import write_urdf

__all__ = [
    "DEFAULT_PERIOD",
    "FULL_GRID",
    "GRAVITY",
    "STANDARD",
    "Cell",
    "Diagram",
    "FolderLocked",
    "Gait",
    "GaitLike",
    "Grid",
    "InvalidMorphology",
    "InvalidRobot",
    "InvalidValue",
    "Legs",
    "Morphology",
    "Perturbation",
    "Protocol",
    "RobotModel",
    "RollCount",
    "SelfRightError",
    "ServoModule",
    "count_rolls",
    "first_turned",
    "link_rolls",
    "load_robot",
    "one_shot",
    "p_sr",
    "perturbation",
    "roll_angles",
    "roll_frame",
    "roll_series",
    "rolling",
    "sequential",
    "trial_seed",
    "unwrap_roll",
    "write_urdf",
]
