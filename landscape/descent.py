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
:data:`ACTIVE_TOL` count as contacts. How a rest state is kept from one shape of a gait to the
next, and when the descent starts again, is :mod:`landscape.follow`. Points inside their own
link's hull can never touch down and are dropped
(:attr:`reduced.model.robot.RobotModel.extreme_points`).

**Tilted floor** (:mod:`reduced.model.floor`). On a floor tilted by θ the state also carries the
tilt τ: the in-floor component of gravity per unit of its normal component (|τ| = tan θ,
pointing downhill, in the head frame), which turns with the body like d. When the body tips
about an axis in the floor plane, its CoM moves downhill at h times its turning rate whatever
the pivot, so the energy rate of a tip δ (the rate of d) is, per m g cos θ,
:math:`\max_i (t_i - h\tau)\cdot\delta`, t_i the contacts' components across d: the descent
is the level floor's with the CoM's foot moved to the gravity line's foot h·τ. The steepest
tip is −g with g the minimum-norm point of the hull of the t_i − hτ, and the body rests where
that foot lies inside its contacts' hull. On a level floor every arc is the exact path of
steepest descent; on a tilted one the foot moves as h changes, and each arc keeps the axis it
started about up to the next touch-down (a tip about a fixed axis, as a rigid body falls
over), its energy falling all along (its lowest point would put the CoM below the floor). A
body may roll away down a slope (a hexagonal prism beyond 30°): a descent that does not
settle within :data:`MAX_EVENTS` touch-downs is then reported, not raised. The model has no
sliding: whether tan θ ≤ μ holds is the caller's question.

**Compiled.** The descent is made of :func:`reduced.model.compiled.kernel`
functions: one trial at a time, event after event, in machine code (written with explicit
loops and comparisons rather than NumPy calls, slice assignments and min/max, which cost
numba compile time). The contacts of a tie
are ordered by height, highest first, by a stable sort (equal heights keep their point
order); the contact triangle is sought among the first eight.

Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import math

import numpy as np

from reduced.errors import SelfRightError
from reduced.model.compiled import kernel

ACTIVE_TOL = 1e-10  # [m] points this close to the lowest are in contact
GRAD_TOL = 1e-12  # [m] a minimum-norm subgradient this short is zero (the foot is on the face)
MAX_EVENTS = 10_000  # touch-down events one descent may take before it is called stuck
TRIANGLE_POINTS = 8  # contacts among which a rest state's contact triangle is sought


class RolloutError(SelfRightError):
    """A quasi-static rollout cannot be run (bad arguments, or a descent that does not settle)."""


_Scratch = tuple[np.ndarray, np.ndarray, np.ndarray]  # heights (P,), contacts (P,), (P, 2)


@kernel
def _scratch(P: int) -> _Scratch:
    """Working arrays of a descent over P points, allocated once per batch."""
    return np.empty(P), np.empty(P, dtype=np.int64), np.empty((P, 2))


@kernel
def _min_norm(t: np.ndarray, k: int) -> tuple[float, float, bool]:
    """Minimum-norm point g of the hull of the 2-D points t[:k] (k, 2), and whether the
    origin lies strictly inside that hull (every angular gap below π).

    Every segment [t_i, t_j] (i = j included) gives its point nearest the origin; the first
    (i, j) in row-major order with the smallest norm wins."""
    best, g0, g1 = np.inf, 0.0, 0.0
    for i in range(k):
        a0, a1 = t[i, 0], t[i, 1]
        for j in range(k):
            ab0, ab1 = t[j, 0] - a0, t[j, 1] - a1
            den = ab0 * ab0 + ab1 * ab1
            lam = -(a0 * ab0 + a1 * ab1) / (den if den > 0.0 else 1.0)
            lam = (
                0.0 if lam < 0.0 else (1.0 if lam > 1.0 else lam)
            )  # no min/max: cheaper to compile
            p0, p1 = a0 + lam * ab0, a1 + lam * ab1
            n2 = p0 * p0 + p1 * p1
            if n2 < best:
                best, g0, g1 = n2, p0, p1
    ang = np.empty(k)
    for i in range(k):  # insertion sort of the angles (k is small)
        a, j = math.atan2(t[i, 1], t[i, 0]), i
        while j > 0 and ang[j - 1] > a:
            ang[j] = ang[j - 1]
            j -= 1
        ang[j] = a
    gap = 0.0
    for i in range(k - 1):
        if ang[i + 1] - ang[i] > gap:
            gap = ang[i + 1] - ang[i]
    wrap = ang[0] + 2.0 * math.pi - ang[k - 1]
    if wrap > gap:
        gap = wrap
    return g0, g1, gap < math.pi


