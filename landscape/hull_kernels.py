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
def _grow(fv: np.ndarray, nb: np.ndarray, eq: np.ndarray, alive: np.ndarray, stamp: np.ndarray):
    n = len(alive)
    fv2, nb2 = np.empty((2 * n, 3), np.int64), np.empty((2 * n, 3), np.int64)
    eq2, alive2 = np.empty((2 * n, 4)), np.zeros(2 * n, np.bool_)
    stamp2 = np.full((2 * n, 2), -1, np.int64)
    fv2[:n], nb2[:n], eq2[:n], alive2[:n], stamp2[:n] = fv, nb, eq, alive, stamp
    return fv2, nb2, eq2, alive2, stamp2


@kernel
def quickhull(q: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Triangulated hull of points ``q`` (P, 3): status (0, or :data:`FLAT`), triangles (T, 3)
    (counter-clockwise seen from outside), neighbours (T, 3) (across the edge opposite each
    vertex) and facet planes (T, 4) (outward unit normal n and offset, n·x + offset = 0)."""
    n_pts = q.shape[0]
    scale = 0.0
    for i in range(n_pts):
        for j in range(3):
            scale = max(scale, abs(q[i, j]))
    eps = PLANE_EPS * max(scale, 1e-300)
    empty = np.empty((0, 3), np.int64)
    if n_pts < 4:
        return FLAT, empty, empty, np.empty((0, 4))
    # initial tetrahedron: extremes of the widest axis, farthest from their line, from the plane
    axis, width = 0, -1.0
    for j in range(3):
        w = q[:, j].max() - q[:, j].min()
        if w > width:
            axis, width = j, w
    i0, i1 = int(np.argmin(q[:, axis])), int(np.argmax(q[:, axis]))
    d = q[i1] - q[i0]
    i2, best = -1, eps * eps
    for i in range(n_pts):
        rx, ry, rz = q[i, 0] - q[i0, 0], q[i, 1] - q[i0, 1], q[i, 2] - q[i0, 2]
        cx, cy, cz = ry * d[2] - rz * d[1], rz * d[0] - rx * d[2], rx * d[1] - ry * d[0]
        s = (cx * cx + cy * cy + cz * cz) / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if s > best:
            i2, best = i, s
    if i2 < 0:
        return FLAT, empty, empty, np.empty((0, 4))
    base = np.empty((1, 4))
    _plane(q, i0, i1, i2, base[0])
    i3, best = -1, eps
    for i in range(n_pts):
        s = abs(_dist(base, 0, q, i))
        if s > best:
            i3, best = i, s
    if i3 < 0:
        return FLAT, empty, empty, np.empty((0, 4))
    if _dist(base, 0, q, i3) > 0.0:
        i1, i2 = i2, i1  # i3 below the base (i0, i1, i2)
    cap = 8 * n_pts
    fv, nb = np.empty((cap, 3), np.int64), np.empty((cap, 3), np.int64)
    eq, alive = np.empty((cap, 4)), np.zeros(cap, np.bool_)
    stamp = np.full((cap, 2), -1, np.int64)  # [visible, seen] iteration stamps
    tet = ((i0, i1, i2), (i0, i3, i1), (i1, i3, i2), (i2, i3, i0))
    nbt = ((2, 3, 1), (2, 0, 3), (3, 0, 1), (1, 0, 2))
    for f in range(4):
        for k in range(3):
            fv[f, k], nb[f, k] = tet[f][k], nbt[f][k]
        _plane(q, fv[f, 0], fv[f, 1], fv[f, 2], eq[f])
        alive[f] = True
    n_fac = 4
    owner = np.full(n_pts, -1, np.int64)
    height = np.zeros(n_pts)
    active = np.empty(n_pts, np.int64)  # the points still outside, owner ≥ 0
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
    visible = np.empty(cap, np.int64)
    h_edge = np.empty((n_pts, 3), np.int64)  # horizon: start, end, facet beyond
    start_of, end_of = np.full(n_pts, -1, np.int64), np.full(n_pts, -1, np.int64)
    it = 0
    while True:
        p, best = -1, 0.0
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
        while n_fac + n_hor > len(alive):
            fv, nb, eq, alive, stamp = _grow(fv, nb, eq, alive, stamp)
            visible = np.concatenate((visible, np.empty(len(visible), np.int64)))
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
            alive[nf] = True
            start_of[a], end_of[b] = nf, nf
        for nf in range(first, n_fac):
            nb[nf, 0] = start_of[fv[nf, 1]]
            nb[nf, 1] = end_of[fv[nf, 0]]
        for v in range(n_vis):
            alive[visible[v]] = False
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
    new_index = np.full(n_fac, -1, np.int64)
    n_tri = 0
    for f in range(n_fac):
        if alive[f]:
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
            plane[t] = eq[f]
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
    parent = np.arange(n_tri)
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
                        parent[max(ra, rb)] = min(ra, rb)
    area = np.empty(n_tri)
    tmp = np.empty(4)
    for t in range(n_tri):
        area[t] = _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
    best = np.full(n_tri, -1, np.int64)
    for t in range(n_tri):
        r = _root(parent, t)
        if best[r] < 0 or area[t] > area[best[r]]:
            best[r] = t
    for t in range(n_tri):
        plane[t] = plane[best[_root(parent, t)]]


@kernel
def _dot(u: np.ndarray, v: np.ndarray) -> float:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@kernel
def face_graph(
    q: np.ndarray,
    tri: np.ndarray,
    nbr: np.ndarray,
    plane: np.ndarray,
    key: np.ndarray,
    tols: np.ndarray,
):
    """The face graph of one triangulated hull (see :func:`landscape.hull.hull_graphs`).

    ``tols`` holds ``NORMAL_TOL``, ``OFFSET_TOL``, ``EDGE_TOL`` and ``ARC_TOL``. Returns
    normals (F, 3), heights (F,), rest flags (F,), face pairs (E, 2), edge heights (E,), tops
    (E, 3), edge points (E, 3) and the vertex indices (V,), sorted. A face's plane is that of
    its largest triangle.
    """
    normal_tol, offset_tol, edge_tol, arc_tol = tols[0], tols[1], tols[2], tols[3]
    n_tri = len(tri)
    sort_key = np.empty(n_tri)
    area = np.empty(n_tri)
    tmp = np.empty(4)
    for t in range(n_tri):
        sort_key[t] = _dot(plane[t], key) + plane[t, 3] * key[3]
        area[t] = _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
    order = np.argsort(sort_key, kind="mergesort")
    label = np.empty(n_tri, np.int64)
    rep = np.empty(n_tri, np.int64)
    n_faces = 0
    for i in range(n_tri):
        t = order[i]
        new = i == 0
        if not new:
            s = order[i - 1]
            dn = max(
                abs(plane[t, 0] - plane[s, 0]),
                abs(plane[t, 1] - plane[s, 1]),
                abs(plane[t, 2] - plane[s, 2]),
            )
            new = dn >= normal_tol or abs(plane[t, 3] - plane[s, 3]) >= offset_tol
        if new:
            rep[n_faces] = t
            n_faces += 1
        elif area[t] > area[rep[n_faces - 1]]:
            rep[n_faces - 1] = t
        label[t] = n_faces - 1
    normals = np.empty((n_faces, 3))
    heights = np.empty(n_faces)
    for f in range(n_faces):
        t = rep[f]
        _plane(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
        normals[f, 0], normals[f, 1], normals[f, 2], heights[f] = tmp[0], tmp[1], tmp[2], -tmp[3]
    # border triangle edges (t, k): opposite vertex k of triangle t, between two faces
    n_border = 0
    for t in range(n_tri):
        for k in range(3):
            if label[t] != label[nbr[t, k]]:
                n_border += 1
    code = np.empty(n_border, np.int64)
    point = np.empty((n_border, 3))
    direc = np.empty((n_border, 3))
    margin = np.full(n_faces, np.inf)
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
                foot[i] = heights[face] * normals[face, i] - q[a, i]
            margin[face] = min(margin[face], _dot(foot, inward) / np.sqrt(_dot(inward, inward)))
            code[j] = min(face, other) * n_faces + max(face, other)
            for i in range(3):
                point[j, i], direc[j, i] = q[a, i], e[i]
            j += 1
    rest = margin > edge_tol
    # one row per adjacent face pair (its first border edge), sorted by the pair
    srt = np.argsort(code, kind="mergesort")
    n_edges = 0
    for i in range(n_border):
        if i == 0 or code[srt[i]] != code[srt[i - 1]]:
            n_edges += 1
    pairs = np.empty((n_edges, 2), np.int64)
    edge_height, edge_top = np.empty(n_edges), np.empty((n_edges, 3))
    edge_point = np.empty((n_edges, 3))
    f = np.empty(3)
    m = 0
    for i in range(n_border):
        b = srt[i]
        if i > 0 and code[b] == code[srt[i - 1]]:
            continue
        lo, hi = code[b] // n_faces, code[b] % n_faces
        along = _dot(point[b], direc[b])
        for k in range(3):
            f[k] = point[b, k] - along * direc[b, k]
        gab = _dot(normals[lo], normals[hi])
        r_a, r_b = _dot(f, normals[lo]), _dot(f, normals[hi])
        # f = α n_a + β n_b (both normals ⊥ the edge); the top is on the arc when α, β ≥ 0
        if r_a - gab * r_b >= -arc_tol and r_b - gab * r_a >= -arc_tol:
            f_norm = np.sqrt(_dot(f, f))
            edge_height[m] = f_norm
            for k in range(3):
                edge_top[m, k] = f[k] / f_norm
        else:
            edge_height[m] = max(heights[lo], heights[hi])
            higher = lo if heights[lo] >= heights[hi] else hi
            for k in range(3):
                edge_top[m, k] = normals[higher, k]
        pairs[m, 0], pairs[m, 1] = lo, hi
        for k in range(3):
            edge_point[m, k] = point[b, k]
        m += 1
    # vertices: the points where three faces meet
    first = np.full(len(q), -1, np.int64)
    second = np.full(len(q), -1, np.int64)
    corner = np.zeros(len(q), np.bool_)
    for t in range(n_tri):
        for k in range(3):
            v, lab = tri[t, k], label[t]
            if first[v] < 0:
                first[v] = lab
            elif lab != first[v] and second[v] < 0:
                second[v] = lab
            elif lab != first[v] and lab != second[v]:
                corner[v] = True
    vertices = np.flatnonzero(corner)
    return normals, heights, rest, pairs, edge_height, edge_top, edge_point, vertices


@kernel
def hull_batch(q: np.ndarray, key: np.ndarray, tols: np.ndarray):
    """:func:`quickhull` and :func:`face_graph` of S clouds ``q`` (S, P, 3), concatenated.

    Returns the index of the first flat cloud (−1 when none), the counts (S, 3) of faces,
    tipping edges and vertices of each shape, and the eight arrays of :func:`face_graph`
    stacked shape by shape (face pairs numbered within their shape).
    """
    n_shapes, n_pts = q.shape[0], q.shape[1]
    max_f, max_e = max(2 * n_pts - 4, 1), max(3 * n_pts - 6, 1)
    counts = np.zeros((n_shapes, 3), np.int64)
    normals, heights = np.empty((n_shapes * max_f, 3)), np.empty(n_shapes * max_f)
    rest = np.empty(n_shapes * max_f, np.bool_)
    pairs, edge_height = np.empty((n_shapes * max_e, 2), np.int64), np.empty(n_shapes * max_e)
    edge_top, edge_point = np.empty((n_shapes * max_e, 3)), np.empty((n_shapes * max_e, 3))
    vertices = np.empty(n_shapes * n_pts, np.int64)
    nf = ne = nv = 0
    for s in range(n_shapes):
        status, tri, nbr, plane = quickhull(q[s])
        if status != 0:
            return (
                s,
                counts,
                normals[:0],
                heights[:0],
                rest[:0],
                pairs[:0],
                edge_height[:0],
                edge_top[:0],
                edge_point[:0],
                vertices[:0],
            )
        g = face_graph(q[s], tri, nbr, plane, key, tols)
        f, e, v = len(g[1]), len(g[3]), len(g[7])
        normals[nf : nf + f], heights[nf : nf + f], rest[nf : nf + f] = g[0], g[1], g[2]
        pairs[ne : ne + e], edge_height[ne : ne + e] = g[3], g[4]
        edge_top[ne : ne + e], edge_point[ne : ne + e] = g[5], g[6]
        vertices[nv : nv + v] = g[7]
        counts[s, 0], counts[s, 1], counts[s, 2] = f, e, v
        nf, ne, nv = nf + f, ne + e, nv + v
    return (
        -1,
        counts,
        normals[:nf],
        heights[:nf],
        rest[:nf],
        pairs[:ne],
        edge_height[:ne],
        edge_top[:ne],
        edge_point[:ne],
        vertices[:nv],
    )


@kernel
def minimax_pass(
    n_faces: int, edges: np.ndarray, edge_height: np.ndarray, start: int, targets: np.ndarray
) -> tuple[float, int, int]:
    """Kruskal's union–find over the tipping edges in increasing height (stable order), stopped
    as soon as face ``start``'s component holds one of ``targets``: the saddle height [m], the
    saddle edge and the first of ``targets`` reached (``inf``, −1, −1 when none is)."""
    parent = np.arange(n_faces)
    is_target = np.zeros(n_faces, np.bool_)
    for t in targets:
        is_target[t] = True
    for e in np.argsort(edge_height, kind="mergesort"):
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
