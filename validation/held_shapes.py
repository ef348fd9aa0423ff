r"""A shape held still on the floor in PyBullet: where it comes to rest and what the servos pull.

The quasi-static model (:mod:`landscape`, :mod:`optimize`) says where a body of fixed shape q
rests and what torque each joint needs to hold that shape against gravity and the floor's
reaction. :func:`hold` measures both in the dynamic simulation: the robot of
:class:`~validation.sim.Simulator` is placed with the given world-up direction (the head frame's
up, as the rollout states it), its lowest point :data:`HOLD_GAP` above the floor, its joints
position-controlled at q by :meth:`~validation.sim.Simulator.servos` (the trial's gains and
torque limit), and left for
``seconds``; the result averages the servos' applied torques (``getJointState``) over the last
:data:`AVERAGE_FRACTION` of that time and reports where the body ended.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reduced.errors import InvalidValue
from reduced.model.floor import gravity_direction
from reduced.model.roll import rotation_from_up
from validation.sim import Simulator

HOLD_GAP = 0.0005  # [m] lowest point above the floor when placed
AVERAGE_FRACTION = 0.1  # last fraction of the hold over which torques are averaged


@dataclass(frozen=True)
class Held:
    """A shape held on the floor.

    Attributes:
        torques: Servo torques averaged at the end (n_joints,) [N·m], PyBullet's sign (about
            each joint's axis, on the child link).
        up: World up in the head frame at the end (3,) [unit].
        angles: Joint angles at the end (n_joints,) [rad].
        speed: Fastest link-frame speed at the end [m/s].
        contacts: Body–floor contact points at the end.
    """

    torques: np.ndarray
    up: np.ndarray
    angles: np.ndarray
    speed: float
    contacts: int


def hold(
    sim: Simulator,
    q: np.ndarray,
    up: np.ndarray,
    seconds: float = 5.0,
    downhill: np.ndarray | None = None,
) -> Held:
    """Place the body of shape ``q`` [rad] with world-up ``up`` (head frame) and hold it.

    Args:
        sim: The simulator (its robot, floor friction, floor tilt and servo settings).
        q: Joint angles held [rad].
        up: World up direction (the floor's normal) in the head frame at placement
            (normalised here).
        seconds: Simulated time held [s].
        downhill: On a tilted floor (``sim.config.floor_roll``/``floor_pitch``), a head-frame
            direction across ``up`` placed along the floor's downhill direction (the
            rollout's tilt τ); ``None``: the yaw of the minimal rotation.
    """
    if not (math.isfinite(seconds) and seconds > 0):
        raise InvalidValue("seconds", seconds, "must be > 0")
    model, cfg, p, cid = sim.model, sim.config, sim.p, sim.client
    q = np.asarray(q, dtype=float)
    sim.reset(cfg.friction)
    rotation = rotation_from_up(np.asarray(up, dtype=float) / np.linalg.norm(up))
    if downhill is not None:
        g, w = gravity_direction(cfg.floor_roll, cfg.floor_pitch), rotation @ downhill
        yaw = math.atan2(g[1], g[0]) - math.atan2(w[1], w[0])
        c, s = math.cos(yaw), math.sin(yaw)
        rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rotation
    pts, com = model.body_points(q, rotation), model.com(q, rotation)
    sim.state.place(rotation, np.array([-com[0], -com[1], HOLD_GAP - pts[:, 2].min()]), q)
    joints = list(range(model.n_joints))
    steps = math.ceil(seconds / cfg.timestep)
    tail = max(1, round(AVERAGE_FRACTION * steps))
    total = np.zeros(model.n_joints)
    servos, targets, zeros = sim.servos(), q.tolist(), [0.0] * model.n_joints
    for k in range(steps):
        servos(targetPositions=targets, targetVelocities=zeros)
        p.stepSimulation(physicsClientId=cid)
        if k >= steps - tail:
            states = p.getJointStates(sim.body, joints, physicsClientId=cid)
            total += [s[3] for s in states]
    rotations, _, _ = sim.state.frames()
    contacts = p.getContactPoints(sim.body, sim.floor, physicsClientId=cid)
    return Held(
        torques=total / tail,
        up=rotations[0].T @ np.array([0.0, 0.0, 1.0]),
        angles=sim.state.joint_angles(),
        speed=sim.state.speed(),
        contacts=len(contacts),
    )