@kernel
def _contact_triangle(t: np.ndarray, k: int, cols: np.ndarray, tri: np.ndarray) -> None:
    """Three of the first eight contacts (columns ``cols``) whose triangle holds the foot
    (origin) into ``tri``, the first such (i < j < l) in lexicographic order, or −1."""
    m = k if k < TRIANGLE_POINTS else TRIANGLE_POINTS
    tri[0], tri[1], tri[2] = -1, -1, -1
    for i in range(m):
        for j in range(i + 1, m):
            for l in range(j + 1, m):  # noqa: E741
                s0 = t[i, 0] * t[j, 1] - t[i, 1] * t[j, 0]  # (b − a) × (−a) = a × b
                s1 = t[j, 0] * t[l, 1] - t[j, 1] * t[l, 0]
                s2 = t[l, 0] * t[i, 1] - t[l, 1] * t[i, 0]
                if (s0 > 0.0 and s1 > 0.0 and s2 > 0.0) or (s0 < 0.0 and s1 < 0.0 and s2 < 0.0):
                    tri[0], tri[1], tri[2] = cols[i], cols[j], cols[l]
                    return


@kernel
def _orthogonalise(tau: np.ndarray, d: np.ndarray) -> None:
    """Remove from τ (3,) its component along the unit d (3,), in place (rounding drift)."""
    c = tau[0] * d[0] + tau[1] * d[1] + tau[2] * d[2]
    tau[0] -= c * d[0]
    tau[1] -= c * d[1]
    tau[2] -= c * d[2]


@kernel
def _point_dot(flat: np.ndarray, p: int, a0: float, a1: float, a2: float) -> float:
    """Point p of the points (P, 3) flattened to ``flat`` (3P,), dotted with (a0, a1, a2).

    The passes over every point index the flattened array: its constant stride of 3 lets the
    compiler vectorise them, which it does not across the rows of a (P, 3) array, whose row
    length it does not know."""
    return flat[3 * p] * a0 + flat[3 * p + 1] * a1 + flat[3 * p + 2] * a2


@kernel
def _descent_step(
    X: np.ndarray, d: np.ndarray, tau: np.ndarray, tri: np.ndarray, scratch: _Scratch
) -> bool:
    """One arc of the descent of shape X (P, 3) from the down direction d (3,) under the tilt
    τ (3,) (zero: a level floor), both in place; True when d is at rest (its contact triangle
    then in ``tri``, −1 if none found)."""
    v, cols, ts = scratch
    tilted = tau[0] != 0.0 or tau[1] != 0.0 or tau[2] != 0.0
    P = len(X)
    flat = X.reshape(3 * P)
    for p in range(P):
        v[p] = _point_dot(flat, p, d[0], d[1], d[2])
    h = -np.inf
    for p in range(P):
        if v[p] > h:
            h = v[p]
    # tangent basis e1, e2 completing d to a right-handed frame
    if abs(d[0]) < 0.9:
        c0, c1, c2 = 0.0, d[2], -d[1]  # d × x̂
    else:
        c0, c1, c2 = -d[2], 0.0, d[0]  # d × ŷ
    norm = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
    e10, e11, e12 = c0 / norm, c1 / norm, c2 / norm
    e20 = d[1] * e12 - d[2] * e11
    e21 = d[2] * e10 - d[0] * e12
    e22 = d[0] * e11 - d[1] * e10

    low = h - ACTIVE_TOL
    k = 0
    for p in range(P):
        if v[p] >= low:
            cols[k] = p
            k += 1
    if k > 3:  # order ties by height so that the contact triangle is sought among the highest
        for i in range(1, k):  # insertion sort, highest first, stable (ties keep point order)
            c, j = cols[i], i
            while j > 0 and v[cols[j - 1]] < v[c]:
                cols[j] = cols[j - 1]
                j -= 1
            cols[j] = c
    t = ts[:k]
    for i in range(k):
        c = cols[i]
        t[i, 0] = X[c, 0] * e10 + X[c, 1] * e11 + X[c, 2] * e12
        t[i, 1] = X[c, 0] * e20 + X[c, 1] * e21 + X[c, 2] * e22
    f0 = f1 = 0.0  # the gravity line's foot, h·τ, in the tangent basis
    if tilted:
        f0 = h * (tau[0] * e10 + tau[1] * e11 + tau[2] * e12)
        f1 = h * (tau[0] * e20 + tau[1] * e21 + tau[2] * e22)
        for i in range(k):
            t[i, 0] -= f0
            t[i, 1] -= f1
    g0, g1, inside = _min_norm(t, k)
    gnorm = math.sqrt(g0 * g0 + g1 * g1)
    if inside or gnorm < GRAD_TOL:
        _contact_triangle(t, k, cols, tri)
        return True
    e0 = -(g0 * e10 + g1 * e20) / gnorm
    e1 = -(g0 * e11 + g1 * e21) / gnorm
    e2 = -(g0 * e12 + g1 * e22) / gnorm
    # −q: the pivot's (the highest contacts') e-component, −|g| on a level floor
    q = gnorm + (f0 * g0 + f1 * g1) / gnorm if tilted else gnorm
    # the first touch-down, min atan2(y, x) over low points (y > 0), is at the largest x / y:
    # atan2 is taken only where x / y is within rounding of it (the same minimum)
    cot = ts[:, 0]  # the contacts' projections are used up: reuse the scratch
    best = -np.inf
    for p in range(P):
        cot[p] = -np.inf
        if v[p] < low:
            cot[p] = (_point_dot(flat, p, e0, e1, e2) + q) / (h - v[p])
            if cot[p] > best:
                best = cot[p]
    near = best - 1e-9 * (abs(best) + 1.0)
    rise = np.inf
    for p in range(P):
        if cot[p] >= near and v[p] < low:
            angle = math.atan2(h - v[p], _point_dot(flat, p, e0, e1, e2) + q)
            if angle < rise:
                rise = angle
    bottom = math.pi - math.atan2(q, h)  # past here h would rise again
    s = rise if rise < bottom else bottom
    cs, sn = math.cos(s), math.sin(s)
    if tilted:  # τ turns with d: its e-component into −d, its component along d × e kept
        te = (tau[0] * e0 + tau[1] * e1 + tau[2] * e2) * (cs - 1.0)
        td = (tau[0] * e0 + tau[1] * e1 + tau[2] * e2) * sn
        tau[0] += te * e0 - td * d[0]
        tau[1] += te * e1 - td * d[1]
        tau[2] += te * e2 - td * d[2]
    n0, n1, n2 = d[0] * cs + e0 * sn, d[1] * cs + e1 * sn, d[2] * cs + e2 * sn
    norm = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    d[0], d[1], d[2] = n0 / norm, n1 / norm, n2 / norm
    if tilted:
        _orthogonalise(tau, d)
    return False


