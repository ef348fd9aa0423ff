"""The roll measure γ: rigid rolls, unwrapping, upright/inverted, curled shapes, degeneracy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from reduced.gait import Gait
from reduced.model.robot import RobotModel
from reduced.model.roll import (
    first_turned,
    held_roll,
    link_rolls,
    roll_angles,
    roll_frame,
    roll_series,
    rotation_from_up,
    unwrap_roll,
    up_direction,
)

ATOL = 1e-9  # [rad]
INVERT = np.diag([1.0, -1.0, -1.0])  # half turn about the head's x axis


def _world(model: RobotModel, q: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, ...]:
    R, p = model.link_placements(q)
    return np.einsum("ij,kjl->kil", rot, R), p @ rot.T


def _curled(model: RobotModel) -> np.ndarray:
    return Gait.two_wave(math.pi / 3, 0.4).angles_at_phase(0.8, model.roles)[0]


@pytest.mark.parametrize(
    ("shape", "base", "expected"),
    [
        ("straight", np.eye(3), 0.0),
        ("straight", INVERT, math.pi),
    ],
)
def test_upright_zero_inverted_pi(
    legged: RobotModel, shape: str, base: np.ndarray, expected: float
) -> None:
    """The straight body dorsal up has γ = 0, dorsal down γ = π."""
    R, p = _world(legged, np.zeros(9), base)
    gamma, links = roll_angles(R, p[0], p[-1])
    assert abs(math.remainder(gamma - expected, 2 * math.pi)) < ATOL
    np.testing.assert_allclose(
        np.abs(np.remainder(links - expected + math.pi, 2 * math.pi) - math.pi), 0.0, atol=ATOL
    )


@pytest.mark.parametrize("curled", [False, True])
def test_rigid_rolls_unwrapped_over_turns(legged: RobotModel, curled: bool) -> None:
    """A chain rolled rigidly about its axis by known angles returns them, unwrapped over turns."""
    q = _curled(legged) if curled else np.zeros(9)
    R, p = legged.link_placements(q)
    x, y, z = roll_frame(R, p[0], p[-1])
    base = np.stack([x, y, z])  # world ← head: axis along world x, mean dorsal axis up
    rolls = np.linspace(-3.5 * math.pi, 4.2 * math.pi, 400)
    rots, heads, tails = [], [], []
    for g in rolls:
        world = Rotation.from_rotvec([g, 0.0, 0.0]).as_matrix() @ base
        Rw, pw = _world(legged, q, world)
        rots.append(Rw)
        heads.append(pw[0])
        tails.append(pw[-1])
    gamma, _ = roll_series(np.array(rots), np.array(heads), np.array(tails))
    assert abs(math.remainder(gamma[0] - rolls[0], 2 * math.pi)) < ATOL
    np.testing.assert_allclose(gamma - gamma[0], rolls - rolls[0], atol=ATOL)


def test_pitched_links_do_not_flip(legged: RobotModel) -> None:
    """A curl that pitches links past 90° keeps γ near the upright value (no Euler flip)."""
    q = np.zeros(9)
    q[[4, 6]] = [1.9, 1.9]  # two vertical joints fold the tail over
    R, p = legged.link_placements(q)
    gamma, _ = roll_angles(R, p[0], p[-1])
    euler = np.arctan2(R[:, 1, 2], R[:, 2, 2])  # per-link Euler roll about world x
    assert np.any(np.abs(euler) > 3.0)  # the naive measure flips for the folded links
    assert abs(gamma) < 0.5


def test_vertical_axis_is_undefined_and_carried(legged: RobotModel) -> None:
    """With the body axis vertical γ is NaN, and unwrapping carries the last value over it."""
    stand = Rotation.from_rotvec([0.0, -math.pi / 2, 0.0]).as_matrix()  # head x → world z
    R, p = _world(legged, np.zeros(9), stand)
    gamma, links = roll_angles(R, p[0], p[-1])
    assert math.isnan(gamma) and np.isnan(links).all()
    series = unwrap_roll(np.array([np.nan, 0.5, 3.0, np.nan, -3.0]))
    np.testing.assert_allclose(series, [0.5, 0.5, 3.0, 3.0, -3.0 + 2 * math.pi], atol=1e-12)


@pytest.mark.parametrize(("gamma", "pitch"), [(0.3, 0.2), (2.9, -0.5), (-2.0, 1.0), (math.pi, 0.0)])
def test_up_direction_round_trip(legged: RobotModel, gamma: float, pitch: float) -> None:
    """Orienting a curled body so that u(γ, θ) is up gives roll measure γ for any pitch θ."""
    R, p = legged.link_placements(_curled(legged))
    up = up_direction(gamma, pitch, roll_frame(R, p[0], p[-1]))
    world = rotation_from_up(up)
    np.testing.assert_allclose(world @ up, [0, 0, 1], atol=1e-12)
    measured, _ = roll_angles(np.einsum("ij,kjl->kil", world, R), world @ p[0], world @ p[-1])
    assert abs(math.remainder(measured - gamma, 2 * math.pi)) < ATOL


@pytest.mark.parametrize("gamma", [0.0, 0.4, -1.3, 2.8])
def test_held_roll_of_a_straight_bar_is_the_analytic_angle(gamma: float) -> None:
    """A straight bar along x with its dorsal axis z, held with up = (0, sin γ, cos γ) in its
    own frame, rolls by γ: e₁ = up, e₂ = x × up, so Σz·e₂ = sin γ and Σz·e₁ = cos γ."""
    up = np.array([[0.0, math.sin(gamma), math.cos(gamma)]])
    measured = held_roll(np.eye(3)[None, None], np.zeros((1, 3)), np.array([[1.0, 0, 0]]), up)
    assert measured[0] == pytest.approx(gamma, abs=1e-12)


def test_held_roll_is_the_roll_of_the_body_turned_into_the_world(legged: RobotModel) -> None:
    """held_roll of a curled body's links (head frame) equals roll_angles of the same links
    turned into the world by rotation_from_up, for random up directions."""
    R, p = legged.link_placements(_curled(legged))
    ups = np.random.default_rng(3).normal(size=(16, 3))
    expected = [
        roll_angles(np.einsum("ij,kjl->kil", w, R), w @ p[0], w @ p[-1])[0]
        for w in rotation_from_up(ups)
    ]
    n = len(ups)
    measured = held_roll(
        np.repeat(R[None], n, 0), np.repeat(p[:1], n, 0), np.repeat(p[-1:], n, 0), ups
    )
    np.testing.assert_allclose(measured, expected, atol=1e-12)


def test_unwrap_carries_each_column_alone() -> None:
    """Columns unwrap independently: leading undefined samples take the column's first value,
    a column that is never defined stays undefined."""
    gamma = np.array([[np.nan, 3.0, np.nan], [0.2, -3.0, np.nan], [np.nan, 3.1, np.nan]])
    out = unwrap_roll(gamma)
    np.testing.assert_allclose(out[:, 0], [0.2, 0.2, 0.2], atol=1e-12)
    np.testing.assert_allclose(out[:, 1], [3.0, 2 * math.pi - 3.0, 3.1], atol=1e-12)
    assert np.isnan(out[:, 2]).all()


def test_rotation_from_up_antipodal() -> None:
    """Up along −z is handled (half turn) and is a proper rotation."""
    rot = rotation_from_up(np.array([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(rot @ [0, 0, -1], [0, 0, 1], atol=1e-15)
    assert np.linalg.det(rot) == pytest.approx(1.0)


@pytest.mark.parametrize("curled", [False, True])
def test_link_rolls_of_a_rigid_roll(legged: RobotModel, curled: bool) -> None:
    """Rolled rigidly, every link turns by the body roll; straight, every γ_k equals γ."""
    q = _curled(legged) if curled else np.zeros(9)
    R, p = legged.link_placements(q)
    base = np.stack(roll_frame(R, p[0], p[-1]))
    rolls = np.linspace(math.pi, 3.2 * math.pi, 200)
    worlds = [_world(legged, q, Rotation.from_rotvec([g, 0, 0]).as_matrix() @ base) for g in rolls]
    rots = np.array([w[0] for w in worlds])
    heads, tails = np.array([w[1][0] for w in worlds]), np.array([w[1][-1] for w in worlds])
    gamma, _ = roll_series(rots, heads, tails)
    links = link_rolls(rots, heads, tails)
    turned = np.broadcast_to((gamma - gamma[0])[:, None], links.shape)
    np.testing.assert_allclose(links - links[0], turned, atol=ATOL)
    if not curled:
        np.testing.assert_allclose(links, np.broadcast_to(gamma[:, None], links.shape), atol=ATOL)


def test_link_rolls_head_tail_mirror(legged: RobotModel) -> None:
    """Read tail to head (axis reversed), link k's roll is minus that of link K−1−k."""
    tilt = Rotation.from_rotvec([2.5, 0.3, -0.2]).as_matrix()
    Rw, pw = _world(legged, _curled(legged), tilt)
    forward = link_rolls(Rw[None], pw[None, 0], pw[None, -1])[0]
    backward = link_rolls(Rw[None, ::-1], pw[None, -1], pw[None, 0])[0]
    np.testing.assert_allclose(backward, -forward[::-1], atol=ATOL)


def test_first_turned_link_and_sample() -> None:
    """The first link past the angle is found with its sample; none past it gives None."""
    t = np.linspace(0.0, 1.0, 11)
    links = np.pi + np.stack([1.0 * t, 3.0 * t, 2.0 * t], axis=1)  # link 1 turns fastest
    assert first_turned(links) == (1, 6)  # 3t ≥ π/2 first at t = 0.6
    assert first_turned(links, angle=2.5) == (1, 9)
    assert first_turned(links, angle=3.5) is None
    assert first_turned(np.pi - links) == (1, 6)  # either direction of turn
