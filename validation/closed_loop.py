r"""Closed-loop evaluation of the righting controller in PyBullet, against an open-loop baseline.

Each trial starts from a seeded tip-over produced physically (:mod:`validation.tipover`): the
body falls with its joints held straight and comes to rest (at most :data:`SETTLE_MAX_S`).
That resting state is t = 0 for two runs, replayed bit for bit from the same seed:

- **controller**: :class:`righting.controller.Controller` ticks every :data:`TICK_STEPS`
  physics steps (80 Hz at 240 Hz) on what a robot senses, :data:`LATENCY_S` late (the
  reading of 5 steps before, 20.8 ms): an IMU on the head link — gravity minus the head's
  acceleration (finite differences of its velocity between readings) plus a constant bias and
  white noise (:data:`ACC_NOISE` m/s², :data:`GYRO_NOISE` rad/s) — and the joint encoders
  (quantised to :data:`ENCODER_STEP` rad). Its targets are commanded with their rate of change
  as feed-forward velocity and held between ticks; ``None`` leaves the last command. The run
  ends :data:`HOLD_S` after the controller is back in ``watch`` having righted the robot, or
  :data:`UPRIGHT_S` into an upright start, or at :data:`BUDGET_S`.
- **baseline**: the rolling gait at A = π/4 (ξ = 0, the protocol's period) for 3 cycles,
  started blind at the tip-over's random phase, every physics step as in validation.sim.

γ for the verdict is the true one (reduced.model.roll of the simulated link frames, floor normal
up). A trial *starts tipped* when its δ = |γ| wrapped to [0, π] exceeds reduced.protocol.CAPTURE at
t = 0. The controller succeeds on a tipped start when the robot is upright (δ ≤ CAPTURE) at the
end and the controller has finished (``watch``); its time to right is the start of that last
upright spell (a body that passes through upright and falls back has not righted), from t = 0,
so it includes the detection dwell. The baseline succeeds when it was righted at any time in its
3 cycles, its time to right the first tick with δ ≤ CAPTURE (its end state is wherever its open
loop left it: a generous count). On an upright start the controller must leave the robot upright
(a ``turned-over`` failure otherwise). Work and peak torque are validation.effort's from t = 0
to the end of the run; a run whose physics fails validation.health's checks (non-finite,
runaway, penetration) is a failure with that cause."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from reduced.diagram.table import cell_median
from reduced.gait import rolling
from reduced.model.roll import roll_angles
from reduced.protocol import CAPTURE, CYCLES, Perturbation
from reduced.run.job import Job
from righting.controller import Controller, Imu
from righting.plan import Plan
from validation.effort import ServoMeter
from validation.health import assess
from validation.sim import SimConfig, Simulator, gravity
from validation.state import point_heights, quat_matrices, start_pose
from validation.tipover import STEP_INSET_M, TipOver

TICK_STEPS = 3  # physics steps per controller tick
LATENCY_S = 0.020  # [s] sensing latency (rounded up to whole physics steps)
ACC_NOISE = 0.3  # [m/s²] accelerometer white noise σ per axis
GYRO_NOISE = 0.02  # [rad/s] gyroscope white noise σ per axis
ENCODER_STEP = 2.0 * math.pi / 4096  # [rad] joint encoder resolution (12 bit)
SETTLE_MAX_S = 4.0  # [s] longest wait for the tip-over to come to rest
SETTLE_MIN_S = 0.3  # [s]
BUDGET_S = 30.0  # [s] longest controller run
HOLD_S = 1.0  # [s] run on after the controller has finished
UPRIGHT_S = 3.0  # [s] run of an upright start
BASELINE_AMPLITUDE = math.pi / 4  # [rad]


@dataclass
class Run:
    """One run (controller or baseline) from a tip-over's resting state.

    Attributes:
        started_tipped: Whether δ > CAPTURE at t = 0.
        start_delta_rad: δ at t = 0 [rad].
        success: See the module docstring.
        cause: ``ok`` or why not (``not-righted``, ``not-settled``, ``never-detected``,
            ``turned-over``, or a health state such as ``runaway``).
        time_to_right_s: Time to right [s] (module docstring; NaN if none or upright start).
        duration_s: Simulated time of the run [s].
        work_J: Servo work over the run [J].
        work_to_right_J: Servo work up to the time to right [J] (NaN if none).
        peak_torque_Nm: Largest |τ_j| over the run [N·m].
        attempts: Attempts the controller started (0 for the baseline).
        final_delta_rad: δ at the end [rad].
    """

    started_tipped: bool
    start_delta_rad: float
    success: bool
    cause: str
    time_to_right_s: float
    duration_s: float
    work_J: float  # noqa: N815
    work_to_right_J: float  # noqa: N815
    peak_torque_Nm: float  # noqa: N815
    attempts: int
    final_delta_rad: float


def _delta(gamma: float) -> float:
    return abs(math.remainder(gamma, 2.0 * math.pi))


class _Trial:
    """One tip-over in one simulator: place, fall, settle; then sense, command, judge."""

    def __init__(self, sim: Simulator, tip: TipOver, config: SimConfig) -> None:
        self.sim, self.tip = sim, tip
        sim.config = replace(config, floor_roll=tip.floor_roll, floor_pitch=tip.floor_pitch)
        sim.reset(config.friction * tip.friction_scale)
        p, cid, model = sim.p, sim.client, sim.model
        self.p, self.cid, self.model, self.dt = p, cid, model, config.timestep
        self.g = np.array(gravity(sim.config))
        self.joints = list(range(model.n_joints))
        q0 = np.zeros(model.n_joints)
        self._place(q0)
        self._servos = sim.servos()
        sim.settle(q0, SETTLE_MIN_S, SETTLE_MAX_S)
        self.meter = ServoMeter(p, cid, sim.body, self.joints, self.dt)
        self.rng = np.random.default_rng(tip.seed)
        self._lag = max(1, math.ceil(LATENCY_S / self.dt - 1e-9))
        self._readings: deque = deque()
        self._last_velocity: np.ndarray | None = None
        self._health = {"z": [], "speed": [], "spin": []}

    def _place(self, q0: np.ndarray) -> None:
        sim, tip, model = self.sim, self.tip, self.model
        p, cid = self.p, self.cid
        velocity = ([0.0] * 3, [0.0] * 3)
        if tip.kind == "drop":
            rotation = quat_matrices(np.array(tip.quaternion))
            pts, com = model.body_points(q0, rotation), model.com(q0, rotation)
            position = np.array([-com[0], -com[1], tip.height - pts[:, 2].min()])
        else:
            gamma0 = 0.0 if tip.kind == "step" else tip.gamma0
            pert = Perturbation(0.0, 0.0, 0.0, 1.0, tip.seed)
            rotation, position = start_pose(model, q0, gamma0, pert, sim.config.drop_height)
        if tip.kind == "step":
            h = tip.height
            half = [0.5 * model.body_length + 0.2, 0.3, 0.5 * h]
            box = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
            step = p.createMultiBody(
                0.0, box, basePosition=[0, -half[1], half[2]], physicsClientId=cid
            )
            friction = sim.config.friction * tip.friction_scale
            p.changeDynamics(step, -1, lateralFriction=friction, physicsClientId=cid)
            position = position + np.array([0.0, -STEP_INSET_M, h])
            velocity = ([0.0, tip.push_speed, 0.0], [tip.push_roll, 0.0, 0.0])
        sim.state.place(rotation, position, q0)
        p.resetBaseVelocity(sim.body, *velocity, physicsClientId=cid)
        self._rotation0 = rotation

    def command(self, q: np.ndarray, v: np.ndarray) -> None:
        """Joint position targets [rad] with feed-forward velocities [rad/s]."""
        q, v = np.asarray(q, dtype=float).tolist(), np.asarray(v, dtype=float).tolist()
        self._servos(targetPositions=q, targetVelocities=v)

    def physics_step(self, k: int, read: bool) -> None:
        """One physics step (number k from t = 0), metered; a sensor reading when asked."""
        self.p.stepSimulation(physicsClientId=self.cid)
        self.meter()
        if read:
            self._readings.append((k, self._sense()))

    def _sense(self) -> tuple[Imu, np.ndarray]:
        """What the robot's sensors report now (module docstring)."""
        p, cid, body = self.p, self.cid, self.sim.body
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        _, head_orn = p.multiplyTransforms(pos, orn, *self.sim.state.inertial_inverse)
        R = quat_matrices(np.array(head_orn))
        lin, ang = (np.array(v) for v in p.getBaseVelocity(body, physicsClientId=cid))
        every = TICK_STEPS * self.dt
        acc = np.zeros(3) if self._last_velocity is None else (lin - self._last_velocity) / every
        self._last_velocity = lin
        noise = self.rng.normal(size=6)
        imu = Imu(
            R.T @ (self.g - acc) + np.array(self.tip.acc_bias) + ACC_NOISE * noise[:3],
            R.T @ ang + np.array(self.tip.gyro_bias) + GYRO_NOISE * noise[3:],
        )
        states = p.getJointStates(body, self.joints, physicsClientId=cid)
        q = np.round(np.array([s[0] for s in states]) / ENCODER_STEP) * ENCODER_STEP
        return imu, q

    def reading(self, k: int) -> tuple[Imu, np.ndarray]:
        """The latest reading taken at least the latency before step k."""
        while len(self._readings) > 1 and self._readings[1][0] <= k - self._lag:
            self._readings.popleft()
        return self._readings[0][1]

    def delta(self) -> float:
        """The true δ [rad] now; notes the health samples."""
        R, o, _ = self.sim.state.frames()
        gamma, _ = roll_angles(R, o[0], o[-1])
        self._health["z"].append(point_heights(self.model, R, o))
        lin, ang = self.p.getBaseVelocity(self.sim.body, physicsClientId=self.cid)
        self._health["speed"].append(np.linalg.norm(lin))
        self._health["spin"].append(np.linalg.norm(ang))
        # a vertical body axis has no roll: neither upright nor righted
        return _delta(float(gamma)) if math.isfinite(gamma) else math.pi / 2

    def health_state(self) -> str:
        """``ok`` or the first word of validation.health's verdict on the run."""
        h = self._health
        return assess(np.array(h["z"]), np.array(h["speed"]), np.array(h["spin"])).state


