"""What a gait may ask of the robot: amplitudes within the joint limits, speed within the servo's.

Both checks read the robot's own limits (its morphology or URDF, through
:class:`reduced.model.robot.RobotModel`), so a user robot with other servos gets its own bounds.
An amplitude beyond a joint's range, or a wave faster than the servo's no-load speed, is bad
input: it raises :class:`reduced.errors.InvalidValue` before anything is computed, never a
number computed from an angle the robot cannot reach.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.model.robot import RobotModel

ROLES = ("vertical", "lateral")


def joint_range(model: RobotModel, role: str | None = None) -> float:
    """The largest |angle| every joint (of ``role``, or all) can reach [rad]."""
    pick = [r == role or role is None for r in model.roles]
    lower = np.asarray(model.joint_lower, dtype=float)[pick]
    upper = np.asarray(model.joint_upper, dtype=float)[pick]
    if len(lower) == 0:
        raise InvalidValue("role", role, "the robot has no joint of this role")
    return float(np.minimum(-lower, upper).min())


def _limit_text(model: RobotModel, role: str | None) -> str:
    limit = joint_range(model, role)
    who = "every joint" if role is None else f"the {role} joints"
    return f"the joint limit of {who} is ±{limit:.3f} rad ({math.degrees(limit):.1f}°)"


def check_amplitudes(
    model: RobotModel, amplitudes: Iterable[float], name: str = "amplitude", role: str | None = None
) -> None:
    """Raise :class:`InvalidValue` for an |amplitude| [rad] beyond the joints' range.

    Args:
        model: The robot whose joint limits apply.
        amplitudes: Wave amplitudes [rad].
        name: The option or field named in the message (e.g. ``--amplitude``).
        role: The joints the amplitude drives (``vertical``/``lateral``), or None for all.
    """
    limit = joint_range(model, role)
    for a in amplitudes:
        a = float(a)
        if not math.isfinite(a):
            raise InvalidValue(name, a, "must be finite")
        if abs(a) > limit + 1e-12:
            hint = ""
            if abs(a) > 2 * math.pi:
                hint = f"; did you mean {a:g}deg?"
            raise InvalidValue(
                name, f"{a:g} rad", f"is beyond the robot's range: {_limit_text(model, role)}{hint}"
            )


SPEED_RTOL = 1e-12  # a peak speed this close above the no-load speed is still within it


def no_load_speed(model: RobotModel) -> float:
    """The slowest servo's no-load speed [rad/s]: the speed every joint can reach."""
    return float(np.min(model.velocity_limit))


def overspeed(model: RobotModel, peak_speed: float) -> bool:
    """Whether a peak commanded speed [rad/s] exceeds the slowest servo's no-load speed (the
    one comparison every command makes)."""
    return peak_speed > no_load_speed(model) * (1 + SPEED_RTOL)


def check_speed(model: RobotModel, peak_speed: float, period: float) -> None:
    """Raise :class:`InvalidValue` when a gait's peak commanded joint speed [rad/s] exceeds
    the slowest servo's no-load speed (:func:`overspeed`; the period T [s] is named in the
    message)."""
    if overspeed(model, peak_speed):
        limit = no_load_speed(model)
        need = period * peak_speed / limit
        raise InvalidValue(
            "period",
            f"{period:g} s",
            f"asks the servos for a peak speed A·ω = {peak_speed:.3f} rad/s, above their "
            f"no-load speed {limit:.3f} rad/s ({limit * 30 / math.pi:.0f} rpm): use a period "
            f"≥ {need:.3g} s, or --allow-overspeed to run it anyway",
        )


def check_gait(model: RobotModel, gait: object, allow_overspeed: bool = False) -> None:
    """Check a two-wave gait's amplitudes (per role) and, unless allowed, its speed.

    ``gait`` needs ``A_lat``, ``A_vert`` [rad], ``peak_speed()`` [rad/s] and ``period`` [s]
    (any gait's speed alone: :func:`check_speed` with its ``peak_speed()``).
    """
    check_amplitudes(model, [gait.A_lat], "A_lat", "lateral")
    check_amplitudes(model, [gait.A_vert], "A_vert", "vertical")
    if not allow_overspeed:
        check_speed(model, gait.peak_speed(), gait.period)


REACH_SAMPLES = 720  # phases over one cycle at which any gait's joint angles are checked


def check_reach(model: RobotModel, gait: object, name: str = "gait") -> None:
    """Raise :class:`InvalidValue` when any gait (anything with ``angles_at_phase``) drives a
    joint beyond its limits at some phase of its cycle (sampled at REACH_SAMPLES phases).

    A two-wave :class:`~reduced.gait.Gait` never drives a joint of a role beyond that role's
    amplitude (|A sin| ≤ |A|), so one within :func:`joint_range` of both roles is within
    reach without sampling (a diagram checks hundreds of gaits); any other is sampled."""
    if isinstance(gait, Gait) and all(
        role not in model.roles or abs(a) <= joint_range(model, role) + 1e-12
        for role, a in (("lateral", gait.A_lat), ("vertical", gait.A_vert))
    ):
        return
    phase = np.linspace(0.0, 2.0 * math.pi, REACH_SAMPLES, endpoint=False)
    q = np.asarray(gait.angles_at_phase(phase, model.roles), dtype=float)
    lower = np.asarray(model.joint_lower, dtype=float) - 1e-12
    upper = np.asarray(model.joint_upper, dtype=float) + 1e-12
    bad = (q < lower) | (q > upper) | ~np.isfinite(q)
    if bad.any():
        j = int(np.nonzero(bad.any(axis=0))[0][0])
        peak = float(np.abs(q[:, j]).max())
        hint = f"; did you mean {peak:g}deg?" if peak > 2 * math.pi else ""
        raise InvalidValue(
            name,
            f"{peak:g} rad at {model.joint_names[j]}",
            f"is beyond that joint's range [{model.joint_lower[j]:.3f}, "
            f"{model.joint_upper[j]:.3f}] rad{hint}",
        )
