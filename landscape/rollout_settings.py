"""The quasi-static rollout's own settings: what a chunk of cells needs besides its robot,
cells and protocol (the ``config`` of a :class:`reduced.run.job.Job`).

Kept apart from :mod:`landscape.rollout` so that the command line can show the default
without importing the rollout (and with it Numba and Pinocchio) to build its parser.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from reduced.schema import Flag, Integer, Spec, validate

STEPS_PER_CYCLE = 192  # shapes per gait cycle (landscape.rollout's module docstring)


@dataclass(frozen=True)
class RolloutSettings:
    """How the trials of a chunk of cells are rolled out.

    Attributes:
        steps_per_cycle: Shapes per gait cycle M (≥ 4).
        efficiency: Also predict each trial's servo work, peak torque and time to right
            (:mod:`landscape.efficiency`).
    """

    steps_per_cycle: int = STEPS_PER_CYCLE
    efficiency: bool = False

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "steps_per_cycle": Integer(ge=4),
        "efficiency": Flag(),
    }

    def __post_init__(self) -> None:
        validate(self)
