r"""The floor both sides stand on: gravity, its nominal friction and its tilt.

**Gravity.** :data:`GRAVITY` g is the one gravitational acceleration [m/s²], along world −z:
of every model, rollout and simulation, and of the controller's accelerometer check (this
module imports only ``math``, so the robot imports it too).

**Tilt.** A floor tilted by :math:`R = R_x(\theta_x) R_y(\theta_y)` (θx = ``floor_roll`` about
world +x, the body's axis at the start, head → tail; θy = ``floor_pitch`` about world +y)
under gravity −g ẑ sees gravity along :math:`-R^\top \hat z` in its own frame (z its normal):
a positive ``floor_roll`` puts the body's −y side downhill, a positive ``floor_pitch`` its tail
(+x). The dynamic side tilts PyBullet's gravity by it (:func:`validation.sim.gravity`), the
quasi-static rollout tips its rest states towards it (:mod:`landscape.descent`).

**Friction.** :data:`FLOOR_FRICTION` is the floor's nominal sliding friction coefficient μ
(the dynamic side's default, :attr:`validation.sim.SimConfig.friction`). A rigid body resting
on a plane tilted by θ needs tan θ ≤ μ at its contacts, whatever its shape: the contact force
balances gravity, so its tangential to normal ratio is tan θ.
"""

from __future__ import annotations

import math

GRAVITY = 9.81  # [m/s²] along world −z
FLOOR_FRICTION = 0.4  # nominal floor μ (acrylic/ABS brackets on a hard floor)


def gravity_direction(floor_roll: float, floor_pitch: float) -> tuple[float, float, float]:
    """Unit gravity direction (pointing down the slope and into the floor) in the frame of a
    floor tilted by ``floor_roll`` and ``floor_pitch`` [rad] (see the module docstring)."""
    sx, cx = math.sin(floor_roll), math.cos(floor_roll)
    sy, cy = math.sin(floor_pitch), math.cos(floor_pitch)
    return (sy * cx, -sx, -cy * cx)  # −Rᵀ ẑ


def slides(floor_roll: float, floor_pitch: float, friction: float) -> bool:
    """Whether a body at rest on the tilted floor slides: tan θ > μ, θ the floor's tilt from
    level (cos θ = cos θx cos θy)."""
    down = gravity_direction(floor_roll, floor_pitch)
    return math.hypot(down[0], down[1]) > friction * -down[2]
