"""Reduced-order model of an elongate legged robot: morphology, URDF, kinematics, gait, roll."""

from __future__ import annotations

import importlib

_EXPORTS = {  # name → the module that defines it, imported on first use
    "Diagram": "reduced.diagram",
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
    "GRAVITY": "reduced.model",
    "RobotModel": "reduced.model",
    "Legs": "reduced.morphology",
    "Morphology": "reduced.morphology",
    "ServoModule": "reduced.morphology",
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
    "load_robot": "reduced.robot",
    "first_turned": "reduced.roll",
    "link_rolls": "reduced.roll",
    "roll_angles": "reduced.roll",
    "roll_frame": "reduced.roll",
    "roll_series": "reduced.roll",
    "unwrap_roll": "reduced.roll",
    "write_urdf": "reduced.urdf",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    """The package's names, each imported from its module on first use (PEP 562): importing
    ``reduced.errors`` or ``reduced.units`` alone, as the robot-side plan reader does, does
    not pull in Pinocchio, Numba or the rest of the model."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'reduced' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
