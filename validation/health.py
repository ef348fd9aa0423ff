"""The health flag of a dynamic trial: did the physics stay believable?

A trial is *invalid* — excluded from P_sr, never a success nor a failure — when any sampled
state is not finite (NaN/inf), when the body runs away (a link frame faster than
:data:`RUNAWAY_SPEED` or spinning faster than :data:`RUNAWAY_SPIN`, far beyond anything a
1.4 N·m servo chain does), or when a body point sinks deeper than :data:`PENETRATION_DEPTH`
into the floor (the contact solver has lost it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RUNAWAY_SPEED = 3.0  # [m/s] base linear speed
RUNAWAY_SPIN = 60.0  # [rad/s] base angular speed
PENETRATION_DEPTH = 0.010  # [m] below the floor plane z = 0


@dataclass
class Health:
    """Verdict on one trial.

    Attributes:
        valid: Whether the trial counts towards P_sr.
        reason: ``ok`` or what went wrong, with the offending value.
        max_speed: Largest base linear speed seen [m/s].
        max_spin: Largest base angular speed seen [rad/s].
        max_penetration: Deepest body point below the floor [m] (0 if none).
    """

    valid: bool
    reason: str
    max_speed: float
    max_spin: float
    max_penetration: float


def assess(
    points_z: np.ndarray, speeds: np.ndarray, spins: np.ndarray, *states: np.ndarray
) -> Health:
    """Health of a trial from its samples.

    Args:
        points_z: Heights of the body's bounding points per sample [m], shape (S, P).
        speeds: Base linear speed per sample [m/s], shape (S,).
        spins: Base angular speed per sample [rad/s], shape (S,).
        *states: Any further sampled arrays that must be finite (joint angles, frames, ...).
    """
    arrays = (points_z, speeds, spins, *states)
    finite = all(np.isfinite(a).all() for a in arrays)
    if not finite:
        return Health(False, "non-finite state (NaN/inf)", float("nan"), float("nan"), float("nan"))
    max_speed = float(np.max(speeds, initial=0.0))
    max_spin = float(np.max(spins, initial=0.0))
    depth = float(max(0.0, -np.min(points_z, initial=0.0)))
    if max_speed > RUNAWAY_SPEED:
        reason = f"runaway: base speed {max_speed:.3g} m/s > {RUNAWAY_SPEED} m/s"
    elif max_spin > RUNAWAY_SPIN:
        reason = f"runaway: base spin {max_spin:.3g} rad/s > {RUNAWAY_SPIN} rad/s"
    elif depth > PENETRATION_DEPTH:
        reason = f"penetration {depth * 1000:.3g} mm > {PENETRATION_DEPTH * 1000:g} mm"
    else:
        return Health(True, "ok", max_speed, max_spin, depth)
    return Health(False, reason, max_speed, max_spin, depth)
