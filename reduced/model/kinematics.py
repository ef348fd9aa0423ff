r"""The chain's forward kinematics and its chord roll γ, in NumPy alone (the robot runs them).

**Forward kinematics.** Joint j (head to tail) sits in its parent link at the placement
:math:`(R_j, t_j)` and turns about its unit axis :math:`u_j` (in the child link's frame) by
:math:`q_j`. In the head link's frame, link 0 is the head (identity, origin 0) and

.. math:: p_{j+1} = p_j + \mathcal R_j t_j, \qquad
          \mathcal R_{j+1} = \mathcal R_j R_j \operatorname{Rot}(u_j, q_j),

Rot by Rodrigues' formula. :class:`Kinematics` holds the placements and axes — those of the
Pinocchio model (:attr:`reduced.model.robot.RobotModel.joint_frames`) or of a saved plan — and
gives the link placements of one configuration. The model's compiled batch kernel
(:meth:`~reduced.model.robot.RobotModel.link_placements_batch`) evaluates the same recursion
for many configurations at once.

**Chord roll.** :func:`chord_roll` is the roll measure γ of :mod:`reduced.model.roll` for one
configuration, in any frame: a the unit head → tail chord, :math:`e_1` the given up direction
minus its a-component, normalised, :math:`e_2 = a \times e_1` and
:math:`\gamma = \operatorname{atan2}(\sum_k d_k\cdot e_2, \sum_k d_k\cdot e_1)` with
:math:`d_k` the links' dorsal axes. It is undefined (NaN) when the chord is within
:data:`VERTICAL_TOLERANCE` of vertical or the summed dorsal axes have less than
:data:`DORSAL_TOLERANCE` across it.

This module imports NumPy and the standard library only: the controller (:mod:`righting`)
imports it on the robot, without Pinocchio or Numba.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

VERTICAL_TOLERANCE = math.sin(math.radians(1.0))  # |ẑ − (ẑ·a)a| below this: a is vertical
DORSAL_TOLERANCE = 1e-9  # |Σ dorsal axes across a| below this: no roll direction


def rodrigues(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) by ``angles`` (n,) [rad] about unit ``axes`` (n, 3)."""
    x, y, z = axes[:, 0], axes[:, 1], axes[:, 2]
    c, s = np.cos(angles), np.sin(angles)
    C = 1.0 - c
    out = np.empty((len(angles), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = c + x * x * C, x * y * C - z * s, x * z * C + y * s
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = y * x * C + z * s, c + y * y * C, y * z * C - x * s
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = z * x * C - y * s, z * y * C + x * s, c + z * z * C
    return out


class Kinematics:
    """The chain's forward kinematics in the head link's frame (module docstring).

    Attributes:
        rotations: Joint placement rotations R_j in the parent link (n, 3, 3).
        translations: Joint placement translations t_j in the parent link (n, 3) [m].
        axes: Unit joint axes u_j in the child link (n, 3).
    """

    def __init__(
        self,
        rotations: Sequence[Sequence[Sequence[float]]] | np.ndarray,
        translations: Sequence[Sequence[float]] | np.ndarray,
        axes: Sequence[Sequence[float]] | np.ndarray,
    ) -> None:
        self.rotations = np.asarray(rotations, dtype=float)
        self.translations = np.asarray(translations, dtype=float)
        self.axes = np.asarray(axes, dtype=float)

    def placements(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link rotations (n + 1, 3, 3) head ← link and origins (n + 1, 3) [m] for joint
        angles q (n,) [rad], head first."""
        n = len(self.axes)
        turns = np.matmul(self.rotations, rodrigues(self.axes, np.asarray(q, dtype=float)))
        R = np.empty((n + 1, 3, 3))
        p = np.empty((n + 1, 3))
        R[0], p[0] = np.eye(3), 0.0
        for j in range(n):
            p[j + 1] = p[j] + R[j] @ self.translations[j]
            R[j + 1] = R[j] @ turns[j]
        return R, p


def chord_roll(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray, up: np.ndarray, dorsal: np.ndarray
) -> float:
    """The chord roll γ [rad] in (−π, π] with up direction ``up`` (unit), all in one frame:
    link rotations (K, 3, 3), head and tail origins (3,) [m], the links' dorsal axes in their
    own frames (K, 3). NaN where undefined (module docstring)."""
    a = np.asarray(tail, dtype=float) - np.asarray(head, dtype=float)
    a = a / math.sqrt(a @ a)
    e1 = up - (up @ a) * a
    norm = math.sqrt(e1 @ e1)
    if norm <= VERTICAL_TOLERANCE:
        return math.nan
    e1 = e1 / norm
    e2 = np.cross(a, e1)
    total = np.einsum("kij,kj->i", rotations, dorsal)
    c, s = float(total @ e1), float(total @ e2)
    return math.atan2(s, c) if math.hypot(c, s) > DORSAL_TOLERANCE else math.nan
