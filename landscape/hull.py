r"""Exact rest states and tipping edges of one rigid shape, from its convex hull.

Work with the mirrored points :math:`q_i = -(p_i - c)` (CoM at the origin): the CoM height for
the world-up direction u is then the support function of their hull,

.. math:: h(u) = \max_i\, u\cdot q_i ,

so every *face* of hull(q) with outward unit normal n and plane offset h_F is the orientation
"up = n" in which the body lies on the corresponding face of hull(p), at CoM height h_F.

- **Faces.** Qhull triangulates; triangles whose planes agree within :data:`NORMAL_TOL` (normal,
  unit-vector components) and :data:`OFFSET_TOL` [m] are merged into one face (a max over box
  corners ties many coplanar points).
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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from reduced.errors import InvalidValue

NORMAL_TOL = 1e-9  # max |Δn| component for two triangles to be one face
OFFSET_TOL = 1e-9  # [m] max plane-offset difference for two triangles to be one face
EDGE_TOL = 1e-9  # [m] the CoM projection must be this far inside a face to be a rest state
ARC_TOL = 1e-12  # tolerance on the arc coefficients of the edge's top direction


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
    """

    normals: np.ndarray
    heights: np.ndarray
    rest: np.ndarray
    edges: np.ndarray
    edge_height: np.ndarray
    edge_top: np.ndarray
    edge_point: np.ndarray
    vertices: np.ndarray

    @property
    def n_faces(self) -> int:
        """Number of (merged) faces."""
        return len(self.heights)


def _merge_faces(hull: ConvexHull) -> tuple[int, np.ndarray]:
    """Face label of each triangle: connected groups of coplanar neighbours, labels 0 … F − 1."""
    eq, nb = hull.equations, hull.neighbors
    same = (np.abs(eq[:, None, :3] - eq[nb, :3]).max(axis=2) < NORMAL_TOL) & (
        np.abs(eq[:, None, 3] - eq[nb, 3]) < OFFSET_TOL
    )
    label = np.arange(len(eq))
    while True:  # min-label propagation with pointer jumping; ends after ~log(face size) steps
        new = np.minimum(label, np.where(same, label[nb], len(eq)).min(axis=1))
        new = new[new]
        if np.array_equal(new, label):
            break
        label = new
    uniq, label = np.unique(label, return_inverse=True)
    return len(uniq), label


def hull_graph(points: np.ndarray) -> HullGraph:
    """The face graph of one shape.

    Args:
        points: Bounding points relative to the CoM (P, 3) [m] (any fixed body frame).

    Raises:
        InvalidValue: the points span no volume (Qhull cannot build a 3-D hull).
    """
    q = -np.asarray(points, dtype=float)
    try:
        hull = ConvexHull(q)
    except QhullError as err:
        raise InvalidValue("shape", f"{len(q)} points", "they span no volume") from err
    n_faces, label = _merge_faces(hull)
    eq, simp, nb = hull.equations, hull.simplices, hull.neighbors
    count = np.bincount(label, minlength=n_faces).astype(float)
    normals = np.zeros((n_faces, 3))
    np.add.at(normals, label, eq[:, :3])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    heights = -np.bincount(label, weights=eq[:, 3], minlength=n_faces) / count

    # triangle edges (t, k): the edge opposite vertex k of triangle t, between two faces
    t = np.repeat(np.arange(len(simp)), 3)
    k = np.tile(np.arange(3), len(simp))
    other = nb[t, k]
    border = label[t] != label[other]
    t, k, other = t[border], k[border], other[border]
    a = q[simp[t, (k + 1) % 3]]
    b = q[simp[t, (k + 2) % 3]]
    c = q[simp[t, k]]
    e = b - a
    e /= np.linalg.norm(e, axis=1, keepdims=True)

    # rest states: the CoM projection h_F n_F strictly inside every border edge of its face
    face = label[t]
    foot = heights[face, None] * normals[face]
    inward = (c - a) - np.sum((c - a) * e, axis=1, keepdims=True) * e
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    margin = np.full(n_faces, np.inf)
    np.minimum.at(margin, face, np.sum((foot - a) * inward, axis=1))
    rest = margin > EDGE_TOL

    # one row per adjacent face pair (collinear pieces of one shared edge give the same row)
    pair = np.sort(np.stack([face, label[other]], axis=1), axis=1)
    _, first = np.unique(pair[:, 0] * n_faces + pair[:, 1], return_index=True)
    pair, a, e = pair[first], a[first], e[first]
    f = a - np.sum(a * e, axis=1, keepdims=True) * e
    n_a, n_b = normals[pair[:, 0]], normals[pair[:, 1]]
    g = np.sum(n_a * n_b, axis=1)
    r_a, r_b = np.sum(f * n_a, axis=1), np.sum(f * n_b, axis=1)
    det = 1.0 - g * g
    alpha = (r_a - g * r_b) / det
    beta = (r_b - g * r_a) / det
    over = (alpha >= -ARC_TOL) & (beta >= -ARC_TOL)
    f_norm = np.linalg.norm(f, axis=1)
    h_a, h_b = heights[pair[:, 0]], heights[pair[:, 1]]
    higher = np.where((h_a >= h_b)[:, None], n_a, n_b)
    edge_height = np.where(over, f_norm, np.maximum(h_a, h_b))
    edge_top = np.where(over[:, None], f / f_norm[:, None], higher)
    return HullGraph(normals, heights, rest, pair, edge_height, edge_top, a, q[hull.vertices])


def support(vertices: np.ndarray, up: np.ndarray) -> np.ndarray:
    """CoM height h(u) = max_i u·q_i [m] for up directions (..., 3) over hull vertices (V, 3)."""
    return np.max(np.asarray(up, dtype=float) @ vertices.T, axis=-1)