def _finish(trial: _Trial, start: float, ttr: float, work_ttr: float, k: int, **kw) -> Run:
    """The run of ``trial`` after ``k`` steps from distance ``start`` [rad], righted at
    ``ttr`` [s] for ``work_ttr`` [J] (NaN if never); ``kw``: ``cause`` (``ok`` = success),
    ``attempts``, ``final_delta_rad``. An unhealthy trial's cause is its health state."""
    health = trial.health_state()
    kw["cause"] = kw["cause"] if health == "ok" else health
    kw["success"] = kw["cause"] == "ok"
    return Run(
        started_tipped=start > CAPTURE,
        start_delta_rad=start,
        time_to_right_s=ttr,
        duration_s=k * trial.dt,
        work_J=trial.meter.work,
        work_to_right_J=work_ttr,
        peak_torque_Nm=trial.meter.peak,
        **kw,
    )


def run_controller(
    sim: Simulator, plan: Plan, tip: TipOver, config: SimConfig, observer: object | None = None
) -> Run:
    """The controller's run from ``tip``'s resting state (module docstring)."""
    trial = _Trial(sim, tip, config)
    controller = Controller(plan)
    start = trial.delta()
    tipped = start > CAPTURE
    budget = round((BUDGET_S if tipped else UPRIGHT_S) / trial.dt)
    hold = round(HOLD_S / trial.dt)
    last = np.zeros(trial.model.n_joints)
    ttr, work_ttr, done_at, delta, k = math.nan, math.nan, None, start, 0
    trial._readings.append((0, trial._sense()))
    obs_every = getattr(observer, "every", 0)
    while k < budget and (done_at is None or k < done_at + hold):
        if k % TICK_STEPS == 0:
            imu, q = trial.reading(k)
            targets = controller.step(imu, q, k * trial.dt)
            if targets is not None:
                trial.command(targets, (targets - last) / (TICK_STEPS * trial.dt))
                last = targets
            else:
                last = q
            was_up, delta = delta <= CAPTURE, trial.delta()
            if tipped and delta <= CAPTURE and (not was_up or math.isnan(ttr)):
                ttr, work_ttr = k * trial.dt, trial.meter.work  # this upright spell's start
            elif delta > CAPTURE:
                ttr, work_ttr = math.nan, math.nan
            finished = controller.state == "watch" and controller.attempts_made > 0
            if done_at is None and finished and delta <= CAPTURE:
                done_at = k
        if obs_every and k % obs_every == 0:
            observer(sim, k * trial.dt)
        k += 1
        trial.physics_step(k, (k + trial._lag) % TICK_STEPS == 0)
    upright = trial.delta() <= CAPTURE
    if tipped:
        if upright and controller.state == "watch":
            cause = "ok"
        elif controller.attempts_made == 0:
            cause = "never-detected"
        else:
            cause = "not-settled" if upright else "not-righted"
    else:
        cause = "ok" if upright else "turned-over"
    attempts, final = controller.attempts_made, trial.delta()
    return _finish(
        trial, start, ttr, work_ttr, k, cause=cause, attempts=attempts, final_delta_rad=final
    )


