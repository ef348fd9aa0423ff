"""The compiled hull against scipy's Qhull, on random clouds and on degenerate box corners."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from landscape import sphere
from landscape.energy import Shapes
from landscape.hull import NORMAL_TOL, OFFSET_TOL, hull_graph
from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel

ATOL_NORMAL = 1e-12  # unit-normal components, compiled hull vs Qhull
ATOL_HEIGHT = 1e-13  # [m] face heights, compiled hull vs Qhull
RNG_SEED = 11


def _qhull_faces(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, set[tuple[int, int]]]:
    """Qhull's faces of the mirrored points ``q``: planes (F, 4) with coplanar triangles merged,
    the face of each triangle, and the pairs of faces that share an edge."""
    hull = ConvexHull(q)
    planes: list[np.ndarray] = []
    face = np.empty(len(hull.equations), dtype=int)
    for t, eq in enumerate(hull.equations):
        for f, p in enumerate(planes):
            if np.all(np.abs(p[:3] - eq[:3]) < NORMAL_TOL) and abs(p[3] - eq[3]) < OFFSET_TOL:
                face[t] = f
                break
        else:
            face[t] = len(planes)
            planes.append(eq)
    pairs = {
        (min(face[t], face[o]), max(face[t], face[o]))
        for t, row in enumerate(hull.neighbors)
        for o in row
        if face[t] != face[o]
    }
    return np.array(planes), hull.vertices, pairs


def _check_against_qhull(points: np.ndarray, widest_gap) -> None:
    graph = hull_graph(points)
    q = -points
    planes, vertices, pairs = _qhull_faces(q)
    assert graph.n_faces == len(planes)
    # match each compiled face to its Qhull face by the plane
    match = np.array(
        [
            int(np.argmin(np.abs(planes[:, :3] - n).max(axis=1) + np.abs(-planes[:, 3] - h)))
            for n, h in zip(graph.normals, graph.heights, strict=True)
        ]
    )
    assert sorted(match.tolist()) == list(range(len(planes)))
    np.testing.assert_allclose(graph.normals, planes[match, :3], atol=ATOL_NORMAL)
    np.testing.assert_allclose(graph.heights, -planes[match, 3], atol=ATOL_HEIGHT)
    mapped = {tuple(sorted((int(match[a]), int(match[b])))) for a, b in graph.edges}
    assert mapped == pairs and len(graph.edges) == len(pairs)
    np.testing.assert_array_equal(graph.vertices, q[np.sort(vertices)])
    # rest: the CoM's projection inside the face, away from every edge of its polygon
    for f in range(graph.n_faces):
        gap = widest_gap(graph.vertices, graph.normals[f], graph.heights[f])
        assert (gap < math.pi) == bool(graph.rest[f])


@pytest.mark.parametrize("n_points", [4, 12, 60, 300])
def test_random_clouds_give_qhull_faces(n_points: int, widest_gap) -> None:
    """Random clouds: the same faces (normals, heights), edges, vertices as Qhull."""
    rng = np.random.default_rng(RNG_SEED + n_points)
    for _ in range(5):
        points = rng.normal(size=(n_points, 3)) * [0.2, 0.05, 0.03]
        _check_against_qhull(points - points.mean(axis=0), widest_gap)


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
@pytest.mark.parametrize("amplitude, xi", [(0.0, 0.0), (math.pi / 4, 0.0), (1.0, 1.5)])
def test_box_corner_shapes_give_qhull_faces(
    leg_cm: float, amplitude: float, xi: float, widest_gap
) -> None:
    """Box corners (many coplanar and collinear points) merge into Qhull's faces."""
    model = RobotModel.from_morphology(Morphology.reference(leg_cm))
    phase = np.linspace(0.0, 2 * math.pi, 9)[:-1]
    shapes = Shapes.from_angles(
        model, Gait.two_wave(amplitude, xi).angles_at_phase(phase, model.roles)
    )
    for points in shapes.points:
        _check_against_qhull(points, widest_gap)


def test_unit_cube_has_six_faces_and_twelve_edges() -> None:
    """A cube's 8 corners plus its face centres and edge midpoints: 6 faces, 12 tipping edges."""
    grid = np.array(np.meshgrid(*[[-0.5, 0.0, 0.5]] * 3)).reshape(3, -1).T
    graph = hull_graph(grid[np.abs(grid).sum(axis=1) > 0.5])
    assert graph.n_faces == 6 and len(graph.edges) == 12 and len(graph.vertices) == 8
    np.testing.assert_allclose(graph.heights, 0.5, atol=ATOL_HEIGHT)
    assert graph.rest.all()


@pytest.mark.parametrize(
    "points",
    [
        np.zeros((5, 3)),
        np.eye(3),
        np.c_[np.random.default_rng(1).normal(size=(20, 2)), np.zeros(20)],
    ],
)
def test_points_spanning_no_volume_are_rejected(points: np.ndarray) -> None:
    """Coincident, too few or coplanar points have no 3-D hull: InvalidValue."""
    with pytest.raises(InvalidValue, match="span no volume"):
        hull_graph(points)


def test_cached_sphere_grid_is_the_computed_grid(tmp_path, monkeypatch) -> None:
    """The sphere grid read back from the per-user cache is the triangulation computed anew."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    sphere.sphere_grid.cache_clear()
    points, edges = sphere.sphere_grid(500)
    assert sphere.grid_cache_file(500).is_file()
    sphere.sphere_grid.cache_clear()
    cached_points, cached_edges = sphere.sphere_grid(500)
    sphere.sphere_grid.cache_clear()
    np.testing.assert_array_equal(cached_points, points)
    np.testing.assert_array_equal(cached_edges, edges)
    np.testing.assert_array_equal(edges, sphere._grid_edges(sphere.fibonacci_sphere(500)))
