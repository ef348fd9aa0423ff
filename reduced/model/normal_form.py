"""Writing a serial Pinocchio model as a normal-form URDF (:mod:`reduced.model.imported`).

Each body is one link in its turned frame (z dorsal), with its inertial in principal axes and
every collision shape written once as visual and once as collision geometry; each spine joint
is revolute about its axis in the turned frames, reversed joints with their limits reversed.
Numbers are written with ``repr`` (shortest round-trip form), so the text loads back exactly.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import coal
import numpy as np
import pinocchio as pin


def _f(x: float) -> str:
    return repr(float(x) + 0.0)


def _vec(v: np.ndarray) -> str:
    return " ".join(_f(x) for x in v)


def _origin(rotation: np.ndarray, translation: np.ndarray) -> str:
    rpy = pin.rpy.matrixToRpy(rotation)
    return f'<origin xyz="{_vec(translation)}" rpy="{_vec(rpy)}"/>'


def _shape_xml(obj: pin.GeometryObject) -> str:
    g = obj.geometry
    if isinstance(g, coal.Box):
        return f'<box size="{_vec(2.0 * np.asarray(g.halfSide))}"/>'
    if isinstance(g, coal.Cylinder):
        return f'<cylinder radius="{_f(g.radius)}" length="{_f(2.0 * g.halfLength)}"/>'
    if isinstance(g, coal.Sphere):
        return f'<sphere radius="{_f(g.radius)}"/>'
    if isinstance(g, coal.Capsule):
        return f'<capsule radius="{_f(g.radius)}" length="{_f(2.0 * g.halfLength)}"/>'
    return f'<mesh filename={quoteattr(obj.meshPath)} scale="{_vec(obj.meshScale)}"/>'


def _inertial_xml(inertia: pin.Inertia, frame: np.ndarray) -> str:
    com = frame.T @ inertia.lever
    tensor = frame.T @ inertia.inertia @ frame
    values, vectors = np.linalg.eigh(0.5 * (tensor + tensor.T))
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]
    return (
        f'    <inertial>{_origin(vectors, com)}<mass value="{_f(inertia.mass)}"/>'
        f'<inertia ixx="{_f(values[0])}" ixy="0" ixz="0" iyy="{_f(values[1])}" iyz="0" '
        f'izz="{_f(values[2])}"/></inertial>\n'
    )


def _body_name(model: pin.Model, j: int) -> str:
    return next(f.name for f in model.frames if f.type == pin.BODY and f.parentJoint == j)


def write_normal_form(
    model: pin.Model,
    geom: pin.GeometryModel,
    frames: np.ndarray,
    axes: list[np.ndarray],
    reversed_: tuple[str, ...],
    name: str,
) -> str:
    """The normal-form URDF text of a serial Pinocchio model (see the module docstring)."""
    parts = [
        '<?xml version="1.0"?>\n',
        f"<robot name={quoteattr(name)}>\n",
        '  <material name="body"><color rgba="0.15 0.35 0.75 1"/></material>\n',
    ]
    links = [_body_name(model, j) for j in range(1, model.njoints)]
    for j, link in enumerate(links, start=1):
        frame = frames[j - 1]
        parts.append(f"  <link name={quoteattr(link)}>\n")
        parts.append(_inertial_xml(model.inertias[j], frame))
        for obj in geom.geometryObjects:
            if obj.parentJoint != j:
                continue
            origin = _origin(frame.T @ obj.placement.rotation, frame.T @ obj.placement.translation)
            shape = _shape_xml(obj)
            parts.append(
                f"    <visual>{origin}<geometry>{shape}</geometry>"
                '<material name="body"/></visual>\n'
                f"    <collision>{origin}<geometry>{shape}</geometry></collision>\n"
            )
        parts.append("  </link>\n")
    for j in range(2, model.njoints):
        joint, placement = model.joints[j], model.jointPlacements[j]
        parent, child = frames[j - 2], frames[j - 1]
        lower = model.lowerPositionLimit[joint.idx_q]
        upper = model.upperPositionLimit[joint.idx_q]
        if model.names[j] in reversed_:
            lower, upper = -upper, -lower
        origin = _origin(parent.T @ placement.rotation @ child, parent.T @ placement.translation)
        parts.append(
            f'  <joint name={quoteattr(model.names[j])} type="revolute">\n'
            f"    <parent link={quoteattr(links[j - 2])}/>\n"
            f"    <child link={quoteattr(links[j - 1])}/>\n"
            f"    {origin}\n"
            f'    <axis xyz="{_vec(axes[j - 2])}"/>\n'
            f'    <limit lower="{_f(lower)}" upper="{_f(upper)}" '
            f'effort="{_f(model.effortLimit[joint.idx_v])}" '
            f'velocity="{_f(model.velocityLimit[joint.idx_v])}"/>\n'
            "  </joint>\n"
        )
    parts.append("</robot>\n")
    return "".join(parts)