def run_baseline(sim: Simulator, tip: TipOver, config: SimConfig, period: float) -> Run:
    """The open-loop baseline's run from ``tip``'s resting state (module docstring)."""
    trial = _Trial(sim, tip, config)
    gait = rolling(BASELINE_AMPLITUDE, period=period, phase=tip.baseline_phase)
    start = trial.delta()
    tipped = start > CAPTURE
    n = round(CYCLES * period / trial.dt)
    t = trial.dt * np.arange(1, n + 1)
    Q, V = gait.angles(t, sim.model.roles), gait.velocities(t, sim.model.roles)
    ttr, work_ttr, righted = math.nan, math.nan, False
    for k in range(n):
        trial.command(Q[k], V[k])
        trial.physics_step(k + 1, False)
        if (k + 1) % TICK_STEPS == 0:
            delta = trial.delta()
            if tipped and not righted and delta <= CAPTURE:
                righted, ttr, work_ttr = True, t[k], trial.meter.work
    final = trial.delta()
    cause = (
        ("ok" if righted else "not-righted")
        if tipped
        else ("ok" if final <= CAPTURE else "turned-over")
    )
    return _finish(trial, start, ttr, work_ttr, n, cause=cause, attempts=0, final_delta_rad=final)


@dataclass(frozen=True)
class RightingConfig:
    """The simulator's side of one closed-loop trial: tip-over ``index`` of the run's seeds.

    Attributes:
        sim: Simulation settings.
        plan: The controller's plan.
        tip: The seeded tip-over.
        index: Its index among the run's tip-overs.
    """

    sim: SimConfig
    plan: Plan
    tip: TipOver
    index: int


