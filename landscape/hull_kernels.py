r"""Compiled kernels of :mod:`landscape.hull`: the convex hull of each shape and its face graph.

:func:`hull_batch` runs, shape by shape, a quickhull over the (mirrored) body points and then
the face analysis of :mod:`landscape.hull` (merged faces, rest states, tipping edges), all in
one compiled pass.

**Quickhull.** An initial tetrahedron from extreme points; then, repeatedly, the point farthest
outside a triangle is added: the triangles it sees (farther above their plane than
:data:`PLANE_EPS` times the size of the cloud) are removed and the horizon is joined to it.
A point within that distance of the hull is never added, so a box face's four corners give two
coplanar triangles, not a sliver. Coplanar neighbouring triangles (each one's far vertex within
the same distance of the other's plane) form one facet, and every triangle of a facet takes
the plane of its largest triangle, as Qhull gives one plane per merged facet.

**Faces.** As before, triangles whose planes agree within ``NORMAL_TOL`` and ``OFFSET_TOL``
are one face (sorted by a generic scalar key of their plane, neighbours in that order
compared), numbered in that key order; tipping edges are sorted by their face pair.
"""

from __future__ import annotations

import numpy as np

from reduced.compiled import kernel

PLANE_EPS = 1e-13  # coplanarity slack, relative to the cloud's largest coordinate
FLAT = 1  # status of a cloud that spans no volume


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
def _plane(q: np.ndarray, a: int, b: int, c: int, out: np.ndarray) -> float:
    """Unit normal and offset of triangle (a, b, c) into ``out`` (4,); returns twice its area."""
    ux, uy, uz = q[b, 0] - q[a, 0], q[b, 1] - q[a, 1], q[b, 2] - q[a, 2]
    vx, vy, vz = q[c, 0] - q[a, 0], q[c, 1] - q[a, 1], q[c, 2] - q[a, 2]
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    norm = np.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx / norm, ny / norm, nz / norm
    mx = (q[a, 0] + q[b, 0] + q[c, 0]) / 3.0
    my = (q[a, 1] + q[b, 1] + q[c, 1]) / 3.0
    mz = (q[a, 2] + q[b, 2] + q[c, 2]) / 3.0
    out[0], out[1], out[2], out[3] = nx, ny, nz, -(nx * mx + ny * my + nz * mz)
    return norm


@kernel
def _dist(eq: np.ndarray, f: int, q: np.ndarray, p: int) -> float:
    return eq[f, 0] * q[p, 0] + eq[f, 1] * q[p, 1] + eq[f, 2] * q[p, 2] + eq[f, 3]


@kernel
def _grow(fv: np.ndarray, nb: np.ndarray, eq: np.ndarray, stamp: np.ndarray, visible: np.ndarray):
    """The face arrays with twice the room (new faces dead, stamps −1)."""
    n = len(fv)
    fv2, nb2 = np.empty((2 * n, 3), np.int64), np.empty((2 * n, 3), np.int64)
    eq2, stamp2 = np.empty((2 * n, 4)), np.empty((2 * n, 3), np.int64)
    visible2 = np.empty(2 * n, np.int64)
    for f in range(n):
        for k in range(3):
            fv2[f, k], nb2[f, k], stamp2[f, k] = fv[f, k], nb[f, k], stamp[f, k]
        for k in range(4):
            eq2[f, k] = eq[f, k]
        visible2[f] = visible[f]
    for f in range(n, 2 * n):
        stamp2[f, 0], stamp2[f, 1], stamp2[f, 2] = -1, -1, 0
    return fv2, nb2, eq2, stamp2, visible2


