"""Reading and setting the robot's state in PyBullet in the frames of reduced/.

PyBullet reports a base's pose at its *inertial* frame (the URDF ``<inertial>`` origin) and a
child link's URDF frame as ``worldLinkFrame{Position,Orientation}``. :class:`SimState` converts
the base pose back to the head link's URDF frame, so the link frames it returns are those of
:meth:`reduced.model.robot.RobotModel.link_placements` (checked in the tests), and the roll measure,
CoM and body points are computed exactly as on the quasi-static side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from reduced.gait import GaitLike
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_frame, roll_series, rotation_from_up, up_direction
from reduced.protocol import Perturbation, RollCount, count_rolls, first_righting_sample
from validation.effort import ServoMeter
from validation.health import Health, assess, tracking_error

OVERLAP_PHASES = 96  # commanded gait phases per cycle checked for self-contact (thin legs
# sweep through each other between coarser samples)


def quat_matrices(quats: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in PyBullet order x, y, z, w."""
    x, y, z, w = np.moveaxis(np.asarray(quats, dtype=float), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def point_heights(model: RobotModel, R: np.ndarray, o: np.ndarray) -> np.ndarray:
    """Heights above the floor [m] of the model's bounding points (..., P), from the link
    rotations (..., K, 3, 3) and URDF frame origins (..., K, 3) [m] of :meth:`SimState.frames`
    (one sample or a series)."""
    idx = model.point_link
    return np.einsum("...pj,pj->...p", R[..., idx, 2, :], model.points_local) + o[..., idx, 2]


def matrix_quat(rotation: np.ndarray) -> list[float]:
    """PyBullet quaternion (x, y, z, w) of a rotation matrix."""
    return [float(x) for x in pin.Quaternion(np.asarray(rotation, dtype=float)).coeffs()]


def start_pose(
    model: RobotModel, q0: np.ndarray, gamma0: float, pert: Perturbation, drop_height: float
) -> tuple[np.ndarray, np.ndarray]:
    """Head-frame rotation (world ← head) and origin [m] of the start pose.

    The body is rolled to ``gamma0`` + the roll offset [rad] and pitched by the pitch offset
    [rad] in the frame of :func:`reduced.model.roll.roll_frame` of the shape ``q0`` [rad], turned
    about the vertical so its axis points along world +x, its CoM above the origin and its
    lowest point ``drop_height`` [m] above the floor.
    """
    R, o = model.link_placements(q0)
    frame = roll_frame(R, o[0], o[-1])
    up = up_direction(gamma0 + pert.roll_offset, pert.pitch_offset, frame)
    rotation = rotation_from_up(up)
    axis = rotation @ frame[0]
    yaw = -math.atan2(axis[1], axis[0])
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rotation
    pts = model.body_points(q0, rotation)
    com = model.com(q0, rotation)
    position = np.array([-com[0], -com[1], drop_height - pts[:, 2].min()])
    return rotation, position


@dataclass
class Trial:
    """Result of one dynamic trial (samples taken during the gait, t = 0 at its start, and
    during a straight start's ramp, at t < 0).

    Attributes:
        t: Sample times [s], shape (S,).
        gamma: Unwrapped body roll γ by reduced.model.roll [rad], shape (S,).
        com: CoM path in the world [m], shape (S, 3).
        count: Rolls counted by reduced.protocol.count_rolls (``None`` if invalid).
        health: The health verdict (physics and tracking); an invalid trial never counts.
        lateral_bl_per_cycle: CoM displacement (start to end of the gait, the ramp of a
            straight start excluded) across the body
            axis per cycle [body lengths]: along world ẑ × the mean horizontal head → tail
            direction over the run (a curved, undulating body's instantaneous axis swings).
        displacement_bl_per_cycle: Horizontal CoM displacement per cycle [body lengths].
        tracking_error: Largest |commanded − actual| joint angle during the gait [rad]
            (validation.health.tracking_error; above TRACKING_ERROR_MAX the trial is invalid).
        settle_time: Time spent settling before the gait [s].
        steps: Physics steps simulated (settling, ramp and gait).
        wall_time: Wall-clock time of the trial [s].
        work_J: The servos' work ∫ Σ_j |τ_j q̇_j| dt over the ramp and the gait, summed every
            physics step (validation.effort) [J].
        peak_torque_Nm: Largest |τ_j| over the joints, the ramp and the gait [N·m].
        time_to_right_s: Time t of the first sample at which a righting is counted
            (reduced.protocol.first_righting_sample), from the gait's start like :attr:`t`
            (negative during a straight start's ramp); NaN when none is (or invalid) [s].
        work_to_right_J: :attr:`work_J` up to that sample; NaN when no righting [J].
    """

    t: np.ndarray
    gamma: np.ndarray
    com: np.ndarray
    count: RollCount | None
    health: Health
    lateral_bl_per_cycle: float
    displacement_bl_per_cycle: float
    tracking_error: float
    settle_time: float
    steps: int
    wall_time: float
    work_J: float  # noqa: N815
    peak_torque_Nm: float  # noqa: N815
    time_to_right_s: float
    work_to_right_J: float  # noqa: N815

    @property
    def valid(self) -> bool:
        """Whether the trial counts towards P_sr."""
        return self.health.valid

    @property
    def rolls_per_cycle(self) -> float:
        """Signed net rolls per cycle (NaN when invalid)."""
        return float("nan") if self.count is None else self.count.rolls_per_cycle

    @property
    def work_per_righting_J(self) -> float:  # noqa: N802
        """:attr:`work_J` per net righting |rightings| [J]; NaN when none (or invalid)."""
        if self.count is None or self.count.rightings == 0:
            return float("nan")
        return self.work_J / abs(self.count.rightings)

    def succeeded(self) -> bool:
        """A valid trial that rolled once per cycle."""
        return self.count is not None and self.count.succeeded()


class SimState:
    """The robot's state in one PyBullet client, in the frames of reduced/."""

    def __init__(self, p: object, client: int, body: int, model: RobotModel) -> None:
        self.p, self.client, self.body, self.model = p, client, body, model
        info = p.getDynamicsInfo(body, -1, physicsClientId=client)
        self._inertial = (list(info[3]), list(info[4]))  # base inertial frame in the head frame
        self.inertial_inverse = p.invertTransform(*self._inertial)
        self.links = list(range(model.n_joints))

    def place(self, rotation: np.ndarray, position: np.ndarray, q: np.ndarray) -> None:
        """Put the head frame at (rotation, position [m]) and the joints at ``q`` [rad], at rest."""
        p, cid = self.p, self.client
        pos, orn = p.multiplyTransforms(
            np.asarray(position, dtype=float).tolist(), matrix_quat(rotation), *self._inertial
        )
        p.resetBasePositionAndOrientation(self.body, pos, orn, physicsClientId=cid)
        p.resetBaseVelocity(self.body, [0.0] * 3, [0.0] * 3, physicsClientId=cid)
        for j, angle in enumerate(np.asarray(q, dtype=float)):
            p.resetJointState(self.body, j, float(angle), 0.0, physicsClientId=cid)

    def frames(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Link rotations (K, 3, 3), URDF frame origins (K, 3) [m] and CoM positions (K, 3) [m]."""
        p, cid = self.p, self.client
        base_pos, base_orn = p.getBasePositionAndOrientation(self.body, physicsClientId=cid)
        head_pos, head_orn = p.multiplyTransforms(base_pos, base_orn, *self.inertial_inverse)
        states = p.getLinkStates(
            self.body, self.links, computeForwardKinematics=1, physicsClientId=cid
        )
        quats = np.array([head_orn] + [s[5] for s in states])
        origins = np.array([head_pos] + [s[4] for s in states])
        coms = np.array([base_pos] + [s[0] for s in states])
        return quat_matrices(quats), origins, coms

    def com(self) -> np.ndarray:
        """Whole-body centre of mass [m] in the world."""
        _, _, coms = self.frames()
        return self.model.link_masses @ coms / self.model.total_mass

    def joint_angles(self) -> np.ndarray:
        """Joint angles [rad], head to tail."""
        states = self.p.getJointStates(self.body, self.links, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def speed(self) -> float:
        """Largest linear speed of the base and link CoMs [m/s]."""
        p, cid = self.p, self.client
        base = np.linalg.norm(p.getBaseVelocity(self.body, physicsClientId=cid)[0])
        states = p.getLinkStates(self.body, self.links, computeLinkVelocity=1, physicsClientId=cid)
        return float(max(base, max(np.linalg.norm(s[6]) for s in states)))

    def exclude_overlaps(self, gait: GaitLike, q0: np.ndarray) -> int:
        """Stop collisions between links the commanded gait brings into contact; restore ``q0``.

        Returns:
            Number of link pairs excluded.
        """
        p, cid, n = self.p, self.client, self.model.n_links
        phases = 2.0 * math.pi * np.arange(OVERLAP_PHASES) / OVERLAP_PHASES
        shapes = gait.angles_at_phase(phases, self.model.roles)
        pairs = {(a, b) for a in range(-1, n - 1) for b in range(a + 2, n - 1)}
        excluded = set()
        for q in shapes:
            for j, angle in enumerate(q):
                p.resetJointState(self.body, j, float(angle), 0.0, physicsClientId=cid)
            for a, b in sorted(pairs - excluded):
                hits = p.getClosestPoints(self.body, self.body, 0.0, a, b, physicsClientId=cid)
                if hits:  # touching or interpenetrating
                    excluded.add((a, b))
        for a, b in excluded:
            p.setCollisionFilterPair(self.body, self.body, a, b, 0, physicsClientId=cid)
        for j, angle in enumerate(np.asarray(q0, dtype=float)):
            p.resetJointState(self.body, j, float(angle), 0.0, physicsClientId=cid)
        return len(excluded)

    def recorder(self, meter: ServoMeter) -> Recorder:
        """A sample buffer of this state that notes ``meter``'s work at each sample."""
        return Recorder(self, meter)

    def finish(
        self, rec: Recorder, cycles: float, settle_time: float, steps: int, wall_time: float
    ) -> Trial:
        """The :class:`Trial` of a finished run from its samples."""
        model = self.model
        a = rec.arrays()
        R, o, com = a["R"], a["o"], a["com"]
        points_z = point_heights(model, R, o)
        tracking = tracking_error(a["q"], a["q_cmd"])
        health = assess(points_z, a["speed"], a["spin"], R, o, com, a["q"], tracking=tracking)
        count, first = None, None
        gamma = np.full(len(a["t"]), np.nan)
        if health.valid:
            gamma, _ = roll_series(R, o[:, 0], o[:, -1])
            count = count_rolls(gamma, cycles)
            first = first_righting_sample(gamma)
        length = model.body_length * cycles
        g0 = int(np.searchsorted(a["t"], 0.0))  # the gait's first sample (after any ramp)
        normal = _lateral_direction(o[g0:, -1] - o[g0:, 0])
        move = com[-1] - com[g0]
        return Trial(
            t=a["t"],
            gamma=gamma,
            com=com,
            count=count,
            health=health,
            lateral_bl_per_cycle=float(move @ normal / length),
            displacement_bl_per_cycle=float(np.hypot(move[0], move[1]) / length),
            tracking_error=tracking,
            settle_time=settle_time,
            steps=steps,
            wall_time=wall_time,
            work_J=rec.meter.work,
            peak_torque_Nm=rec.meter.peak,
            time_to_right_s=math.nan if first is None else float(a["t"][first]),
            work_to_right_J=math.nan if first is None else float(a["work"][first]),
        )


def _lateral_direction(axes: np.ndarray) -> np.ndarray:
    """World ẑ × (mean horizontal head → tail direction over the samples), a unit vector."""
    flat = axes[:, :2] / np.maximum(np.linalg.norm(axes[:, :2], axis=1, keepdims=True), 1e-12)
    mean = flat.mean(axis=0)
    if np.linalg.norm(mean) < 1e-6:  # the body turned full circles: use the start
        mean = flat[0]
    mean = mean / np.linalg.norm(mean)
    return np.array([-mean[1], mean[0], 0.0])


class Recorder:
    """Raw samples of a run (PyBullet tuples, converted once at the end); call it to sample."""

    def __init__(self, state: SimState, meter: ServoMeter) -> None:
        p, cid, body = state.p, state.client, state.body
        self.state = state
        self.meter = meter
        self.t: list[float] = []
        self.work: list[float] = []  # the meter's work at each sample [J]
        self.q_cmd: list[np.ndarray] = []
        self._raw: list[tuple] = []
        inertial = state.inertial_inverse
        links = state.links

        def sample() -> tuple:
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=cid)
            head = p.multiplyTransforms(pos, orn, *inertial)
            links_ = p.getLinkStates(body, links, computeForwardKinematics=1, physicsClientId=cid)
            joints = p.getJointStates(body, links, physicsClientId=cid)
            return pos, head, links_, joints, p.getBaseVelocity(body, physicsClientId=cid)

        self._sample = sample

    def __call__(self, t: float, q_cmd: np.ndarray) -> None:
        """Sample the state at time ``t`` [s] with the commanded angles ``q_cmd`` [rad]."""
        self.t.append(float(t))
        self.work.append(self.meter.work)
        self.q_cmd.append(q_cmd)
        self._raw.append(self._sample())

    def arrays(self) -> dict[str, np.ndarray]:
        """Samples as arrays: t, R (S, K, 3, 3), o (S, K, 3), com (S, 3), q, q_cmd (S, n),
        speed, spin, work (S,)."""
        model = self.state.model
        raw = self._raw
        quats = np.array([[head[1]] + [s[5] for s in links] for _, head, links, _, _ in raw])
        origins = np.array([[head[0]] + [s[4] for s in links] for _, head, links, _, _ in raw])
        coms = np.array([[pos] + [s[0] for s in links] for pos, _, links, _, _ in raw])
        vel = np.array([v[0] + v[1] for *_, v in raw]).reshape(len(raw), 6)
        return {
            "t": np.array(self.t),
            "R": quat_matrices(quats.reshape(len(raw), model.n_links, 4)),
            "o": origins.reshape(len(raw), model.n_links, 3),
            "com": np.einsum("k,ski->si", model.link_masses, coms.reshape(len(raw), -1, 3))
            / model.total_mass,
            "q": np.array([[j[0] for j in joints] for _, _, _, joints, _ in raw]),
            "q_cmd": np.array(self.q_cmd),
            "speed": np.linalg.norm(vel[:, :3], axis=1),
            "spin": np.linalg.norm(vel[:, 3:], axis=1),
            "work": np.array(self.work),
        }
