"""Exact heights of curved bodies (landscape.exact): the analytic support against coal's own
distance to a plane, and rest states, profiles and passes of analytic cases and the snake."""

from __future__ import annotations

import math
from dataclasses import replace

import coal
import numpy as np
import pytest

from landscape.barrier import analyse_all, barrier_path, shape_barrier
from landscape.energy import Shapes
from landscape.exact import Exact
from landscape.hull import HullGraph, hull_graph
from landscape.maps import roll_grid, roll_profile
from landscape.rest import rest_states
from landscape.sphere import grid_pass
from reduced.gait import Gait
from reduced.model.floor import GRAVITY
from reduced.model.imported import import_urdf
from reduced.model.robot import RobotModel
from reduced.model.shapes import shape_geometry, stack

ATOL_SUPPORT = 1e-12  # [m] analytic support against coal's distance
ATOL_HEIGHT = 1e-9  # [m] exact heights against analytic values
ATOL_ENERGY = 1e-9  # [J]
FAR = 10.0  # [m] offset of the reference plane
FRAME = (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]))
MASS = 1.0  # [kg]


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _body(parts: list[tuple[coal.CollisionGeometry, np.ndarray, np.ndarray]], com) -> HullGraph:
    """The hull graph, with its exact pieces, of shapes placed x ↦ R x + t, CoM ``com``."""
    placed = []
    for geometry, rot, trans in parts:
        p, pieces, of = shape_geometry(geometry, "test")
        placed.append((p @ rot.T + trans, pieces.placed(rot, trans), of))
    points, pieces, owner = stack(placed)
    exact = Exact.of(points - com, pieces.centre - com, pieces.axis, pieces.radius, owner)
    return replace(hull_graph(points - com), exact=exact)


@pytest.mark.parametrize(
    "geometry",
    [coal.Cylinder(0.05, 0.3), coal.Sphere(0.07), coal.Capsule(0.04, 0.2), coal.Box(0.1, 0.2, 0.3)],
    ids=["cylinder", "sphere", "capsule", "box"],
)
def test_support_is_coals_distance_to_a_plane(geometry: coal.CollisionGeometry) -> None:
    """For a placed shape and 200 directions, h(u) equals FAR − coal's distance from the shape
    to the half-space {x · u ≤ −FAR} (the shape's support along −u)."""
    rng = np.random.default_rng(3)
    rot, trans = _rotation(rng), rng.normal(size=3) * 0.1
    graph = _body([(geometry, rot, trans)], np.zeros(3))
    for u in rng.normal(size=(200, 3)):
        u /= np.linalg.norm(u)
        result = coal.DistanceResult()
        distance = coal.distance(
            geometry,
            coal.Transform3s(rot, trans),
            coal.Halfspace(u, -FAR),
            coal.Transform3s(),
            coal.DistanceRequest(),
            result,
        )
        assert graph.height(u) == pytest.approx(FAR - distance, abs=ATOL_SUPPORT)


def _lying_cylinder(offset: float) -> HullGraph:
    """A cylinder (r 5 cm, length 60 cm) along x, its CoM ``offset`` [m] below its axis (−z)."""
    return _body([(coal.Cylinder(0.05, 0.6), _about_y(), np.zeros(3))], np.array([0, 0, -offset]))


def _about_y() -> np.ndarray:
    return np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # coal's z → x


def test_cylinder_with_offset_com_rests_once_at_r_minus_e() -> None:
    """A lying cylinder whose CoM is 1 mm off its axis rests on its side at exactly r − e
    (up = +z): the skeleton's flats also hold it on neighbouring faces, the exact body not."""
    graph = _lying_cylinder(0.001)
    skeleton = [s for s in rest_states(replace(graph, exact=None), FRAME, MASS) if s.kind != "end"]
    lying = [s for s in rest_states(graph, FRAME, MASS) if s.kind != "end"]
    assert len(skeleton) > 1  # spurious flats of the 32-gon
    assert len(lying) == 1 and not lying[0].neutral
    assert lying[0].height_m == pytest.approx(0.05 - 0.001, abs=ATOL_HEIGHT)
    assert lying[0].up == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)


def test_cylinder_roll_profile_is_the_analytic_cosine() -> None:
    """Pitch relaxed, U(γ) of the lying cylinder is m g (r − e cos γ) at every roll, where the
    skeleton is off by up to m g r (1 − cos(π/32))."""
    graph, e = _lying_cylinder(0.001), 0.001
    gamma = roll_grid(360)
    exact = roll_profile(graph, FRAME, MASS, gamma).energy_J
    analytic = MASS * GRAVITY * (0.05 - e * np.cos(gamma))
    assert exact == pytest.approx(analytic, abs=ATOL_ENERGY)
    skeleton = roll_profile(replace(graph, exact=None), FRAME, MASS, gamma).energy_J
    assert np.max(analytic - skeleton) > 100 * ATOL_ENERGY