@kernel
def quickhull(q: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Triangulated hull of points ``q`` (P, 3): status (0, or :data:`FLAT`), triangles (T, 3)
    (counter-clockwise seen from outside), neighbours (T, 3) (across the edge opposite each
    vertex) and facet planes (T, 4) (outward unit normal n and offset, n·x + offset = 0)."""
    n_pts = q.shape[0]
    # typed indices: a literal 0 or -1 reaching a helper would compile it once more for it
    none, zero = np.int64(-1), np.int64(0)
    scale = 0.0
    for i in range(n_pts):
        for j in range(3):
            a = abs(q[i, j])
            scale = a if a > scale else scale
    eps = PLANE_EPS * (1e-300 if scale < 1e-300 else scale)
    empty = np.empty((0, 3), np.int64)
    if n_pts < 4:
        return FLAT, empty, empty, np.empty((0, 4))
    # initial tetrahedron: extremes of the widest axis, farthest from their line, from the plane
    axis, width = 0, -1.0
    for j in range(3):
        lo, hi = q[0, j], q[0, j]
        for i in range(1, n_pts):
            x = q[i, j]
            lo, hi = x if x < lo else lo, x if x > hi else hi
        if hi - lo > width:
            axis, width = j, hi - lo
    i0, i1 = zero, zero  # first minimum and first maximum along the axis
    for i in range(1, n_pts):
        if q[i, axis] < q[i0, axis]:
            i0 = i
        if q[i, axis] > q[i1, axis]:
            i1 = i
    dx, dy, dz = q[i1, 0] - q[i0, 0], q[i1, 1] - q[i0, 1], q[i1, 2] - q[i0, 2]
    i2, best = none, eps * eps
    for i in range(n_pts):
        rx, ry, rz = q[i, 0] - q[i0, 0], q[i, 1] - q[i0, 1], q[i, 2] - q[i0, 2]
        cx, cy, cz = ry * dz - rz * dy, rz * dx - rx * dz, rx * dy - ry * dx
        s = (cx * cx + cy * cy + cz * cz) / (dx * dx + dy * dy + dz * dz)
        if s > best:
            i2, best = i, s
    if i2 < 0:
        return FLAT, empty, empty, np.empty((0, 4))
    cap = 8 * n_pts
    fv, nb = np.empty((cap, 3), np.int64), np.empty((cap, 3), np.int64)
    eq = np.empty((cap, 4))
    # [visible, seen] iteration stamps, and whether the triangle is on the hull (0 or 1)
    stamp = np.empty((cap, 3), np.int64)
    for f in range(cap):
        stamp[f, 0], stamp[f, 1], stamp[f, 2] = -1, -1, 0
    visible = np.empty(cap, np.int64)
    _plane(q, i0, i1, i2, eq[0])  # the base plane, in row 0 until the tetrahedron is built
    i3, best = none, eps
    for i in range(n_pts):
        s = abs(_dist(eq, zero, q, i))
        if s > best:
            i3, best = i, s
    if i3 < 0:
        return FLAT, empty, empty, np.empty((0, 4))
    if _dist(eq, zero, q, i3) > 0.0:
        i1, i2 = i2, i1  # i3 below the base (i0, i1, i2)
    tet = ((i0, i1, i2), (i0, i3, i1), (i1, i3, i2), (i2, i3, i0))
    nbt = ((2, 3, 1), (2, 0, 3), (3, 0, 1), (1, 0, 2))
    for f in range(4):
        for k in range(3):
            fv[f, k], nb[f, k] = tet[f][k], nbt[f][k]
        _plane(q, fv[f, 0], fv[f, 1], fv[f, 2], eq[f])
        stamp[f, 2] = 1
    n_fac = 4
    owner, height = np.empty(n_pts, np.int64), np.empty(n_pts)
    active = np.empty(n_pts, np.int64)  # the points still outside, owner ≥ 0
    start_of, end_of = np.empty(n_pts, np.int64), np.empty(n_pts, np.int64)
    for i in range(n_pts):
        owner[i], height[i], start_of[i], end_of[i] = -1, 0.0, -1, -1
    n_act = 0
    for i in range(n_pts):
        if i in (i0, i1, i2, i3):
            continue
        for f in range(4):
            s = _dist(eq, f, q, i)
            if s > eps:
                owner[i], height[i] = f, s
                active[n_act] = i
                n_act += 1
                break
    h_edge = np.empty((n_pts, 3), np.int64)  # horizon: start, end, facet beyond
    it = 0
    while True:
        p, best = none, 0.0
        for j in range(n_act):
            i = active[j]
            if height[i] > best:
                p, best = i, height[i]
        if p < 0:
            break
        # visible triangles: breadth-first from the seed over neighbours that see p
        n_vis = 1
        visible[0] = owner[p]
        stamp[owner[p], 0] = it
        stamp[owner[p], 1] = it
        n_hor = 0
        k_vis = 0
        while k_vis < n_vis:
            f = visible[k_vis]
            k_vis += 1
            for k in range(3):
                g = nb[f, k]
                if stamp[g, 1] != it:
                    stamp[g, 1] = it
                    if _dist(eq, g, q, p) > eps:
                        stamp[g, 0] = it
                        visible[n_vis] = g
                        n_vis += 1
        for v in range(n_vis):
            f = visible[v]
            for k in range(3):
                g = nb[f, k]
                if stamp[g, 0] != it:
                    h_edge[n_hor, 0] = fv[f, (k + 1) % 3]
                    h_edge[n_hor, 1] = fv[f, (k + 2) % 3]
                    h_edge[n_hor, 2] = g
                    n_hor += 1
        while n_fac + n_hor > len(fv):
            fv, nb, eq, stamp, visible = _grow(fv, nb, eq, stamp, visible)
        first = n_fac
        for h in range(n_hor):
            a, b, g = h_edge[h, 0], h_edge[h, 1], h_edge[h, 2]
            nf = n_fac
            n_fac += 1
            fv[nf, 0], fv[nf, 1], fv[nf, 2] = a, b, p
            nb[nf, 2] = g
            for k in range(3):
                if fv[g, (k + 1) % 3] == b and fv[g, (k + 2) % 3] == a:
                    nb[g, k] = nf
            _plane(q, a, b, p, eq[nf])
            stamp[nf, 2] = 1
            start_of[a], end_of[b] = nf, nf
        for nf in range(first, n_fac):
            nb[nf, 0] = start_of[fv[nf, 1]]
            nb[nf, 1] = end_of[fv[nf, 0]]
        for v in range(n_vis):
            stamp[visible[v], 2] = 0
        owner[p] = -1
        kept = 0
        for j in range(n_act):
            i = active[j]
            f = owner[i]
            if f >= 0 and stamp[f, 0] == it:
                owner[i] = -1
                for nf in range(first, n_fac):
                    s = _dist(eq, nf, q, i)
                    if s > eps:
                        owner[i], height[i] = nf, s
                        break
            if owner[i] >= 0:
                active[kept] = i
                kept += 1
        n_act = kept
        it += 1
    new_index = np.empty(n_fac, np.int64)
    n_tri = 0
    for f in range(n_fac):
        new_index[f] = -1
        if stamp[f, 2] == 1:
            new_index[f] = n_tri
            n_tri += 1
    tri, nbr, plane = (
        np.empty((n_tri, 3), np.int64),
        np.empty((n_tri, 3), np.int64),
        np.empty((n_tri, 4)),
    )
    for f in range(n_fac):
        t = new_index[f]
        if t >= 0:
            for k in range(3):
                tri[t, k] = fv[f, k]
                nbr[t, k] = new_index[nb[f, k]]
            for k in range(4):
                plane[t, k] = eq[f, k]
    _facet_planes(q, tri, nbr, plane, eps)
    return 0, tri, nbr, plane


@kernel
def _root(parent: np.ndarray, i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@kernel
def _facet_planes(
    q: np.ndarray, tri: np.ndarray, nbr: np.ndarray, plane: np.ndarray, eps: float
) -> None:
    """Give every triangle the plane of the largest triangle of its facet (coplanar neighbours)."""
    n_tri = len(tri)
    parent = np.empty(n_tri, np.int64)
    for t in range(n_tri):
        parent[t] = t
    for t in range(n_tri):
        for k in range(3):
            g = nbr[t, k]
            if g > t:
                far_g = (
                    tri[g, 0] + tri[g, 1] + tri[g, 2] - tri[t, (k + 1) % 3] - tri[t, (k + 2) % 3]
                )
                if (
                    abs(_dist(plane, t, q, far_g)) <= eps
                    or abs(_dist(plane, g, q, tri[t, k])) <= eps
                ):
                    ra, rb = _root(parent, t), _root(parent, g)
                    if ra != rb:
                        parent[rb if rb > ra else ra] = rb if rb < ra else ra
    area = np.empty(n_tri)
    tmp = np.empty(4)
    for t in range(n_tri):
        area[t] = _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
    best = np.empty(n_tri, np.int64)
    for t in range(n_tri):
        best[t] = -1
    for t in range(n_tri):
        r = _root(parent, t)
        if best[r] < 0 or area[t] > area[best[r]]:
            best[r] = t
    for t in range(n_tri):
        b = best[_root(parent, t)]
        for k in range(4):
            plane[t, k] = plane[b, k]


@kernel
def _dot(u: np.ndarray, v: np.ndarray) -> float:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@kernel
def _face_graph(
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
        area[t] = _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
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
        _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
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
def hull_batch(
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
        ra, rb = _root(parent, edges[e, 0]), _root(parent, edges[e, 1])
        if ra == rb:
            continue
        parent[rb] = ra
        is_target[ra] = is_target[ra] or is_target[rb]
        if is_target[ra] and _root(parent, start) == ra:
            for t in targets:
                if _root(parent, t) == ra:
                    return edge_height[e], e, t
    return np.inf, -1, -1
