r"""Joint torques of a body resting on flat ground, for many rest states at once (compiled).

A body of fixed shape q at rest with world up u (head frame) carries its weight M g on the
points that touch the floor, the points within :data:`CONTACT_TOL` of the lowest. On more than
three points the share of each is statically indeterminate; it is taken as the elastic-plate
(compliant floor, equal stiffness) distribution, the linear-in-position shares that balance
the weight and its moment about the CoM,

.. math:: f_i = a + b\cdot r_i \ \text{(on the floor; 0 elsewhere)}, \qquad
          \sum_i f_i = 1, \qquad \sum_i f_i\,r_i = 0,

with r_i the point's offset from the CoM across u (the minimiser of Σ f_i² under those
conditions; exact for three contacts; a share can be negative when the CoM's foot is near an
edge of a face with more corners). The torque joint j must hold is then the moment, about its
axis, of the gravity and the floor's shares acting on the links beyond it (towards the tail):

.. math:: \tau_j = g\,a_j\cdot\Big[\Big(\sum_{k>j} m_k (c_k - o_j)
          - M \sum_{i\ \text{beyond}\ j} f_i\,(p_i - o_j)\Big)\times u\Big]

``benchmarks/torque.py`` compares these torques with the servo torques PyBullet applies to
settled shapes held still (:func:`validation.held_shapes.hold`). The smooth model of the NLP
(:attr:`optimize.symbolic.SymbolicRobot.supported_torques`, shares = the softmax weights of
h_β) is balanced at the rest states of h_β, where the NLP evaluates it (∇h_β = 0 there is the
moment condition), but not at the exact rest states of the rollout, where its shares leave the
CoM off their centroid; that is why the rollout uses these shares.

Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import numpy as np

from reduced.model.compiled import kernel
from reduced.model.floor import GRAVITY
from reduced.model.robot import RobotModel

CONTACT_TOL = 1e-9  # [m] points this close to the lowest touch the floor
PLATE_REGULARISATION = 1e-10  # [m^2] of the shares' moment system (contact on one edge only)


@kernel
def _solve(A: np.ndarray, b: np.ndarray) -> None:
    """Solve A x = b in place (x in b, A overwritten) by Gaussian elimination with partial
    pivoting (LAPACK's dgesv, written out: a Numba LAPACK call costs seconds to compile)."""
    n = len(b)
    for c in range(n):
        pivot = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[pivot, c]):
                pivot = r
        if pivot != c:
            for k in range(n):
                A[c, k], A[pivot, k] = A[pivot, k], A[c, k]
            b[c], b[pivot] = b[pivot], b[c]
        for r in range(c + 1, n):
            m = A[r, c] / A[c, c]
            for k in range(c + 1, n):
                A[r, k] -= m * A[c, k]
            b[r] -= m * b[c]
    for c in range(n - 1, -1, -1):
        for k in range(c + 1, n):
            b[c] -= A[c, k] * b[k]
        b[c] /= A[c, c]


@kernel
def _shares(points: np.ndarray, u: np.ndarray, f: np.ndarray) -> None:
    """Shares ``f`` (P,) (written) of points (P, 3) [m] from the CoM resting with unit up u:
    the plate shares on the touching points (within CONTACT_TOL of the lowest), 0 elsewhere."""
    P = len(points)
    along = np.empty(P)
    for i in range(P):
        along[i] = points[i, 0] * u[0] + points[i, 1] * u[1] + points[i, 2] * u[2]
    low = along.min() + CONTACT_TOL
    system = np.zeros((4, 4))
    r = np.empty(3)
    for i in range(P):
        if along[i] <= low:
            for a in range(3):
                r[a] = points[i, a] - along[i] * u[a]  # offset across u [m]
            system[0, 0] += 1.0
            for a in range(3):
                system[0, a + 1] += r[a]
                for b in range(a, 3):
                    system[a + 1, b + 1] += r[a] * r[b]
    for a in range(3):
        system[a + 1, 0] = system[0, a + 1]
        for b in range(a, 3):
            system[a + 1, b + 1] += u[a] * u[b] + (PLATE_REGULARISATION if a == b else 0.0)
            system[b + 1, a + 1] = system[a + 1, b + 1]
    ab = np.zeros(4)
    ab[0] = 1.0
    _solve(system, ab)
    for i in range(P):
        f[i] = 0.0
        if along[i] <= low:
            for a in range(3):
                r[a] = points[i, a] - along[i] * u[a]
            f[i] = ab[0] + r[0] * ab[1] + r[1] * ab[2] + r[2] * ab[3]


@kernel
def _all_shares(points: np.ndarray, up: np.ndarray) -> np.ndarray:
    """:func:`_shares` (S, P) of S rest states: points (S, P, 3) [m], unit up (S, 3)."""
    shares = np.empty(points.shape[:2])
    for s in range(len(points)):
        _shares(points[s], up[s], shares[s])
    return shares