@kernel
def _descend_one(
    X: np.ndarray, d: np.ndarray, tau: np.ndarray, tri: np.ndarray, scratch: _Scratch
) -> bool:
    """Descend from d (3,) to rest on shape X (P, 3) under the tilt τ (3,), both in place;
    False if it did not settle within :data:`MAX_EVENTS` arcs."""
    for _ in range(MAX_EVENTS):  # noqa: SIM110 (a compiled loop, not a generator)
        if _descent_step(X, d, tau, tri, scratch):
            return True
    return False


@kernel
def _descend(
    points: np.ndarray, d: np.ndarray, tau: np.ndarray, tri: np.ndarray, ok: np.ndarray
) -> None:
    """:func:`_descend_one` for every row of (n, P, 3) points, in place; ``ok`` (n,) says
    which settled."""
    scratch = _scratch(points.shape[1])
    for r in range(len(d)):
        ok[r] = _descend_one(points[r], d[r], tau[r], tri[r], scratch)


def _tilts(tilt: np.ndarray | None, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The tilt vectors τ (n, 3) to update in place (zeros for ``None``: a level floor), and
    which rows are level."""
    if tilt is None:
        return np.zeros((n, 3)), np.ones(n, dtype=bool)
    if not (
        isinstance(tilt, np.ndarray)
        and tilt.shape == (n, 3)
        and tilt.dtype == np.float64
        and tilt.flags.c_contiguous
    ):
        raise RolloutError(f"the tilt must be a C-contiguous float array of shape ({n}, 3)")
    return tilt, ~np.any(tilt != 0.0, axis=1)


def _check_settled(settled: np.ndarray, level: np.ndarray) -> None:
    """Raise if a descent on a level floor did not settle: there it always comes to rest
    (h is bounded below and falls at every touch-down), so that is a fault, not physics."""
    if np.any(level & ~settled):
        raise RolloutError(f"descent did not settle after {MAX_EVENTS} touch-downs")


def descend(
    points: np.ndarray, down: np.ndarray, tilt: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quasi-static descent of each row to its rest state (see the module docstring).

    Args:
        points: Bounding points relative to the CoM (n, P, 3) [m].
        down: Starting down directions, the floor's inward normal (n, 3) [unit].
        tilt: The floor's tilt τ (n, 3), across ``down`` (``None``: a level floor); turned
            with the body to the rest states, in place.

    Returns:
        Down directions at rest (n, 3); per row three contact point indices whose triangle
        holds the gravity line's foot (−1 when none was found among the first eight); and
        whether each row settled within :data:`MAX_EVENTS` touch-downs (on a tilted floor a
        body may roll away down the slope).

    Raises:
        RolloutError: a descent on a level floor did not settle.
    """
    d = np.array(down, dtype=float)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    tau, level = _tilts(tilt, len(d))
    tri = np.full((len(d), 3), -1, dtype=np.int64)
    settled = np.ones(len(d), dtype=bool)
    _descend(np.ascontiguousarray(points, dtype=float), d, tau, tri, settled)
    _check_settled(settled, level)
    return d, tri, settled
