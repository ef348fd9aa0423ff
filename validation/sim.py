r"""One dynamic trial in PyBullet: the robot description of reduced/, a gait, a floor.

**World.** The URDF text of the :class:`~reduced.model.robot.RobotModel` is loaded with inertias
from the file (``URDF_USE_INERTIA_FROM_FILE``) and a free base on the plane z = 0, gravity
9.81 m/s² along −z. Self-collision is on between non-adjacent links (parent–child pairs are
excluded, since adjacent boxes overlap at large bends); pairs that the *commanded* gait brings
into contact somewhere in its cycle (checked at 96 phases: the curl of the rolling gait closing
on itself at A ≳ 2π/5, 11 cm legs of modules two apart crossing at large lateral bends) are
excluded too, for that trial. The quasi-static model assumes the commanded shape is realised;
with those contacts the joints would jam or the chain be blown apart. Contacts that arise only
from deviations from the commanded shape remain.

**Friction.** Bullet multiplies the two bodies' coefficients, so the links carry μ = 1 and the
floor carries the trial's coefficient :attr:`SimConfig.friction` × the perturbation's friction
scale. The default μ = 0.4 is a typical sliding friction of acrylic/ABS brackets on a hard
floor (laminate, lab bench).

**Servos.** Every joint is position-controlled with explicit gains, its torque bounded by the
servo's stall torque (the model's effort limit) × :attr:`SimConfig.torque_fraction` (1 by
default; below 1 a sagging battery) and its speed by the no-load speed (the motor's
``maxVelocity``; external forces may still back-drive it faster). The command includes the
gait's velocity as a feed-forward term, so the default gains track the gait closely; the trial
reports the tracking error :math:`\max_t \max_j |q_{\text{cmd},j}(t) - q_j(t)|`; above
:data:`validation.health.TRACKING_ERROR_MAX` the joints did not follow the gait and the trial
is invalid (health state ``tracking``).

**Protocol** (reduced.protocol). The gait runs from the phase ωt = ``start_phase`` (plus the
trial's phase offset φ0); its starting posture is q0 = q(start_phase + φ0). The body is placed
with roll γ = π (inverted; 0 for an upright start) plus the perturbation's roll and pitch
offsets, in the frame of reduced.model.roll.roll_frame, its lowest point
:attr:`SimConfig.drop_height` above the floor, head → tail along world +x, with its joints at
q0 (start ``settled``) or straight, q = 0 (start ``straight``). It then settles with the
joints held until at rest. From the straight start every joint then moves linearly to q0 at
the servos' no-load speed — the slowest joint sets the ramp time max_j |q0_j| / v_max,j,
rounded up to a whole physics step — commanded as positions with the ramp velocity as
feed-forward, same gains. The gait then runs for ``cycles`` cycles. γ(t) is sampled every
:attr:`SimConfig.sample_every` steps from the URDF link frames (during the ramp too, at
t < 0) and counted by reduced.protocol.count_rolls from the first sample, so a roll during the
ramp counts.

**Effort** (validation.effort). Over the same span as the count — a straight start's ramp and
the gait, not the settling, in which the joints only hold the posture the body was put down
in — the servos' work ∫ Σ_j |τ_j q̇_j| dt is summed every physics step from the torques PyBullet
applied, with the largest |τ_j|. The time to right is the time t (from the gait's start, as
γ(t)'s; negative for a righting during the ramp) of the first sample at which
reduced.protocol.count_rolls counts a righting (:func:`reduced.protocol.first_righting_sample`),
and the work to right the work summed up to that sample.

**Slope.** A floor tilted by :attr:`SimConfig.floor_roll` about world +x (the body's axis at
the start, head → tail) and :attr:`SimConfig.floor_pitch` about world +y is simulated by
tilting gravity instead of the plane (:func:`gravity`): the dynamics depend only on gravity
relative to the floor, and the floor stays z = 0, so the start placement, the health checks
(penetration below z = 0) and the roll measure γ (relative to the floor normal) are those of
the flat floor.
"""

from __future__ import annotations

import functools
import math
import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import ClassVar

import numpy as np

from reduced.errors import InvalidValue, SelfRightError
from reduced.experiment.robustness import MAX_SLOPE_DEG
from reduced.gait import GaitLike
from reduced.model.floor import FLOOR_FRICTION, GRAVITY, gravity_direction
from reduced.model.limits import check_reach
from reduced.model.robot import RobotModel
from reduced.protocol import CYCLES, START, Perturbation
from reduced.schema import Flag, Integer, Number, Spec, check, validate
from validation.effort import ServoMeter
from validation.state import SimState, Trial, start_pose

