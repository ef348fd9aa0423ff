"""PyBullet as the independent reference: static shapes dropped near a rest state settle in it.

Each shape is held by stiff position-controlled joints, dropped 5 mm above the floor tilted
0.05 rad off a predicted rest orientation, and simulated for 2 s at 240 Hz. The settled CoM
height (from PyBullet's link states and masses) and the settled roll (reduced.model.roll on
PyBullet's link frames) must match the predicted rest state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.barrier import analyse
from landscape.energy import Shapes
from reduced.gait import rolling
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_angles, rotation_from_up

pybullet = pytest.importorskip("pybullet")

ATOL_HEIGHT_SIM = 5e-4  # [m] contact penetration, joint compliance, residual rocking
ATOL_ROLL_SIM = 0.01  # [rad]
TILT = 0.05  # [rad] initial offset from the rest orientation
DROP = 0.005  # [m] initial clearance of the lowest point
STEPS = 480  # 2 s at 240 Hz
HOLD_FORCE = 50.0  # [N·m] far above any gravity torque of this chain


def _settle(model: RobotModel, q: np.ndarray, up: np.ndarray, tmp_path) -> tuple[float, float]:
    """Drop the frozen shape q near 'up = up' (head frame); return settled CoM height and roll."""
    path = tmp_path / "robot.urdf"
    path.write_text(model.urdf)
    axis = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    axis /= np.linalg.norm(axis)
    tilted = math.cos(TILT) * up + math.sin(TILT) * axis
    rot = rotation_from_up(tilted)
    pts = model.body_points(q, rot)
    pos = np.array([0.0, 0.0, DROP - pts[:, 2].min()])
    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
        pybullet.createMultiBody(0, plane, physicsClientId=client)
        quat = [float(x) for x in model.configuration(q, rot)[3:7]]
        body = pybullet.loadURDF(str(path), pos.tolist(), quat, physicsClientId=client)
        # loadURDF places the inertial frame; shift so the head link frame sits at pos
        local = np.array(pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[3])
        pybullet.resetBasePositionAndOrientation(
            body, (pos + rot @ local).tolist(), quat, physicsClientId=client
        )
        for j, angle in enumerate(q):
            pybullet.resetJointState(body, j, float(angle), physicsClientId=client)
            pybullet.setJointMotorControl2(
                body,
                j,
                pybullet.POSITION_CONTROL,
                targetPosition=float(angle),
                force=HOLD_FORCE,
                positionGain=1.0,
                physicsClientId=client,
            )
        for _ in range(STEPS):
            pybullet.stepSimulation(physicsClientId=client)
        n = pybullet.getNumJoints(body, physicsClientId=client)
        base_pos, base_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
        masses = [
            pybullet.getDynamicsInfo(body, k, physicsClientId=client)[0] for k in range(-1, n)
        ]
        coms = [base_pos]
        frames = [np.array(pybullet.getMatrixFromQuaternion(base_quat)).reshape(3, 3)]
        origins = [np.array(base_pos) - frames[0] @ local]
        for k in range(n):
            state = pybullet.getLinkState(
                body, k, computeForwardKinematics=True, physicsClientId=client
            )
            coms.append(state[0])
            frames.append(np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3))
            origins.append(np.array(state[4]))
    finally:
        pybullet.disconnect(client)
    com_z = float(np.average(np.array(coms)[:, 2], weights=masses))
    gamma, _ = roll_angles(np.array(frames), origins[0], origins[-1])
    return com_z, float(gamma)


CASES = [
    (0.0, 0.0, 0.0, "upright"),
    (11.0, 0.0, 0.0, "inverted"),
    (11.0, math.pi / 4, 1.6, "lowest"),
    (0.0, math.pi / 4, 0.8, "lowest"),
    (11.0, math.pi / 6, 3.3, "inverted"),
]


@pytest.mark.parametrize("leg_cm, amplitude, phase, which", CASES)
def test_pybullet_settles_in_the_predicted_rest_state(
    leg_cm: float, amplitude: float, phase: float, which: str, tmp_path
) -> None:
    """The settled CoM height and roll match the predicted rest state of the basin."""
    model = RobotModel.from_morphology(Morphology.reference(leg_cm))
    q = rolling(amplitude).angles_at_phase(phase, model.roles)[0]
    result = analyse(Shapes.from_angles(model, q[None]))
    state = (
        result.states[0] if which == "lowest" else next(s for s in result.states if s.kind == which)
    )
    height, gamma = _settle(model, q, state.up, tmp_path)
    assert height == pytest.approx(state.height_m, abs=ATOL_HEIGHT_SIM)
    assert abs(math.remainder(gamma - state.roll_rad, 2 * math.pi)) < ATOL_ROLL_SIM