def reaction_shares(points: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Shares of the weight (S, P) carried by each point, for points (S, P, 3) [m] relative
    to the CoM and world up (S, 3) [unit] at rest states (sum 1, no moment about the CoM)."""
    u = up / np.linalg.norm(up, axis=1, keepdims=True)
    return _all_shares(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(u))


@kernel
def _place(R: np.ndarray, o: np.ndarray, s: int, k: int, v: np.ndarray, out: np.ndarray) -> None:
    """``out`` ← R[s, k] v + o[s, k]: the point v (3,) [m] of link k in shape s's frame."""
    for a in range(3):
        out[a] = R[s, k, a, 0] * v[0] + R[s, k, a, 1] * v[1] + R[s, k, a, 2] * v[2] + o[s, k, a]


@kernel
def _torques(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    R: np.ndarray,
    o: np.ndarray,
    up: np.ndarray,
    local: np.ndarray,
    owner: np.ndarray,
    masses: np.ndarray,
    levers: np.ndarray,
    axes: np.ndarray,
) -> np.ndarray:
    """Joint torques (S, K − 1) [N·m] of S rest states: link rotations R (S, K, 3, 3) and
    origins o (S, K, 3) [m], unit up (S, 3), bounding points ``local`` (P, 3) [m] of links
    ``owner`` (P,), link masses (K,) [kg] and CoM levers (K, 3) [m], joint axes (K − 1, 3)."""
    S, K = o.shape[:2]
    P = len(local)
    total = masses.sum()
    tau = np.empty((S, K - 1))
    pts = np.empty((P, 3))
    rel = np.empty((P, 3))
    f = np.empty(P)
    centres = np.empty((K, 3))
    link_f = np.empty(K)
    link_fp = np.empty((K, 3))
    com = np.empty(3)
    m_c, f_p, moment, cross = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for s in range(S):
        com[:] = 0.0
        for k in range(K):
            _place(R, o, s, k, levers[k], centres[k])
            for a in range(3):
                com[a] += masses[k] * centres[k, a]
        com /= total
        for i in range(P):
            _place(R, o, s, owner[i], local[i], pts[i])
            for a in range(3):
                rel[i, a] = pts[i, a] - com[a]
        _shares(rel, up[s], f)
        link_f[:] = 0.0
        link_fp[:] = 0.0
        for i in range(P):
            link_f[owner[i]] += f[i]
            for a in range(3):
                link_fp[owner[i], a] += f[i] * pts[i, a]
        m_tail, f_tail = 0.0, 0.0  # sums over the links beyond joint j − 1
        m_c[:] = 0.0
        f_p[:] = 0.0
        for j in range(K - 1, 0, -1):  # joint j − 1 carries links j … K − 1
            m_tail += masses[j]
            f_tail += link_f[j]
            for a in range(3):
                m_c[a] += masses[j] * centres[j, a]
                f_p[a] += link_fp[j, a]
            for a in range(3):  # the moment about joint j − 1, crossed with up
                moment[a] = m_c[a] - m_tail * o[s, j, a] - total * (f_p[a] - f_tail * o[s, j, a])
            cross[0] = moment[1] * up[s, 2] - moment[2] * up[s, 1]
            cross[1] = moment[2] * up[s, 0] - moment[0] * up[s, 2]
            cross[2] = moment[0] * up[s, 1] - moment[1] * up[s, 0]
            torque = 0.0
            for a in range(3):
                axis = (
                    R[s, j, a, 0] * axes[j - 1, 0]
                    + R[s, j, a, 1] * axes[j - 1, 1]
                    + R[s, j, a, 2] * axes[j - 1, 2]
                )
                torque += axis * cross[a]
            tau[s, j - 1] = GRAVITY * torque
    return tau


def rest_torques(model: RobotModel, Q: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Joint torques (S, n) [N·m] holding shapes Q (S, n) [rad] at rest with world up (S, 3)
    in the head frame (each a rest state: the CoM's foot inside the contact face)."""
    Q, up = np.atleast_2d(Q), np.atleast_2d(up)
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    R, o = model.link_placements_batch(Q)
    keep = model.extreme_points
    levers = np.array([model.pin_model.inertias[k + 1].lever for k in range(model.n_links)])
    _, _, axes = model.joint_frames
    return _torques(
        R,
        o,
        np.ascontiguousarray(up),
        np.ascontiguousarray(model.points_local[keep]),
        np.ascontiguousarray(model.point_link[keep]),
        np.ascontiguousarray(model.link_masses, dtype=float),
        levers,
        np.ascontiguousarray(axes, dtype=float),
    )
