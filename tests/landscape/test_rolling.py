"""The exact rollout of curved bodies (landscape.rolling): analytic rests of a lying cylinder
and a sphere weeble where their skeletons stop on flats, the weeble's rolling threshold on a
slope, and a snake rollout whose every state is a minimum of the exact height."""

from __future__ import annotations

import math

import coal
import numpy as np
import pytest

from landscape import rollout as rollout_module
from landscape.descent import descend
from landscape.energy import Shapes
from landscape.exact import Exact
from landscape.rolling import GAP, descend_exact
from reduced.gait import Gait
from reduced.model.imported import import_urdf
from reduced.model.robot import RobotModel
from reduced.model.shapes import shape_geometry

RADIUS = 0.05  # [m] of the cylinder and the sphere
ABOUT_Y = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # coal's z → x
PROBE = 1e-3  # [rad] scale of the directions probed around a rollout's rest states
ATOL_PROBE = 1e-12  # [m] rounding of the probed heights
ATOL_BALANCE = 1e-6  # [m] moment arm of gravity about the contact on a slope


def _body(geometry: coal.CollisionGeometry, rot: np.ndarray, com: np.ndarray) -> Exact:
    """One placed shape about its CoM, as the landscape's exact support (landscape.exact)."""
    points, pieces, owner = shape_geometry(geometry, "test")
    placed = pieces.placed(rot, -com)
    return Exact.of(points @ rot.T - com, placed.centre, placed.axis, placed.radius, owner)


def _arguments(body: Exact, n: int) -> tuple:
    """The body n times over, as :func:`descend_exact` takes it (Exact keeps it mirrored)."""
    curved = body.radius > 0.0
    return (
        np.repeat(-body.points[None], n, 0),
        np.repeat(-body.centre[curved][None], n, 0),
        np.repeat(body.axis[curved][None], n, 0),
        body.radius[curved],
    )


def _bounds(offset: float) -> tuple[float, float]:
    """How far from its exact rest a settle may stop: its last contacts span an arc of at most
    δ = √(8 GAP / r) of the round piece (a chord sags r δ²/8), which holds a CoM ``offset`` [m]
    off the centre within a tilt r δ / (2 e) [rad], a height e θ²/2 above the rest."""
    tilt = RADIUS * math.sqrt(8.0 * GAP / RADIUS) / (2.0 * offset)
    return tilt, GAP + offset * tilt**2 / 2.0


def test_offset_cylinder_rolls_off_the_skeletons_flats() -> None:
    """A lying cylinder with its CoM 1 mm below its axis, started up to 69° off: the skeleton
    stops on whichever flat of its 32-gon it lands, the exact descent rolls every start to the
    one rest, CoM down, at r − e."""
    e = 0.001
    body = _body(coal.Cylinder(RADIUS, 0.6), ABOUT_Y, np.array([0.0, 0.0, -e]))
    theta = np.linspace(-1.2, 1.2, 25)
    down = np.column_stack([np.zeros_like(theta), np.sin(theta), -np.cos(theta)])
    d, _, _, _, ok = descend_exact(*_arguments(body, len(theta)), down)
    tilt, height = _bounds(e)
    assert ok.all()
    assert np.max(np.abs(np.arctan2(d[:, 1], -d[:, 2]))) <= tilt
    assert body.height(-d) == pytest.approx(RADIUS - e, abs=height)
    skeleton, _, _ = descend(np.repeat(-body.points[None], len(theta), 0), down)
    assert len(np.unique(np.round(np.arctan2(skeleton[:, 1], -skeleton[:, 2]), 6))) >= 10


def test_sphere_weeble_rolls_to_its_one_rest_from_anywhere() -> None:
    """A sphere whose CoM is 2 cm below its centre, started up to 160° off (its skeleton rests
    on many flats), always comes to rest CoM down at r − e."""
    e = 0.02
    body = _body(coal.Sphere(RADIUS), np.eye(3), np.array([0.0, 0.0, -e]))
    theta = np.radians(np.linspace(-160.0, 160.0, 33))
    down = np.column_stack([0.6 * np.sin(theta), 0.8 * np.sin(theta), -np.cos(theta)])
    d, _, _, _, ok = descend_exact(*_arguments(body, len(theta)), down)
    tilt, height = _bounds(e)
    assert ok.all()
    assert np.max(np.arccos(np.clip(-d[:, 2], -1.0, 1.0))) <= tilt
    assert body.height(-d) == pytest.approx(RADIUS - e, abs=height)


