r"""Seeded tip-overs for the closed-loop righting evaluation, produced physically in PyBullet.

Trial ``k`` of seed ``s`` draws, from ``numpy.random.default_rng(SeedSequence([s, k]))``, one
of three :data:`KINDS` with equal probability and its parameters (uniform unless said):

- ``drop``: the straight body in a uniformly random orientation, its lowest point
  :data:`DROP_HEIGHT_M` (10–30 cm) above the floor, released at rest;
- ``step``: the straight body upright on a box of height :data:`STEP_HEIGHT_M` (5–10 cm), its
  CoM :data:`STEP_INSET_M` inside the box's long edge, pushed off it across the body axis at
  :data:`PUSH_SPEED_M_S` with a roll rate of :data:`PUSH_ROLL_RAD_S` (either sign);
- ``slope``: the straight body put down inverted (γ = π) or on either side (γ = ±π/2), plus a
  roll of ±:data:`SLOPE_ROLL_RAD`, on a floor tilted in a random direction (gravity tilted,
  validation.sim) by up to :data:`MAX_SLOPE_RAD` (20°), and left there. The tilt is drawn
  uniformly up to the smaller of 20° and the trial floor's sliding angle arctan μ less
  :data:`SLIDE_MARGIN_RAD` (:func:`reduced.model.floor.slides`: at μ = 0.4 × 0.7, the slipperiest
  trial floor, a straight body slides beyond 15.6°), because on the unbounded plane a sliding
  body would slide for ever — a runaway, not a tip-over to right;

and for every kind: floor friction × (1 ± :data:`FRICTION_SPREAD`) (±30 %), a constant IMU
bias per axis (accelerometer ±:data:`ACC_BIAS`, gyroscope ±:data:`GYRO_BIAS`), the seed of the
IMU's white noise, and the open-loop baseline's random starting phase in [0, 2π). The body
then falls and comes to rest with its joints held straight; that resting state is the trial's
start for both the controller and the baseline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KINDS = ("drop", "step", "slope")
DROP_HEIGHT_M = (0.10, 0.30)  # [m]
STEP_HEIGHT_M = (0.05, 0.10)  # [m]
STEP_INSET_M = 0.02  # [m] CoM inside the step's edge at the start
PUSH_SPEED_M_S = (0.3, 0.8)  # [m/s]
PUSH_ROLL_RAD_S = (4.0, 12.0)  # [rad/s]
SLOPE_ROLL_RAD = 0.3  # [rad]
MAX_SLOPE_RAD = math.radians(20.0)  # [rad]
SLIDE_MARGIN_RAD = math.radians(2.0)  # [rad] below the sliding angle
FRICTION_SPREAD = 0.3  # relative
ACC_BIAS = 0.3  # [m/s²] per axis
GYRO_BIAS = 0.05  # [rad/s] per axis


@dataclass(frozen=True)
class TipOver:
    """One seeded tip-over (module docstring).

    Attributes:
        kind: One of :data:`KINDS`.
        seed: The trial's seed (also the IMU noise's).
        friction_scale: Multiplier of the floor friction coefficient.
        floor_roll: Floor tilt about world +x [rad] (``slope``; 0 otherwise).
        floor_pitch: Floor tilt about world +y [rad].
        quaternion: Start orientation (x, y, z, w) of a ``drop``.
        height: Drop height of the lowest point or step height [m].
        push_speed: Push-off speed across the body [m/s] (``step``).
        push_roll: Roll rate of the push [rad/s] (``step``).
        gamma0: Start roll of a ``slope`` trial [rad].
        acc_bias: Accelerometer bias (3,) [m/s²].
        gyro_bias: Gyroscope bias (3,) [rad/s].
        baseline_phase: The open-loop baseline's starting gait phase [rad].
    """

    kind: str
    seed: int
    friction_scale: float
    floor_roll: float
    floor_pitch: float
    quaternion: tuple[float, float, float, float]
    height: float
    push_speed: float
    push_roll: float
    gamma0: float
    acc_bias: tuple[float, float, float]
    gyro_bias: tuple[float, float, float]
    baseline_phase: float


def tip_over(seed: int, trial: int, friction: float) -> TipOver:
    """The tip-over of trial ``trial`` of base seed ``seed`` on a floor of nominal sliding
    friction ``friction`` (validation.sim.SimConfig.friction; module docstring)."""
    sequence = np.random.SeedSequence([int(seed) & 0xFFFFFFFF, int(trial)])
    rng = np.random.default_rng(sequence)
    kind = KINDS[int(rng.integers(len(KINDS)))]
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    slope, azimuth = rng.uniform(0.0, 1.0), rng.uniform(0.0, 2.0 * math.pi)
    height_range = DROP_HEIGHT_M if kind == "drop" else STEP_HEIGHT_M
    scale = float(rng.uniform(1.0 - FRICTION_SPREAD, 1.0 + FRICTION_SPREAD))
    sliding = math.atan(friction * scale) - SLIDE_MARGIN_RAD
    slope *= max(0.0, min(MAX_SLOPE_RAD, sliding))
    values = {
        "friction_scale": scale,
        "height": float(rng.uniform(*height_range)),
        "push_speed": float(rng.uniform(*PUSH_SPEED_M_S)),
        "push_roll": float(rng.choice([-1.0, 1.0]) * rng.uniform(*PUSH_ROLL_RAD_S)),
        "gamma0": float(
            rng.choice([math.pi, math.pi / 2, -math.pi / 2])
            + rng.uniform(-SLOPE_ROLL_RAD, SLOPE_ROLL_RAD)
        ),
        "acc_bias": tuple(float(v) for v in rng.uniform(-ACC_BIAS, ACC_BIAS, 3)),
        "gyro_bias": tuple(float(v) for v in rng.uniform(-GYRO_BIAS, GYRO_BIAS, 3)),
        "baseline_phase": float(rng.uniform(0.0, 2.0 * math.pi)),
    }
    tilt = kind == "slope"
    return TipOver(
        kind=kind,
        seed=int(sequence.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)),
        floor_roll=float(slope * math.cos(azimuth)) if tilt else 0.0,
        floor_pitch=float(slope * math.sin(azimuth)) if tilt else 0.0,
        quaternion=tuple(float(v) for v in q),
        **values,
    )
