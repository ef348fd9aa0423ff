"""PyBullet against the quasi-static descent on a tilted floor: static shapes stay at their
predicted rest states on a slope, and a level floor's rest state tips on the slope where the
tilted descent says it does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.descent import descend
from reduced.gait import Gait
from reduced.model.roll import roll_frame, up_direction
from validation.held_shapes import hold
from validation.sim import SimConfig, Simulator

SLOPE = math.radians(20.0)  # [rad] floor tilted about the body axis at the start
HELD_S = 2.0  # [s] of holding each shape still
MOVED_DEG = 2.0  # [deg] a body whose floor normal turned more than this did not rest there
FRICTION = 1.0  # high enough that no shape slides at 20° (tan 20° = 0.36)
TIPPED_DEG = 0.5  # [deg] a predicted rest state this far from where it started: it tipped


def shapes_and_rests(model, theta: float):
    """Shapes of three two-wave gaits at four phases, their rest states on a floor tilted by
    θ [rad] (downhill across the body, each start rolled at random near inverted) and on the
    level floor from the same start: (Q, d, τ, d_level)."""
    gaits = [Gait.two_wave(a, xi) for a, xi in ((math.pi / 8, 0.0), (math.pi / 4, 0.3),
                                                (math.pi / 3, 0.0))]  # fmt: skip
    Q = np.concatenate([g.angles_at_phase(np.arange(4) * math.pi / 2, model.roles) for g in gaits])
    R, p = model.link_placements_batch(Q)
    pts = model.points_of_placements(R, p, origin=model.com_of_placements(R, p))
    frame = roll_frame(R, p[:, 0], p[:, -1])
    rng = np.random.default_rng(1)
    up0 = up_direction(math.pi + rng.uniform(-0.5, 0.5, len(Q)), 0.0, frame)
    side = np.cross(up0, frame[0])
    tau = np.ascontiguousarray(side / np.linalg.norm(side, axis=1, keepdims=True))
    tau *= math.tan(theta)
    d, _, settled = descend(pts, -up0, tau)
    level, _, _ = descend(pts, -up0)
    assert settled.all()
    return Q, d, tau, level


def turned(up: np.ndarray, predicted: np.ndarray) -> float:
    """Angle [deg] between two unit vectors."""
    return math.degrees(math.acos(float(np.clip(up @ predicted, -1.0, 1.0))))


@pytest.mark.parametrize("leg_m", [0.0, 0.11])
def test_pybullet_rests_where_the_slope_descent_says(leg_m: float, request) -> None:
    """On the 20° slope (12 shapes per robot, held 2 s by the servos, μ = 1 so nothing
    slides): PyBullet keeps at least 9 of 12 shapes within 2° of their predicted rest state
    (measured 12 limbless, 9 with legs: three curled legged shapes creep on the compliant
    servos), at least 2 more than it keeps at their level-floor rest states; and the tilted
    descent started from each level rest state says whether it tips on the slope as PyBullet
    does for at least 8 of 12 (measured 12 and 8; 3 and 5 predicted tips)."""
    model = request.getfixturevalue("legged" if leg_m else "limbless")
    Q, d, tau, level = shapes_and_rests(model, SLOPE)
    R, p = model.link_placements_batch(Q)
    pts = model.points_of_placements(R, p, origin=model.com_of_placements(R, p))
    across = tau - np.sum(tau * level, axis=1, keepdims=True) * level
    across *= math.tan(SLOPE) / np.linalg.norm(across, axis=1, keepdims=True)
    on_slope, _, _ = descend(pts, level, np.ascontiguousarray(across))  # turns its tilt
    tips = [turned(a, b) > TIPPED_DEG for a, b in zip(on_slope, level, strict=True)]
    across = tau - np.sum(tau * level, axis=1, keepdims=True) * level
    held, held_level, agree = 0, 0, 0
    with Simulator(model, SimConfig(floor_roll=SLOPE, friction=FRICTION)) as sim:
        for k, q in enumerate(Q):
            held += turned(hold(sim, q, -d[k], HELD_S, downhill=tau[k]).up, -d[k]) <= MOVED_DEG
            moved = turned(hold(sim, q, -level[k], HELD_S, downhill=across[k]).up, -level[k])
            held_level += moved <= MOVED_DEG
            agree += (moved > MOVED_DEG) == tips[k]
    assert held >= 9
    assert held >= held_level + 2
    assert agree >= 8
    assert sum(tips) >= 3  # the slope matters for these shapes
