r"""A dense grid on the sphere of orientations: the independent check of the exact hull methods.

:func:`fibonacci_sphere` spreads N up directions evenly (golden-angle spiral); the edges of
their convex hull (a Delaunay triangulation of the sphere) are the grid's neighbour graph.
The mountain pass between two grid points is the merge level of their sublevel components:
Kruskal's union–find over the grid edges weighted by the larger energy of their two ends (a
merge tree in energy order), with the grid path through the merge point.

Resolution: neighbouring points are about :math:`\sqrt{4\pi/N}` rad apart; the grid barrier
can miss a saddle by at most the energy difference across the grid edges around it, which
:attr:`GridPass.resolution_J` reports.
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from landscape.hull import HullGraph, support
from reduced.model.floor import GRAVITY

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))  # [rad]
GRID_VERSION = 1  # bump when the grid's points or triangulation change: a new cache file


def fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform unit vectors (n, 3) on the golden-angle spiral."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = GOLDEN_ANGLE * i
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _grid_edges(points: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull

    tri = ConvexHull(points).simplices
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    return np.unique(np.sort(edges, axis=1), axis=0)


def grid_cache_file(n: int) -> Path:
    """The file caching the neighbour edges of the ``n``-point grid (per user, beside the
    compiled kernels of :mod:`reduced.model.compiled`)."""
    from reduced.model.compiled import cache_dir

    return cache_dir() / f"sphere_grid_{GRID_VERSION}_{n}.npy"


@lru_cache(maxsize=4)
def sphere_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Grid points (n, 3) and the unique neighbour edges (E, 2) of their triangulation.

    The triangulation is computed once per user and read back from :func:`grid_cache_file`
    afterwards (written atomically; an unreadable file is computed again).
    """
    points = fibonacci_sphere(n)
    path = grid_cache_file(n)
    try:
        edges = np.load(path, allow_pickle=False)
        if edges.ndim == 2 and edges.shape[1] == 2 and edges.dtype.kind == "i":
            return points, edges
    except (OSError, ValueError):
        pass  # not cached yet, or a damaged file: compute it again
    edges = _grid_edges(points)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npy", delete=False) as fh:
            np.save(fh, edges)
        os.replace(fh.name, path)
    except OSError:
        pass  # a read-only cache only costs the recomputation
    return points, edges


@dataclass
class GridPass:
    """The mountain pass between two grid points, on the grid.

    Attributes:
        level_J: Energy at the grid saddle [J].
        saddle_up: Up direction of the grid saddle point (3,).
        path_up: Up directions of the grid path (N, 3) through the saddle.
        resolution_J: Largest energy difference along grid edges at the saddle point [J].
        n_points: Number of grid points.
    """

    level_J: float  # noqa: N815
    saddle_up: np.ndarray
    path_up: np.ndarray
    resolution_J: float  # noqa: N815
    n_points: int


def grid_energy(shape: HullGraph | np.ndarray, mass: float, up: np.ndarray) -> np.ndarray:
    """U = m g h [J] at grid up directions: the heights of a hull graph (exact for curved
    pieces, :meth:`~landscape.hull.HullGraph.height`) or the support of hull vertices."""
    if isinstance(shape, HullGraph):
        return mass * GRAVITY * shape.height(up)
    return mass * GRAVITY * support(shape, up)


def grid_pass(
    shape: HullGraph | np.ndarray,
    mass: float,
    start_up: np.ndarray,
    target_up: np.ndarray,
    n: int = 40_000,
) -> GridPass:
    """Grid mountain pass between the grid points nearest ``start_up`` and ``target_up``."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

    points, edges = sphere_grid(n)
    energy = grid_energy(shape, mass, points)
    start = int(np.argmax(points @ start_up))
    target = int(np.argmax(points @ target_up))
    weight = np.maximum(energy[edges[:, 0]], energy[edges[:, 1]])
    # shift to keep every weight > 0 (csgraph drops zeros); order is all that matters
    graph = coo_matrix((weight - weight.min() + 1.0, (edges[:, 0], edges[:, 1])), shape=(n, n))
    tree = minimum_spanning_tree(graph.tocsr())
    _, pred = breadth_first_order(tree, start, directed=False, return_predecessors=True)
    path = [target]
    while path[-1] != start:
        path.append(int(pred[path[-1]]))
    path = np.array(path[::-1])
    top = int(path[np.argmax(energy[path])])
    around = edges[(edges[:, 0] == top) | (edges[:, 1] == top)]
    resolution = float(np.max(np.abs(energy[around[:, 0]] - energy[around[:, 1]])))
    return GridPass(float(energy[top]), points[top], points[path], resolution, n)