def test_sphere_weeble_rests_once() -> None:
    """A sphere with its CoM 2 cm below its centre rests only CoM-down, at r − e, where its
    skeleton holds it on several flats."""
    graph = _body([(coal.Sphere(0.05), np.eye(3), np.zeros(3))], np.array([0.0, 0.0, -0.02]))
    assert np.count_nonzero(graph.rest) > 1
    states = rest_states(graph, FRAME, MASS)
    assert len(states) == 1 and states[0].kind == "upright"
    assert states[0].height_m == pytest.approx(0.03, abs=ATOL_HEIGHT)
    assert states[0].up == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)


@pytest.mark.parametrize(
    "parts",
    [
        [(coal.Capsule(0.04, 0.4), _about_y(), np.zeros(3))],
        [(coal.Cylinder(0.04, 0.2), _about_y(), np.array([x, 0.0, 0.0])) for x in (-0.2, 0.2)],
    ],
    ids=["capsule", "two-coaxial-cylinders"],
)
def test_lying_on_a_round_side_is_one_neutral_set(parts: list) -> None:
    """With the CoM on the axis, every lying orientation is a rest state at h = r: one
    neutral set, of the upright kind (it reaches upright at no cost), zero barrier."""
    (state,) = (s for s in rest_states(_body(parts, np.zeros(3)), FRAME, MASS) if s.kind != "end")
    assert state.neutral and state.kind == "upright" and len(state.faces) > 1
    assert state.height_m == pytest.approx(0.04, abs=ATOL_HEIGHT)


@pytest.fixture(scope="module")
def bent_snake(robots) -> list:
    """Analyses of the test snake at four phases of a π/4 rolling gait."""
    model = RobotModel.from_imported(import_urdf(robots.snake_urdf(16, tail_dummy=False)))
    gait = Gait(A_lat=math.pi / 4, A_vert=math.pi / 4, xi=0.0)
    phases = 2.0 * math.pi * np.arange(4) / 4 + 0.3
    return analyse_all(Shapes.from_angles(model, gait.angles_at_phase(phases, model.roles)))


def test_snake_rest_states_are_exact_local_minima(bent_snake: list) -> None:
    """Every rest state of the bent snake is a local minimum of the exact height (no direction
    within 1e-4 rad is lower) and lies above its skeleton's height there."""
    rng = np.random.default_rng(0)
    for analysis in bent_snake:
        for state in analysis.states:
            around = state.up + rng.normal(size=(400, 3)) * 1e-4
            around /= np.linalg.norm(around, axis=1, keepdims=True)
            assert analysis.graph.height(around).min() >= state.height_m - 1e-12
            assert state.height_m >= float(np.max(analysis.graph.vertices @ state.up)) - 1e-12


def test_snake_barrier_matches_the_exact_sphere_grid(bent_snake: list) -> None:
    """The exact barrier of each bent shape agrees with the mountain pass of the exact heights
    on a 40 000-point sphere grid within the grid's resolution."""
    checked = 0
    for analysis in bent_snake:
        b = analysis.barrier
        if b.start is None or b.target is None:
            continue
        grid = grid_pass(analysis.graph, analysis.mass, b.start.up, b.target.up, 40_000)
        assert abs(b.barrier_J - (grid.level_J - b.start.energy_J)) <= grid.resolution_J
        checked += 1
    assert checked >= 2


def test_a_pass_not_found_is_bounded_by_the_skeleton_path(
    bent_snake: list, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without a critical point at the skeleton's saddle, the barrier is the highest exact
    point along the skeleton's minimax path: never below the exact pass."""
    found = [a for a in bent_snake if a.barrier.start is not None and a.barrier.target is not None]
    monkeypatch.setattr(Exact, "critical", lambda self, up: None)
    for analysis in found:
        bound = shape_barrier(analysis.graph, analysis.states, analysis.mass)
        path = barrier_path(analysis.graph, bound)
        top = analysis.mass * GRAVITY * float(np.max(analysis.graph.height(path)))
        assert bound.saddle_J == pytest.approx(top, abs=ATOL_ENERGY)
        assert bound.barrier_J >= analysis.barrier.barrier_J - ATOL_ENERGY
