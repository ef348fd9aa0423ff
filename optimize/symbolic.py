r"""The chain's kinematics as CasADi expressions, built from the Pinocchio model's own data.

The PyPI ``pin`` wheel has no ``pinocchio.casadi``, so the forward kinematics is rebuilt here
symbolically from what the loaded :class:`~reduced.model.robot.RobotModel` holds: the joint
placements and axes (:attr:`~reduced.model.robot.RobotModel.joint_frames`), the link inertias (mass
and lever of ``pin_model.inertias``) and the bounding points (``points_local``, ``point_link``).
Nothing is re-typed. Everything is in the head link's frame, as in ``RobotModel``:

.. math:: R_{j+1} = R_j\,R^\text{pl}_j\,\operatorname{Rot}(a_j, q_j), \qquad
          p_{j+1} = p_j + R_j\,t^\text{pl}_j, \qquad R_0 = I,\ p_0 = 0

Orientations on the ground are written as the world's up direction u in the head frame, in
the roll frame of :func:`reduced.model.roll.roll_frame` (built here symbolically too), so that γ is
the roll measure the rollout reports.

The smooth CoM height is the log-sum-exp support function with sharpness β [1/m]

.. math:: h_\beta(u) = \frac1\beta \log \sum_i e^{\beta\,(-u)\cdot(p_i - c)},
          \qquad h(u) \le h_\beta(u) \le h(u) + \frac{\log n}{\beta}

over the n *contact points*: the bounding points that are vertices of their own link's hull
(:attr:`reduced.model.robot.RobotModel.extreme_points`; the others never touch the ground, so h is
unchanged). Its softmax weights :math:`w_i = \partial h_\beta/\partial(\beta\,d\cdot
p_i)` are used as the ground reaction's distribution over the points (see
:attr:`SymbolicRobot.supported_torques`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from reduced.model.floor import GRAVITY
from reduced.model.robot import RobotModel


def _rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rotation matrix about a fixed unit ``axis`` by a symbolic ``angle`` [rad] (Rodrigues)."""
    K = ca.DM([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return ca.DM.eye(3) + ca.sin(angle) * K + (1.0 - ca.cos(angle)) * (K @ K)


def _normalise(v: ca.SX) -> ca.SX:
    return v / ca.sqrt(ca.dot(v, v))


class SymbolicRobot:
    """CasADi functions of the joint angles q (n,) [rad] for one :class:`RobotModel`.

    Attributes:
        model: The robot model the expressions were built from.
        placements: ``q -> (R (3, 3K), p (3, K))``: link rotations side by side and origins [m].
        com: ``q -> c (3,)``: centre of mass [m].
        points: ``q -> P (n_points, 3)``: bounding points [m] (rows match ``point_link``).
        contact_index: Rows of ``points`` that can touch the ground (hull vertices per link).
        contacts: ``q -> P_c - c (n_contacts, 3)``: those points relative to the CoM [m].
        frame: ``q -> (x_B, y_B, z_B)``: the roll frame of :func:`reduced.model.roll.roll_frame`.
        up: ``(q, γ, θ) -> u (3,)``: world up for roll γ and pitch θ [rad] in that frame.
        height: ``(q, u, β) -> h_β``: smooth CoM height [m] above the ground (log-sum-exp).
        gravity_torques: ``(q, u) -> τ (n,)``: gravity torques [N·m] with the head link held
            and the rest hanging (equals :meth:`RobotModel.gravity_torques`).
        supported_torques: ``(q, u, β) -> τ (n,)``: gravity torques [N·m] when the ground
            carries the weight at the points with the softmax weights of h_β. These balance
            the weight's moment only at rest states of h_β (the NLP's); at exact rest states
            use :func:`landscape.statics.rest_torques`.
    """

    def __init__(self, model: RobotModel) -> None:
        self.model = model
        n = model.n_joints
        q = ca.SX.sym("q", n)
        R, p = self._placements(q)
        pin_model = model.pin_model
        masses = [float(pin_model.inertias[k + 1].mass) for k in range(model.n_links)]
        levers = [np.asarray(pin_model.inertias[k + 1].lever) for k in range(model.n_links)]
        centres = [R[k] @ levers[k] + p[k] for k in range(model.n_links)]
        total = sum(masses)
        com = sum(m * c for m, c in zip(masses, centres, strict=True)) / total
        pts_local, idx = model.points_local, model.point_link
        pts = [R[idx[i]] @ pts_local[i] + p[idx[i]] for i in range(len(idx))]
        P = ca.horzcat(*pts).T
        self.placements = ca.Function("placements", [q], [ca.horzcat(*R), ca.horzcat(*p)])
        self.com = ca.Function("com", [q], [com])
        self.points = ca.Function("points", [q], [P])

        x_b = _normalise(p[-1] - p[0])
        z_sum = sum(R[k][:, 2] for k in range(model.n_links))
        z_b = _normalise(z_sum - ca.dot(z_sum, x_b) * x_b)
        y_b = ca.cross(z_b, x_b)
        self.frame = ca.Function("frame", [q], [x_b, y_b, z_b])
        gamma, theta = ca.SX.sym("gamma"), ca.SX.sym("theta")
        up = ca.cos(theta) * (ca.cos(gamma) * z_b + ca.sin(gamma) * y_b) + ca.sin(theta) * x_b
        self.up = ca.Function("up", [q, gamma, theta], [up])

        self.contact_index = model.extreme_points
        contacts = [pts[i] - com for i in self.contact_index]
        self.contacts = ca.Function("contacts", [q], [ca.horzcat(*contacts).T])
        u, beta = ca.SX.sym("u", 3), ca.SX.sym("beta")
        depth = -(ca.horzcat(*contacts).T @ u)  # (n_contacts,) depths below the CoM along −u
        h_beta = ca.logsumexp(beta * depth) / beta
        weights = ca.exp(beta * depth - ca.logsumexp(beta * depth))
        self.height = ca.Function("height", [q, u, beta], [h_beta])

        _, _, axes = model.joint_frames
        # Per link: mass moment m_k c_k, and the reaction's weight W_k and moment Σ w_i p_i;
        # suffix sums over links give each joint's distal totals in O(links + points).
        K = model.n_links
        owner = idx[self.contact_index]
        link_w = [sum((weights[c] for c in np.flatnonzero(owner == k)), ca.SX(0)) for k in range(K)]
        link_wp = [
            sum(
                (weights[c] * pts[self.contact_index[c]] for c in np.flatnonzero(owner == k)),
                ca.SX.zeros(3),
            )
            for k in range(K)
        ]
        m_tail, mc_tail, w_tail, wp_tail = 0.0, ca.SX.zeros(3), ca.SX(0), ca.SX.zeros(3)
        hanging, supported = [None] * n, [None] * n
        for j in reversed(range(n)):
            k = j + 1
            m_tail, mc_tail = m_tail + masses[k], mc_tail + masses[k] * centres[k]
            w_tail, wp_tail = w_tail + link_w[k], wp_tail + link_wp[k]
            o_j, a_j = p[j + 1], R[j + 1] @ axes[j]
            moment = mc_tail - m_tail * o_j
            reaction = wp_tail - w_tail * o_j
            hanging[j] = GRAVITY * ca.dot(a_j, ca.cross(moment, u))
            supported[j] = GRAVITY * ca.dot(a_j, ca.cross(moment - total * reaction, u))
        self.gravity_torques = ca.Function("gravity_torques", [q, u], [ca.vertcat(*hanging)])
        self.supported_torques = ca.Function(
            "supported_torques", [q, u, beta], [ca.vertcat(*supported)]
        )

    def _placements(self, q: ca.SX) -> tuple[list[ca.SX], list[ca.SX]]:
        """Link rotations and origins [m] in the head frame, head to tail."""
        rots, trans, axes = self.model.joint_frames
        R, p = [ca.SX.eye(3)], [ca.SX.zeros(3)]
        for j in range(self.model.n_joints):
            p.append(p[j] + R[j] @ trans[j])
            R.append((R[j] @ rots[j]) @ _rotation(axes[j], q[j]))
        return R, p

    def smoothing_bound(self, beta: float) -> float:
        """Largest overestimate log(n)/β [m] of the CoM height by h_β (n contact points)."""
        return float(np.log(len(self.contact_index)) / beta)
