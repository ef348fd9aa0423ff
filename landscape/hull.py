r"""Exact rest states and tipping edges of one rigid shape, from its convex hull.

Work with the mirrored points :math:`q_i = -(p_i - c)` (CoM at the origin): the CoM height for
the world-up direction u is then the support function of their hull,

.. math:: h(u) = \max_i\, u\cdot q_i ,

so every *face* of hull(q) with outward unit normal n and plane offset h_F is the orientation
"up = n" in which the body lies on the corresponding face of hull(p), at CoM height h_F.

- **Faces.** Qhull triangulates; triangles whose planes agree within :data:`NORMAL_TOL` (normal,
  unit-vector components) and :data:`OFFSET_TOL` [m] are merged into one face (a max over box
  corners ties many coplanar points). Distinct faces of a convex polytope lie in distinct
  planes, so the grouping needs no adjacency: triangles are sorted by a generic scalar key of
  their plane and neighbours in that order are compared.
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
_KEY = np.array([0.5773502691896258, 0.6180339887498949, 0.5358983848622454, 1.0])  # generic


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


def _merge_faces(eq: np.ndarray, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face label of each triangle and one representative triangle per face, for many shapes.

    The faces of a convex polytope lie in distinct planes, so triangles are grouped by their
    plane alone: sorted by shape, then by a generic scalar key of the plane equation,
    consecutive triangles of one shape whose equations agree within the tolerances belong to
    one face. Labels run 0 … F − 1 over all shapes, shape by shape.
    """
    order = np.lexsort((eq @ _KEY, shape))
    srt = eq[order]
    diff = np.abs(srt[1:] - srt[:-1])
    new = (diff[:, :3].max(axis=1) >= NORMAL_TOL) | (diff[:, 3] >= OFFSET_TOL)
    new |= shape[order][1:] != shape[order][:-1]
    starts = np.concatenate([[True], new])
    label = np.empty(len(eq), dtype=int)
    label[order] = np.cumsum(starts) - 1
    return label, order[starts]


def _rowdot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", u, v)


def _hulls(q: np.ndarray) -> list[ConvexHull]:
    try:
        return [ConvexHull(qs) for qs in q]
    except QhullError as err:
        raise InvalidValue("shape", f"{q.shape[1]} points", "they span no volume") from err


def hull_graph(points: np.ndarray) -> HullGraph:
    """The face graph of one shape.

    Args:
        points: Bounding points relative to the CoM (P, 3) [m] (any fixed body frame).

    Raises:
        InvalidValue: the points span no volume (Qhull cannot build a 3-D hull).
    """
    return hull_graphs(np.asarray(points, dtype=float)[None])[0]


def hull_graphs(points: np.ndarray) -> list[HullGraph]:
    """The face graphs of S shapes, points (S, P, 3) [m]; one Qhull call per shape, the rest
    vectorised over all shapes at once.

    Raises:
        InvalidValue: the points of a shape span no volume.
    """
    q = -np.asarray(points, dtype=float)
    n_shapes, n_points = q.shape[:2]
    hulls = _hulls(q)
    n_tri = np.array([len(h.simplices) for h in hulls])
    first_tri = np.concatenate([[0], np.cumsum(n_tri)[:-1]])
    eq = np.concatenate([h.equations for h in hulls])
    shape = np.repeat(np.arange(n_shapes), n_tri)
    simp = np.concatenate([h.simplices for h in hulls]) + (shape * n_points)[:, None]
    nb = np.concatenate([h.neighbors for h in hulls]) + first_tri[shape][:, None]
    flat = q.reshape(-1, 3)
    label, rep = _merge_faces(eq, shape)
    n_faces = len(rep)
    normals, heights = eq[rep, :3], -eq[rep, 3]

    # triangle edges (t, k): the edge opposite vertex k of triangle t, between two faces
    other = nb.ravel()
    t = np.repeat(np.arange(len(simp)), 3)
    border = label[t] != label[other]
    t, other = t[border], other[border]
    k = np.tile(np.arange(3), len(simp))[border]
    a = flat[simp[t, (k + 1) % 3]]
    e = flat[simp[t, (k + 2) % 3]] - a
    e /= np.sqrt(_rowdot(e, e))[:, None]
    ca = flat[simp[t, k]] - a

    # rest states: the CoM projection h_F n_F strictly inside every border edge of its face
    face = label[t]
    inward = ca - _rowdot(ca, e)[:, None] * e
    foot = heights[face, None] * normals[face]
    margin = np.full(n_faces, np.inf)
    np.minimum.at(margin, face, _rowdot(foot - a, inward) / np.sqrt(_rowdot(inward, inward)))
    rest = margin > EDGE_TOL

    # one row per adjacent face pair (collinear pieces of one shared edge give the same row)
    lo, hi = np.minimum(face, label[other]), np.maximum(face, label[other])
    _, first = np.unique(lo * n_faces + hi, return_index=True)
    pair = np.stack([lo[first], hi[first]], axis=1)
    a, e = a[first], e[first]
    f = a - _rowdot(a, e)[:, None] * e
    n_a, n_b = normals[pair[:, 0]], normals[pair[:, 1]]
    g = _rowdot(n_a, n_b)
    r_a, r_b = _rowdot(f, n_a), _rowdot(f, n_b)
    # f = α n_a + β n_b (both normals ⊥ the edge); the top is on the arc when α, β ≥ 0
    over = (r_a - g * r_b >= -ARC_TOL) & (r_b - g * r_a >= -ARC_TOL)
    f_norm = np.sqrt(_rowdot(f, f))
    h_a, h_b = heights[pair[:, 0]], heights[pair[:, 1]]
    higher = np.where((h_a >= h_b)[:, None], n_a, n_b)
    edge_height = np.where(over, f_norm, np.maximum(h_a, h_b))
    edge_top = np.where(over[:, None], f / f_norm[:, None], higher)

    # split per shape: faces are numbered shape by shape, so are the sorted face pairs
    face_cut = np.searchsorted(shape[rep], np.arange(n_shapes + 1))
    edge_cut = np.searchsorted(pair[:, 0], face_cut)
    graphs = []
    for s, hull in enumerate(hulls):
        fs, es = slice(face_cut[s], face_cut[s + 1]), slice(edge_cut[s], edge_cut[s + 1])
        graphs.append(
            HullGraph(
                normals[fs],
                heights[fs],
                rest[fs],
                pair[es] - face_cut[s],
                edge_height[es],
                edge_top[es],
                a[es],
                q[s][hull.vertices],
            )
        )
    return graphs


def support(vertices: np.ndarray, up: np.ndarray) -> np.ndarray:
    """CoM height h(u) = max_i u·q_i [m] for up directions (..., 3) over hull vertices (V, 3)."""
    return np.max(np.asarray(up, dtype=float) @ vertices.T, axis=-1)