MAX_FLOOR_TILT = math.radians(MAX_SLOPE_DEG)  # [rad] steepest floor tilt a SimConfig accepts
# bumped when the same settings simulate differently; 2: every link's friction applied (before,
# the floor's μ acted as μ × 0.5 on every link but the head)
REVISION = 2
SETTLE_MIN_S = 0.1  # [s] a trial's settling lasts at least this long


class SimulationError(SelfRightError):
    """PyBullet could not be used (not installed, URDF refused, solver failure)."""


def _pybullet():
    try:
        import pybullet
    except ImportError as err:
        raise SimulationError("pybullet is needed for validation: pip install pybullet") from err
    return pybullet


@dataclass(frozen=True)
class SimConfig:
    """Settings of the dynamic simulation.

    Attributes:
        timestep: Physics step [s] (240 Hz by default).
        friction: Floor sliding friction coefficient μ (before the perturbation's scale).
        position_gain: PyBullet POSITION_CONTROL position gain (error fraction corrected per
            step).
        velocity_gain: PyBullet POSITION_CONTROL velocity gain.
        solver_iterations: Constraint solver iterations per step.
        sample_every: Steps between samples of the state (γ, CoM, tracking).
        settle_max: Longest settling time before the gait starts [s].
        settle_speed: At rest when every link frame moves slower than this [m/s].
        drop_height: Gap between the lowest body point and the floor at the start [m].
        self_collision: Collide non-adjacent links with each other.
        floor_roll: Floor tilt about world +x, the body's axis [rad] (|·| ≤ 45°; see
            :func:`gravity`).
        floor_pitch: Floor tilt about world +y, across the body [rad] (|·| ≤ 45°).
        torque_fraction: The servos' torque limit as a fraction of stall, in (0, 1].
    """

    timestep: float = 1.0 / 240.0  # [s]
    friction: float = FLOOR_FRICTION
    position_gain: float = 0.5
    velocity_gain: float = 1.0
    solver_iterations: int = 10
    sample_every: int = 4
    settle_max: float = 2.0  # [s]
    settle_speed: float = 0.005  # [m/s]
    drop_height: float = 0.002  # [m]
    self_collision: bool = True
    floor_roll: float = 0.0  # [rad]
    floor_pitch: float = 0.0  # [rad]
    torque_fraction: float = 1.0

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "timestep": Number(gt=0, unit="s"),
        "friction": Number(gt=0),
        "position_gain": Number(gt=0),
        "velocity_gain": Number(ge=0),
        "solver_iterations": Integer(ge=1),
        "sample_every": Integer(ge=1),
        "settle_max": Number(gt=0, unit="s"),
        "settle_speed": Number(gt=0, unit="m/s"),
        "drop_height": Number(ge=0, unit="m"),
        "self_collision": Flag(),
        "floor_roll": Number(ge=-MAX_FLOOR_TILT, le=MAX_FLOOR_TILT, unit="rad"),
        "floor_pitch": Number(ge=-MAX_FLOOR_TILT, le=MAX_FLOOR_TILT, unit="rad"),
        "torque_fraction": Number(gt=0, le=1, unit="fraction of stall"),
    }

    def __post_init__(self) -> None:
        validate(self)

    def fingerprint(self) -> dict[str, float | int | bool]:
        """The settings as a dict, without the robustness fields (floor tilt, torque fraction)
        while at their defaults, and the simulation's :data:`REVISION`: a folder simulated by
        another revision of the same settings does not resume."""
        data = asdict(self)
        for name in ("floor_roll", "floor_pitch", "torque_fraction"):
            if data[name] == getattr(SimConfig, name):
                del data[name]
        data["revision"] = REVISION
        return data


def gravity(config: SimConfig) -> tuple[float, float, float]:
    """Gravity [m/s²] in the floor's frame for the floor tilt of ``config``
    (:func:`reduced.model.floor.gravity_direction`: a positive ``floor_roll`` puts the body's −y
    side downhill, a positive ``floor_pitch`` its tail (+x))."""
    down = gravity_direction(config.floor_roll, config.floor_pitch)
    return (GRAVITY * down[0], GRAVITY * down[1], GRAVITY * down[2])


