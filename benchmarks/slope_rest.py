"""The quasi-static descent on a tilted floor against PyBullet holding static shapes.

For the 0 and 11 cm reference robots, 36 shapes (three amplitudes × two ξ × six phases of the
two-wave gait) are put down near inverted (a seeded roll offset within ±0.5 rad) on a floor
tilted by θ about the body axis, descended to rest by :func:`landscape.descent.descend`, and
held still by the servos in PyBullet for 3 s on the same tilted floor (gravity tilted, μ = 1 so
that nothing slides; :func:`validation.held_shapes.hold` with the rest state's downhill
direction). Printed per robot and θ:

- **slope rests held**: shapes whose floor normal stayed within 2° of the predicted one;
- **level rests held**: the same shapes put down at their *level-floor* rest state instead;
- **tip agreement**: whether the tilted descent started from the level rest state moves it
  (by more than 0.5°) against whether PyBullet moves it (by more than 2°), shape by shape.

Run: ``python benchmarks/slope_rest.py [--slopes 10,20,30]`` (about a minute; the machine may
be shared).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from landscape.descent import descend
from reduced.gait import Gait
from reduced.model.loading import load_robot
from reduced.model.roll import roll_frame, up_direction
from validation.held_shapes import hold
from validation.sim import SimConfig, Simulator

AMPLITUDES = (math.pi / 8, math.pi / 4, math.pi / 3)  # [rad]
XIS = (0.0, 0.3)
PHASES = np.arange(6) * math.pi / 3  # [rad]
HELD_S = 3.0  # [s]
MOVED_DEG = 2.0  # [deg] PyBullet moved the body off the state
TIPPED_DEG = 0.5  # [deg] the tilted descent moved the level rest state
FRICTION = 1.0
ROLL_SPREAD = 0.5  # [rad] start rolled within ±this of inverted


def angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle [deg] between unit vectors."""
    return math.degrees(math.acos(float(np.clip(a @ b, -1.0, 1.0))))


def run(leg_m: float, theta: float) -> str:
    """One robot on one slope θ [rad]: the summary line."""
    model = load_robot(leg_m=leg_m)
    gaits = [Gait.two_wave(a, xi) for a in AMPLITUDES for xi in XIS]
    Q = np.concatenate([g.angles_at_phase(PHASES, model.roles) for g in gaits])
    R, p = model.link_placements_batch(Q)
    pts = model.points_of_placements(R, p, origin=model.com_of_placements(R, p))
    frame = roll_frame(R, p[:, 0], p[:, -1])
    rng = np.random.default_rng(1)
    up0 = up_direction(math.pi + rng.uniform(-ROLL_SPREAD, ROLL_SPREAD, len(Q)), 0.0, frame)
    side = np.cross(up0, frame[0])
    tau = side / np.linalg.norm(side, axis=1, keepdims=True) * math.tan(theta)
    tau = np.ascontiguousarray(tau)
    d, _, settled = descend(pts, -up0, tau)
    level, _, _ = descend(pts, -up0)
    across = tau - np.sum(tau * level, axis=1, keepdims=True) * level
    across *= math.tan(theta) / np.linalg.norm(across, axis=1, keepdims=True)
    downhill = across.copy()
    on_slope, _, _ = descend(pts, level, np.ascontiguousarray(across))
    tips = np.array([angle(a, b) > TIPPED_DEG for a, b in zip(on_slope, level, strict=True)])
    held, held_level, pb_tips = 0, 0, []
    with Simulator(model, SimConfig(floor_roll=theta, friction=FRICTION)) as sim:
        for k, q in enumerate(Q):
            if settled[k]:
                held += angle(hold(sim, q, -d[k], HELD_S, downhill=tau[k]).up, -d[k]) <= MOVED_DEG
            moved = angle(hold(sim, q, -level[k], HELD_S, downhill=downhill[k]).up, -level[k])
            held_level += moved <= MOVED_DEG
            pb_tips.append(moved > MOVED_DEG)
    agree = int(np.sum(tips == np.array(pb_tips)))
    n = len(Q)
    return (
        f"leg {100 * leg_m:g} cm, {math.degrees(theta):g}°: {settled.sum()}/{n} settle; slope "
        f"rests held {held}/{settled.sum()}; level rests held {held_level}/{n}; tip agreement "
        f"{agree}/{n} ({tips.sum()} predicted tips, {sum(pb_tips)} in PyBullet)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slopes", default="10,20,30", help="floor tilts [deg]")
    args = parser.parse_args()
    start = time.perf_counter()
    for deg in (float(v) for v in args.slopes.split(",")):
        for leg in (0.0, 0.11):
            print(run(leg, math.radians(deg)), flush=True)
    print(f"{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
