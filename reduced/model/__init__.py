"""The robot: morphology, its URDF, the Pinocchio model, kinematics, roll, limits, units."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "GRAVITY": "reduced.model.floor",
    "Legs": "reduced.model.morphology",
    "Morphology": "reduced.model.morphology",
    "RobotModel": "reduced.model.robot",
    "ServoModule": "reduced.model.morphology",
    "load_robot": "reduced.model.loading",
    "write_urdf": "reduced.model.urdf",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
