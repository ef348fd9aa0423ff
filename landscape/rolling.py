r"""Exact rollout of a body with curved pieces: the descent of :mod:`landscape.descent` made exact.

A cylinder, sphere or capsule enters the hull machinery as an inscribed sampling, the
*skeleton* (:mod:`landscape.exact`); a polygon's flat can hold a body that the round piece
rolls off, so a rollout on the skeleton alone can stop where the real body rolls on. Here
every rest state of a rollout is one of the exact body, whose CoM height along the down
direction d is :math:`h(d) = \max_k h_k(d)`, :math:`h_k(d) = d\cdot c_k + r_k\lVert P_k d\rVert`
over the skeleton's exact points and the curved pieces (centre c_k, radius r_k, disc normal
a_k, P_k = I − a_k a_kᵀ; a = 0 for a ball), with the contact point
:math:`x_k(d) = c_k + r_k P_k d / \lVert P_k d\rVert` (the gradient of h_k).

**Refinement.** The exact event-driven descent runs on a polytope that grows where the body
is: the skeleton plus contact points x_k(d_i) of the pieces at the directions d_i the descent
has reached. Every such point lies on the body, so the polytope's height never exceeds h and
equals it at each d_i. At a rest state d of the polytope, every piece whose exact height
h_k(d) is more than :data:`GAP` above the polytope's adds its contact point x_k(d), and the
descent goes on from d; when no piece does, d is a rest state of a polytope whose points all
lie on the body and whose height at d is the body's within :data:`GAP`: the body rests on
contact points at most GAP above the floor. Each round bisects, or better, the arc of a
round piece that holds the body, so on a level floor a settle takes about
log₂(arc / √(8 GAP / r)) rounds (at most 16 on the 16-joint test snake over the diagram's
grid). Near a slope's rolling threshold the body creeps and the rounds grow without bound:
a settle that has not closed the gap after :data:`REFINE_ROUNDS` rounds has not settled (on
a slope a runaway, on a level floor an error, as for a descent that does not end).

**Between shapes.** A trial carries its contact triangle: skeleton points by their index and
added points as (piece, direction), which give the same material point of the piece in the
next shape as nearly as its contact point at that direction does. The triangle is kept, and
on a tilted floor the tilt carried, by :func:`landscape.follow._keep_contact` exactly as on
a polytope; the refinement then settles the new shape. A body without curved pieces never
comes here (its skeleton is exact).

Point arrays are (S, P, 3): shape, point, coordinate; one shape's, and the polytope buffers,
are (P, 3).
"""

from __future__ import annotations

import numpy as np

from landscape.descent import MAX_EVENTS, RolloutError, _descend_one, _point_dot, _scratch, _tilts
from landscape.follow import _keep_contact
from reduced.model.compiled import kernel

GAP = 1e-10  # [m] exact height above the polytope's at a rest state that ends the refinement
REFINE_ROUNDS = 256  # refinement rounds of one settle before it has not settled (docstring)

_Work = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # now, before, piece, direction


@kernel
def _work(P: int, F: int) -> _Work:
    """Polytope buffers (P + 3 + F·rounds, 3) for the shape and the one before, and the piece
    (−1 for none) and direction of each added point."""
    m = P + 3 + F * REFINE_ROUNDS
    return np.empty((m, 3)), np.empty((m, 3)), np.full(m, -1, dtype=np.int64), np.empty((m, 3))


@kernel
def _contact(
    centre: np.ndarray, axis: np.ndarray, radius: np.ndarray, k: int, d: np.ndarray
) -> tuple[float, float, float, float]:
    """Exact height h_k(d) [m] and contact point x_k(d) (three floats) of piece k of a shape
    (centres and axes (F, 3), radii (F,)); a disc seen face on touches with its centre."""
    c0, c1, c2 = centre[k, 0], centre[k, 1], centre[k, 2]
    a0, a1, a2 = axis[k, 0], axis[k, 1], axis[k, 2]
    along = d[0] * a0 + d[1] * a1 + d[2] * a2
    p0, p1, p2 = d[0] - along * a0, d[1] - along * a1, d[2] - along * a2
    norm = np.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    h = d[0] * c0 + d[1] * c1 + d[2] * c2 + radius[k] * norm
    if norm > 0.0:
        s = radius[k] / norm
        return h, c0 + s * p0, c1 + s * p1, c2 + s * p2
    return h, c0, c1, c2


