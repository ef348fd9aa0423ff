r"""The URDF writer: the single robot description that Pinocchio and PyBullet both load.

Conventions of the generated file:

- Links ``link_0`` (head) … ``link_{n}`` (tail). Link k's frame sits on joint k's axis (link 0's
  frame sits where a joint 0 would be), x towards the tail, z dorsal; its box is centred at
  ``(pitch/2, 0, 0)``.
- Joints are named by role and by their index within that role, counted from the head:
  ``vertical_1, lateral_1, vertical_2, …``. Vertical joints turn about the link's y axis
  (pitch, bending the body in its vertical plane); lateral joints about its z axis (yaw).
  Joint k's origin is ``(pitch, 0, 0)`` in link k − 1.
- Every box (module or leg bar) appears once as visual and once as collision geometry; the
  link's inertial is the exact sum of its boxes (solid cuboids, parallel-axis theorem):

  .. math:: I_\text{box} = \tfrac{m}{12}\,\mathrm{diag}(b^2+c^2,\ a^2+c^2,\ a^2+b^2)

- Joint limits: ±``module.joint_limit`` [rad]; effort = stall torque [N·m]; velocity =
  no-load speed [rad/s].
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from reduced.model.morphology import Morphology


@dataclass(frozen=True)
class Box:
    """A solid cuboid rigidly attached to a link.

    Attributes:
        size: Edge lengths along the box's own x, y, z [m].
        xyz: Centre in the link frame [m].
        rpy: Orientation in the link frame, URDF roll-pitch-yaw [rad].
        mass: Mass [kg].
        name: What the box is (``module``, ``leg_left``, ``leg_right``; ``leg_left_k``, … with
            several pairs per link).
    """

    size: tuple[float, float, float]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    mass: float
    name: str


def rpy_matrix(rpy: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Rotation matrix of URDF roll-pitch-yaw angles [rad] (R = Rz(y) Ry(p) Rx(r))."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def box_inertia(mass: float, size: tuple[float, float, float]) -> np.ndarray:
    """Inertia tensor of a solid cuboid about its centre, in its own axes [kg·m²]."""
    a, b, c = size
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def link_boxes(morph: Morphology, k: int) -> list[Box]:
    """The boxes of link ``k``: its module box, then its leg bars if it carries legs."""
    mod = morph.module
    boxes = [
        Box(
            (mod.length, mod.width, mod.height),
            (mod.pitch / 2, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            morph.link_mass(k),
            "module",
        )
    ]
    if k in morph.leg_links:
        legs = morph.legs
        # the bar's root: flush with the ventral face at mount 0, the dorsal face at mount 1
        z_mount = -mod.height / 2 + legs.thickness / 2 + legs.mount * (mod.height - legs.thickness)
        for pair in range(legs.pairs):
            # pair k of p at the middle of the k-th of p slices of the box (one pair: its middle)
            x = mod.pitch / 2 + mod.length * ((pair + 0.5) / legs.pairs - 0.5)
            for side, sign in (("left", 1.0), ("right", -1.0)):
                roll = -sign * legs.tilt  # tips go down for a positive tilt
                half = rpy_matrix((roll, 0.0, 0.0)) @ np.array([0.0, sign * legs.length / 2, 0.0])
                centre = np.array([x, sign * mod.width / 2, z_mount]) + half
                boxes.append(
                    Box(
                        (legs.width, legs.length, legs.thickness),
                        (float(centre[0]), float(centre[1]), float(centre[2])),
                        (roll, 0.0, 0.0),
                        legs.bar_mass,
                        f"leg_{side}" if legs.pairs == 1 else f"leg_{side}_{pair + 1}",
                    )
                )
    return boxes


def combined_inertial(boxes: list[Box]) -> tuple[float, np.ndarray, np.ndarray]:
    """Total mass [kg], centre of mass [m] and inertia about it [kg·m²] of rigid boxes."""
    mass = sum(b.mass for b in boxes)
    com = sum(b.mass * np.asarray(b.xyz) for b in boxes) / mass
    inertia = np.zeros((3, 3))
    for b in boxes:
        rot = rpy_matrix(b.rpy)
        r = np.asarray(b.xyz) - com
        inertia += rot @ box_inertia(b.mass, b.size) @ rot.T
        inertia += b.mass * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def joint_names(morph: Morphology) -> tuple[str, ...]:
    """Joint names head to tail: role plus 1-based index within the role."""
    counts = {"vertical": 0, "lateral": 0}
    names = []
    for role in morph.roles:
        counts[role] += 1
        names.append(f"{role}_{counts[role]}")
    return tuple(names)


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v: tuple[float, ...] | np.ndarray) -> str:
    return " ".join(_f(x) for x in v)


def _box_xml(tag: str, box: Box) -> str:
    return (
        f'    <{tag} name="{box.name}">\n'
        f'      <origin xyz="{_vec(box.xyz)}" rpy="{_vec(box.rpy)}"/>\n'
        f'      <geometry><box size="{_vec(box.size)}"/></geometry>\n'
        + ('      <material name="body"/>\n' if tag == "visual" else "")
        + f"    </{tag}>\n"
    )


def write_urdf(morph: Morphology, name: str = "selfright_chain") -> str:
    """The URDF text of ``morph`` (see the module docstring for its conventions)."""
    mod = morph.module
    parts = [
        '<?xml version="1.0"?>\n',
        f"<robot name={quoteattr(name)}>\n",
        '  <material name="body"><color rgba="0.15 0.35 0.75 1"/></material>\n',
    ]
    for k in range(morph.n_links):
        boxes = link_boxes(morph, k)
        mass, com, inertia = combined_inertial(boxes)
        parts.append(f'  <link name="link_{k}">\n')
        parts.append(
            "    <inertial>\n"
            f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{_f(mass)}"/>\n'
            f'      <inertia ixx="{_f(inertia[0, 0])}" ixy="{_f(inertia[0, 1])}" '
            f'ixz="{_f(inertia[0, 2])}" iyy="{_f(inertia[1, 1])}" iyz="{_f(inertia[1, 2])}" '
            f'izz="{_f(inertia[2, 2])}"/>\n'
            "    </inertial>\n"
        )
        for box in boxes:
            parts.append(_box_xml("visual", box))
            parts.append(_box_xml("collision", box))
        parts.append("  </link>\n")
    for j, (jname, role) in enumerate(zip(joint_names(morph), morph.roles, strict=True), start=1):
        axis = "0 1 0" if role == "vertical" else "0 0 1"
        parts.append(
            f'  <joint name="{jname}" type="revolute">\n'
            f'    <parent link="link_{j - 1}"/>\n'
            f'    <child link="link_{j}"/>\n'
            f'    <origin xyz="{_f(mod.pitch)} 0 0" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit lower="{_f(-mod.joint_limit)}" upper="{_f(mod.joint_limit)}" '
            f'effort="{_f(mod.stall_torque)}" velocity="{_f(mod.no_load_speed)}"/>\n'
            "  </joint>\n"
        )
    parts.append("</robot>\n")
    return "".join(parts)
