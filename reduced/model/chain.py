"""Reading a URDF as a serial chain of revolute joints, with its collision shapes as points.

Pinocchio reads the file (:func:`load_model`, fixed joints merged into their parent body) and
its collision geometry (:func:`load_geometry`, coal shapes, meshes resolved against
``--mesh-dir`` and the URDF's folder); :mod:`reduced.model.shapes` turns the shapes into bounding
points. :func:`read_chain` accepts the toolkit's own robot descriptions: serial chains of
revolute joints. The generated URDF goes through it too, so the reference robot and a user's
robot are checked and measured by the same code; a user's file with fixed joints, a tree,
prismatic leg joints or other link frames is first made into such a description by
:mod:`reduced.model.imported`.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from reduced.errors import InvalidRobot
from reduced.model.morphology import ROLES
from reduced.model.shapes import Rounds, shape_geometry, stack
from reduced.model.urdf import rpy_matrix

_SHAPES = ("box", "cylinder", "sphere", "capsule", "mesh")


@dataclass(frozen=True)
class Chain:
    """A serial chain read from a URDF.

    Attributes:
        base_link: Name of the root (head) link.
        link_names: Links from the base to the tail.
        joint_names: Joints from the base to the tail (joint k joins links k and k + 1).
        roles: Role of each joint (``vertical`` or ``lateral``), same order.
        link_points: Per link, the bounding points of its collision geometry in its frame [m].
        link_rounds: Per link, its curved pieces (:class:`reduced.model.shapes.Rounds`) in its
        frame. link_point_round: Per link, the piece of ``link_rounds`` each point samples (``-1``:
            an exact point).
    """

    base_link: str
    link_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    roles: tuple[str, ...]
    link_points: tuple[np.ndarray, ...]
    link_rounds: tuple[Rounds, ...] = field(default=())
    link_point_round: tuple[np.ndarray, ...] = field(default=())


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


def resolve_mesh(filename: str, folder: Path | None, mesh_dir: Path | None, link: str) -> Path:
    """The file a URDF mesh ``filename`` names: ``package://PKG/REL``, relative or absolute.

    ``package://PKG/REL`` is looked for as ``MESH_DIR/PKG/REL``, ``MESH_DIR/REL``, then the same
    under the URDF's folder; a relative path under ``MESH_DIR`` then the URDF's folder.

    Raises:
        InvalidRobot: no such file (the message names it and where it was looked for).
    """
    roots = [d for d in (mesh_dir, folder) if d is not None]
    if filename.startswith("package://"):
        rel = filename[len("package://") :]
        package_free = rel.split("/", 1)[1] if "/" in rel else rel
        candidates = [d / r for d in roots for r in (rel, package_free)]
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://") :])]
    elif Path(filename).is_absolute():
        candidates = [Path(filename)]
    else:
        candidates = [d / filename for d in roots]
    for path in candidates:
        if path.is_file():
            return path.resolve()
    where = ", ".join(str(d) for d in roots) or "no folder (give --mesh-dir)"
    raise InvalidRobot(
        f"link {link}", f"mesh collision geometry file {filename!r} not found (looked in {where})"
    )


@dataclass(frozen=True)
class _Capsule:
    link: str
    placement: pin.SE3
    radius: float  # [m]
    length: float  # [m], of the cylindrical part


def _prepare(
    root: ET.Element, folder: Path | None, mesh_dir: Path | None
) -> tuple[str, list[_Capsule]]:
    """URDF text Pinocchio can load: mesh files made absolute, capsules taken out (urdfdom does
    not read them; :func:`load_geometry` adds them back)."""
    root = copy.deepcopy(root)
    capsules = []
    for link in root.findall("link"):
        name = link.get("name", "")
        for coll in link.findall("collision"):
            geometry = coll.find("geometry")
            shape = None if geometry is None else next(iter(geometry), None)
            if shape is None:
                raise InvalidRobot(f"link {name}", "collision element without geometry")
            if shape.tag == "mesh":
                filename = shape.get("filename", "")
                shape.set("filename", str(resolve_mesh(filename, folder, mesh_dir, name)))
            elif shape.tag == "capsule":
                origin = coll.find("origin")
                xyz = _floats(None if origin is None else origin.get("xyz"), 3, f"link {name}")
                rpy = _floats(None if origin is None else origin.get("rpy"), 3, f"link {name}")
                radius = float(shape.get("radius", "nan"))
                length = float(shape.get("length", "nan"))
                if not (radius > 0 and length >= 0):
                    raise InvalidRobot(f"link {name}", "capsule needs a positive radius and length")
                capsules.append(_Capsule(name, pin.SE3(rpy_matrix(rpy), xyz), radius, length))
                link.remove(coll)
            elif shape.tag not in _SHAPES:
                raise InvalidRobot(
                    f"link {name}",
                    f"{shape.tag} collision geometry is not supported (use {', '.join(_SHAPES)})",
                )
    return ET.tostring(root, encoding="unicode"), capsules


def parse_urdf(urdf: str) -> ET.Element:
    """The ``<robot>`` element of URDF text.

    Raises:
        InvalidRobot: not XML, or not a ``<robot>``.
    """
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as err:
        raise InvalidRobot("URDF", f"not valid XML ({err})") from err
    if root.tag != "robot":
        raise InvalidRobot("URDF", f"root element is <{root.tag}>, expected <robot>")
    return root


def load_model(urdf: str) -> pin.Model:
    """Pinocchio's model of URDF text with a free-flyer root (fixed joints merged).

    Raises:
        InvalidRobot: Pinocchio cannot load it.
    """
    try:
        return pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as err:
        message = " ".join(str(err).split())  # one line
        raise InvalidRobot("URDF", f"Pinocchio cannot load it ({message})") from err


def load_geometry(
    urdf: str, model: pin.Model, folder: Path | None = None, mesh_dir: Path | None = None
) -> pin.GeometryModel:
    """Pinocchio's collision geometry (coal shapes) of URDF text, attached to ``model``.

    Capsules, which Pinocchio's URDF parser does not read, are attached by hand to the body
    their link was merged into; mesh files are resolved by :func:`resolve_mesh`.

    Raises:
        InvalidRobot: a missing mesh file, an unsupported or unreadable shape.
    """
    text, capsules = _prepare(parse_urdf(urdf), folder, mesh_dir)
    try:
        geom = pin.buildGeomFromUrdfString(model, text, pin.COLLISION)
    except (RuntimeError, ValueError) as err:
        message = " ".join(str(err).split())  # one line
        raise InvalidRobot(
            "URDF", f"Pinocchio cannot load its collision geometry ({message})"
        ) from err
    for k, capsule in enumerate(capsules):
        frame_id = model.getFrameId(capsule.link, pin.BODY)
        frame = model.frames[frame_id]
        geom.addGeometryObject(
            pin.GeometryObject(
                f"{capsule.link}_capsule_{k}",
                frame.parentJoint,
                frame_id,
                frame.placement * capsule.placement,
                coal.Capsule(capsule.radius, capsule.length),
            )
        )
    return geom


def body_points(
    model: pin.Model, geom: pin.GeometryModel
) -> tuple[list[np.ndarray], list[Rounds], list[np.ndarray]]:
    """Per joint of ``model`` (1 = the root body), the bounding points of its collision shapes,
    their curved pieces and the piece each point samples
    (:func:`reduced.model.shapes.shape_geometry`) in the joint's frame [m]."""
    parts: list[list[tuple[np.ndarray, Rounds, np.ndarray]]] = [[] for _ in range(model.njoints)]
    for obj in geom.geometryObjects:
        local, pieces, of = shape_geometry(
            obj.geometry, f"link {model.frames[obj.parentFrame].name}"
        )
        rot, trans = obj.placement.rotation, obj.placement.translation
        parts[obj.parentJoint].append((local @ rot.T + trans, pieces.placed(rot, trans), of))
    stacked = [stack(p) for p in parts[1:]]
    return [s[0] for s in stacked], [s[1] for s in stacked], [s[2] for s in stacked]