@kernel
def _refine(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    W: np.ndarray,
    m: int,
    centre: np.ndarray,
    axis: np.ndarray,
    radius: np.ndarray,
    d: np.ndarray,
    tau: np.ndarray,
    tri: np.ndarray,
    piece: np.ndarray,
    direction: np.ndarray,
    scratch: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> tuple[bool, int]:
    """Settle d (3,) on the polytope W[:m] grown by the pieces' contact points until it is
    exact at d within :data:`GAP` (module docstring); returns whether every descent settled
    and the rows used. ``tri`` is the rest state's contact triangle (rows of W)."""
    flat = W.reshape(3 * len(W))
    for _ in range(REFINE_ROUNDS):
        h = -np.inf
        for p in range(m):
            v = _point_dot(flat, p, d[0], d[1], d[2])
            if v > h:
                h = v
        added = 0
        for k in range(len(radius)):
            hk, x0, x1, x2 = _contact(centre, axis, radius, k, d)
            if hk > h + GAP:  # the work buffers hold REFINE_ROUNDS rounds of every piece
                W[m, 0], W[m, 1], W[m, 2] = x0, x1, x2
                piece[m] = k
                direction[m, 0], direction[m, 1], direction[m, 2] = d[0], d[1], d[2]
                m += 1
                added += 1
        if added == 0:
            return True, m
        if not _descend_one(W[:m], d, tau, tri, scratch):
            return False, m
    return False, m


@kernel
def _place(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    W: np.ndarray,
    points: np.ndarray,
    centres: np.ndarray,
    axes: np.ndarray,
    radius: np.ndarray,
    s: int,
    cp: np.ndarray,
    cd: np.ndarray,
    tri: np.ndarray,
    piece: np.ndarray,
    direction: np.ndarray,
) -> int:
    """Fill W with shape s's skeleton (points (n, P, 3)) and the carried added corners of the
    contact triangle (pieces ``cp`` (3,), −1 for a skeleton corner, at directions ``cd``
    (3, 3)), renumbering ``tri`` to W's rows; returns the rows used."""
    X, centre, axis, P = points[s], centres[s], axes[s], points.shape[1]
    for p in range(P):
        W[p, 0], W[p, 1], W[p, 2] = X[p, 0], X[p, 1], X[p, 2]
    m = P
    for i in range(3):
        if cp[i] >= 0:
            _, x0, x1, x2 = _contact(centre, axis, radius, cp[i], cd[i])
            W[m, 0], W[m, 1], W[m, 2] = x0, x1, x2
            piece[m] = cp[i]
            direction[m, 0], direction[m, 1], direction[m, 2] = cd[i, 0], cd[i, 1], cd[i, 2]
            tri[i] = m
            m += 1
    return m


@kernel
def _carry(
    P: int,
    tri: np.ndarray,
    piece: np.ndarray,
    direction: np.ndarray,
    cp: np.ndarray,
    cd: np.ndarray,
) -> None:
    """Record the contact triangle's added corners as (piece, direction) in ``cp``, ``cd``
    (its skeleton corners keep their index in ``tri``; −1 in ``cp``)."""
    for i in range(3):
        cp[i] = -1
        if tri[i] >= P:
            cp[i] = piece[tri[i]]
            cd[i, 0], cd[i, 1], cd[i, 2] = (
                direction[tri[i], 0],
                direction[tri[i], 1],
                direction[tri[i], 2],
            )


@kernel
def _descend_exact(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    points: np.ndarray,
    centres: np.ndarray,
    axes: np.ndarray,
    radius: np.ndarray,
    d: np.ndarray,
    tau: np.ndarray,
    tri: np.ndarray,
    cp: np.ndarray,
    cd: np.ndarray,
    ok: np.ndarray,
) -> None:
    """Exact descent of every row of (n, P, 3) points with its pieces (n, F, 3) to rest, in
    place; ``ok`` (n,) says which settled."""
    P, F = points.shape[1], len(radius)
    W, _, piece, direction = _work(P, F)
    scratch = _scratch(len(W))
    for r in range(len(d)):  # cp holds −1 (no carried corner) on entry
        m = _place(W, points, centres, axes, radius, r, cp[r], cd[r], tri[r], piece, direction)
        ok[r] = _descend_one(W[:m], d[r], tau[r], tri[r], scratch)
        if ok[r]:
            ok[r], m = _refine(
                W,
                m,
                centres[r],
                axes[r],
                radius,
                d[r],
                tau[r],
                tri[r],
                piece,
                direction,
                scratch,
            )
        _carry(P, tri[r], piece, direction, cp[r], cd[r])


@kernel
def _follow_exact(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    points: np.ndarray,
    centres: np.ndarray,
    axes: np.ndarray,
    radius: np.ndarray,
    rows: np.ndarray,
    d: np.ndarray,
    tau: np.ndarray,
    tri: np.ndarray,
    cp: np.ndarray,
    cd: np.ndarray,
    downs: np.ndarray,
    ok: np.ndarray,
) -> None:
    """Follow each trial's exact rest state through its shapes ``rows`` (n, L), in place (see
    :func:`follow_exact`)."""
    P, F = points.shape[1], len(radius)
    W, B, piece, direction = _work(P, F)
    scratch = _scratch(len(W))
    for r in range(rows.shape[0]):
        dr, tr, gr = d[r], tri[r], tau[r]
        for at in range(1, rows.shape[1]):
            if ok[r]:
                now, then = rows[r, at], rows[r, at - 1]
                _place(B, points, centres, axes, radius, then, cp[r], cd[r], tr, piece, direction)
                m = _place(
                    W, points, centres, axes, radius, now, cp[r], cd[r], tr, piece, direction
                )
                if not _keep_contact(B[:m], W[:m], tr, dr, gr):
                    ok[r] = _descend_one(W[:m], dr, gr, tr, scratch)
                if ok[r]:
                    ok[r], m = _refine(
                        W,
                        m,
                        centres[now],
                        axes[now],
                        radius,
                        dr,
                        gr,
                        tr,
                        piece,
                        direction,
                        scratch,
                    )
                _carry(P, tr, piece, direction, cp[r], cd[r])
            downs[r, at, 0], downs[r, at, 1], downs[r, at, 2] = dr[0], dr[1], dr[2]


def _check_settled(settled: np.ndarray, level: np.ndarray) -> None:
    """Raise if a settle on a level floor did not end (module docstring)."""
    if np.any(level & ~settled):
        raise RolloutError(
            f"exact descent did not settle within {MAX_EVENTS} touch-downs "
            f"and {REFINE_ROUNDS} refinement rounds"
        )


def _pieces(
    centres: np.ndarray, axes: np.ndarray, radius: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.ascontiguousarray(centres, dtype=float),
        np.ascontiguousarray(axes, dtype=float),
        np.ascontiguousarray(radius, dtype=float),
    )


def descend_exact(
    points: np.ndarray,
    centres: np.ndarray,
    axes: np.ndarray,
    radius: np.ndarray,
    down: np.ndarray,
    tilt: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact quasi-static descent of each row to its rest state (see the module docstring).

    Args:
        points: The skeleton: bounding points relative to the CoM (n, P, 3) [m].
        centres: The curved pieces' centres relative to the CoM (n, F, 3) [m].
        axes: Their disc normals (n, F, 3) (zero rows for balls).
        radius: Their radii (F,) [m].
        down: Starting down directions (n, 3) [unit].
        tilt: The floor's tilt τ (n, 3) (:func:`landscape.descent.descend`), in place.

    Returns:
        Down directions at rest (n, 3); the contact triangles (n, 3) (skeleton indices where
        the carried pieces (n, 3) are −1); the carried pieces and their directions (n, 3, 3);
        whether each row settled.

    Raises:
        RolloutError: a descent on a level floor did not settle.
    """
    d = np.array(down, dtype=float)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tau, level = _tilts(tilt, len(d))
    n = len(d)
    tri = np.full((n, 3), -1, dtype=np.int64)
    cp = np.full((n, 3), -1, dtype=np.int64)
    cd = np.zeros((n, 3, 3))
    ok = np.ones(n, dtype=bool)
    X = np.ascontiguousarray(points, dtype=float)
    _descend_exact(X, *_pieces(centres, axes, radius), d, tau, tri, cp, cd, ok)
    _check_settled(ok, level)
    return d, tri, cp, cd, ok


def follow_exact(
    points: np.ndarray,
    centres: np.ndarray,
    axes: np.ndarray,
    radius: np.ndarray,
    rows: np.ndarray,
    state: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    *,
    downs: np.ndarray,
    tilt: np.ndarray | None = None,
) -> np.ndarray:
    """Follow every trial's exact rest state through its shapes, in place
    (:func:`landscape.follow.follow` made exact).

    Args:
        points: Table of skeletons (S, P, 3) [m].
        centres, axes: The curved pieces of each table shape (S, F, 3).
        radius: Their radii (F,) [m].
        rows: Per trial, the table rows of its shapes in order (N, L).
        state: :func:`descend_exact`'s result in each trial's first shape; updated.
        downs: Filled with the down direction at rest in every shape after the first
            (N, L, 3); a trial that did not settle keeps its last one.
        tilt: The floor's tilt τ (N, 3) (``None``: level floors), in place.

    Returns:
        Whether each trial settled at every shape (N,).

    Raises:
        RolloutError: a descent on a level floor did not settle.
    """
    d, tri, cp, cd, settled = state
    tau, level = _tilts(tilt, len(d))
    ok = np.array(settled, dtype=bool)
    _follow_exact(
        np.ascontiguousarray(points, dtype=float),
        *_pieces(centres, axes, radius),
        np.ascontiguousarray(rows, dtype=np.int64),
        d,
        tau,
        tri,
        cp,
        cd,
        downs,
        ok,
    )
    _check_settled(ok, level)
    return ok
