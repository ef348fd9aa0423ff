r"""Joint torques of a body resting on flat ground, for many rest states at once (NumPy).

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
settled shapes held still (:func:`validation.statics.hold`). The smooth model of the NLP
(:attr:`optimize.symbolic.SymbolicRobot.supported_torques`, shares = the softmax weights of
h_β) is balanced at the rest states of h_β, where the NLP evaluates it (∇h_β = 0 there is the
moment condition), but not at the exact rest states of the rollout, where its shares leave the
CoM off their centroid; that is why the rollout uses these shares.
"""

from __future__ import annotations

import numpy as np

from reduced.model import GRAVITY, RobotModel

CONTACT_TOL = 1e-9  # [m] points this close to the lowest touch the floor
PLATE_REGULARISATION = 1e-10  # [m^2] of the shares' moment system (contact on one edge only)


def _contacts(points: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, columns and shares of the touching points of each rest state (see
    :func:`reaction_shares`), as sparse triples."""
    along = np.einsum("spi,si->sp", points, u)
    rows, cols = np.nonzero(along <= along.min(axis=1, keepdims=True) + CONTACT_TOL)
    r = points[rows, cols] - along[rows, cols, None] * u[rows]  # offsets across u [m]
    S = len(u)
    system = np.empty((S, 4, 4))
    system[:, 0, 0] = np.bincount(rows, minlength=S)
    for a in range(3):
        system[:, 0, a + 1] = system[:, a + 1, 0] = np.bincount(rows, r[:, a], S)
        for b in range(a, 3):
            system[:, a + 1, b + 1] = system[:, b + 1, a + 1] = np.bincount(
                rows, r[:, a] * r[:, b], S
            )
    system[:, 1:, 1:] += u[:, :, None] * u[:, None, :] + PLATE_REGULARISATION * np.eye(3)
    rhs = np.zeros((S, 4))
    rhs[:, 0] = 1.0
    ab = np.linalg.solve(system, rhs[..., None])[..., 0]
    return rows, cols, ab[rows, 0] + np.einsum("ci,ci->c", r, ab[rows, 1:])


def reaction_shares(points: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Shares of the weight (S, P) carried by each point, for points (S, P, 3) [m] relative
    to the CoM and world up (S, 3) [unit] at rest states (sum 1, no moment about the CoM)."""
    u = up / np.linalg.norm(up, axis=1, keepdims=True)
    rows, cols, f = _contacts(points, u)
    shares = np.zeros(points.shape[:2])
    shares[rows, cols] = f
    return shares


def rest_torques(model: RobotModel, Q: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Joint torques (S, n) [N·m] holding shapes Q (S, n) [rad] at rest with world up (S, 3)
    in the head frame (each a rest state: the CoM's foot inside the contact face)."""
    Q, up = np.atleast_2d(Q), np.atleast_2d(up)
    up = up / np.linalg.norm(up, axis=1, keepdims=True)
    R, o = model.link_placements_batch(Q)
    keep = model.extreme_points
    owner = model.point_link[keep]
    local = model.points_local[keep]
    masses = model.link_masses
    levers = np.array([model.pin_model.inertias[k + 1].lever for k in range(model.n_links)])
    centres = (R @ levers[None, :, :, None])[..., 0] + o
    total = masses.sum()
    com = masses @ centres / total
    S, K = len(Q), model.n_links
    pts = np.empty((S, len(keep), 3))
    for k in range(K):  # one rigid link at a time: R_k p_local + o_k
        rows = np.flatnonzero(owner == k)
        rotated = np.tensordot(R[:, k], local[rows], axes=([2], [1]))  # (S, 3, rows)
        pts[:, rows] = rotated.transpose(0, 2, 1) + o[:, k, None]
    rows, cols, f = _contacts(pts - com[:, None], up)
    key = rows * K + owner[cols]  # (state, link) of each contact
    link_f = np.bincount(key, f, S * K).reshape(S, K)
    fp = f[:, None] * pts[rows, cols]
    link_fp = np.stack([np.bincount(key, fp[:, a], S * K) for a in range(3)], axis=1)
    link_fp = link_fp.reshape(S, K, 3)

    def beyond(x: np.ndarray) -> np.ndarray:  # sums over links k ≥ j, per j (axis 1)
        return np.flip(np.cumsum(np.flip(x, axis=1), axis=1), axis=1)

    m_tail = beyond(np.broadcast_to(masses, (len(Q), K)))[:, 1:]
    mc_tail = beyond(masses[None, :, None] * centres)[:, 1:]
    f_tail, fp_tail = beyond(link_f)[:, 1:], beyond(link_fp)[:, 1:]
    origin = o[:, 1:]
    moment = mc_tail - m_tail[..., None] * origin - total * (fp_tail - f_tail[..., None] * origin)
    _, _, axes = model.joint_frames
    axis = np.einsum("sjab,jb->sja", R[:, 1:], axes)
    return GRAVITY * np.einsum("sja,sja->sj", axis, np.cross(moment, up[:, None, :]))