def read_chain(
    urdf: str,
    roles: dict[str, str],
    base_link: str | None = None,
    folder: Path | None = None,
    mesh_dir: Path | None = None,
) -> Chain:
    """Parse URDF text into a :class:`Chain`, checking it is a serial chain of revolute joints.

    Args:
        urdf: URDF XML text.
        roles: Role (``vertical`` or ``lateral``) of every joint, by joint name.
        base_link: The head link; by default the URDF's root link. It must be the root.
        folder: The URDF's folder, against which relative mesh paths are resolved.
        mesh_dir: The folder of ``package://`` and relative mesh paths (``--mesh-dir``).

    Raises:
        InvalidRobot: not a serial chain, a joint that is not revolute, a role missing or
            unknown, unsupported collision geometry or a missing mesh file.
    """
    root = parse_urdf(urdf)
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
    model = load_model(urdf)
    points, rounds, owner = body_points(model, load_geometry(urdf, model, folder, mesh_dir))
    if not any(len(p) for p in points):
        raise InvalidRobot("URDF", "no link has collision geometry to bound the body")
    return Chain(
        base_link,
        tuple(chain_links),
        tuple(chain_joints),
        tuple(chain_roles),
        tuple(points),
        tuple(rounds),
        tuple(owner),
    )


def roles_from_names(urdf: str) -> dict[str, str]:
    """Roles read from joint names that follow the ``vertical_k`` / ``lateral_k`` scheme."""
    roles = {}
    for joint in parse_urdf(urdf).findall("joint"):
        name = joint.get("name", "")
        role = name.split("_", 1)[0]
        if role not in ROLES:
            raise InvalidRobot(
                f"joint {name}", "name does not start with vertical_/lateral_; give its role"
            )
        roles[name] = role
    return roles
