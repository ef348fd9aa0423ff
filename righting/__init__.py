"""On-robot righting: the controller (NumPy only) and its plan; the planner is
:mod:`righting.planner` (it imports ``landscape``), the command line :mod:`righting.cli`.

Only the controller is imported here, so ``import righting`` stays as light as the tick.
"""

from righting.controller import Controller, Imu

__all__ = ["Controller", "Imu"]
