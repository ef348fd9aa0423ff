"""The descent on a tilted floor: analytic thresholds of prisms, the balance of the rest states
against an independent hull, the level case unchanged, and the rollout on a slope."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from landscape.descent import RolloutError, descend
from landscape.rollout import rollout
from reduced.gait import Gait
from reduced.model.floor import FLOOR_FRICTION, gravity_direction, slides
from reduced.protocol import perturbation, trial_seed

ATOL_DOWN = 1e-9  # unit-vector components
CONTACT_TOL = 1e-9  # [m] points this close to the lowest are contacts (above ACTIVE_TOL)
ATOL_MIRROR = 1e-6  # [rad] mirrored runs agree to rounding


def prism(polygon: np.ndarray, length: float = 1.0) -> np.ndarray:
    """Corners (2n, 3) of a prism along x with cross-section ``polygon`` (n, 2) in (y, z)."""
    ends = [np.column_stack([np.full(len(polygon), x), polygon]) for x in (-length / 2, length / 2)]
    return np.concatenate(ends)


def hexagon(apothem: float = 0.1) -> np.ndarray:
    """A regular hexagon (y, z) with a flat side down (its outward normal −z)."""
    radius = apothem / math.cos(math.pi / 6)
    angles = -math.pi / 2 + math.pi / 6 + np.arange(6) * math.pi / 3
    return radius * np.column_stack([np.cos(angles), np.sin(angles)])


def tilt_across(theta: float) -> np.ndarray:
    """τ (1, 3) of a floor tilted by θ [rad] whose downhill is +y, for a body down along −z."""
    return np.array([[0.0, math.tan(theta), 0.0]])


@pytest.mark.parametrize("deg", [5.0, 20.0, 29.0])
def test_hexagonal_prism_rests_below_thirty_degrees(deg: float) -> None:
    """A regular hexagonal prism on a face stays on it while θ < 30° (its gravity line's foot,
    a·tan θ downhill, is within the half side a·tan 30°)."""
    tau = tilt_across(math.radians(deg))
    d, _, settled = descend(prism(hexagon())[None], np.array([[0.0, 0.0, -1.0]]), tau)
    assert settled[0]
    np.testing.assert_allclose(d[0], [0.0, 0.0, -1.0], atol=ATOL_DOWN)
    np.testing.assert_allclose(tau[0], [0.0, math.tan(math.radians(deg)), 0.0], atol=ATOL_DOWN)


@pytest.mark.parametrize("deg", [31.0, 40.0])
def test_hexagonal_prism_rolls_away_beyond_thirty_degrees(deg: float) -> None:
    """Beyond 30° every face of the hexagonal prism tips downhill onto the next: the descent
    never settles (it would not, either, if the tilt did not turn with the body: after one
    sixth of a turn it would be tan θ·cos 60° < tan 30° across the new face)."""
    tau = tilt_across(math.radians(deg))
    _, _, settled = descend(prism(hexagon())[None], np.array([[0.0, 0.0, -1.0]]), tau)
    assert not settled[0]


def test_tall_box_tips_downhill_once_and_turns_its_tilt() -> None:
    """A box 0.4 wide and 1 tall (along y, z) tips when tan θ > 0.4 / 1 (θ > 21.8°), onto its
    downhill (+y) side, where 0.2·tan θ < 0.5 holds it; the tilt turned by the same quarter
    turn points along +z, the new downhill."""
    box = prism(np.array([[-0.2, -0.5], [0.2, -0.5], [0.2, 0.5], [-0.2, 0.5]]))
    down = np.array([[0.0, 0.0, -1.0]] * 2)
    theta = np.radians([21.0, 23.0])
    tau = np.column_stack([np.zeros(2), np.tan(theta), np.zeros(2)])
    d, _, settled = descend(np.stack([box, box]), down, tau)
    assert settled.all()
    np.testing.assert_allclose(d[0], [0.0, 0.0, -1.0], atol=ATOL_DOWN)
    np.testing.assert_allclose(d[1], [0.0, 1.0, 0.0], atol=ATOL_DOWN)
    np.testing.assert_allclose(tau[1], [0.0, 0.0, math.tan(theta[1])], atol=ATOL_DOWN)


def random_bodies(rng: np.random.Generator, n: int) -> np.ndarray:
    """n random point clouds (n, 40, 3) [m] about their mean (the CoM of equal point masses)."""
    pts = rng.normal(size=(n, 40, 3)) * np.array([0.3, 0.1, 0.06])
    return pts - pts.mean(axis=1, keepdims=True)


def test_rest_states_on_a_slope_balance_against_scipy() -> None:
    """On random bodies and tilts up to 25°, every settled rest state has its gravity line's
    foot (h·d + h·τ) strictly inside the hull of its contacts, by scipy's Delaunay, with τ
    across d and |τ| = tan θ: the rest states are in balance under the tilted gravity."""
    rng = np.random.default_rng(7)
    pts = random_bodies(rng, 60)
    down = rng.normal(size=(60, 3))
    down /= np.linalg.norm(down, axis=1, keepdims=True)
    theta = rng.uniform(0.0, math.radians(25.0), 60)
    side = rng.normal(size=(60, 3))
    side -= np.sum(side * down, axis=1, keepdims=True) * down
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    tau = np.ascontiguousarray(side * np.tan(theta)[:, None])
    d, _, settled = descend(pts, down, tau)
    assert settled.sum() >= 50
    for k in np.flatnonzero(settled):
        np.testing.assert_allclose(np.linalg.norm(tau[k]), math.tan(theta[k]), rtol=1e-9)
        assert abs(tau[k] @ d[k]) < ATOL_DOWN
        heights = pts[k] @ d[k]
        h = heights.max()
        contacts = pts[k][heights >= h - CONTACT_TOL]
        e1 = np.cross(d[k], [1.0, 0.0, 0.0] if abs(d[k][0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(d[k], e1)
        flat = np.column_stack([contacts @ e1, contacts @ e2])
        foot = h * (d[k] + tau[k])
        foot2 = np.array([foot @ e1, foot @ e2])
        assert len(contacts) >= 3
        hull = ConvexHull(flat)
        assert (hull.equations[:, :2] @ foot2 + hull.equations[:, 2]).max() < 0.0


def test_a_level_tilt_is_the_level_descent() -> None:
    """τ = 0 given explicitly is the level floor, bit for bit."""
    rng = np.random.default_rng(3)
    pts = random_bodies(rng, 20)
    down = rng.normal(size=(20, 3))
    d0, tri0, _ = descend(pts, down)
    d1, tri1, _ = descend(pts, down, np.zeros((20, 3)))
    assert np.array_equal(d0, d1)
    assert np.array_equal(tri0, tri1)


def test_a_bad_tilt_array_is_refused() -> None:
    """The tilt is updated in place, so it must be a float array of one row per body."""
    with pytest.raises(RolloutError, match="tilt"):
        descend(prism(hexagon())[None], np.array([[0.0, 0.0, -1.0]]), np.zeros(3))


def test_gravity_direction_and_the_friction_cone() -> None:
    """The floor's gravity is a unit vector tilted by θ from its normal (cos θ = cos θx cos θy),
    the −y side downhill for a positive floor roll; a body slides exactly beyond arctan μ."""
    g = np.array(gravity_direction(math.radians(20.0), math.radians(10.0)))
    assert np.linalg.norm(g) == pytest.approx(1.0)
    assert -g[2] == pytest.approx(math.cos(math.radians(20.0)) * math.cos(math.radians(10.0)))
    assert gravity_direction(0.3, 0.0)[1] < 0.0 and gravity_direction(0.0, 0.3)[0] > 0.0
    edge = math.atan(FLOOR_FRICTION)
    assert not slides(edge - 1e-6, 0.0, FLOOR_FRICTION)
    assert slides(edge + 1e-6, 0.0, FLOOR_FRICTION)


def test_rollout_on_no_slope_is_the_level_rollout(limbless) -> None:
    """A tilt of (0, 0) is the level rollout, sample for sample."""
    gait = Gait.two_wave(math.pi / 4, 0.3)
    flat = rollout(limbless, gait)
    zero = rollout(limbless, gait, tilt=(0.0, 0.0))
    assert np.array_equal(flat.gamma, zero.gamma)
    assert not zero.runaway


def test_still_body_on_a_slope_stays_inverted(limbless, legged) -> None:
    """A straight body (A = 0) on its back, on a slope of 20° about its axis, does not roll:
    its gravity line's foot is well within its back's width for both robots."""
    for model in (limbless, legged):
        run = rollout(model, Gait.two_wave(0.0, 0.0), tilt=(math.radians(20.0), 0.0))
        assert not run.runaway
        np.testing.assert_allclose(run.gamma, math.pi, atol=1e-9)


@pytest.mark.parametrize("pitch_deg", [0.0, 8.0])
def test_slope_mirror_symmetry(legged, pitch_deg: float) -> None:
    """The left–right mirror (the lateral wave negated, the roll offset negated) on the
    mirrored slope (the +y side downhill instead of −y; a tilt across the body is its own
    mirror) mirrors γ exactly: γ → −γ up to a constant, rightings negated."""
    pert = perturbation(trial_seed(5, 11.0, math.pi / 4, 0.2, 1))
    gait = Gait.two_wave(math.pi / 4, 0.2)
    roll, pitch = math.radians(12.0), math.radians(pitch_deg)
    run = rollout(legged, gait, perturbation=pert, steps_per_cycle=48, tilt=(roll, pitch))
    mirror = rollout(
        legged,
        replace(gait, A_lat=-gait.A_lat),
        perturbation=replace(pert, roll_offset=-pert.roll_offset),
        steps_per_cycle=48,
        tilt=(-roll, pitch),
    )
    assert not run.runaway and not mirror.runaway
    assert mirror.count.rightings == -run.count.rightings
    total = mirror.gamma + run.gamma
    np.testing.assert_allclose(total, total[0], atol=ATOL_MIRROR)


def test_the_slope_changes_the_rollout(legged) -> None:
    """A slope is not a no-op: at 20° about the body axis the 11 cm robot's rolling gait at
    π/4 runs a different γ(t) than on the level floor (both the downhill and uphill slope)."""
    gait = Gait.two_wave(math.pi / 4, 0.0)
    level = rollout(legged, gait, steps_per_cycle=48)
    for sign in (1.0, -1.0):
        run = rollout(legged, gait, steps_per_cycle=48, tilt=(sign * math.radians(20.0), 0.0))
        assert np.abs(run.gamma - level.gamma).max() > 0.05


def test_out_of_range_tilt_is_refused(limbless) -> None:
    """Tilts beyond 45° are bad input, not a number to compute with."""
    with pytest.raises(RolloutError, match="45"):
        rollout(limbless, Gait.two_wave(0.3, 0.0), tilt=(math.radians(50.0), 0.0))
