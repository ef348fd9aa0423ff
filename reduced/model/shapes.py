r"""Bounding points of collision shapes: the points whose convex hull stands for a link's body.

The landscape needs, per link, a finite set of points whose hull is the body; this module turns
each collision shape Pinocchio loads (a coal geometry, in its own frame) into such points:

- box: its 8 corners (exact);
- mesh (STL, OBJ, DAE: whatever Pinocchio's assimp reads): the vertices of the convex hull of
  its vertices, already scaled (exact for the hull, which is also what PyBullet collides with);
- cylinder, sphere, capsule: a polygonal sampling *inscribed* in the shape, so the support
  function (the height of the shape above its lowest point, and so the CoM height h) is
  underestimated, never overestimated:

  - cylinder (radius r): each end circle a regular :data:`CYLINDER_SIDES`-gon; the error in the
    support is at most :math:`r\,(1-\cos(\pi/32)) = 0.0048\,r` (0.12 mm for r = 25 mm);
  - sphere and capsule ends (radius r): :data:`SPHERE_RINGS` + 1 circles of latitude (poles
    included) spaced π/16, each of ``2 · SPHERE_RINGS`` points; the error in the support is at
    most :data:`SPHERE_SUPPORT_ERROR` · r (1.9 %; measured in the tests over random directions
    and bounded there).

  A body's h is the support of its points along the vertical, so these are also the largest
  errors in h a curved shape adds (per shape; they do not add up along the chain).

The points are the combinatorial skeleton the hull machinery works on. The curved shapes are
also kept exactly, as :class:`Rounds` (:func:`shape_geometry`): a cylinder is the hull of its
two rim discs, a capsule of its two end balls, a sphere one ball, and the support of a piece
with centre c, radius r and disc normal a (a = 0 for a ball) is

.. math:: h(u) = u\cdot c + r\,\lVert u - (u\cdot a)\,a \rVert ,

which :mod:`landscape.exact` uses to make every height the landscape reports exact. Each
sampled point knows the piece it samples (``-1`` for box corners and mesh vertices, which are
exact themselves).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np

from reduced.errors import InvalidRobot

CYLINDER_SIDES = 32  # vertices of each end circle of a cylinder
SPHERE_RINGS = 16  # latitude steps pole to pole of a sphere (or a capsule's end)
SPHERE_SUPPORT_ERROR = 0.019  # bound on (exact − sampled support) / radius of the sphere sampling


@dataclass(frozen=True)
class Rounds:
    """Curved pieces of collision shapes, exactly: balls (axis 0) and discs (unit normal axis).

    Attributes:
        centre: Centres (F, 3) [m].
        axis: Disc normals (F, 3), unit; zero rows for balls.
        radius: Radii (F,) [m].
    """

    centre: np.ndarray
    axis: np.ndarray
    radius: np.ndarray

    @classmethod
    def none(cls) -> Rounds:
        """No curved piece."""
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))

    def __len__(self) -> int:
        return len(self.radius)

    def placed(self, rotation: np.ndarray, translation: np.ndarray) -> Rounds:
        """The pieces in a parent frame: x ↦ rotation x + translation [m]."""
        return Rounds(self.centre @ rotation.T + translation, self.axis @ rotation.T, self.radius)

    @classmethod
    def concatenate(cls, parts: list[Rounds]) -> Rounds:
        """All pieces of ``parts``, in order."""
        if not parts:
            return cls.none()
        return cls(
            np.concatenate([p.centre for p in parts]),
            np.concatenate([p.axis for p in parts]),
            np.concatenate([p.radius for p in parts]),
        )


def stack(
    parts: list[tuple[np.ndarray, Rounds, np.ndarray]],
) -> tuple[np.ndarray, Rounds, np.ndarray]:
    """Shapes' points (P_i, 3), pieces and the piece each point samples, stacked in order:
    the points' piece indices (``-1`` kept) follow their pieces into the stacked numbering."""
    owners, offset = [], 0
    for _, pieces, owner in parts:
        owners.append(np.where(owner >= 0, owner + offset, -1))
        offset += len(pieces)
    return (
        np.concatenate([p for p, _, _ in parts]) if parts else np.zeros((0, 3)),
        Rounds.concatenate([r for _, r, _ in parts]),
        np.concatenate(owners) if owners else np.zeros(0, dtype=int),
    )


