r"""The righting plan: what the on-robot controller needs, as versioned, validated JSON.

A plan (``plan.json``, :data:`PLAN_VERSION` = 1) is made offline by :mod:`righting.planner`
from the toolkit's predictions and read on the robot by :func:`load_plan`. It holds:

- ``robot``: the chain's kinematics as the controller's NumPy forward kinematics needs them —
  per joint its placement in the parent link (rotation, translation [m]) and unit axis (child
  frame), exported from :class:`reduced.model.robot.RobotModel`; per link its dorsal axis (the link
  z axis for the generated robot); the head and tail links; per joint the limits [rad], the
  servo speed [rad/s] and stall torque [N·m], the role and the gait's phase index
  (:func:`reduced.gait.phase_indices`), the vertical sign and the number N of lateral joints.
- ``neutral``: the posture [rad] the robot returns to once upright and settled.
- ``detection``: the thresholds and times of the tip-over detector (:class:`Detection`).
- ``attempts``: the escalation ladder (:class:`Attempt`): the gaits the controller tries in
  turn, each with its predicted success, time to right, work and peak torque, its deadline and
  why the planner put it there.
- ``table``: every candidate the planner scored (for a person; the controller ignores it).

:func:`load_plan` checks every field as :data:`righting.plan_schema.PLAN` declares it (type,
shape, range, and the relations between fields: an attempt's amplitude within the robot's
joint range, its period within the servos' speed, …) and raises :class:`InvalidPlan` naming
the file and the field (``attempts[1].xi``), so a bad file stops the CLI with one line and
exit 2.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reduced.run.files import write_json
from reduced.schema import check, read_json
from righting.plan_schema import PLAN, InvalidPlan
from righting.plan_schema import PLAN_VERSION as PLAN_VERSION  # re-exported: a plan's version


@dataclass(frozen=True)
class PlanRobot:
    """The chain's kinematics and servo limits as the controller reads them.

    Attributes:
        joint_names: Joint names head to tail (n,).
        roles: ``vertical``/``lateral`` per joint (n,).
        joint_rotations: Joint placement rotations in the parent link (n, 3, 3).
        joint_translations: Joint placement translations in the parent link (n, 3) [m].
        joint_axes: Unit joint axes in the child link (n, 3).
        dorsal_axes: Each link's dorsal (up when upright) unit axis in its frame (K, 3).
        head_link: Index of the head link (the IMU's link; the kinematics' root), 0.
        tail_link: Index of the tail link, K − 1.
        joint_lower: Lower joint limits (n,) [rad].
        joint_upper: Upper joint limits (n,) [rad].
        velocity_limit: Servo no-load speeds (n,) [rad/s].
        effort_limit: Servo stall torques (n,) [N·m].
        phase_index: The gait's phase index i of each joint (n,) (reduced.gait).
        vertical_sign: The gait's vertical sign s (+1/−1).
        n_lateral: N, the number of lateral joints.
    """

    joint_names: tuple[str, ...]
    roles: tuple[str, ...]
    joint_rotations: np.ndarray
    joint_translations: np.ndarray
    joint_axes: np.ndarray
    dorsal_axes: np.ndarray
    head_link: int
    tail_link: int
    joint_lower: np.ndarray
    joint_upper: np.ndarray
    velocity_limit: np.ndarray
    effort_limit: np.ndarray
    phase_index: np.ndarray
    vertical_sign: int
    n_lateral: int

    @property
    def n_joints(self) -> int:
        """Number of actuated joints n."""
        return len(self.joint_names)


@dataclass(frozen=True)
class Detection:
    """Tip-over detection and settling (module :mod:`righting.controller`).

    Attributes:
        tipped_rad: Distance from upright |γ| [rad] beyond which the robot is tipped (on its
            side or inverted).
        upright_rad: |γ| [rad] within which the robot is upright again (below tipped_rad:
            the band between them is the hysteresis).
        inverted_rad: |γ| [rad] beyond which the robot is inverted: no roll direction is
            shorter, the attempt's planned direction is taken.
        dwell_s: Time the robot must stay tipped before the controller acts [s].
        confirm_s: Time it must stay upright while righting before the gait stops [s].
        settle_s: Time it must stay upright, slower than settle_rate, to be settled [s].
        settle_rate_rad_s: Head angular speed below which it is at rest [rad/s].
        filter_s: Time constant with which the accelerometer's gravity corrects the
            gyroscope-propagated up direction [s] (a complementary filter).
    """

    tipped_rad: float = math.pi / 3
    upright_rad: float = math.pi / 4
    inverted_rad: float = 5 * math.pi / 6
    dwell_s: float = 0.5
    confirm_s: float = 0.25
    settle_s: float = 0.5
    settle_rate_rad_s: float = 0.5
    filter_s: float = 0.3


@dataclass(frozen=True)
class Attempt:
    """One rung of the escalation ladder: a gait and when to give up on it.

    Attributes:
        strategy: ``one-shot`` (half a cycle of ξ = 0 from ψ = 0), ``sequential`` (ξ ≠ 0) or
            ``rolling`` (ξ = 0, whole cycles).
        A_lat: Lateral amplitude [rad].
        A_vert: Vertical amplitude [rad].
        xi: Spatial frequency ξ.
        period_s: Gait period T [s].
        start_phases_rad: Gait phases ψ0 [rad] the attempt may start at.
        phase_times_s: Per start phase, the predicted time to right from it [s] (None where
            not every predicted trial from it rights); the controller starts at the phase
            with the least blend time + this.
        roll_sign: Predicted sign of dγ/dt when the gait is played forward (+1/−1).
        direction: ``auto`` (roll the short way back to upright) or ``reverse`` (the other).
        deadline_s: Longest time the attempt runs after its blend [s].
        stall_s: Time without progress (|γ| not nearer upright by the plan's progress_rad)
            after which the attempt is given up [s].
        predicted: The predictions behind it (P_sr, time_to_right_s, work_J,
            peak_torque_Nm, A_star_rad; None where not defined).
        reason: Why the planner put it on the ladder.
    """

    strategy: str
    A_lat: float
    A_vert: float
    xi: float
    period_s: float
    start_phases_rad: tuple[float, ...]
    phase_times_s: tuple[float | None, ...]
    roll_sign: int
    direction: str
    deadline_s: float
    stall_s: float
    predicted: dict[str, float | None] = field(default_factory=dict)
    reason: str = ""


@dataclass(frozen=True)
class Plan:
    """A righting plan (module docstring).

    Attributes:
        version: :data:`PLAN_VERSION`.
        leg_cm: Leg length label of the robot [cm].
        urdf_sha256: SHA-256 of the robot description it was made for.
        robot: Kinematics and limits.
        neutral: Posture to return to when upright (n,) [rad].
        tick_s: Nominal controller period [s] (the servo rate), for the first tick.
        speed_fraction: Fraction of each servo's no-load speed the commands may ask for.
        neutral_speed_fraction: Fraction of that speed for the return to neutral.
        progress_rad: Improvement of |γ| [rad] that counts as progress.
        detection: Detection and settling thresholds.
        attempts: The escalation ladder, first attempt first.
        table: The candidates the planner scored (one record each).
    """

    version: int
    leg_cm: float
    urdf_sha256: str
    robot: PlanRobot
    neutral: np.ndarray
    tick_s: float
    speed_fraction: float
    neutral_speed_fraction: float
    progress_rad: float
    detection: Detection
    attempts: tuple[Attempt, ...]
    table: tuple[dict[str, Any], ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The plan as plain JSON data (arrays as lists)."""
        robot = {
            k: (v.tolist() if isinstance(v, np.ndarray) else v)
            for k, v in self.robot.__dict__.items()
        }
        return {
            "version": self.version,
            "leg_cm": self.leg_cm,
            "urdf_sha256": self.urdf_sha256,
            "robot": {k: list(v) if isinstance(v, tuple) else v for k, v in robot.items()},
            "neutral": self.neutral.tolist(),
            "tick_s": self.tick_s,
            "speed_fraction": self.speed_fraction,
            "neutral_speed_fraction": self.neutral_speed_fraction,
            "progress_rad": self.progress_rad,
            "detection": asdict(self.detection),
            "attempts": [asdict(a) for a in self.attempts],
            "table": list(self.table),
        }

    def save(self, path: str | Path) -> Path:
        """Write the plan as indented JSON to ``path``."""
        path = Path(path)
        write_json(path, self.to_json())
        return path


def _plan(values: dict[str, Any]) -> Plan:
    """The :class:`Plan` of values :data:`righting.plan_schema.PLAN` has checked."""
    nested = {
        "robot": PlanRobot(**values["robot"]),
        "detection": Detection(**values["detection"]),
        "attempts": tuple(Attempt(**a) for a in values["attempts"]),
    }
    return Plan(**(values | nested))


def plan_from_json(data: object) -> Plan:
    """A :class:`Plan` from parsed JSON, every field checked (:class:`InvalidPlan` if not)."""
    return _plan(check(PLAN, data, error=InvalidPlan))


def load_plan(path: str | Path) -> Plan:
    """Read and validate a ``plan.json`` (:class:`InvalidPlan` naming the file and the field
    if bad)."""
    return _plan(read_json(path, PLAN, InvalidPlan))
