r"""plan.json declared: the tables :func:`righting.plan.load_plan` checks a plan file against.

Each table names the fields of one dataclass of :mod:`righting.plan` with what each may hold
(:mod:`reduced.schema`: type, unit, range, array shape with ``n`` joints and ``n + 1`` links)
and the relations between them, as :class:`~reduced.schema.Rule`\ s: the joint placements
are rotations, the tail is link n, lower ≤ upper limits, N = the number of lateral roles;
upright < tipped ≤ inverted ≤ π; per attempt, ξ ≠ 0 exactly for the sequential strategy, the
amplitudes within the joint range of the file's robot, the peak speed within its servos',
one predicted time per start phase; the neutral posture within the joint limits. A refusal
is one :class:`InvalidPlan` naming the file and the field (``attempts[1].A_lat``).

Like the controller, this imports NumPy and the toolkit's light modules only (no Pinocchio).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from reduced.errors import InvalidField
from reduced.gait import CONVENTIONS
from reduced.model.morphology import ROLES
from reduced.schema import (
    Array,
    Choice,
    Custom,
    Instance,
    Integer,
    ListOf,
    MapOf,
    Maybe,
    Number,
    Opt,
    Rule,
    Table,
    Text,
)

PLAN_VERSION = 1
STRATEGIES = ("one-shot", "sequential", "rolling")
DIRECTIONS = ("auto", "reverse")
ROTATION_TOL = 1e-6  # largest |RᵀR − I| entry of a joint placement rotation


class InvalidPlan(InvalidField):
    """A plan file or plan field that cannot be used (the field is named, with its value);
    ``name`` is ``plan field <field>``."""

    def __init__(self, field: str, value: object, reason: str, *, source: str | None = None):
        super().__init__(field, value, reason, source=source)
        self.name = f"plan field {field}"


def _version(value: object) -> int:
    if isinstance(value, bool) or value != PLAN_VERSION:
        raise ValueError(value)
    return PLAN_VERSION


def _rotation_error(rotations: np.ndarray) -> float:
    """Largest |RᵀR − I| entry of the (n, 3, 3) rotations; inf when one is a reflection."""
    if np.any(np.linalg.det(rotations) < 0):
        return math.inf
    return float(np.abs(np.einsum("nji,njk->nik", rotations, rotations) - np.eye(3)).max())


def _within_reach(name: str, role: str) -> Rule:
    """An attempt's amplitude ``name`` must be within the range of the robot's ``role`` joints."""

    def holds(v: dict[str, Any], root: dict[str, Any]) -> bool:
        robot = root["robot"]
        pick = np.array([r == role for r in robot["roles"]])
        reach = np.minimum(-robot["joint_lower"][pick], robot["joint_upper"][pick])
        return not pick.any() or v[name] <= reach.min() + 1e-9

    return Rule(name, holds, f"is beyond the range of the {role} joints")


def _within_speed(v: dict[str, Any], root: dict[str, Any]) -> bool:
    peak = max(v["A_lat"], v["A_vert"]) * 2 * math.pi / v["period_s"]  # [rad/s]
    return peak <= root["robot"]["velocity_limit"].min() * (1 + 1e-9)


def _neutral_within_limits(v: dict[str, Any], _: object) -> bool:
    lower, upper = v["robot"]["joint_lower"], v["robot"]["joint_upper"]
    return bool(np.all(v["neutral"] >= lower - 1e-12) and np.all(v["neutral"] <= upper + 1e-12))


ROBOT = Table(
    {
        "joint_names": ListOf(Text(), min_len=1, dim="n"),
        "roles": ListOf(Choice(ROLES), dim="n"),
        "joint_rotations": Array(("n", 3, 3)),
        "joint_translations": Array(("n", 3), unit="m"),
        "joint_axes": Array(("n", 3), unit_rows=ROTATION_TOL),
        "dorsal_axes": Array(("n+1", 3), unit_rows=ROTATION_TOL),
        "head_link": Integer(choices=(0,)),
        "tail_link": Integer(ge=1),
        "joint_lower": Array(("n",), unit="rad"),
        "joint_upper": Array(("n",), unit="rad"),
        "velocity_limit": Array(("n",), gt=0, unit="rad/s"),
        "effort_limit": Array(("n",), gt=0, unit="N·m"),
        "phase_index": Array(("n",)),
        "vertical_sign": CONVENTIONS["vertical_sign"],
        "n_lateral": Integer(ge=1),
    },
    rules=(
        Rule(
            "joint_rotations",
            lambda v, _: _rotation_error(v["joint_rotations"]) <= ROTATION_TOL,
            f"must be rotation matrices (|RᵀR − I| ≤ {ROTATION_TOL:g}, det R > 0)",
            lambda v: _rotation_error(v["joint_rotations"]),
        ),
        Rule(
            "tail_link",
            lambda v, _: v["tail_link"] == len(v["joint_names"]),
            "must be the last link, n (one per joint after the head)",
        ),
        Rule(
            "joint_lower",
            lambda v, _: bool(np.all(v["joint_lower"] <= v["joint_upper"])),
            "must be ≤ robot.joint_upper",
            lambda v: v["joint_lower"].tolist(),
        ),
        Rule(
            "n_lateral",
            lambda v, _: v["n_lateral"] == v["roles"].count("lateral"),
            "must be the number of lateral roles",
        ),
    ),
)  # PlanRobot's fields: n joints, n + 1 links

DETECTION = Table(
    {
        "tipped_rad": Number(gt=0, unit="rad"),
        "upright_rad": Number(gt=0, unit="rad"),
        "inverted_rad": Number(gt=0, unit="rad"),
        "dwell_s": Number(ge=0, unit="s"),
        "confirm_s": Number(ge=0, unit="s"),
        "settle_s": Number(ge=0, unit="s"),
        "settle_rate_rad_s": Number(ge=0, unit="rad/s"),
        "filter_s": Number(ge=0, unit="s"),
    },
    rules=(
        Rule(
            "tipped_rad",
            lambda v, _: v["upright_rad"] < v["tipped_rad"] <= v["inverted_rad"] <= math.pi,
            "needs upright_rad < tipped_rad ≤ inverted_rad ≤ π",
        ),
    ),
)  # Detection's fields

ATTEMPT = Table(
    {
        "strategy": Choice(STRATEGIES),
        "A_lat": Number(ge=0, unit="rad"),
        "A_vert": Number(ge=0, unit="rad"),
        "xi": Number(),
        "period_s": Number(gt=0, unit="s"),
        "start_phases_rad": ListOf(Number(unit="rad"), min_len=1),
        "phase_times_s": ListOf(Maybe(Number(ge=0, unit="s"))),
        "roll_sign": Integer(choices=(1, -1)),
        "direction": Choice(DIRECTIONS),
        "deadline_s": Number(gt=0, unit="s"),
        "stall_s": Number(gt=0, unit="s"),
        "predicted": MapOf(Maybe(Number())),
        "reason": Text(),
    },
    rules=(
        Rule(
            "xi",
            lambda v, _: (v["strategy"] == "sequential") == (v["xi"] != 0.0),
            "must be ≠ 0 for sequential, 0 for one-shot and rolling",
        ),
        _within_reach("A_lat", "lateral"),
        _within_reach("A_vert", "vertical"),
        Rule("period_s", _within_speed, "asks the servos for more than their no-load speed"),
        Rule(
            "phase_times_s",
            lambda v, _: len(v["phase_times_s"]) == len(v["start_phases_rad"]),
            "must have one entry per start phase",
        ),
    ),
)  # Attempt's fields; the robot's joints (the file's robot, checked before) bound them

PLAN = Table(
    {
        "version": Custom(_version, f"must be {PLAN_VERSION} (this toolkit's format)"),
        "leg_cm": Number(ge=0, unit="cm"),
        "urdf_sha256": Text(),
        "robot": ROBOT,
        "neutral": Array(("n",), unit="rad"),
        "tick_s": Number(gt=0, unit="s"),
        "speed_fraction": Number(gt=0, le=1),
        "neutral_speed_fraction": Number(gt=0, le=1),
        "progress_rad": Number(gt=0, unit="rad"),
        "detection": DETECTION,
        "attempts": ListOf(ATTEMPT, min_len=1),
        "table": Opt(ListOf(Instance(dict)), ()),
    },
    rules=(
        Rule(
            "neutral",
            _neutral_within_limits,
            "must be within the joint limits",
            lambda v: v["neutral"].tolist(),
        ),
    ),
)  # plan.json: Plan's fields
