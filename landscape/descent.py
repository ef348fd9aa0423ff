r"""Exact steepest descent of the CoM height on the sphere: how a rigid shape tips to rest.

**State.** The world's up direction u, in the head frame (a unit vector, continuous on the
sphere); the down direction is d = −u and, with p_i the bounding points relative to the CoM,
the CoM height is the support function :math:`h(d) = \max_i d\cdot p_i`
(:mod:`landscape.energy`).

**Physics.** Quasi-statically (slow gait, heavy damping, no slip) the body keeps its contact
face while that face is a face of the hull that holds the CoM's projection; when it stops
being one it tips, and tipping is the steepest descent of h on the sphere: on one contact
point the body pivots in the vertical plane through the CoM, on two it rotates about their
edge, until the next point touches down.

**Descent (exact, event-driven).** The steepest-descent direction is −g, g the minimum-norm
point of the convex hull of the active points' components across d (the CoM's foot is the
origin). Along the great circle d cos s + e sin s every d·p_j is a sinusoid in s and the
direction stays the steepest one until a new point touches down, so each arc is taken to that
exact angle,

.. math:: s_j = \operatorname{atan2}\big(h - d\cdot p_j,\ e\cdot p_j + |g|\big),
          \qquad d \leftarrow d\cos s + e \sin s, \quad e = -g/|g|,

and the descent stops where the foot lies inside the active points' hull (a face rest state,
a strict local minimum of h). No step size, no tolerance on the energy: only ties within
:data:`ACTIVE_TOL` count as contacts. Per time step the contact triangle is first kept if it
is still a hull face holding the foot (one pass over the points); otherwise the descent starts
from that triangle's normal in the new shape (the contact held until some instant of the
step; the start is that instant's nearest sample). Points inside their own link's hull can
never touch down and are dropped (:attr:`reduced.model.RobotModel.extreme_points`). In
:func:`follow` trials advance independently (one arc per tipping trial per pass), so the
batch is not held up by the trial with the longest tipping sequence.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from reduced.errors import SelfRightError

ACTIVE_TOL = 1e-10  # [m] points this close to the lowest are in contact
GRAD_TOL = 1e-12  # [m] a minimum-norm subgradient this short is zero (the foot is on the face)
MAX_EVENTS = 10_000  # touch-down events one descent may take before it is called stuck


class RolloutError(SelfRightError):
    """A quasi-static rollout cannot be run (bad arguments, or a descent that does not settle)."""


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross costs more for small batches)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def _tangent_basis(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (n, 3) completing unit vectors d (n, 3) to right-handed frames."""
    helper = np.where((np.abs(d[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    e1 = _cross(d, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, _cross(d, e1)


def _min_norm(t: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm point g (n, 2) of the hull of 2-D points t (n, k, 2) where mask, and
    whether the origin lies strictly inside that hull (every angular gap below π)."""
    a, ab = t[:, :, None, :], t[:, None, :, :] - t[:, :, None, :]
    den = np.sum(ab * ab, axis=-1)
    lam = np.clip(-np.sum(a * ab, axis=-1) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    pts = a + lam[..., None] * ab  # nearest point of every segment [t_i, t_j]
    n2 = np.where(mask[:, :, None] & mask[:, None, :], np.sum(pts * pts, axis=-1), np.inf)
    m = len(t)
    best = np.argmin(n2.reshape(m, -1), axis=1)
    g = pts.reshape(m, -1, 2)[np.arange(m), best]
    ang = np.sort(np.where(mask, np.arctan2(t[..., 1], t[..., 0]), 4.0), axis=1)
    count = mask.sum(axis=1)
    gaps = np.where(np.arange(t.shape[1] - 1) < (count - 1)[:, None], np.diff(ang, axis=1), 0.0)
    wrap = ang[:, 0] + 2.0 * math.pi - ang[np.arange(m), count - 1]
    inside = np.maximum(gaps.max(axis=1, initial=0.0), wrap) < math.pi
    return g, inside


_TRIANGLES = np.array(
    [(i, j, k) for i in range(8) for j in range(i + 1, 8) for k in range(j + 1, 8)]
)


def _contact_triangle(t: np.ndarray, mask: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Per row, three contact point indices whose triangle holds the foot (origin), or −1."""
    k = min(t.shape[1], 8)
    tri = _TRIANGLES[_TRIANGLES.max(axis=1) < k]
    out = np.full((len(t), 3), -1)
    if len(tri) == 0:
        return out
    p = t[:, tri]  # (n, C, 3, 2)
    q = np.roll(p, -1, axis=2)
    side = p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]  # (b − a) × (−a) = a × b
    ok = np.all(mask[:, tri], axis=2) & (np.all(side > 0, axis=2) | np.all(side < 0, axis=2))
    found = ok.any(axis=1)
    first = np.argmax(ok, axis=1)
    out[found] = np.take_along_axis(cols[found], tri[first[found]], axis=1)
    return out


def _active_columns(v: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns of the points in contact, highest first (n, k), and which of them are."""
    rows, cols = np.nonzero(v >= (h - ACTIVE_TOL)[:, None])
    count = np.bincount(rows, minlength=len(v))
    k = int(count.max())
    rank = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
    out = np.zeros((len(v), k), dtype=int)
    mask = np.zeros((len(v), k), dtype=bool)
    out[rows, rank], mask[rows, rank] = cols, True
    if k > 3:  # order ties by height so that the contact triangle is sought among the highest
        order = np.argsort(-np.where(mask, np.take_along_axis(v, out, axis=1), -np.inf), axis=1)
        out, mask = np.take_along_axis(out, order, 1), np.take_along_axis(mask, order, 1)
    return out, mask


def _descent_step(X: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One arc of the exact descent for each row: the new down directions (n, 3) (unchanged
    where the row is at rest), whether it is at rest, and its contact triangle (−1 if not)."""
    v = np.einsum("npi,ni->np", X, d)
    h = v.max(axis=1)
    n = len(d)
    e1, e2 = _tangent_basis(d)
    g = np.empty((n, 2))
    inside = np.empty(n, dtype=bool)
    tri = np.full((n, 3), -1)
    contact = v >= (h - ACTIVE_TOL)[:, None]
    few = contact.sum(axis=1) <= 3
    for group in (few, ~few):  # ties of many coplanar points are few: pay apart
        idx = np.flatnonzero(group)
        if not len(idx):
            continue
        cols, mask = _active_columns(v[idx], h[idx])
        pa = X[idx[:, None], cols]
        t = np.stack(
            [np.einsum("nki,ni->nk", pa, e1[idx]), np.einsum("nki,ni->nk", pa, e2[idx])], -1
        )
        g_group, inside_group = _min_norm(t, mask)
        rest = inside_group | (np.linalg.norm(g_group, axis=1) < GRAD_TOL)
        g[idx], inside[idx] = g_group, inside_group
        if rest.any():
            tri[idx[rest]] = _contact_triangle(t[rest], mask[rest], cols[rest])
    gnorm = np.linalg.norm(g, axis=1)
    stop = inside | (gnorm < GRAD_TOL)
    out = d.copy()
    move = np.flatnonzero(~stop)
    if len(move):
        every = len(move) == n  # usually: skip the copies
        Xm, vm, hm, dm = (X, v, h, d) if every else (X[move], v[move], h[move], d[move])
        gm = gnorm[move, None]
        e = -(g[move, :1] * e1[move] + g[move, 1:] * e2[move]) / gm
        y, x = hm[:, None] - vm, np.einsum("npi,ni->np", Xm, e) + gm
        low = ~contact if every else ~contact[move]
        # the first touch-down, min atan2(y, x) over low points (y > 0), is at the largest
        # x / y: atan2 is taken only where x / y is within rounding of it (same minimum)
        cot = np.where(low, x / np.where(low, y, 1.0), -np.inf)
        best = cot.max(axis=1, keepdims=True)
        near = low & (cot >= best - 1e-9 * (np.abs(best) + 1.0))
        rise = np.full(y.shape, np.inf)
        rise[near] = np.arctan2(y[near], x[near])
        bottom = math.pi - np.arctan2(gm[:, 0], hm)  # h would rise again past here
        s = np.minimum(rise.min(axis=1), bottom)[:, None]
        new = dm * np.cos(s) + e * np.sin(s)
        out[move] = new / np.linalg.norm(new, axis=1, keepdims=True)
    return out, stop, tri


def descend(points: np.ndarray, down: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Steepest descent of h(d) = max_i d·p_i on the sphere to the rest state of each row.

    Args:
        points: Bounding points relative to the CoM (n, P, 3) [m].
        down: Starting down directions (n, 3) [unit].

    Returns:
        Down directions at rest (n, 3), and per row three contact point indices whose
        triangle holds the CoM's foot (−1 when none was found among the first eight).

    Raises:
        RolloutError: a descent took more than :data:`MAX_EVENTS` touch-downs.
    """
    d = np.array(down, dtype=float)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tri = np.full((len(d), 3), -1)
    todo = np.arange(len(d))
    for _ in range(MAX_EVENTS):
        if todo.size == 0:
            return d, tri
        d[todo], stop, tri[todo] = _descent_step(points[todo], d[todo])
        todo = todo[~stop]
    raise RolloutError(f"descent did not settle after {MAX_EVENTS} touch-downs")


def _keep_contact(points: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Whether each row's contact triangle is still a hull face holding the CoM's foot; the
    outward normal of the triangle's plane (n, 3); whether that triangle exists.

    When the contact does not hold any more, the descent starts from the triangle's new
    normal: the body rested on it up to some instant of the last step, and this is the
    closest sample of that instant (within one step, like every other event)."""
    rows = np.arange(len(tri))[:, None]
    A, B, C = np.moveaxis(points[rows, np.maximum(tri, 0)], 1, 0)
    n = _cross(B - A, C - A)
    norm = np.linalg.norm(n, axis=1)
    n = n / np.where(norm > 0, norm, 1.0)[:, None]
    h = np.einsum("ni,ni->n", n, A)
    n *= np.where(h < 0, -1.0, 1.0)[:, None]
    h = np.abs(h)
    top = np.einsum("npi,ni->np", points, n).max(axis=1)
    foot = h[:, None] * n
    sides = [np.einsum("ni,ni->n", _cross(Q - P, foot - P), n) for P, Q in ((A, B), (B, C), (C, A))]
    inside = np.all(np.stack(sides) > 0, axis=0) | np.all(np.stack(sides) < 0, axis=0)
    valid = (tri[:, 0] >= 0) & (norm > 0)
    return valid & (top <= h + ACTIVE_TOL) & inside, n, valid


def follow(
    points: np.ndarray,
    rows: np.ndarray,
    d: np.ndarray,
    tri: np.ndarray,
    downs: np.ndarray,
    progress: Callable[[int, int], None] | None,
) -> None:
    """Follow every trial's rest state through its sequence of shapes, in place.

    Trials advance independently: each loop pass moves every resting trial to its next
    shape (keeping its contact when it still holds) and takes one descent arc for every
    trial that is tipping, so a long tipping sequence of one trial does not hold up the
    others.

    Args:
        points: Table of shapes: bounding points relative to the CoM (S, P, 3) [m].
        rows: Per trial, the table rows of its shapes in order (N, L).
        d: Down directions (N, 3) [unit] at rest in each trial's first shape; updated.
        tri: Contact triangles (N, 3) of those rest states (:func:`descend`); updated.
        downs: Filled with the down direction at rest in every shape (N, L, 3) [unit].
        progress: Called as ``progress(done, total)`` after each pass, or ``None``.

    Raises:
        RolloutError: a descent took more than :data:`MAX_EVENTS` touch-downs.
    """
    N, L = rows.shape
    at = np.zeros(N, dtype=int)  # sample each trial is at
    tipping = np.zeros(N, dtype=bool)
    arcs = np.zeros(N, dtype=int)
    while True:
        ready = np.flatnonzero(~tipping & (at < L - 1))
        if ready.size:
            at[ready] += 1
            ok, n, valid = _keep_contact(points[rows[ready, at[ready]]], tri[ready])
            d[ready[valid]] = n[valid]
            held = ready[ok]
            downs[held, at[held]] = d[held]
            tipping[ready[~ok]] = True
            arcs[ready[~ok]] = 0
        moving = np.flatnonzero(tipping)
        if moving.size:
            d[moving], stop, tri_new = _descent_step(points[rows[moving, at[moving]]], d[moving])
            done = moving[stop]
            tri[done], tipping[done] = tri_new[stop], False
            downs[done, at[done]] = d[done]
            arcs[moving] += 1
            if arcs.max() > MAX_EVENTS:
                raise RolloutError(f"descent did not settle after {MAX_EVENTS} touch-downs")
        elif not ready.size:
            return
        if progress is not None:
            progress(int(at.sum()), N * (L - 1))
