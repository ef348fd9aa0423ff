"""The robot: morphology, its URDF, the Pinocchio model, kinematics, roll, limits, units."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "reduced.model.floor": ("GRAVITY",),
    "reduced.model.loading": ("load_robot",),
    "reduced.model.morphology": ("Legs", "Morphology", "ServoModule"),
    "reduced.model.robot": ("RobotModel",),
    "reduced.model.urdf": ("write_urdf",),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
