r"""Exact rest states and tipping edges of one rigid shape, from its convex hull.

Work with the mirrored points :math:`q_i = -(p_i - c)` (CoM at the origin): the CoM height for
the world-up direction u is then the support function of their hull,

.. math:: h(u) = \max_i\, u\cdot q_i ,

so every *face* of hull(q) with outward unit normal n and plane offset h_F is the orientation
"up = n" in which the body lies on the corresponding face of hull(p), at CoM height h_F.

- **Faces.** A compiled quickhull (:mod:`landscape.hull_kernels`) triangulates; triangles whose
  planes agree within :data:`NORMAL_TOL` (normal, unit-vector components) and
  :data:`OFFSET_TOL` [m] are merged into one face (a max over box corners ties many coplanar
  points), which takes the plane of its largest triangle. Distinct faces of a convex polytope
  lie in distinct planes, so the grouping needs no adjacency: triangles are sorted by a
  generic scalar key of their plane and neighbours in that order are compared.
- **Rest states.** A face is a rest state (a strict local minimum of h) when the CoM's
  projection h_F n lies inside it farther than :data:`EDGE_TOL` [m] from each of its edges.
- **Tipping edges.** Two faces A and B that share a hull edge are joined on the sphere by the
  great-circle arc from n_A to n_B (the normal cone of the edge). On it the support set is the
  edge, so h(u) = u·f with f the foot of the perpendicular from the CoM to the edge's line:
  pivoting about the edge lifts the CoM to |f| when the direction f/|f| lies on the arc (the
  CoM passes over the edge's line), otherwise h is monotone along the arc and its largest value
  is max(h_A, h_B).

Inside the normal cone of one hull vertex v, h(u) = u·v only decreases away from v/|v|, so
every sublevel set of h on the sphere is connected exactly as the face graph with these arc
maxima as edge weights: the mountain pass between two rest states is the minimax path of
this graph (see :mod:`landscape.barrier`), with no discretisation.

Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from reduced.errors import InvalidValue

if TYPE_CHECKING:
    from landscape.exact import Exact

NORMAL_TOL = 1e-9  # max |Δn| component for two triangles to be one face
OFFSET_TOL = 1e-9  # [m] max plane-offset difference for two triangles to be one face
EDGE_TOL = 1e-9  # [m] the CoM projection must be this far inside a face to be a rest state
ARC_TOL = 1e-12  # tolerance on the arc coefficients of the edge's top direction
_KEY = np.array([0.5773502691896258, 0.6180339887498949, 0.5358983848622454, 1.0])  # generic
_TOLS = np.array([NORMAL_TOL, OFFSET_TOL, EDGE_TOL, ARC_TOL])


@dataclass
class HullGraph:
    """Faces of one shape's hull (of the CoM-relative points, mirrored) and their tipping edges.

    Attributes:
        normals: World-up direction of each face's resting orientation, (F, 3), in the frame
            the points were given in (unit).
        heights: CoM height when resting on each face (F,) [m].
        rest: Whether each face is a rest state (F,).
        edges: Pairs of adjacent faces (E, 2), one row per shared hull edge.
        edge_height: Largest CoM height while tipping over each edge (E,) [m].
        edge_top: Up direction where that largest height is reached (E, 3).
        edge_point: One point of each edge (mirrored points), (E, 3) [m].
        vertices: Hull vertices (mirrored points) (V, 3) [m].
        exact: The shape's curved pieces exactly (:mod:`landscape.exact`), ``None`` when the
            points are the body itself; with them, the graph is the skeleton of the body.
    """

    normals: np.ndarray
    heights: np.ndarray
    rest: np.ndarray
    edges: np.ndarray
    edge_height: np.ndarray
    edge_top: np.ndarray
    edge_point: np.ndarray
    vertices: np.ndarray
    exact: Exact | None = None

    @property
    def n_faces(self) -> int:
        """Number of (merged) faces."""
        return len(self.heights)

    def height(self, up: np.ndarray) -> np.ndarray:
        """CoM height h(u) [m] for unit up directions (..., 3): the body's exact height when
        it has curved pieces, else the support of the hull vertices."""
        if self.exact is not None:
            return self.exact.height(up)
        return support(self.vertices, up)


def hull_graph(points: np.ndarray) -> HullGraph:
    """The face graph of one shape.

    Args:
        points: Bounding points relative to the CoM (P, 3) [m] (any fixed body frame).

    Raises:
        InvalidValue: the points span no volume (no 3-D hull).
    """
    return hull_graphs(np.asarray(points, dtype=float)[None])[0]


def hull_graphs(points: np.ndarray) -> list[HullGraph]:
    """The face graphs of S shapes, points (S, P, 3) [m], in one compiled pass
    (:func:`landscape.hull_kernels.hull_batch`).

    Raises:
        InvalidValue: the points of a shape span no volume.
    """
    from landscape.hull_kernels import hull_batch

    q = np.ascontiguousarray(-np.asarray(points, dtype=float))
    n_shapes, n_pts = q.shape[0], q.shape[1]
    max_f, max_e = n_shapes * max(2 * n_pts - 4, 1), n_shapes * max(3 * n_pts - 6, 1)
    normals, heights, rest = np.empty((max_f, 3)), np.empty(max_f), np.empty(max_f, dtype=bool)
    edges, edge_height = np.empty((max_e, 2), dtype=np.int64), np.empty(max_e)
    edge_top, edge_point = np.empty((max_e, 3)), np.empty((max_e, 3))
    vertices = np.empty(n_shapes * n_pts, dtype=np.int64)
    counts = np.zeros((n_shapes, 3), dtype=np.int64)
    out_f, out_e = (normals, heights, rest), (edges, edge_height, edge_top, edge_point)
    if hull_batch(q, _KEY, _TOLS, out_f, out_e, vertices, counts) >= 0:
        raise InvalidValue("shape", f"{n_pts} points", "they span no volume")
    cut = np.zeros((len(q) + 1, 3), dtype=int)
    np.cumsum(counts, axis=0, out=cut[1:])
    return [
        HullGraph(
            normals[f0:f1],
            heights[f0:f1],
            rest[f0:f1],
            edges[e0:e1],
            edge_height[e0:e1],
            edge_top[e0:e1],
            edge_point[e0:e1],
            q[s, vertices[v0:v1]],
        )
        for s, ((f0, e0, v0), (f1, e1, v1)) in enumerate(itertools.pairwise(cut))
    ]


def support(vertices: np.ndarray, up: np.ndarray) -> np.ndarray:
    """CoM height h(u) = max_i u·q_i [m] for up directions (..., 3) over hull vertices (V, 3)."""
    return np.max(np.asarray(up, dtype=float) @ vertices.T, axis=-1)