@pytest.mark.parametrize("deg", [5.0, 15.0, 20.0, 23.0, 24.0, 30.0])
def test_sphere_weeble_on_a_slope_rests_below_its_threshold(deg: float) -> None:
    """On a floor tilted by θ, the weeble (CoM e below the centre of its sphere of radius r)
    balances where e sin(φ − θ) = r sin θ, φ the tilt of its CoM axis from the floor normal,
    and rolls away when sin θ > e / r (θ > 23.58° here): below, it settles at that φ with the
    gravity line through its contact point; beyond, it does not settle."""
    e, theta = 0.02, math.radians(deg)
    body = _body(coal.Sphere(RADIUS), np.eye(3), np.array([0.0, 0.0, -e]))
    tau = np.array([[0.0, math.tan(theta), 0.0]])
    d, _, _, _, ok = descend_exact(*_arguments(body, 1), np.array([[0.0, 0.0, -1.0]]), tau)
    if math.sin(theta) > e / RADIUS:
        assert not ok[0]
        return
    assert ok[0]
    phi = math.asin(RADIUS / e * math.sin(theta)) - theta
    assert math.acos(-d[0, 2]) == pytest.approx(phi, abs=_bounds(e)[0])
    contact = -body.centre[body.radius > 0.0][0] + RADIUS * d[0]
    gravity = (d[0] + tau[0]) / np.linalg.norm(d[0] + tau[0])
    assert np.linalg.norm(np.cross(contact, gravity)) <= ATOL_BALANCE


@pytest.fixture(scope="module")
def snake(robots) -> RobotModel:
    """The 16-joint public-style snake: cylinder modules, 34 curved pieces."""
    return RobotModel.from_imported(import_urdf(robots.snake_urdf(16, tail_dummy=False)))


def _rise(model: RobotModel, run: rollout_module.Rollout, gait: Gait) -> np.ndarray:
    """Per sample of a rollout, the lowest exact height within ~PROBE of its rest state, less
    the rest state's own (positive at a local minimum of h) [m]."""
    shapes = Shapes.from_angles(model, run.shapes(gait, model.roles, 0.0))
    centre, axis, radius, point_round = shapes.rounds
    rng = np.random.default_rng(1)
    rise = np.empty(len(run.up))
    for i, up in enumerate(run.up):
        body = Exact.of(shapes.points[i], centre[i], axis[i], radius, point_round)
        probes = up + rng.normal(size=(64, 3)) * PROBE
        probes /= np.linalg.norm(probes, axis=1, keepdims=True)
        rise[i] = np.min(body.height(probes)) - body.height(up)
    return rise


@pytest.mark.parametrize(("amplitude", "xi"), [(math.pi / 6, 0.3), (math.pi / 24, 0.6)])
def test_snake_rollout_rests_are_minima_of_the_exact_height(
    snake: RobotModel, amplitude: float, xi: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every state of one cycle of the snake's rollout is a local minimum of its exact CoM
    height; on the skeleton alone, many are not (the body could roll lower)."""
    gait = Gait.two_wave(amplitude, xi)
    exact = rollout_module.rollout(snake, gait, cycles=1)
    assert np.all(_rise(snake, exact, gait) >= -ATOL_PROBE)
    build = rollout_module._Table.build

    def skeleton_only(model, Q, keep):
        table = build(model, Q, keep)
        table.pieces = None
        return table

    monkeypatch.setattr(rollout_module._Table, "build", skeleton_only)
    skeleton = rollout_module.rollout(snake, gait, cycles=1)
    assert np.count_nonzero(_rise(snake, skeleton, gait) < -1e-6) > len(skeleton.up) // 4
