"""A small hand-made plan of the legged reference robot (no prediction needed) for the tests."""

from __future__ import annotations

import math

import pytest

from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD
from righting.plan import PLAN_VERSION, Attempt, Detection, Plan
from righting.planner import plan_robot


def attempt(xi: float = 0.4, amplitude: float = math.pi / 4, **kw: object) -> Attempt:
    """A sequential (or, at ξ = 0, rolling) attempt with two start phases."""
    fields = {
        "strategy": "rolling" if xi == 0 else "sequential",
        "A_lat": amplitude,
        "A_vert": amplitude,
        "xi": xi,
        "period_s": 4.0,
        "start_phases_rad": (0.0, math.pi / 2),
        "phase_times_s": (1.3, None),
        "roll_sign": -1,
        "direction": "auto",
        "deadline_s": 6.0,
        "stall_s": 2.0,
        "predicted": {"P_sr": 1.0, "time_to_right_s": 1.3},
        "reason": "test",
    }
    return Attempt(**(fields | kw))


def make_plan(model: RobotModel, attempts: tuple[Attempt, ...] | None = None) -> Plan:
    """A plan of ``model`` with the default detection and two attempts."""
    import numpy as np

    return Plan(
        version=PLAN_VERSION,
        leg_cm=model.leg_cm,
        urdf_sha256=model.urdf_sha256,
        robot=plan_robot(model, STANDARD),
        neutral=np.zeros(model.n_joints),
        tick_s=1.0 / 80.0,
        speed_fraction=0.9,
        neutral_speed_fraction=0.2,
        progress_rad=math.pi / 8,
        detection=Detection(),
        attempts=attempts or (attempt(), attempt(0.0, math.pi / 3)),
    )


@pytest.fixture(scope="session")
def plan(legged: RobotModel) -> Plan:
    """The hand-made plan of the 11 cm robot."""
    return make_plan(legged)