RightingJob = Job[RightingConfig]  # Job(robot, (), Protocol(period=the baseline's), config)


def run_righting_job(job: RightingJob) -> tuple[int, Run, Run]:
    """(index, controller run, baseline run) of one job; the baseline plays the open-loop
    rolling gait at the job's protocol period."""
    cfg = job.config
    with Simulator(job.robot.model(), cfg.sim) as sim:
        mine = run_controller(sim, cfg.plan, cfg.tip, cfg.sim)
        base = run_baseline(sim, cfg.tip, cfg.sim, job.protocol.period)
    return cfg.index, mine, base


def _p95(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.percentile(finite, 95)) if finite else math.nan


def summarise(runs: list[Run], prefix: str = "") -> dict[str, object]:
    """The evaluation's figures of one side's runs, names prefixed by ``prefix``.

    Rates are over the runs that started tipped; the times to right (median, p95) over those
    that succeeded; work and peak torque over all tipped starts; ``failures`` counts the tipped
    starts by cause; ``upright_turned_over`` the upright starts left tipped.
    """
    tipped = [r for r in runs if r.started_tipped]
    won = [r for r in tipped if r.success]
    causes: dict[str, int] = {}
    for r in tipped:
        if not r.success:
            causes[r.cause] = causes.get(r.cause, 0) + 1
    out = {
        "success_rate": len(won) / len(tipped) if tipped else math.nan,
        "time_to_right_median_s": cell_median([r.time_to_right_s for r in won]),
        "time_to_right_p95_s": _p95([r.time_to_right_s for r in won]),
        "work_J_median": cell_median([r.work_J for r in tipped]),
        "work_to_right_J_median": cell_median([r.work_to_right_J for r in won]),
        "peak_torque_Nm_median": cell_median([r.peak_torque_Nm for r in tipped]),
        "peak_torque_Nm_max": max((r.peak_torque_Nm for r in tipped), default=math.nan),
        "attempts_median": cell_median([float(r.attempts) for r in tipped]),
        "failures": dict(sorted(causes.items())),
        "upright_turned_over": sum(1 for r in runs if not r.started_tipped and not r.success),
    }
    return {f"{prefix}{k}": v for k, v in out.items()}
