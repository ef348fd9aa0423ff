r"""A user's URDF made into the toolkit's robot description (its *normal form*).

The landscape, the roll measure and the simulator take a serial chain of revolute joints whose
link frames have z dorsal. A robot as people publish it has fixed joints inside its modules, a
dummy root, module frames turned about the body axis at every joint, legs with joints of their
own. :func:`import_urdf` makes one URDF text of the normal form from it, which Pinocchio and
PyBullet then both load (so both engines see one robot):

1. **Fixed joints merged**: Pinocchio's URDF model merges every fixed joint's child into its
   parent body (masses, CoMs and inertias summed, frames kept); the normal form writes each
   merged body as one link with its inertial in principal axes. A link without ``<inertial>``
   is 0 kg in both engines (PyBullet alone would give it 1 kg and unit inertia).
2. **Spine and locked joints**: the spine is ``spine`` (``--spine``) or, by default, the
   longest chain of one-degree-of-freedom joints from the base link, stopping at a link where
   two branches tie (the left and right legs of the last segment). Every other joint is locked
   at ``lock`` (``--lock``, default 0 rad) with ``pin.buildReducedModel``: its child bodies
   become part of the spine link they hang from, so PyBullet holds them as rigid parts of one
   link — exactly rigid, with no servo compliance, no extra actuators and no extra
   self-collision pairs, which position servos would add.
3. **Body frames**: the dorsal axis d is the base link's z (``dorsal_axis`` overrides it) and
   the body axis runs from the base link's origin to the far end's at q = 0; each link's frame
   is turned, at q = 0, to the base body frame (x head → tail across d, z = d), so every link's
   z is its dorsal axis in every configuration. Joint axes, inertias and shapes are rewritten
   in the turned frames; joint angles are unchanged (the joints' origins stay put).
4. **Roles**: a joint whose axis at q = 0 lies within :data:`ROLE_ANGLE` of the body's lateral
   direction is vertical (pitch), of the dorsal direction lateral (yaw); ``roles`` overrides.
   An axis pointing the negative way is reversed (with its limits), so a positive angle bends
   every joint of a role the same way, as on the generated robot; the joint's angle then reads
   −q of the user's.

A URDF already in normal form (the generated one, or one this module wrote) is returned as it
is, so importing is idempotent and the reference robots do not change.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from reduced.errors import InvalidRobot
from reduced.model.chain import load_geometry, load_model, parse_urdf
from reduced.model.inertias import placeholder_warnings
from reduced.model.morphology import ROLES
from reduced.model.normal_form import write_normal_form

ROLE_ANGLE = math.radians(10.0)  # [rad] a joint axis this close to lateral/dorsal has that role
MIN_JOINTS, MAX_JOINTS = 5, 20  # spine joints the toolkit takes
FRAME_TOLERANCE = 1e-12  # |C − I| below this: a link frame already is its body frame
_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}


@dataclass(frozen=True)
class ImportedRobot:
    """A user's URDF in normal form.

    Attributes:
        urdf: The normal-form URDF text (the input itself when it already was).
        roles: Role of every spine joint, by name.
        base_link: The head link.
        warnings: One line per kind of placeholder inertia found (loaded as given).
        locked: Locked joint angles [rad], by joint name.
        reversed: Spine joints whose axis was reversed (their angle is −q of the user's).
    """

    urdf: str
    roles: dict[str, str]
    base_link: str
    warnings: tuple[str, ...] = ()
    locked: dict[str, float] | None = None
    reversed: tuple[str, ...] = ()


# ---- reading ---------------------------------------------------------------------------------
def _xml_joints(root: ET.Element) -> dict[str, str]:
    return {j.get("name", ""): j.get("type", "") for j in root.findall("joint")}


def _root_link(root: ET.Element, base_link: str | None) -> str:
    links = [el.get("name", "") for el in root.findall("link")]
    children = {j.find("child").get("link") for j in root.findall("joint")}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise InvalidRobot("URDF", f"not one tree: {len(roots)} root links {roots}")
    if base_link is not None and base_link != roots[0]:
        kind = "is not a link of the URDF" if base_link not in links else "is not the root link"
        raise InvalidRobot(f"base link {base_link}", f"{kind} (the root is {roots[0]})")
    return roots[0]


def _one_dof(model: pin.Model, j: int) -> bool:
    return model.joints[j].nv == 1


def _default_spine(model: pin.Model) -> list[int]:
    children: list[list[int]] = [[] for _ in range(model.njoints)]
    for j in range(2, model.njoints):
        if _one_dof(model, j):
            children[model.parents[j]].append(j)
    depth = [0] * model.njoints
    for j in reversed(range(1, model.njoints)):  # children come after their parents
        depth[j] = 1 + max((depth[c] for c in children[j]), default=0)
    spine, at = [], 1
    while children[at]:
        best = max(depth[c] for c in children[at])
        tied = [c for c in children[at] if depth[c] == best]
        if len(tied) > 1:
            break
        at = tied[0]
        spine.append(at)
    return spine


def _spine_ids(
    model: pin.Model, spine: tuple[str, ...] | None, xml_types: dict[str, str]
) -> list[int]:
    if spine is None:
        ids = _default_spine(model)
    else:
        ids = []
        for name in spine:
            if not model.existJointName(name):
                what = "is a fixed joint" if xml_types.get(name) == "fixed" else "is not a joint"
                raise InvalidRobot(f"joint {name}", f"{what} of the URDF (--spine)")
            ids.append(model.getJointId(name))
        for k, j in enumerate(ids):
            parent = 1 if k == 0 else ids[k - 1]
            if model.parents[j] != parent:
                raise InvalidRobot(
                    f"joint {model.names[j]}",
                    f"does not follow {model.names[parent]} outward from the base link (--spine)",
                )
    for j in ids:
        if model.joints[j].shortname() not in _REVOLUTE:
            name = model.names[j]
            raise InvalidRobot(
                f"joint {name}", f"type {xml_types.get(name, '?')!r} is not revolute (in the spine)"
            )
    if not MIN_JOINTS <= len(ids) <= MAX_JOINTS:
        names = ",".join(model.names[j] for j in ids) or "none"
        raise InvalidRobot(
            "spine",
            f"{len(ids)} revolute joints ({names}); the toolkit takes {MIN_JOINTS} to "
            f"{MAX_JOINTS} (name them with --spine)",
        )
    return ids


def _lock(
    model: pin.Model,
    geom: pin.GeometryModel,
    spine_ids: list[int],
    lock: dict[str, float],
) -> tuple[pin.Model, pin.GeometryModel, dict[str, float]]:
    spine_names = {model.names[j] for j in spine_ids}
    for name in lock:
        if name in spine_names:
            raise InvalidRobot(f"joint {name}", "is in the spine and cannot be locked (--lock)")
        if not model.existJointName(name):
            raise InvalidRobot(f"joint {name}", "is not a moving joint of the URDF (--lock)")
    q_ref = pin.neutral(model)
    locked_ids, locked = [], {}
    for j in range(2, model.njoints):
        if j in spine_ids:
            continue
        name, joint = model.names[j], model.joints[j]
        angle = lock.get(name, 0.0)
        if joint.nq == 1:
            q_ref[joint.idx_q] = angle
        elif joint.nq == 2 and joint.nv == 1:  # continuous joint: (cos, sin)
            q_ref[joint.idx_q : joint.idx_q + 2] = (math.cos(angle), math.sin(angle))
        elif name in lock:
            raise InvalidRobot(f"joint {name}", "has several degrees of freedom: lock it at 0")
        locked_ids.append(j)
        locked[name] = angle
    if not locked_ids:
        return model, geom, locked
    reduced_model, reduced_geom = pin.buildReducedModel(model, geom, locked_ids, q_ref)
    return reduced_model, reduced_geom, locked


def _body_frames(model: pin.Model, dorsal: np.ndarray) -> np.ndarray:
    """Per body (joint 1 …), C with columns the body frame's axes in the link frame."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    rots = [data.oMi[j].rotation for j in range(1, model.njoints)]
    axis = data.oMi[model.njoints - 1].translation - data.oMi[1].translation
    across = axis - (axis @ dorsal) * dorsal
    if np.linalg.norm(across) < 1e-9 * max(1.0, np.linalg.norm(axis)):
        raise InvalidRobot(
            "dorsal axis", f"{dorsal.tolist()} runs along the body: choose another --dorsal-axis"
        )
    x = across / np.linalg.norm(across)
    base = np.column_stack([x, np.cross(dorsal, x), dorsal])
    return np.array([R.T @ base for R in rots])


def _joint_axis(model: pin.Model, j: int) -> np.ndarray:
    kind = model.joints[j].shortname()
    if kind == "JointModelRevoluteUnaligned":
        axis = np.asarray(model.joints[j].extract().axis, dtype=float)
        return axis / np.linalg.norm(axis)
    return np.eye(3)["XYZ".index(kind[-1])]


def _roles(
    model: pin.Model, frames: np.ndarray, roles: dict[str, str] | None
) -> tuple[dict[str, str], list[np.ndarray], tuple[str, ...]]:
    """Roles, body-frame axes (signs made positive) and the reversed joints."""
    names = [model.names[j] for j in range(2, model.njoints)]
    if roles is not None:
        unknown = sorted(set(roles) - set(names))
        if unknown:
            raise InvalidRobot(f"joint {unknown[0]}", "has a role but is not in the spine")
    out, axes, reversed_ = {}, [], []
    threshold = math.cos(ROLE_ANGLE)
    for j, name in zip(range(2, model.njoints), names, strict=True):
        body_axis = frames[j - 1].T @ _joint_axis(model, j)
        if roles is not None:
            if name not in roles:
                raise InvalidRobot(f"joint {name}", "has no role (vertical or lateral)")
            if roles[name] not in ROLES:
                raise InvalidRobot(f"joint {name}", f"role {roles[name]!r} is not one of {ROLES}")
            role = roles[name]
        elif abs(body_axis[1]) >= threshold:
            role = "vertical"
        elif abs(body_axis[2]) >= threshold:
            role = "lateral"
        else:
            shown = " ".join(f"{v:.3g}" for v in frames[0] @ body_axis + 0.0)
            raise InvalidRobot(
                f"joint {name}",
                f"axis ({shown}) in the base link's body frame at q = 0 is neither lateral "
                "(vertical role) nor dorsal (lateral role): give --roles",
            )
        component = body_axis[1] if role == "vertical" else body_axis[2]
        if component < 0:
            body_axis = -body_axis
            reversed_.append(name)
        out[name] = role
        axes.append(body_axis)
    return out, axes, tuple(reversed_)


def _is_normal(
    root: ET.Element, model: pin.Model, frames: np.ndarray, locked: dict, reversed_: tuple
) -> bool:
    links = root.findall("link")
    meshes_absolute = all(Path(m.get("filename", "")).is_absolute() for m in root.iter("mesh"))
    return (
        len(links) == model.njoints - 1
        and all(link.find("inertial") is not None for link in links)
        and not locked
        and not reversed_
        and meshes_absolute
        and float(np.abs(frames - np.eye(3)).max()) <= FRAME_TOLERANCE
    )


def import_urdf(
    urdf: str,
    folder: Path | None = None,
    mesh_dir: Path | None = None,
    *,
    roles: dict[str, str] | None = None,
    base_link: str | None = None,
    spine: tuple[str, ...] | None = None,
    lock: dict[str, float] | None = None,
    dorsal_axis: np.ndarray | None = None,
) -> ImportedRobot:
    """A user's URDF text in normal form (module docstring).

    Args:
        urdf: URDF XML text.
        folder: The URDF's folder (relative mesh paths).
        mesh_dir: Folder of ``package://`` and relative mesh paths (``--mesh-dir``).
        roles: Role of every spine joint, by name (default: inferred from the axes).
        base_link: The head link; must be the URDF's root (default: the root).
        spine: Spine joints, base outward (default: the longest chain, module docstring).
        lock: Angles [rad] of locked joints by name (default 0 for every joint off the spine).
        dorsal_axis: The base link's dorsal axis, a unit vector of its frame (default +z).

    Raises:
        InvalidRobot: a missing mesh file, a spine that is not a chain of 5–20 revolute joints
            from the base link, a joint whose role cannot be inferred, unknown names.
    """
    root = parse_urdf(urdf)
    base = _root_link(root, base_link)
    xml_types = _xml_joints(root)
    model = load_model(urdf)
    geom = load_geometry(urdf, model, folder, mesh_dir)
    spine_ids = _spine_ids(model, spine, xml_types)
    model, geom, locked = _lock(model, geom, spine_ids, lock or {})
    frames = _body_frames(model, np.eye(3)[2] if dorsal_axis is None else dorsal_axis)
    roles_out, axes, reversed_ = _roles(model, frames, roles)
    warnings = placeholder_warnings(root)
    if _is_normal(root, model, frames, locked, reversed_):
        return ImportedRobot(urdf, roles_out, base, warnings, locked, reversed_)
    text = write_normal_form(model, geom, frames, axes, reversed_, root.get("name", "robot"))
    return ImportedRobot(text, roles_out, base, warnings, locked, reversed_)


def import_file(
    path: str | Path, mesh_dir: str | Path | None = None, **options: Any
) -> ImportedRobot:
    """:func:`import_urdf` of a file (``options``: its ``roles``, ``base_link``, ``spine``,
    ``lock``, ``dorsal_axis``); relative mesh paths are resolved against its folder."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise InvalidRobot(str(path), f"cannot be read ({err.strerror})") from err
    return import_urdf(
        text,
        path.parent.resolve(),
        None if mesh_dir is None else Path(mesh_dir),
        **options,
    )
