r"""Compiled convex hull of a point cloud (quickhull), for :mod:`landscape.hull_kernels`.

An initial tetrahedron from extreme points; then, repeatedly, the point farthest outside a
triangle is added: the triangles it sees (farther above their plane than :data:`PLANE_EPS`
times the size of the cloud) are removed and the horizon is joined to it. A point within that
distance of the hull is never added, so a box face's four corners give two coplanar
triangles, not a sliver. Coplanar neighbouring triangles (each one's far vertex within the
same distance of the other's plane) form one facet, and every triangle of a facet takes the
plane of its largest triangle, as Qhull gives one plane per merged facet.

Point arrays are (P, 3): point, coordinate (one shape of the toolkit's (S, P, 3)).
"""

from __future__ import annotations

import numpy as np

from reduced.model.compiled import kernel

PLANE_EPS = 1e-13  # coplanarity slack, relative to the cloud's largest coordinate
FLAT = 1  # status of a cloud that spans no volume


@kernel
def plane_of(q: np.ndarray, a: int, b: int, c: int, out: np.ndarray) -> float:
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
    plane_of(q, i0, i1, i2, eq[0])  # the base plane, in row 0 until the tetrahedron is built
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
        plane_of(q, fv[f, 0], fv[f, 1], fv[f, 2], eq[f])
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
            plane_of(q, a, b, p, eq[nf])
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
def find_root(parent: np.ndarray, i: int) -> int:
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
                    ra, rb = find_root(parent, t), find_root(parent, g)
                    if ra != rb:
                        parent[rb if rb > ra else ra] = rb if rb < ra else ra
    area = np.empty(n_tri)
    tmp = np.empty(4)
    for t in range(n_tri):
        area[t] = plane_of(q, tri[t, 0], tri[t, 1], tri[t, 2], tmp)
    best = np.empty(n_tri, np.int64)
    for t in range(n_tri):
        best[t] = -1
    for t in range(n_tri):
        r = find_root(parent, t)
        if best[r] < 0 or area[t] > area[best[r]]:
            best[r] = t
    for t in range(n_tri):
        b = best[find_root(parent, t)]
        for k in range(4):
            plane[t, k] = plane[b, k]
