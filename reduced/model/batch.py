"""The batch side of :class:`~reduced.model.robot.RobotModel`: many shapes at once, compiled.

The kinematics of S joint configurations in one call — link placements, the bounding points
they place, the curved pieces and the centre of mass — from the Pinocchio model's own joint
placements and axes (:attr:`RobotModel.joint_frames`), in kernels compiled once
(:mod:`reduced.model.compiled`). They are checked against Pinocchio in the tests.

Point arrays are (S, P, 3): shape, point, coordinate.
"""

from __future__ import annotations

import math

import numpy as np

from reduced.model.compiled import kernel


@kernel
def _placements(
    Q: np.ndarray, rots: np.ndarray, trans: np.ndarray, axes: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Link rotations (S, n + 1, 3, 3) and origins (S, n + 1, 3) [m] of a serial chain, head
    frame, for (S, n) joint angles [rad]: joint j sits at ``trans[j]`` [m] turned by
    ``rots[j]`` in its parent link and rotates about the unit ``axes[j]`` (child frame)."""
    S, n = Q.shape
    R = np.empty((S, n + 1, 3, 3))
    p = np.empty((S, n + 1, 3))
    M = np.empty((3, 3))
    A = np.empty((3, 3))
    for s in range(S):
        for i in range(3):  # loops, not slice assignments (cheaper to compile)
            p[s, 0, i] = 0.0
            for k in range(3):
                R[s, 0, i, k] = 1.0 if i == k else 0.0
        for j in range(n):
            Rp = R[s, j]
            for i in range(3):
                p[s, j + 1, i] = p[s, j, i] + (
                    Rp[i, 0] * trans[j, 0] + Rp[i, 1] * trans[j, 1] + Rp[i, 2] * trans[j, 2]
                )
                for k in range(3):
                    M[i, k] = Rp[i, 0] * rots[j, 0, k] + Rp[i, 1] * rots[j, 1, k]
                    M[i, k] += Rp[i, 2] * rots[j, 2, k]
            x, y, z = axes[j]
            c, sn = math.cos(Q[s, j]), math.sin(Q[s, j])
            C = 1.0 - c
            A[0, 0], A[0, 1], A[0, 2] = c + x * x * C, x * y * C - z * sn, x * z * C + y * sn
            A[1, 0], A[1, 1], A[1, 2] = y * x * C + z * sn, c + y * y * C, y * z * C - x * sn
            A[2, 0], A[2, 1], A[2, 2] = z * x * C - y * sn, z * y * C + x * sn, c + z * z * C
            for i in range(3):
                for k in range(3):
                    R[s, j + 1, i, k] = M[i, 0] * A[0, k] + M[i, 1] * A[1, k] + M[i, 2] * A[2, k]
    return R, p


@kernel
def _placed_points(
    R: np.ndarray,
    p: np.ndarray,
    origin: np.ndarray,
    link: np.ndarray,
    local: np.ndarray,
) -> np.ndarray:
    """Points ``local`` (P, 3) [m] fixed in links ``link`` (P,), placed at R (S, K, 3, 3),
    p (S, K, 3) [m], relative to ``origin`` (S, 3) [m]: (S, P, 3)."""
    S, P = R.shape[0], len(link)
    out = np.empty((S, P, 3))
    for s in range(S):
        for q in range(P):
            k = link[q]
            for i in range(3):
                turned = local[q, 0] * R[s, k, i, 0] + local[q, 1] * R[s, k, i, 1]
                turned += local[q, 2] * R[s, k, i, 2]
                out[s, q, i] = turned + (p[s, k, i] - origin[s, i])
    return out


class BatchKinematics:
    """The batch methods of :class:`~reduced.model.robot.RobotModel` (its base class).

    They read the model's joint frames (:attr:`joint_frames`), bounding points
    (:attr:`points_local`, :attr:`point_link`), curved pieces (:attr:`rounds_local`,
    :attr:`round_link`) and masses (:attr:`link_masses`, :attr:`total_mass` and the links'
    centres of mass in their own frames, ``_link_com_local``).
    """

    def link_placements_batch(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link rotations (S, K, 3, 3) and origins (S, K, 3) [m], head frame, for (S, n) angles."""
        Q = np.ascontiguousarray(np.atleast_2d(np.asarray(Q, dtype=float)))
        return _placements(Q, *self.joint_frames)

    def body_points_batch(self, Q: np.ndarray) -> np.ndarray:
        """Bounding points (S, P, 3) [m] (shape, point, coordinate) in the head frame for (S, n)
        joint angles [rad]."""
        return self.points_of_placements(*self.link_placements_batch(Q))

    def points_of_placements(
        self,
        R: np.ndarray,
        p: np.ndarray,
        origin: np.ndarray | None = None,
        keep: np.ndarray | None = None,
    ) -> np.ndarray:
        """Bounding points (S, P, 3) [m] (shape, point, coordinate) of link placements
        R (S, K, 3, 3), p (S, K, 3) [m] (:meth:`link_placements_batch`), relative to
        ``origin`` (S, 3) [m] (e.g. the CoM; default: the placements' frame), the rows
        ``keep`` of :attr:`points_local` (default all)."""
        rows = np.arange(len(self.point_link)) if keep is None else np.asarray(keep)
        at = np.zeros((len(R), 3)) if origin is None else np.ascontiguousarray(origin, dtype=float)
        return _placed_points(
            np.ascontiguousarray(R),
            np.ascontiguousarray(p),
            at,
            np.ascontiguousarray(self.point_link[rows], dtype=np.int64),
            np.ascontiguousarray(self.points_local[rows], dtype=float),
        )

    def com_batch(self, Q: np.ndarray) -> np.ndarray:
        """Centre of mass (S, 3) [m] in the head frame for (S, n) joint angles."""
        return self.com_of_placements(*self.link_placements_batch(Q))

    def com_of_placements(self, R: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Centre of mass (S, 3) [m] of link placements R (S, K, 3, 3), p (S, K, 3) [m]
        (:meth:`link_placements_batch`), in their frame."""
        centres = np.einsum("skij,kj->ski", R, self._link_com_local) + p
        return np.einsum("k,ski->si", self.link_masses, centres) / self.total_mass

    def rounds_of_placements(
        self, R: np.ndarray, p: np.ndarray, origin: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Centres relative to ``origin`` (S, 3) [m] and axes of the curved pieces, (S, F, 3)
        each, for link placements R (S, K, 3, 3), p (S, K, 3) [m]."""
        k, pieces = self.round_link, self.rounds_local
        centre = np.einsum("sfij,fj->sfi", R[:, k], pieces.centre) + p[:, k] - origin[:, None]
        return centre, np.einsum("sfij,fj->sfi", R[:, k], pieces.axis)
