r"""Potential energy of a rigid body shape resting on flat ground, for many directions at once.

A shape is the robot with its joints frozen at angles q. With u the world's up direction
expressed in the head frame (d = −u the ground-normal down direction), p_i the bounding points
and c the centre of mass (head frame), the CoM height above the ground it rests on is the
support function

.. math:: h(u) = \max_i\, (-u)\cdot(p_i - c), \qquad U = m\,g\,h(u)

Orientations are written in the roll frame of :func:`reduced.model.roll.roll_frame` (x_B head →
tail, z_B mean dorsal axis): u(γ, θ) with roll γ and pitch θ, so that γ here *is* the roll measure
that the rollout and the dynamic simulation report.

Point arrays are (S, P, 3): shape, point, coordinate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reduced.model.floor import GRAVITY
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_frame, up_direction


@dataclass
class Shapes:
    """A batch of S frozen shapes of one robot, everything in the head frame.

    Attributes:
        q: Joint angles (S, n) [rad].
        points: Bounding points relative to the CoM (S, P, 3) [m].
        com: Centre of mass (S, 3) [m].
        rotations: Link rotations (S, K, 3, 3).
        origins: Link origins (S, K, 3) [m].
        frame: Roll frame axes x_B, y_B, z_B, each (S, 3).
        mass: Total mass [kg].
        rounds: The curved pieces exactly (:mod:`landscape.exact`), ``None`` when the body
            has none: centres relative to the CoM (S, F, 3) [m], axes (S, F, 3), radii (F,)
            [m] and the piece each point samples (P,) (``-1``: an exact point).
    """

    q: np.ndarray
    points: np.ndarray
    com: np.ndarray
    rotations: np.ndarray
    origins: np.ndarray
    frame: tuple[np.ndarray, np.ndarray, np.ndarray]
    mass: float
    rounds: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    @classmethod
    def from_angles(cls, model: RobotModel, Q: np.ndarray) -> Shapes:
        """Shapes for joint angles ``Q`` (S, n) [rad] (one row per shape)."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        R, p = model.link_placements_batch(Q)
        com = model.com_of_placements(R, p)
        pts = model.points_of_placements(R, p, origin=com)
        frame = roll_frame(R, p[:, 0], p[:, -1])
        rounds = None
        if len(model.rounds_local):
            centre, axis = model.rounds_of_placements(R, p, com)
            rounds = (centre, axis, model.rounds_local.radius, model.point_round)
        return cls(Q, pts, com, R, p, frame, model.total_mass, rounds)

    def __len__(self) -> int:
        return len(self.q)

    def up(self, gamma: np.ndarray, pitch: np.ndarray) -> np.ndarray:
        """World up (S, ..., 3) in the head frame for roll γ and pitch θ [rad] (broadcast)."""
        g = np.asarray(gamma, dtype=float)
        t = np.asarray(pitch, dtype=float)
        extra = (None,) * max(g.ndim, t.ndim)
        frame = tuple(v[(slice(None), *extra)] for v in self.frame)
        return up_direction(g, t, frame)


def height(points: np.ndarray, up: np.ndarray) -> np.ndarray:
    """CoM height h [m] for up directions: points (S, P, 3), up (S, D, 3) or (D, 3) → (S, D)."""
    up = np.asarray(up, dtype=float)
    if up.ndim == 2:
        return np.max(-np.einsum("spi,di->sdp", points, up), axis=-1)
    return np.max(-np.einsum("spi,sdi->sdp", points, up), axis=-1)


def energy(points: np.ndarray, up: np.ndarray, mass: float, gravity: float = GRAVITY) -> np.ndarray:
    """Potential energy U = m g h [J] (shapes as in :func:`height`)."""
    return mass * gravity * height(points, up)
