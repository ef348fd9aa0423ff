"""The descent and the following of rest states (landscape.descent) on the toolkit's one point
layout, (S, P, 3): the rest states they reach are rest faces of the hull of the same arrays,
and the exact descent of a body without curved pieces is this descent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.descent import descend
from landscape.energy import Shapes
from landscape.follow import follow
from landscape.hull import hull_graphs
from landscape.rolling import descend_exact, follow_exact
from reduced.gait import Gait
from reduced.model.robot import RobotModel

ATOL_NORMAL = 1e-9  # unit-vector components: a rest state's up against its hull face's normal
ATOL_HEIGHT = 1e-12  # [m] a rest state's CoM height against its hull face's
TRIALS = 24  # seeded starting orientations
STEPS = 48  # shapes of the followed gait cycle


def _gait_shapes(model: RobotModel) -> Shapes:
    """One cycle of a rolling two-wave gait in :data:`STEPS` shapes."""
    phases = 2.0 * math.pi * np.arange(STEPS) / STEPS
    gait = Gait.two_wave(math.pi / 4, 0.3)
    return Shapes.from_angles(model, gait.angles_at_phase(phases, model.roles))


def _starts(n: int, seed: int = 0) -> np.ndarray:
    """n seeded unit down directions (n, 3)."""
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _assert_rest_faces(points: np.ndarray, down: np.ndarray) -> None:
    """Each row's world up −down is the normal of a rest face of the hull of its points (P, 3)
    [m] (:mod:`landscape.hull`, a separate quickhull of the same array), at that face's height."""
    graphs = hull_graphs(points)
    for graph, pts, d in zip(graphs, points, down, strict=True):
        face = int(np.argmin(np.linalg.norm(graph.normals + d, axis=1)))
        np.testing.assert_allclose(graph.normals[face], -d, atol=ATOL_NORMAL)
        assert graph.rest[face]
        assert np.max(pts @ d) == pytest.approx(graph.heights[face], abs=ATOL_HEIGHT)


@pytest.mark.parametrize("model_name", ["limbless", "legged"])
def test_descent_rests_on_a_rest_face_of_the_same_points(
    model_name: str, request: pytest.FixtureRequest
) -> None:
    """Seeded orientations of one gait shape descend to rest states that are rest faces of the
    hull of the very (S, P, 3) array the descent was given."""
    shapes = _gait_shapes(request.getfixturevalue(model_name))
    points = np.repeat(shapes.points[:1], TRIALS, axis=0)
    d, tri, settled = descend(points, _starts(TRIALS))
    assert settled.all()
    assert np.all(tri >= 0)
    _assert_rest_faces(points, d)


def test_followed_rest_states_are_rest_faces_of_each_shape(legged: RobotModel) -> None:
    """Following trials through a cycle of shapes, (S, P, 3), leaves every trial at every step
    on a rest face of that step's shape."""
    shapes = _gait_shapes(legged)
    rows = np.tile(np.arange(STEPS), (TRIALS // 4, 1))
    d, tri, _ = descend(shapes.points[rows[:, 0]], _starts(len(rows), seed=1))
    downs = np.empty((*rows.shape, 3))
    downs[:, 0] = d
    assert follow(shapes.points, rows, d, tri, downs).all()
    for at in range(STEPS):
        _assert_rest_faces(shapes.points[rows[:, at]], downs[:, at])


def _no_pieces(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres and axes (n, 0, 3) and radii (0,) of a body without curved pieces."""
    return np.zeros((n, 0, 3)), np.zeros((n, 0, 3)), np.zeros(0)


def test_exact_descent_without_curved_pieces_is_the_descent(legged: RobotModel) -> None:
    """On a body with no curved pieces the exact descent and its following (landscape.rolling)
    take the same (S, P, 3) array as landscape.descent and give exactly its rest states."""
    shapes = _gait_shapes(legged)
    rows = np.tile(np.arange(STEPS), (TRIALS // 4, 1))
    start = _starts(len(rows), seed=2)
    d, tri, _ = descend(shapes.points[rows[:, 0]], start)
    state = descend_exact(shapes.points[rows[:, 0]], *_no_pieces(len(rows)), start)
    np.testing.assert_array_equal(state[0], d)
    np.testing.assert_array_equal(state[1], tri)
    downs, downs_exact = np.empty((*rows.shape, 3)), np.empty((*rows.shape, 3))
    follow(shapes.points, rows, d, tri, downs)
    follow_exact(shapes.points, *_no_pieces(STEPS), rows, state, downs=downs_exact)
    np.testing.assert_array_equal(downs_exact[:, 1:], downs[:, 1:])
