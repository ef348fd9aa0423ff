r"""The Pinocchio model of the chain: kinematics, centre of mass, mass and gravity torques.

A :class:`RobotModel` is built from one URDF text (the generated one, or a user's) loaded with a
free-flyer root joint on the head link. Joint configurations ``q`` given to its methods hold the
*actuated* joint angles only [rad], head to tail; the base pose is given separately as a
rotation matrix and a position (default: identity, i.e. everything in the head link's frame).

The batch methods (:class:`~reduced.model.batch.BatchKinematics`, its base class) evaluate many
configurations at once, in compiled kernels, from the Pinocchio model's own joint placements and
axes; they are checked against Pinocchio in the tests.

Point arrays are (S, P, 3): shape, point, coordinate; one shape's are (P, 3).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from reduced.errors import InvalidRobot
from reduced.model.batch import BatchKinematics
from reduced.model.chain import Chain, load_model, read_chain, roles_from_names
from reduced.model.floor import GRAVITY
from reduced.model.imported import ImportedRobot, import_file
from reduced.model.morphology import Morphology
from reduced.model.shapes import Rounds, stack
from reduced.model.urdf import write_urdf


def _joint_axis(joint: pin.JointModel) -> np.ndarray:
    kind = joint.shortname()
    fixed_axes = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
    if kind in fixed_axes:
        axis = np.zeros(3)
        axis[fixed_axes[kind]] = 1.0
        return axis
    if kind == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.extract().axis, dtype=float)
        return axis / np.linalg.norm(axis)
    raise InvalidRobot(f"joint {joint.id}", f"Pinocchio joint {kind} is not a revolute joint")


@dataclass(frozen=True)
class RobotModel(BatchKinematics):
    """A serial chain loaded in Pinocchio, with its joint roles and bounding points.

    Attributes:
        urdf: The URDF text the model was built from (the single robot description).
        chain: Link and joint names, roles and per-link bounding points.
        pin_model: The Pinocchio model (free-flyer root on the head link).
        morphology: The morphology that generated the URDF, or ``None`` for a user's URDF.
    """

    urdf: str
    chain: Chain
    pin_model: pin.Model
    morphology: Morphology | None = None

    # ---- construction ------------------------------------------------------------------------
    @classmethod
    def from_morphology(cls, morph: Morphology) -> RobotModel:
        """Write the URDF of ``morph`` and load it."""
        urdf = write_urdf(morph)
        return cls.from_urdf_text(urdf, roles_from_names(urdf), morphology=morph)

    @classmethod
    def from_urdf_text(
        cls,
        urdf: str,
        roles: dict[str, str] | None = None,
        base_link: str | None = None,
        morphology: Morphology | None = None,
    ) -> RobotModel:
        """Load URDF text; ``roles`` maps every joint name to ``vertical`` or ``lateral``.

        Without ``roles``, joint names must follow the ``vertical_k``/``lateral_k`` scheme.
        """
        if roles is None:
            roles = roles_from_names(urdf)
        chain = read_chain(urdf, roles, base_link)
        model = load_model(urdf)
        names = tuple(model.names[2:])
        if names != chain.joint_names:
            raise InvalidRobot("URDF", f"Pinocchio joint order {names} is not the chain order")
        return cls(urdf, chain, model, morphology)

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        roles: dict[str, str] | None = None,
        base_link: str | None = None,
        **options: Any,
    ) -> RobotModel:
        """Load a user's URDF file in normal form (:func:`reduced.model.imported.import_file`).

        Args:
            path: The URDF file.
            roles: Role of every spine joint (default: inferred from the joint axes).
            base_link: The head link (default: the URDF's root link).
            **options: ``mesh_dir``, ``spine``, ``lock``, ``dorsal_axis`` of
                :func:`~reduced.model.imported.import_file`.
        """
        return cls.from_imported(import_file(path, roles=roles, base_link=base_link, **options))

    @classmethod
    def from_imported(cls, imported: ImportedRobot) -> RobotModel:
        """Load a URDF made into normal form by :mod:`reduced.model.imported`."""
        return cls.from_urdf_text(imported.urdf, imported.roles, imported.base_link)

    # ---- static facts ------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of actuated revolute joints."""
        return len(self.chain.joint_names)

    @property
    def n_links(self) -> int:
        """Number of rigid links."""
        return len(self.chain.link_names)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names head to tail (model order)."""
        return self.chain.joint_names

    @property
    def roles(self) -> tuple[str, ...]:
        """Joint roles head to tail (model order)."""
        return self.chain.roles

    @property
    def link_names(self) -> tuple[str, ...]:
        """Link names head to tail."""
        return self.chain.link_names

    @cached_property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return float(pin.computeTotalMass(self.pin_model))

    @cached_property
    def link_masses(self) -> np.ndarray:
        """Mass of each link (with its legs) [kg], head to tail."""
        return np.array([self.pin_model.inertias[j].mass for j in range(1, self.n_links + 1)])

    @cached_property
    def _link_com_local(self) -> np.ndarray:
        return np.array([self.pin_model.inertias[j].lever for j in range(1, self.n_links + 1)])

    @cached_property
    def _joint_data(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rots, trans, axes = [], [], []
        for j in range(2, self.n_joints + 2):
            placement = self.pin_model.jointPlacements[j]
            rots.append(placement.rotation)
            trans.append(placement.translation)
            axes.append(_joint_axis(self.pin_model.joints[j]))
        return np.array(rots), np.array(trans), np.array(axes)

    @property
    def joint_frames(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per actuated joint, from the Pinocchio model: placement rotation (n, 3, 3) and
        translation (n, 3) [m] in the parent link's frame, and unit axis (n, 3) in the child's."""
        return self._joint_data

    @cached_property
    def points_local(self) -> np.ndarray:
        """All bounding points (P, 3) [m] (point, coordinate) (box corners, leg tips) stacked,
        each in its link's frame."""
        return np.concatenate(self.chain.link_points)

    @cached_property
    def point_link(self) -> np.ndarray:
        """Index of the link each row of :attr:`points_local` belongs to."""
        return np.concatenate(
            [np.full(len(p), k, dtype=int) for k, p in enumerate(self.chain.link_points)]
        )

    @cached_property
    def _stacked_rounds(self) -> tuple[Rounds, np.ndarray]:
        chain = self.chain
        if not chain.link_rounds:  # a chain made without its pieces
            return Rounds.none(), np.full(len(self.point_link), -1)
        parts = zip(chain.link_points, chain.link_rounds, chain.link_point_round, strict=True)
        _, pieces, owner = stack(list(parts))
        return pieces, owner

    @property
    def rounds_local(self) -> Rounds:
        """All curved pieces (cylinder rims, sphere and capsule balls) stacked, each in its
        link's frame (:mod:`reduced.model.shapes`); empty for a body of boxes, meshes and leg
        tips."""
        return self._stacked_rounds[0]

    @cached_property
    def round_link(self) -> np.ndarray:
        """Index of the link each piece of :attr:`rounds_local` belongs to."""
        counts = [len(r) for r in self.chain.link_rounds]
        return np.repeat(np.arange(len(counts), dtype=int), counts)

    @property
    def point_round(self) -> np.ndarray:
        """The piece of :attr:`rounds_local` each row of :attr:`points_local` samples (``-1``:
        an exact point)."""
        return self._stacked_rounds[1]

    @cached_property
    def extreme_points(self) -> np.ndarray:
        """Indices (sorted) of the bounding points that are vertices of their own link's hull.

        A point inside (or on a face of) the hull of its rigid link's other points is a convex
        combination of them in every shape, so it is never a vertex of the body's hull and
        never the only contact: dropping it leaves the CoM height h(d) and every rest state
        unchanged.
        """
        from scipy.spatial import ConvexHull, QhullError

        keep = []
        for k in range(self.n_links):
            idx = np.flatnonzero(self.point_link == k)
            try:
                keep.extend(idx[ConvexHull(self.points_local[idx]).vertices])
            except (QhullError, ValueError):  # flat or tiny link geometry: keep all its points
                keep.extend(idx)
        return np.sort(np.asarray(keep, dtype=int))

    @cached_property
    def joint_lower(self) -> np.ndarray:
        """Lower joint limits [rad], head to tail."""
        return np.asarray(self.pin_model.lowerPositionLimit[7:], dtype=float)

    @cached_property
    def joint_upper(self) -> np.ndarray:
        """Upper joint limits [rad], head to tail."""
        return np.asarray(self.pin_model.upperPositionLimit[7:], dtype=float)

    @cached_property
    def effort_limit(self) -> np.ndarray:
        """Joint torque limits [N·m] (servo stall torque), head to tail."""
        return np.asarray(self.pin_model.effortLimit[6:], dtype=float)

    @cached_property
    def velocity_limit(self) -> np.ndarray:
        """Joint speed limits [rad/s] (servo no-load speed), head to tail."""
        return np.asarray(self.pin_model.velocityLimit[6:], dtype=float)

    @cached_property
    def urdf_sha256(self) -> str:
        """SHA-256 of the robot description (URDF text): which robot a saved result is for."""
        return hashlib.sha256(self.urdf.encode()).hexdigest()

    @property
    def leg_length(self) -> float | None:
        """Leg length [m] of the generating morphology, or ``None`` for a user's URDF."""
        return None if self.morphology is None else self.morphology.legs.length

    @property
    def leg_cm(self) -> float:
        """Leg length [cm] that labels (and seeds) this robot's cells: 0 for a user's URDF."""
        if self.leg_length is None:
            return 0.0
        return round(self.leg_length * 100.0, 6)

    @cached_property
    def body_length(self) -> float:
        """Length of the straight body [m]: extent of its bounding points along head → tail."""
        pts = self.body_points(np.zeros(self.n_joints))
        axis = self.body_axis(np.zeros(self.n_joints))
        proj = pts @ axis
        return float(proj.max() - proj.min())

    # ---- single configuration (Pinocchio) -----------------------------------------------------
    def configuration(
        self,
        q: np.ndarray,
        rotation: np.ndarray | None = None,
        position: np.ndarray | None = None,
    ) -> np.ndarray:
        """Pinocchio configuration vector from joint angles [rad] and the head link's pose."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n_joints,):
            raise ValueError(f"expected {self.n_joints} joint angles, got shape {q.shape}")
        rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
        pos = np.zeros(3) if position is None else np.asarray(position, dtype=float)
        quat = pin.Quaternion(rot).coeffs()  # x, y, z, w
        return np.concatenate([pos, quat, q])

    def com(
        self, q: np.ndarray, rotation: np.ndarray | None = None, position: np.ndarray | None = None
    ) -> np.ndarray:
        """Centre of mass [m] in the world (the head frame when no pose is given)."""
        data = self.pin_model.createData()
        return np.array(
            pin.centerOfMass(self.pin_model, data, self.configuration(q, rotation, position))
        )

    def link_placements(
        self, q: np.ndarray, rotation: np.ndarray | None = None, position: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Link frame rotations (K, 3, 3) and origins (K, 3) [m] in the world, via Pinocchio."""
        data = self.pin_model.createData()
        pin.forwardKinematics(self.pin_model, data, self.configuration(q, rotation, position))
        oMi = [data.oMi[j] for j in range(1, self.n_links + 1)]
        return np.array([m.rotation for m in oMi]), np.array([m.translation for m in oMi])

    def gravity_torques(
        self, q: np.ndarray, rotation: np.ndarray | None = None, gravity: float = GRAVITY
    ) -> np.ndarray:
        r"""Quasi-static gravity torques at the joints [N·m] for a head-link orientation.

        The torque each joint must exert to hold the shape ``q`` at rest when the head link is
        held and the rest of the chain hangs free (a cantilever, no ground contact):
        :math:`\tau = g(q)` of the free-flyer model, actuated part. ``gravity`` [m/s²] points
        along world −z.
        """
        model = self.pin_model.copy()
        model.gravity = pin.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
        data = model.createData()
        tau = pin.computeGeneralizedGravity(model, data, self.configuration(q, rotation))
        return np.asarray(tau[6:], dtype=float)

    def body_points(
        self, q: np.ndarray, rotation: np.ndarray | None = None, position: np.ndarray | None = None
    ) -> np.ndarray:
        """All bounding points (P, 3) [m] (point, coordinate) in the world (rows match
        :attr:`point_link`)."""
        rots, origins = self.link_placements(q, rotation, position)
        idx = self.point_link
        return np.einsum("pij,pj->pi", rots[idx], self.points_local) + origins[idx]

    def body_axis(self, q: np.ndarray) -> np.ndarray:
        """Unit vector from the head link's origin to the tail link's origin (head frame)."""
        _, origins = self.link_placements(q)
        axis = origins[-1] - origins[0]
        return axis / np.linalg.norm(axis)