class Simulator:
    """A PyBullet client (``DIRECT``, headless) that runs trials of one robot, one at a time.

    Each trial starts from ``resetSimulation``, so its result depends only on its inputs.
    Use as a context manager or call :meth:`close`.
    """

    def __init__(self, model: RobotModel, config: SimConfig | None = None) -> None:
        self.p = _pybullet()
        self.model = model
        self.config = config or SimConfig()
        self.client = self.p.connect(self.p.DIRECT)
        self.body = -1
        self.floor = -1

    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Disconnect the client."""
        if self.client >= 0:
            self.p.disconnect(physicsClientId=self.client)
            self.client = -1

    # ---- world -------------------------------------------------------------------------------
    def reset(self, friction: float) -> None:
        """Empty the world and load the floor and the robot (base pose set later) [μ]."""
        p, cid, cfg = self.p, self.client, self.config
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(*gravity(cfg), physicsClientId=cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=cfg.timestep,
            numSolverIterations=cfg.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=cid,
        )
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid)
        self.floor = p.createMultiBody(0.0, plane, physicsClientId=cid)
        flags = p.URDF_USE_INERTIA_FROM_FILE
        if cfg.self_collision:
            flags |= p.URDF_USE_SELF_COLLISION
        try:
            # PyBullet reads URDF from a file only while loading: a private temporary folder
            # per load leaves nothing behind even when a worker process is killed later.
            with tempfile.TemporaryDirectory(prefix="selfright-pb-") as folder:
                path = os.path.join(folder, "robot.urdf")
                with open(path, "w") as fh:
                    fh.write(self.model.urdf)
                self.body = p.loadURDF(path, flags=flags, physicsClientId=cid)
        except p.error as err:
            raise SimulationError(f"PyBullet cannot load the robot URDF ({err})") from err
        if p.getNumJoints(self.body, physicsClientId=cid) != self.model.n_joints:
            raise SimulationError("PyBullet joint count differs from the model's")
        p.changeDynamics(self.floor, -1, lateralFriction=friction, physicsClientId=cid)
        for j in range(-1, self.model.n_joints):
            # two calls: given with a damping in the same call, PyBullet (API 202010061) drops
            # a link's (not the base's) lateralFriction, leaving its default 0.5
            p.changeDynamics(
                self.body,
                j,
                lateralFriction=1.0,
                spinningFriction=0.0,
                rollingFriction=0.0,
                physicsClientId=cid,
            )
            p.changeDynamics(
                self.body, j, linearDamping=0.0, angularDamping=0.0, physicsClientId=cid
            )
        # The motor's speed clamp (maxVelocity) persists across later array commands; a
        # joint's maxJointVelocity would instead clamp the joint itself and break contacts.
        for j, (vmax, force) in enumerate(
            zip(self.model.velocity_limit, self.model.effort_limit, strict=True)
        ):
            p.setJointMotorControl2(
                self.body,
                j,
                p.POSITION_CONTROL,
                targetPosition=0.0,
                force=float(force * cfg.torque_fraction),
                maxVelocity=float(vmax),
                physicsClientId=cid,
            )
        self.state = SimState(p, cid, self.body, self.model)

    def servos(self) -> Callable[..., None]:
        """The servo command of every joint after :meth:`reset`: call it with
        ``targetPositions`` [rad] and ``targetVelocities`` [rad/s] (feed-forward); position
        control with the config's gains, each torque bounded by the stall torque ×
        :attr:`SimConfig.torque_fraction`."""
        cfg, n = self.config, self.model.n_joints
        return functools.partial(
            self.p.setJointMotorControlArray,
            self.body,
            list(range(n)),
            self.p.POSITION_CONTROL,
            forces=(self.model.effort_limit * cfg.torque_fraction).tolist(),
            positionGains=[cfg.position_gain] * n,
            velocityGains=[cfg.velocity_gain] * n,
            physicsClientId=self.client,
        )

    def settle(self, q: np.ndarray, min_s: float, max_s: float) -> int:
        """Hold the joints at ``q`` [rad] until every link frame moves slower than
        :attr:`SimConfig.settle_speed` (checked every ``sample_every`` steps once more than
        ``min_s`` [s] have passed), at most ``max_s`` [s]; the physics steps taken."""
        cfg, p, cid = self.config, self.p, self.client
        servos, targets, zeros = self.servos(), list(map(float, q)), [0.0] * len(q)
        steps, most = 0, math.ceil(max_s / cfg.timestep)
        while steps < most:
            for _ in range(cfg.sample_every):
                servos(targetPositions=targets, targetVelocities=zeros)
                p.stepSimulation(physicsClientId=cid)
            steps += cfg.sample_every
            if self.state.speed() < cfg.settle_speed and steps * cfg.timestep > min_s:
                break
        return steps

    # ---- one trial ---------------------------------------------------------------------------
    def trial(
        self,
        gait: GaitLike,
        perturbation: Perturbation | None = None,
        cycles: float = CYCLES,
        inverted: bool = True,
        *,
        observer: object | None = None,
        start: str = "settled",
        start_phase: float = 0.0,
    ) -> Trial:
        """Run one trial: place, settle, (ramp,) then ``cycles`` gait cycles.

        Args:
            gait: The gait (its phase offset is added to the perturbation's).
            perturbation: Seeded perturbation (reduced.protocol.perturbation); none if ``None``.
            cycles: Gait cycles to run (> 0).
            inverted: Start dorsal down (γ = π) or, if ``False``, upright (γ = 0).
            observer: Object with ``every`` (steps) and ``__call__(sim, t)``, called during
                the gait (e.g. a GIF recorder).
            start: ``settled`` (at rest in the starting posture) or ``straight`` (at rest
                straight, then the ramp to it; see the module docstring).
            start_phase: Gait phase ωt at which the gait begins [rad].

        Returns:
            The :class:`~validation.state.Trial` with γ(t) (ramp samples at t < 0), rolls
            counted from the first sample, CoM path, health, the servos' work and peak torque
            and the time to right.
        """
        if not (math.isfinite(cycles) and cycles > 0):
            raise InvalidValue("cycles", cycles, "must be > 0")
        check(START["start"], start, path="start")
        start_phase = check(START["start_phase"], start_phase, path="start_phase")
        check_reach(self.model, gait)
        pert = perturbation or Perturbation.none()
        gait = replace(gait, phase=gait.phase + pert.phase_offset + start_phase)
        wall0 = time.perf_counter()
        cfg, p, cid, model = self.config, self.p, self.client, self.model
        self.reset(cfg.friction * pert.friction_scale)
        roles = model.roles
        q0 = gait.angles(0.0, roles)[0]
        q_rest = q0 if start == "settled" else np.zeros_like(q0)
        rotation, position = start_pose(
            model, q_rest, math.pi if inverted else 0.0, pert, cfg.drop_height
        )
        self.state.place(rotation, position, q_rest)
        self.state.exclude_overlaps(gait, q_rest)
        joints = list(range(model.n_joints))
        motor = self.servos()  # one servo command per physics step; only the targets change
        step = p.stepSimulation
        # settle: the joints held at the rest posture until every link frame is at rest
        settle_steps = self.settle(q_rest, SETTLE_MIN_S, cfg.settle_max)
        every = cfg.sample_every
        meter = ServoMeter(p, cid, self.body, joints, cfg.timestep)
        record = self.state.recorder(meter)
        # ramp (straight start): q0·k/n at a constant velocity ≤ the no-load speed
        n_ramp = ramp_steps(q0, model.velocity_limit, cfg.timestep) if start == "straight" else 0
        if n_ramp:
            record(-n_ramp * cfg.timestep, q_rest)
            velocity = (q0 / (n_ramp * cfg.timestep)).tolist()
            for k in range(1, n_ramp + 1):
                target = q0 * (k / n_ramp)
                motor(targetPositions=target.tolist(), targetVelocities=velocity)
                step(physicsClientId=cid)
                meter()
                if k % every == 0 and k < n_ramp:
                    record((k - n_ramp) * cfg.timestep, target)
        # gait: commands precomputed, one motor call and one step per physics step
        n_steps = round(cycles * gait.period / cfg.timestep)
        t_cmd = cfg.timestep * np.arange(1, n_steps + 1)
        Q = gait.angles(t_cmd, roles)
        V = gait.velocities(t_cmd, roles)
        Q_list, V_list = Q.tolist(), V.tolist()
        record(0.0, q0)
        obs_every = getattr(observer, "every", 0)
        for k in range(n_steps):
            motor(targetPositions=Q_list[k], targetVelocities=V_list[k])
            step(physicsClientId=cid)
            meter()
            if (k + 1) % every == 0:
                record(t_cmd[k], Q[k])
            if obs_every and k % obs_every == 0:
                observer(self, t_cmd[k])
        return self.state.finish(
            record,
            cycles,
            settle_steps * cfg.timestep,
            n_steps + settle_steps + n_ramp,
            time.perf_counter() - wall0,
        )


def ramp_steps(q0: np.ndarray, velocity_limit: np.ndarray, timestep: float) -> int:
    """Physics steps of the straight start's ramp q = 0 → ``q0`` [rad]: the slowest joint's
    time max_j |q0_j| / v_max,j [s] (``velocity_limit`` [rad/s]) in whole steps of
    ``timestep`` [s], rounded up (0 when q0 = 0)."""
    t_ramp = float(np.max(np.abs(q0) / np.asarray(velocity_limit, dtype=float)))
    return math.ceil(t_ramp / timestep - 1e-9)
