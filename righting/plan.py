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

:func:`load_plan` checks every field (type, shape, range) and raises :class:`InvalidPlan`
naming the field (``attempts[1].xi``), so a bad file stops the CLI with one line and exit 2.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reduced.cli.runner import json_safe
from reduced.errors import InvalidValue

PLAN_VERSION = 1
STRATEGIES = ("one-shot", "sequential", "rolling")
DIRECTIONS = ("auto", "reverse")
ROTATION_TOL = 1e-6  # largest |RᵀR − I| entry of a joint placement rotation


class InvalidPlan(InvalidValue):
    """A plan file or plan field that cannot be used (the field is named, with its value)."""

    def __init__(self, name: str, value: object, reason: str) -> None:
        super().__init__(f"plan field {name}", value, reason)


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
        path.write_text(json.dumps(json_safe(self.to_json()), indent=2) + "\n")
        return path


# ---- reading and validating -------------------------------------------------------------------
def _get(data: dict, key: str, where: str) -> Any:
    name = f"{where}.{key}" if where else key
    if not isinstance(data, dict):
        raise InvalidPlan(where or "plan", type(data).__name__, "must be a JSON object")
    if key not in data:
        raise InvalidPlan(name, None, "is missing")
    return data[key]


def _check_number(value: object, name: str, lo: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidPlan(name, value, "must be a finite number")
    if lo is not None and (value < lo or (strict and value == lo)):
        raise InvalidPlan(name, value, f"must be {'>' if strict else '≥'} {lo:g}")
    return float(value)


def _number(
    data: dict, key: str, where: str, lo: float | None = None, strict: bool = False
) -> float:
    value = _get(data, key, where)
    return _check_number(value, f"{where}.{key}" if where else key, lo, strict)


def _integer(data: dict, key: str, where: str, choices: tuple[int, ...] | None = None) -> int:
    value = _get(data, key, where)
    name = f"{where}.{key}" if where else key
    if isinstance(value, bool) or not isinstance(value, int):
        raise InvalidPlan(name, value, "must be an integer")
    if choices is not None and value not in choices:
        raise InvalidPlan(name, value, f"must be one of {', '.join(map(str, choices))}")
    return int(value)


def _choice(data: dict, key: str, where: str, choices: tuple[str, ...]) -> str:
    value = _get(data, key, where)
    if value not in choices:
        raise InvalidPlan(f"{where}.{key}", value, f"must be one of {', '.join(choices)}")
    return str(value)


def _array(data: dict, key: str, where: str, shape: tuple[int, ...]) -> np.ndarray:
    value = _get(data, key, where)
    name = f"{where}.{key}" if where else key
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidPlan(name, value, "must be an array of numbers") from err
    if arr.shape != shape:
        raise InvalidPlan(name, list(arr.shape), f"must have shape {list(shape)}")
    if not np.isfinite(arr).all():
        raise InvalidPlan(name, "NaN/inf", "must hold finite numbers")
    return arr


def _strings(data: dict, key: str, where: str, n: int | None = None) -> tuple[str, ...]:
    value = _get(data, key, where)
    name = f"{where}.{key}"
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InvalidPlan(name, value, "must be a list of strings")
    if n is not None and len(value) != n:
        raise InvalidPlan(name, len(value), f"must have {n} entries")
    return tuple(value)


def _unit_rows(arr: np.ndarray, name: str) -> np.ndarray:
    norms = np.linalg.norm(arr, axis=-1)
    if np.any(np.abs(norms - 1.0) > ROTATION_TOL):
        raise InvalidPlan(name, arr.tolist(), "must hold unit vectors")
    return arr


def _robot(data: dict) -> PlanRobot:
    w = "robot"
    names = _strings(data, "joint_names", w)
    n = len(names)
    if n < 1:
        raise InvalidPlan("robot.joint_names", [], "must name at least one joint")
    roles = _strings(data, "roles", w, n)
    for role in roles:
        if role not in ("vertical", "lateral"):
            raise InvalidPlan("robot.roles", role, "must be vertical or lateral")
    rots = _array(data, "joint_rotations", w, (n, 3, 3))
    err = np.abs(np.einsum("nji,njk->nik", rots, rots) - np.eye(3)).max()
    if err > ROTATION_TOL or np.any(np.linalg.det(rots) < 0):
        raise InvalidPlan("robot.joint_rotations", float(err), "must be rotation matrices")
    lower = _array(data, "joint_lower", w, (n,))
    upper = _array(data, "joint_upper", w, (n,))
    if np.any(lower > upper):
        raise InvalidPlan("robot.joint_lower", lower.tolist(), "must be ≤ robot.joint_upper")
    velocity = _array(data, "velocity_limit", w, (n,))
    if np.any(velocity <= 0):
        raise InvalidPlan("robot.velocity_limit", velocity.tolist(), "must be > 0 rad/s")
    effort = _array(data, "effort_limit", w, (n,))
    if np.any(effort <= 0):
        raise InvalidPlan("robot.effort_limit", effort.tolist(), "must be > 0 N·m")
    head = _integer(data, "head_link", w, (0,))
    tail = _integer(data, "tail_link", w, (n,))
    n_lat = _integer(data, "n_lateral", w)
    if n_lat != sum(r == "lateral" for r in roles) or n_lat < 1:
        raise InvalidPlan("robot.n_lateral", n_lat, "must be the number of lateral roles (≥ 1)")
    return PlanRobot(
        joint_names=names,
        roles=roles,
        joint_rotations=rots,
        joint_translations=_array(data, "joint_translations", w, (n, 3)),
        joint_axes=_unit_rows(_array(data, "joint_axes", w, (n, 3)), "robot.joint_axes"),
        dorsal_axes=_unit_rows(_array(data, "dorsal_axes", w, (n + 1, 3)), "robot.dorsal_axes"),
        head_link=head,
        tail_link=tail,
        joint_lower=lower,
        joint_upper=upper,
        velocity_limit=velocity,
        effort_limit=effort,
        phase_index=_array(data, "phase_index", w, (n,)),
        vertical_sign=_integer(data, "vertical_sign", w, (1, -1)),
        n_lateral=n_lat,
    )


def _detection(data: dict) -> Detection:
    w = "detection"
    values = {
        name: _number(data, name, w, 0.0, strict=name.endswith("_rad"))
        for name in Detection.__dataclass_fields__
    }
    if not values["upright_rad"] < values["tipped_rad"] <= values["inverted_rad"] <= math.pi:
        raise InvalidPlan(
            "detection.tipped_rad",
            values["tipped_rad"],
            "needs upright_rad < tipped_rad ≤ inverted_rad ≤ π",
        )
    return Detection(**values)


def _attempt(data: dict, i: int, robot: PlanRobot) -> Attempt:
    w = f"attempts[{i}]"
    strategy = _choice(data, "strategy", w, STRATEGIES)
    xi = _number(data, "xi", w)
    if (strategy == "sequential") == (xi == 0.0):
        raise InvalidPlan(f"{w}.xi", xi, f"must be {'≠' if xi == 0 else '='} 0 for {strategy}")
    amps = {}
    for name, role in (("A_lat", "lateral"), ("A_vert", "vertical")):
        a = _number(data, name, w, 0.0)
        pick = np.array([r == role for r in robot.roles])
        reach = np.minimum(-robot.joint_lower[pick], robot.joint_upper[pick])
        if pick.any() and a > reach.min() + 1e-9:
            raise InvalidPlan(f"{w}.{name}", a, f"is beyond the joint range {reach.min():.3f} rad")
        amps[name] = a
    period = _number(data, "period_s", w, 0.0, strict=True)
    peak = max(amps.values()) * 2 * math.pi / period
    if peak > robot.velocity_limit.min() * (1 + 1e-9):
        raise InvalidPlan(f"{w}.period_s", period, "asks the servos for more than their speed")
    phases = _get(data, "start_phases_rad", w)
    times = _get(data, "phase_times_s", w)
    if not isinstance(phases, list) or not phases:
        raise InvalidPlan(f"{w}.start_phases_rad", phases, "must be a non-empty list")
    if not isinstance(times, list) or len(times) != len(phases):
        raise InvalidPlan(f"{w}.phase_times_s", times, "must have one entry per start phase")
    phases = tuple(_check_number(v, f"{w}.start_phases_rad[{j}]") for j, v in enumerate(phases))
    times = tuple(
        None if v is None else _check_number(v, f"{w}.phase_times_s[{j}]", 0.0)
        for j, v in enumerate(times)
    )
    predicted = _get(data, "predicted", w)
    if not isinstance(predicted, dict) or not all(
        v is None or (isinstance(v, int | float) and not isinstance(v, bool))
        for v in predicted.values()
    ):
        raise InvalidPlan(f"{w}.predicted", predicted, "must map names to numbers or null")
    reason = _get(data, "reason", w)
    if not isinstance(reason, str):
        raise InvalidPlan(f"{w}.reason", reason, "must be a string")
    return Attempt(
        strategy=strategy,
        A_lat=amps["A_lat"],
        A_vert=amps["A_vert"],
        xi=xi,
        period_s=period,
        start_phases_rad=phases,
        phase_times_s=times,
        roll_sign=_integer(data, "roll_sign", w, (1, -1)),
        direction=_choice(data, "direction", w, DIRECTIONS),
        deadline_s=_number(data, "deadline_s", w, 0.0, strict=True),
        stall_s=_number(data, "stall_s", w, 0.0, strict=True),
        predicted={k: None if v is None else float(v) for k, v in predicted.items()},
        reason=reason,
    )


def plan_from_json(data: object) -> Plan:
    """A :class:`Plan` from parsed JSON, every field checked (:class:`InvalidPlan` if not)."""
    if not isinstance(data, dict):
        raise InvalidPlan("plan", type(data).__name__, "must be a JSON object")
    version = _get(data, "version", "")
    if version != PLAN_VERSION:
        raise InvalidPlan("version", version, f"must be {PLAN_VERSION} (this toolkit's format)")
    robot = _robot(_get(data, "robot", ""))
    sha = _get(data, "urdf_sha256", "")
    if not isinstance(sha, str):
        raise InvalidPlan("urdf_sha256", sha, "must be a string")
    neutral = _array(data, "neutral", "", (robot.n_joints,))
    if np.any(neutral < robot.joint_lower - 1e-12) or np.any(neutral > robot.joint_upper + 1e-12):
        raise InvalidPlan("neutral", neutral.tolist(), "must be within the joint limits")
    fractions = {}
    for name in ("speed_fraction", "neutral_speed_fraction"):
        fractions[name] = _number(data, name, "", 0.0, strict=True)
        if fractions[name] > 1.0:
            raise InvalidPlan(name, fractions[name], "must be within (0, 1]")
    attempts = _get(data, "attempts", "")
    if not isinstance(attempts, list) or not attempts:
        raise InvalidPlan("attempts", attempts, "must be a non-empty list")
    table = data.get("table", [])
    if not isinstance(table, list) or not all(isinstance(r, dict) for r in table):
        raise InvalidPlan("table", type(table).__name__, "must be a list of objects")
    return Plan(
        version=PLAN_VERSION,
        leg_cm=_number(data, "leg_cm", "", 0.0),
        urdf_sha256=sha,
        robot=robot,
        neutral=neutral,
        tick_s=_number(data, "tick_s", "", 0.0, strict=True),
        **fractions,
        progress_rad=_number(data, "progress_rad", "", 0.0, strict=True),
        detection=_detection(_get(data, "detection", "")),
        attempts=tuple(_attempt(a, i, robot) for i, a in enumerate(attempts)),
        table=tuple(table),
    )


def load_plan(path: str | Path) -> Plan:
    """Read and validate a ``plan.json`` (:class:`InvalidPlan` naming the field if bad)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise InvalidPlan("file", str(path), f"cannot be read ({err.strerror or err})") from err
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InvalidPlan("file", str(path), f"is not JSON ({err.msg}, line {err.lineno})") from err
    return plan_from_json(data)
