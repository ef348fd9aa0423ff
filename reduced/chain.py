"""Reading a URDF as a serial chain of revolute joints, with its collision boxes as points.

This is the bring-your-own-robot path, and the generated URDF goes through it too, so the
reference robot and a user's robot are checked and measured by the same code.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from reduced.errors import InvalidRobot
from reduced.morphology import ROLES
from reduced.urdf import rpy_matrix

CYLINDER_SIDES = 16  # polygon used for a cylinder's end circles


@dataclass(frozen=True)
class Chain:
    """A serial chain read from a URDF.

    Attributes:
        base_link: Name of the root (head) link.
        link_names: Links from the base to the tail.
        joint_names: Joints from the base to the tail (joint k joins links k and k + 1).
        roles: Role of each joint (``vertical`` or ``lateral``), same order.
        link_points: Per link, the bounding points of its collision geometry in its frame [m].
    """

    base_link: str
    link_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    roles: tuple[str, ...]
    link_points: tuple[np.ndarray, ...]


def _floats(text: str | None, n: int, what: str) -> np.ndarray:
    if text is None:
        return np.zeros(n)
    try:
        values = np.array([float(x) for x in text.split()])
    except ValueError as err:
        raise InvalidRobot(what, f"cannot read numbers from {text!r}") from err
    if values.shape != (n,):
        raise InvalidRobot(what, f"expected {n} numbers, got {text!r}")
    return values


def _geometry_points(link: str, geometry: ET.Element) -> np.ndarray:
    shape = next(iter(geometry), None)
    if shape is None:
        raise InvalidRobot(f"link {link}", "collision element without geometry")
    if shape.tag == "box":
        sx, sy, sz = _floats(shape.get("size"), 3, f"link {link} box size") / 2
        return np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    if shape.tag == "cylinder":
        r = float(shape.get("radius", "nan"))
        h = float(shape.get("length", "nan"))
        if not (r > 0 and h > 0):
            raise InvalidRobot(f"link {link}", "cylinder needs positive radius and length")
        ang = np.linspace(0, 2 * math.pi, CYLINDER_SIDES, endpoint=False)
        ring = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
        return np.concatenate(
            [np.column_stack([ring, np.full(len(ring), z)]) for z in (-h / 2, h / 2)]
        )
    if shape.tag == "sphere":
        r = float(shape.get("radius", "nan"))
        if not r > 0:
            raise InvalidRobot(f"link {link}", "sphere needs a positive radius")
        grid = np.array(
            [[x, y, z] for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if x or y or z],
            dtype=float,
        )
        return r * grid / np.linalg.norm(grid, axis=1, keepdims=True)
    raise InvalidRobot(
        f"link {link}",
        f"{shape.tag} collision geometry is not supported (use box, cylinder, sphere)",
    )


def read_chain(urdf: str, roles: dict[str, str], base_link: str | None = None) -> Chain:
    """Parse URDF text into a :class:`Chain`, checking it is a serial chain of revolute joints.

    Args:
        urdf: URDF XML text.
        roles: Role (``vertical`` or ``lateral``) of every joint, by joint name.
        base_link: The head link; by default the URDF's root link. It must be the root.

    Raises:
        InvalidRobot: not a serial chain, a joint that is not revolute, a role missing or
            unknown, or unsupported collision geometry.
    """
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as err:
        raise InvalidRobot("URDF", f"not valid XML ({err})") from err
    if root.tag != "robot":
        raise InvalidRobot("URDF", f"root element is <{root.tag}>, expected <robot>")
    links = {el.get("name"): el for el in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, list[ET.Element]] = {name: [] for name in links}
    parent_of: dict[str, str] = {}
    for joint in joints:
        name = joint.get("name")
        jtype = joint.get("type")
        if jtype != "revolute":
            raise InvalidRobot(f"joint {name}", f"type {jtype!r} is not revolute")
        parent = joint.find("parent").get("link")
        child = joint.find("child").get("link")
        for link in (parent, child):
            if link not in links:
                raise InvalidRobot(f"joint {name}", f"refers to unknown link {link!r}")
        children[parent].append(joint)
        parent_of[child] = parent
    roots = [name for name in links if name not in parent_of]
    if base_link is None:
        if len(roots) != 1:
            raise InvalidRobot("URDF", f"not a serial chain: {len(roots)} root links {roots}")
        base_link = roots[0]
    if base_link not in links:
        raise InvalidRobot(f"base link {base_link}", "is not a link of the URDF")
    if base_link not in roots:
        raise InvalidRobot(f"base link {base_link}", "is not the URDF's root link")
    chain_links, chain_joints = [base_link], []
    while children[chain_links[-1]]:
        kids = children[chain_links[-1]]
        if len(kids) > 1:
            names = [j.get("name") for j in kids]
            raise InvalidRobot(f"link {chain_links[-1]}", f"not a serial chain: joints {names}")
        chain_joints.append(kids[0].get("name"))
        chain_links.append(kids[0].find("child").get("link"))
    if len(chain_links) != len(links):
        stray = sorted(set(links) - set(chain_links))
        raise InvalidRobot("URDF", f"not a serial chain: links {stray} hang off the chain")
    if not chain_joints:
        raise InvalidRobot("URDF", "has no joints")
    unknown = sorted(set(roles) - set(chain_joints))
    if unknown:
        raise InvalidRobot(f"joint {unknown[0]}", "has a role but is not in the URDF")
    chain_roles = []
    for name in chain_joints:
        if name not in roles:
            raise InvalidRobot(f"joint {name}", "has no role (vertical or lateral)")
        if roles[name] not in ROLES:
            raise InvalidRobot(f"joint {name}", f"role {roles[name]!r} is not one of {ROLES}")
        chain_roles.append(roles[name])
    points = []
    for name in chain_links:
        pts = []
        for coll in links[name].findall("collision"):
            origin = coll.find("origin")
            xyz = _floats(None if origin is None else origin.get("xyz"), 3, f"link {name} origin")
            rpy = _floats(None if origin is None else origin.get("rpy"), 3, f"link {name} origin")
            local = _geometry_points(name, coll.find("geometry"))
            pts.append(local @ rpy_matrix(rpy).T + xyz)
        points.append(np.concatenate(pts) if pts else np.zeros((0, 3)))
    if not any(len(p) for p in points):
        raise InvalidRobot("URDF", "no link has collision geometry to bound the body")
    return Chain(
        base_link, tuple(chain_links), tuple(chain_joints), tuple(chain_roles), tuple(points)
    )


def roles_from_names(urdf: str) -> dict[str, str]:
    """Roles read from joint names that follow the ``vertical_k`` / ``lateral_k`` scheme."""
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as err:
        raise InvalidRobot("URDF", f"not valid XML ({err})") from err
    roles = {}
    for joint in root.findall("joint"):
        name = joint.get("name", "")
        role = name.split("_", 1)[0]
        if role not in ROLES:
            raise InvalidRobot(
                f"joint {name}", "name does not start with vertical_/lateral_; give its role"
            )
        roles[name] = role
    return roles
