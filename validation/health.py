"""The health flag of a dynamic trial: did the physics stay believable, did the joints follow?

A trial is *invalid* — excluded from P_sr, never a success nor a failure — when any sampled
state is not finite (NaN/inf), when the body runs away (a link frame faster than
:data:`RUNAWAY_SPEED` or spinning faster than :data:`RUNAWAY_SPIN`, far beyond anything a
1.4 N·m servo chain does), when a body point sinks deeper than :data:`PENETRATION_DEPTH`
into the floor (the contact solver has lost it), or when the joints do not follow the gait
(the tracking error exceeds :data:`TRACKING_ERROR_MAX`): the quasi-static prediction is made
for the commanded shape, so a trial run in another shape measures nothing about it.

Each verdict has a *state* — the first word of its reason, one of :data:`STATES` — by which
invalid trials are counted.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

RUNAWAY_SPEED = 3.0  # [m/s] base linear speed
RUNAWAY_SPIN = 60.0  # [rad/s] base angular speed
PENETRATION_DEPTH = 0.010  # [m] below the floor plane z = 0
# Largest |commanded − measured| joint angle over a trial's samples and joints. Over the full
# sweep (1920 trials, legs 0 and 11 cm; `python benchmarks/tracking.py DIR` prints the
# distribution) honest trials stay at or below 0.28 rad (p99 0.054 rad limbless, 0.22 rad
# legged) and the 6 jammed ones (11 cm legs, A = π/2) are above 2.2 rad: the bound sits in that
# gap, 3.6× the worst honest trial.
TRACKING_ERROR_MAX = 1.0  # [rad]
STATES = ("ok", "non-finite", "runaway", "penetration", "tracking")


@dataclass
class Health:
    """Verdict on one trial.

    Attributes:
        valid: Whether the trial counts towards P_sr.
        reason: ``ok`` or what went wrong, with the offending value; its first word is the
            :attr:`state`.
        max_speed: Largest base linear speed seen [m/s].
        max_spin: Largest base angular speed seen [rad/s].
        max_penetration: Deepest body point below the floor [m] (0 if none).
        tracking_error: Largest |commanded − measured| joint angle [rad] (0 if not given).
    """

    valid: bool
    reason: str
    max_speed: float
    max_spin: float
    max_penetration: float
    tracking_error: float = 0.0

    @property
    def state(self) -> str:
        """``ok`` or the kind of failure, one of :data:`STATES`."""
        return state_of(self.reason)


def bounds() -> dict[str, float]:
    """The health bounds, for a sweep's metadata (a sweep resumes only under the same ones)."""
    return {
        "RUNAWAY_SPEED": RUNAWAY_SPEED,
        "RUNAWAY_SPIN": RUNAWAY_SPIN,
        "PENETRATION_DEPTH": PENETRATION_DEPTH,
        "TRACKING_ERROR_MAX": TRACKING_ERROR_MAX,
    }


def state_of(reason: str) -> str:
    """The health state of a stored reason: its first word (``failed-to-run`` stays itself)."""
    return reason.split(":")[0].split(" ")[0]


def invalid_by_state(reasons: Iterable[str]) -> dict[str, int]:
    """How many of these health reasons are invalid, per state (sorted; ``ok`` left out)."""
    counts = Counter(state_of(r) for r in reasons)
    counts.pop("ok", None)
    return dict(sorted(counts.items()))


def tracking_error(q: np.ndarray, q_cmd: np.ndarray) -> float:
    r"""Largest tracking error :math:`\max_t \max_j |q_{\text{cmd},j}(t) - q_j(t)|` [rad].

    The maximum, not a median or mean over time: a joint that jams for part of the run must
    show, however short the jam.

    Args:
        q: Measured joint angles [rad], shape (S, n).
        q_cmd: Commanded joint angles [rad], shape (S, n).
    """
    return float(np.max(np.abs(np.asarray(q) - np.asarray(q_cmd)), initial=0.0))


def assess(
    points_z: np.ndarray,
    speeds: np.ndarray,
    spins: np.ndarray,
    *states: np.ndarray,
    tracking: float = 0.0,
) -> Health:
    """Health of a trial from its samples.

    Args:
        points_z: Heights of the body's bounding points per sample [m], shape (S, P).
        speeds: Base linear speed per sample [m/s], shape (S,).
        spins: Base angular speed per sample [rad/s], shape (S,).
        *states: Any further sampled arrays that must be finite (joint angles, frames, ...).
        tracking: The trial's :func:`tracking_error` [rad].
    """
    arrays = (points_z, speeds, spins, *states, np.asarray(tracking))
    finite = all(np.isfinite(a).all() for a in arrays)
    if not finite:
        nan = float("nan")
        return Health(False, "non-finite state (NaN/inf)", nan, nan, nan, nan)
    max_speed = float(np.max(speeds, initial=0.0))
    max_spin = float(np.max(spins, initial=0.0))
    depth = float(max(0.0, -np.min(points_z, initial=0.0)))
    if max_speed > RUNAWAY_SPEED:
        reason = f"runaway: base speed {max_speed:.3g} m/s > {RUNAWAY_SPEED} m/s"
    elif max_spin > RUNAWAY_SPIN:
        reason = f"runaway: base spin {max_spin:.3g} rad/s > {RUNAWAY_SPIN} rad/s"
    elif depth > PENETRATION_DEPTH:
        reason = f"penetration {depth * 1000:.3g} mm > {PENETRATION_DEPTH * 1000:g} mm"
    elif tracking > TRACKING_ERROR_MAX:
        reason = f"tracking: joint error {tracking:.3g} rad > {TRACKING_ERROR_MAX:g} rad"
    else:
        return Health(True, "ok", max_speed, max_spin, depth, float(tracking))
    return Health(False, reason, max_speed, max_spin, depth, float(tracking))
