r"""Following a rest state through the shapes of a gait: the contact kept, or the descent.

A trial's body changes shape step by step; at each new shape its rest state either holds or
the body tips to the next one (:mod:`landscape.descent`). Per time step the contact triangle
is first kept if it is still a hull face holding the gravity line's foot (one pass over the
points); otherwise the descent starts from that triangle's normal in the new shape (the
contact held until some instant of the step; the start is that instant's nearest sample).

**Tilted floor.** Between shapes the body's yaw keeps its contact triangle's place on the
floor as nearly as the triangle's change of shape allows (no slip: the best-fitting rotation
of its corners), and the tilt τ turns with it (:func:`_carry_tilt`).

The kernels are :func:`reduced.model.compiled.kernel` functions, one trial at a time, as the
descent's. Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import math

import numpy as np

from landscape.descent import (
    ACTIVE_TOL,
    _check_settled,
    _descend_one,
    _orthogonalise,
    _point_dot,
    _scratch,
    _tilts,
)
from reduced.model.compiled import kernel


@kernel
def _carry_tilt(
    before: np.ndarray,
    X: np.ndarray,
    tri: np.ndarray,
    d: np.ndarray,
    n: np.ndarray,
    tau: np.ndarray,
) -> None:
    """Turn τ (3,) in place from the rest state d (3,) of the shape ``before`` (P, 3) to the
    contact triangle ``tri``'s unit normal n (3,) in X (P, 3): by the minimal rotation taking
    d to n, then about n by the angle that best maps the triangle's corners (about their
    centroid, across n) in ``before`` onto those in X — a rotation of the whole triangle, so it
    does not depend on the order of its corners and mirrors with the body."""
    c = d[0] * n[0] + d[1] * n[1] + d[2] * n[2]
    if not c > -0.5:  # a rest state's contact face turns little in one step: not this one
        _orthogonalise(tau, n)
        return
    k0, k1, k2 = d[1] * n[2] - d[2] * n[1], d[2] * n[0] - d[0] * n[2], d[0] * n[1] - d[1] * n[0]
    inv = 1.0 / (1.0 + c)
    b0 = (before[tri[0], 0] + before[tri[1], 0] + before[tri[2], 0]) / 3.0
    b1 = (before[tri[0], 1] + before[tri[1], 1] + before[tri[2], 1]) / 3.0
    b2 = (before[tri[0], 2] + before[tri[1], 2] + before[tri[2], 2]) / 3.0
    x0 = (X[tri[0], 0] + X[tri[1], 0] + X[tri[2], 0]) / 3.0
    x1 = (X[tri[0], 1] + X[tri[1], 1] + X[tri[2], 1]) / 3.0
    x2 = (X[tri[0], 2] + X[tri[1], 2] + X[tri[2], 2]) / 3.0
    dot, cross = 0.0, 0.0
    for m in range(3):
        i = tri[m]
        w0, w1, w2 = before[i, 0] - b0, before[i, 1] - b1, before[i, 2] - b2
        kw = (k0 * w0 + k1 * w1 + k2 * w2) * inv  # w turned by the minimal rotation d → n
        p0 = c * w0 + (k1 * w2 - k2 * w1) + k0 * kw
        p1 = c * w1 + (k2 * w0 - k0 * w2) + k1 * kw
        p2 = c * w2 + (k0 * w1 - k1 * w0) + k2 * kw
        q0, q1, q2 = X[i, 0] - x0, X[i, 1] - x1, X[i, 2] - x2
        dot += p0 * q0 + p1 * q1 + p2 * q2
        cross += (
            n[0] * (p1 * q2 - p2 * q1) + n[1] * (p2 * q0 - p0 * q2) + n[2] * (p0 * q1 - p1 * q0)
        )
    kt = (k0 * tau[0] + k1 * tau[1] + k2 * tau[2]) * inv
    t0 = c * tau[0] + (k1 * tau[2] - k2 * tau[1]) + k0 * kt
    t1 = c * tau[1] + (k2 * tau[0] - k0 * tau[2]) + k1 * kt
    t2 = c * tau[2] + (k0 * tau[1] - k1 * tau[0]) + k2 * kt
    norm = math.sqrt(dot * dot + cross * cross)
    cs, sn = (dot / norm, cross / norm) if norm > 0.0 else (1.0, 0.0)
    tau[0] = t0 * cs + (n[1] * t2 - n[2] * t1) * sn
    tau[1] = t1 * cs + (n[2] * t0 - n[0] * t2) * sn
    tau[2] = t2 * cs + (n[0] * t1 - n[1] * t0) * sn
    _orthogonalise(tau, n)


@kernel
def _keep_contact(
    before: np.ndarray, X: np.ndarray, tri: np.ndarray, d: np.ndarray, tau: np.ndarray
) -> bool:
    """Whether the contact triangle ``tri`` is still a hull face of X (P, 3) holding the foot
    of the gravity line (the CoM's foot h·d plus h·τ). Where the triangle exists, d becomes the
    outward normal of its plane: when the contact does not hold any more, the descent starts
    from there (the body rested on it up to some instant of the last step, and this is the
    closest sample of that instant, within one step like every other event). On a tilted
    floor τ turns with it (:func:`_carry_tilt`: the contact triangle keeps its place on the
    floor, no slip, as nearly as its change of shape since ``before`` allows)."""
    if tri[0] < 0:
        return False
    a, b, c = tri[0], tri[1], tri[2]
    u0, u1, u2 = X[b, 0] - X[a, 0], X[b, 1] - X[a, 1], X[b, 2] - X[a, 2]
    w0, w1, w2 = X[c, 0] - X[a, 0], X[c, 1] - X[a, 1], X[c, 2] - X[a, 2]
    n0, n1, n2 = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
    norm = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    if not norm > 0.0:
        return False
    n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
    h = n0 * X[a, 0] + n1 * X[a, 1] + n2 * X[a, 2]
    if h < 0.0:
        n0, n1, n2, h = -n0, -n1, -n2, -h
    f0, f1, f2 = h * n0, h * n1, h * n2
    if tau[0] != 0.0 or tau[1] != 0.0 or tau[2] != 0.0:
        normal = np.array((n0, n1, n2))
        _carry_tilt(before, X, tri, d, normal, tau)
        f0, f1, f2 = h * (n0 + tau[0]), h * (n1 + tau[1]), h * (n2 + tau[2])
    d[0], d[1], d[2] = n0, n1, n2
    lim = h + ACTIVE_TOL
    above = False
    flat = X.reshape(3 * len(X))
    for p in range(len(X)):  # a boolean reduction: vectorised
        above |= _point_dot(flat, p, n0, n1, n2) > lim
    if above:
        return False
    positive, negative = True, True
    for i, j in ((a, b), (b, c), (c, a)):
        q0, q1, q2 = X[j, 0] - X[i, 0], X[j, 1] - X[i, 1], X[j, 2] - X[i, 2]
        r0, r1, r2 = f0 - X[i, 0], f1 - X[i, 1], f2 - X[i, 2]
        side = (q1 * r2 - q2 * r1) * n0 + (q2 * r0 - q0 * r2) * n1 + (q0 * r1 - q1 * r0) * n2
        positive &= side > 0.0
        negative &= side < 0.0
    return positive or negative


@kernel
def _follow(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    points: np.ndarray,
    rows: np.ndarray,
    d: np.ndarray,
    tau: np.ndarray,
    tri: np.ndarray,
    downs: np.ndarray,
    ok: np.ndarray,
) -> None:
    """Follow each trial's rest state through its shapes ``rows`` (n, L), in place (see
    :func:`follow`); a trial whose descent does not settle keeps its last down direction."""
    scratch = _scratch(points.shape[1])
    for r in range(rows.shape[0]):
        dr, tr, gr = d[r], tri[r], tau[r]
        for at in range(1, rows.shape[1]):
            if ok[r]:
                X = points[rows[r, at]]
                if not _keep_contact(points[rows[r, at - 1]], X, tr, dr, gr):
                    ok[r] = _descend_one(X, dr, gr, tr, scratch)
            downs[r, at, 0], downs[r, at, 1], downs[r, at, 2] = dr[0], dr[1], dr[2]


def follow(
    points: np.ndarray,
    rows: np.ndarray,
    d: np.ndarray,
    tri: np.ndarray,
    downs: np.ndarray,
    *,
    tilt: np.ndarray | None = None,
    settled: np.ndarray | None = None,
) -> np.ndarray:
    """Follow every trial's rest state through its sequence of shapes, in place.

    At each shape a trial keeps its contact triangle when it still holds; otherwise it
    descends, from that triangle's normal, to the next rest state.

    Args:
        points: Table of shapes: bounding points relative to the CoM (S, P, 3) [m].
        rows: Per trial, the table rows of its shapes in order (N, L).
        d: Down directions (N, 3) [unit] at rest in each trial's first shape; updated.
        tri: Contact triangles (N, 3) of those rest states
            (:func:`landscape.descent.descend`); updated.
        downs: Filled with the down direction at rest in every shape after the first
            (N, L, 3) [unit]; a trial that did not settle keeps its last one.
        tilt: The floor's tilt τ (N, 3) at those rest states (``None``: level floors);
            turned with the body, in place.
        settled: Whether each trial's first descent settled (N,)
            (:func:`landscape.descent.descend`; ``None``: all did); a trial that did not is
            not followed.

    Returns:
        Whether each trial settled at every shape (N,).

    Raises:
        RolloutError: a descent on a level floor did not settle.
    """
    points = np.ascontiguousarray(points, dtype=float)
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    tau, level = _tilts(tilt, len(d))
    ok = np.ones(len(d), dtype=bool) if settled is None else np.array(settled, dtype=bool)
    _follow(points, rows, d, tau, tri, downs, ok)
    _check_settled(ok, level)
    return ok
