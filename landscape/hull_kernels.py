r"""Compiled kernels of :mod:`landscape.hull`: the convex hull of each shape and its face graph.

:func:`hull_batch` runs, shape by shape, a quickhull over the (mirrored) body points and then
the face analysis of :mod:`landscape.hull` (merged faces, rest states, tipping edges), all in
one compiled pass.

**Quickhull** (:mod:`landscape.quickhull`): the triangulated hull of each shape, one plane per
merged facet.

**Faces.** As before, triangles whose planes agree within ``NORMAL_TOL`` and ``OFFSET_TOL``
are one face (sorted by a generic scalar key of their plane, neighbours in that order
compared), numbered in that key order; tipping edges are sorted by their face pair.

Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import numpy as np

from landscape.quickhull import find_root, plane_of, quickhull
from reduced.model.compiled import kernel


@kernel
def _argsort(keys: np.ndarray) -> np.ndarray:
    """Stable ascending order of ``keys`` (NaN last): ``np.argsort(keys, kind="mergesort")``.

    A bottom-up merge sort, written once for float64 keys so that every sort of the module
    shares one compiled instance (integer keys below 2**53 are sorted as exact floats).
    """
    n = len(keys)
    order, work = np.empty(n, np.int64), np.empty(n, np.int64)
    for i in range(n):
        order[i] = i
    width = 1
    while width < n:
        for lo in range(0, n, 2 * width):
            mid, hi = lo + width, lo + 2 * width
            mid, hi = mid if mid < n else n, hi if hi < n else n
            i, j = lo, mid
            for k in range(lo, hi):
                take_right = False
                if i == mid:
                    take_right = True
                elif j < hi:
                    a, b = keys[order[j]], keys[order[i]]
                    take_right = a < b or (b != b and a == a)
                if take_right:
                    work[k] = order[j]
                    j += 1
                else:
                    work[k] = order[i]
                    i += 1
        order, work = work, order
        width *= 2
    return order


@kernel
def _dot(u: np.ndarray, v: np.ndarray) -> float:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@kernel
def _face_graph(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    q: np.ndarray,
    tri: np.ndarray,
    nbr: np.ndarray,
    plane: np.ndarray,
    key: np.ndarray,
    tols: np.ndarray,
    out_f: tuple[np.ndarray, np.ndarray, np.ndarray],
    out_e: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    vertices: np.ndarray,
    at: np.ndarray,
) -> None:
    """The face graph of one triangulated hull (see :func:`landscape.hull.hull_graphs`).

    ``tols`` holds ``NORMAL_TOL``, ``OFFSET_TOL``, ``EDGE_TOL`` and ``ARC_TOL``. Writes, from
    the rows ``at`` = (faces, edges, vertices) on, normals and heights and rest flags of the
    faces into ``out_f``, face pairs and edge heights and tops and edge points into ``out_e``
    and the sorted vertex indices into ``vertices``; returns nothing and advances ``at`` by
    the counts written. A face's plane is that of its largest triangle.
    """
    normals, heights, rest = out_f
    pairs, edge_height, edge_top, edge_point = out_e
    f0, e0, v0 = at[0], at[1], at[2]
    normal_tol, offset_tol, edge_tol, arc_tol = tols[0], tols[1], tols[2], tols[3]
    n_tri = len(tri)
    sort_key = np.empty(n_tri)
    area = np.empty(n_tri)
    tmp = np.empty(4)
    for t in range(n_tri):
        sort_key[t] = _dot(plane[t], key) + plane[t, 3] * key[3]
        area[t] = plane_of(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
    order = _argsort(sort_key)
    label = np.empty(n_tri, np.int64)
    rep = np.empty(n_tri, np.int64)
    n_faces = 0
    for i in range(n_tri):
        t = order[i]
        new = i == 0
        if not new:
            s = order[i - 1]
            dn, d1, d2 = (
                abs(plane[t, 0] - plane[s, 0]),
                abs(plane[t, 1] - plane[s, 1]),
                abs(plane[t, 2] - plane[s, 2]),
            )
            dn = d1 if d1 > dn else dn
            dn = d2 if d2 > dn else dn
            new = dn >= normal_tol or abs(plane[t, 3] - plane[s, 3]) >= offset_tol
        if new:
            rep[n_faces] = t
            n_faces += 1
        elif area[t] > area[rep[n_faces - 1]]:
            rep[n_faces - 1] = t
        label[t] = n_faces - 1
    for f in range(n_faces):
        t = rep[f]
        plane_of(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
        for i in range(3):
            normals[f0 + f, i] = tmp[i]
        heights[f0 + f] = -tmp[3]
    # border triangle edges (t, k): opposite vertex k of triangle t, between two faces
    n_border = 0
    for t in range(n_tri):
        for k in range(3):
            if label[t] != label[nbr[t, k]]:
                n_border += 1
    code = np.empty(n_border)  # the face pair, lo · F + hi, exact as a float
    point = np.empty((n_border, 3))
    direc = np.empty((n_border, 3))
    margin = np.empty(n_faces)
    for f in range(n_faces):
        margin[f] = np.inf
    e, ca, inward, foot = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    j = 0
    for t in range(n_tri):
        for k in range(3):
            face, other = label[t], label[nbr[t, k]]
            if face == other:
                continue
            a, b, c = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3], tri[t, k]
            for i in range(3):
                e[i] = q[b, i] - q[a, i]
                ca[i] = q[c, i] - q[a, i]
            length = np.sqrt(_dot(e, e))
            for i in range(3):
                e[i] /= length
            along = _dot(ca, e)
            for i in range(3):
                inward[i] = ca[i] - along * e[i]
                foot[i] = heights[f0 + face] * normals[f0 + face, i] - q[a, i]
            x = _dot(foot, inward) / np.sqrt(_dot(inward, inward))
            margin[face] = x if x < margin[face] else margin[face]
            lo, hi = (other, face) if other < face else (face, other)
            code[j] = lo * n_faces + hi
            for i in range(3):
                point[j, i], direc[j, i] = q[a, i], e[i]
            j += 1
    for f in range(n_faces):
        rest[f0 + f] = margin[f] > edge_tol
    # one row per adjacent face pair (its first border edge), sorted by the pair
    srt = _argsort(code)
    f = np.empty(3)
    m = e0
    for i in range(n_border):
        b = srt[i]
        if i > 0 and code[b] == code[srt[i - 1]]:
            continue
        pair = int(code[b])
        lo, hi = pair // n_faces, pair % n_faces
        along = _dot(point[b], direc[b])
        for k in range(3):
            f[k] = point[b, k] - along * direc[b, k]
        n_lo, n_hi = normals[f0 + lo], normals[f0 + hi]
        h_lo, h_hi = heights[f0 + lo], heights[f0 + hi]
        gab = _dot(n_lo, n_hi)
        r_a, r_b = _dot(f, n_lo), _dot(f, n_hi)
        # f = α n_a + β n_b (both normals ⊥ the edge); the top is on the arc when α, β ≥ 0
        if r_a - gab * r_b >= -arc_tol and r_b - gab * r_a >= -arc_tol:
            f_norm = np.sqrt(_dot(f, f))
            edge_height[m] = f_norm
            for k in range(3):
                edge_top[m, k] = f[k] / f_norm
        else:
            edge_height[m] = h_hi if h_hi > h_lo else h_lo
            higher = n_lo if h_lo >= h_hi else n_hi
            for k in range(3):
                edge_top[m, k] = higher[k]
        pairs[m, 0], pairs[m, 1] = lo, hi
        for k in range(3):
            edge_point[m, k] = point[b, k]
        m += 1
    # vertices: the points where three faces meet
    first, second = np.empty(len(q), np.int64), np.empty(len(q), np.int64)
    corner = np.empty(len(q), np.bool_)
    for v in range(len(q)):
        first[v], second[v], corner[v] = -1, -1, False
    for t in range(n_tri):
        for k in range(3):
            v, lab = tri[t, k], label[t]
            if first[v] < 0:
                first[v] = lab
            elif lab != first[v] and second[v] < 0:
                second[v] = lab
            elif lab != first[v] and lab != second[v]:
                corner[v] = True
    n_v = v0
    for v in range(len(q)):
        if corner[v]:
            vertices[n_v] = v
            n_v += 1
    at[0], at[1], at[2] = f0 + n_faces, m, n_v


@kernel
def hull_batch(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    q: np.ndarray,
    key: np.ndarray,
    tols: np.ndarray,
    out_f: tuple[np.ndarray, np.ndarray, np.ndarray],
    out_e: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    vertices: np.ndarray,
    counts: np.ndarray,
) -> int:
    """:func:`quickhull` and the face graph of S clouds ``q`` (S, P, 3), concatenated.

    Fills the buffers (sized for the largest hulls of P points, see
    :func:`landscape.hull.hull_graphs`) shape by shape: ``out_f`` the faces' normals, heights
    and rest flags, ``out_e`` the tipping edges' face pairs (numbered within their shape),
    heights, tops and points, ``vertices`` the hull vertex indices, and ``counts`` (S, 3) the
    faces, tipping edges and vertices of each shape. Returns the index of the first flat
    cloud (−1 when none; the shapes from it on are not filled).
    """
    at = np.empty(3, np.int64)
    at[0], at[1], at[2] = 0, 0, 0
    for s in range(q.shape[0]):
        status, tri, nbr, plane = quickhull(q[s])
        if status != 0:
            return s
        f, e, v = at[0], at[1], at[2]
        _face_graph(q[s], tri, nbr, plane, key, tols, out_f, out_e, vertices, at)
        counts[s, 0], counts[s, 1], counts[s, 2] = at[0] - f, at[1] - e, at[2] - v
    return -1


@kernel
def minimax_pass(
    n_faces: int, edges: np.ndarray, edge_height: np.ndarray, start: int, targets: np.ndarray
) -> tuple[float, int, int]:
    """Kruskal's union–find over the tipping edges in increasing height (stable order), stopped
    as soon as face ``start``'s component holds one of ``targets``: the saddle height [m], the
    saddle edge and the first of ``targets`` reached (``inf``, −1, −1 when none is)."""
    parent = np.empty(n_faces, np.int64)
    is_target = np.empty(n_faces, np.bool_)
    for t in range(n_faces):
        parent[t], is_target[t] = t, False
    for t in targets:
        is_target[t] = True
    for e in _argsort(edge_height):
        ra, rb = find_root(parent, edges[e, 0]), find_root(parent, edges[e, 1])
        if ra == rb:
            continue
        parent[rb] = ra
        is_target[ra] = is_target[ra] or is_target[rb]
        if is_target[ra] and find_root(parent, start) == ra:
            for t in targets:
                if find_root(parent, t) == ra:
                    return edge_height[e], e, t
    return np.inf, -1, -1