def _circle(radius: float, n: int, z: float) -> np.ndarray:
    ang = 2.0 * math.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(ang), radius * np.sin(ang), np.full(n, z)])


def _sphere(radius: float, shift: float = 0.0) -> np.ndarray:
    """The sphere sampling centred at (0, 0, 0); a capsule's halves move by ±``shift`` [m]."""
    rows = []
    for i in range(SPHERE_RINGS + 1):
        polar = math.pi * i / SPHERE_RINGS
        z = radius * math.cos(polar)
        offset = shift if z > 0 else -shift if z < 0 else 0.0
        if i in (0, SPHERE_RINGS):
            rows.append(np.array([[0.0, 0.0, z + offset]]))
        elif offset == 0.0 and shift > 0.0:  # a capsule's equator: a ring at each end
            ring = _circle(radius * math.sin(polar), 2 * SPHERE_RINGS, 0.0)
            up = np.array([0.0, 0.0, shift])
            rows += [ring + up, ring - up]
        else:
            rows.append(_circle(radius * math.sin(polar), 2 * SPHERE_RINGS, z + offset))
    return np.concatenate(rows)


def _hull_vertices(vertices: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull, QhullError

    unique = np.unique(vertices, axis=0)
    try:
        return unique[np.sort(ConvexHull(unique).vertices)]
    except (QhullError, ValueError):  # a flat or tiny mesh: all its vertices bound it
        return unique


def shape_points(geometry: coal.CollisionGeometry, what: str) -> np.ndarray:
    """Bounding points (P, 3) [m] of a coal collision shape, in the shape's own frame
    (:func:`shape_geometry`'s points)."""
    return shape_geometry(geometry, what)[0]


def shape_geometry(
    geometry: coal.CollisionGeometry, what: str
) -> tuple[np.ndarray, Rounds, np.ndarray]:
    """Bounding points (P, 3) [m] of a coal collision shape, its curved pieces and the piece
    each point samples (P,) (``-1``: an exact point), in the shape's own frame.

    Args:
        geometry: A coal Box, Cylinder, Sphere, Capsule or mesh (BVH model or Convex).
        what: The shape's owner for error messages (e.g. ``link module_3``).

    Raises:
        InvalidRobot: a shape kind that cannot bound a body (plane, cone, ellipsoid, …) or an
            empty mesh.
    """
    if isinstance(geometry, coal.Box):
        sx, sy, sz = np.asarray(geometry.halfSide, dtype=float)
        box = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
        return box, Rounds.none(), np.full(8, -1)
    if isinstance(geometry, coal.Cylinder):
        r, h = float(geometry.radius), float(geometry.halfLength)
        points = np.concatenate([_circle(r, CYLINDER_SIDES, -h), _circle(r, CYLINDER_SIDES, h)])
        rims = Rounds(
            np.array([[0.0, 0.0, -h], [0.0, 0.0, h]]),
            np.tile([0.0, 0.0, 1.0], (2, 1)),
            np.full(2, r),
        )
        return points, rims, np.repeat([0, 1], CYLINDER_SIDES)
    if isinstance(geometry, (coal.Sphere, coal.Capsule)):
        r = float(geometry.radius)
        h = float(geometry.halfLength) if isinstance(geometry, coal.Capsule) else 0.0
        points = _sphere(r, h)
        if h == 0.0:
            return (
                points,
                Rounds(np.zeros((1, 3)), np.zeros((1, 3)), np.array([r])),
                np.zeros(len(points), dtype=int),
            )
        ends = Rounds(np.array([[0.0, 0.0, h], [0.0, 0.0, -h]]), np.zeros((2, 3)), np.full(2, r))
        return points, ends, np.where(points[:, 2] > 0.0, 0, 1)
    if isinstance(geometry, coal.BVHModelBase):
        vertices = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
        if len(vertices) == 0:
            raise InvalidRobot(what, "mesh collision geometry has no vertices")
        hull = _hull_vertices(vertices)
        return hull, Rounds.none(), np.full(len(hull), -1)
    raise InvalidRobot(
        what,
        f"{type(geometry).__name__} collision geometry is not supported "
        "(use box, cylinder, sphere, capsule or mesh)",
    )
