"""Robots as people publish them, written here (none is copied from a public repository).

- :func:`snake_urdf`: a modular snake in the style of public modular-snake descriptions: a
  dummy root link without ``<inertial>``, a fixed joint into each module, a fixed joint inside
  each module that turns its output frame 90° about the body axis (so the next module's frame,
  and the joint axis, turn 90° at every joint), cylinder collisions, zero-mass output links and
  a 1 kg unit-inertia dummy link at the tail.
- :func:`centipede_urdf`: a tree: a spine of alternating vertical/lateral joints, on every
  segment a pair of legs with a hip and a knee, box collisions and mesh collisions (a binary
  STL shank by ``package://`` and an OBJ head by a relative path; both written here).

The tests load this file by path; ``python examples/urdf_robots.py DIR`` writes both robots
(``DIR/snake.urdf``, ``DIR/centipede.urdf`` with ``DIR/meshes/head.obj`` and the
``--mesh-dir`` folder ``DIR/packages``) for the README's examples.
"""

from __future__ import annotations

import math
import struct
import sys
from pathlib import Path

import numpy as np

PITCH = 0.065  # [m] snake module pitch
RADIUS = 0.025  # [m] snake cylinder radius
CYL_LENGTH = 0.06  # [m] snake cylinder length (a gap between modules)
MODULE_MASS = 0.16  # [kg]
LIMIT = math.pi / 2  # [rad]


def _inertial(mass: float, xyz: str, ixx: float, iyy: float, izz: float) -> str:
    return (
        f'<inertial><origin xyz="{xyz}"/><mass value="{mass!r}"/>'
        f'<inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/></inertial>'
    )


def _limit() -> str:
    return f'<limit lower="{-LIMIT!r}" upper="{LIMIT!r}" effort="7.0" velocity="3.0"/>'


def snake_urdf(n_joints: int = 16, first: str = "lateral", tail_dummy: bool = True) -> str:
    """A modular snake of ``n_joints`` joints, the first of role ``first`` (docstring above).

    Every module's joint turns about its own y axis; module k's frame is turned k·90° (plus
    −90° when ``first`` is vertical) about the body axis x, so the roles alternate and the axes
    point alternately the positive and the negative way in the base frame.
    """
    r, length, m = RADIUS, CYL_LENGTH, MODULE_MASS
    ixx = m * r * r / 2
    iyy = m * (3 * r * r + length * length) / 12
    start = 0.0 if first == "lateral" else -math.pi / 2
    parts = ['<?xml version="1.0"?>\n<robot name="test_snake">\n']
    parts.append('  <link name="dummy_root"/>\n')
    parts.append(
        '  <joint name="dummy_root_to_module_0" type="fixed"><parent link="dummy_root"/>'
        f'<child link="module_0_body"/><origin xyz="0 0 0" rpy="{start!r} 0 0"/></joint>\n'
    )
    for k in range(n_joints + 1):
        parts.append(
            f'  <link name="module_{k}_body">{_inertial(m, f"{PITCH / 2!r} 0 0", ixx, iyy, iyy)}'
            f'<collision><origin xyz="{PITCH / 2!r} 0 0" rpy="0 {math.pi / 2!r} 0"/>'
            f'<geometry><cylinder radius="{r!r}" length="{length!r}"/></geometry></collision>'
            "</link>\n"
        )
        parts.append(
            f'  <link name="module_{k}_output"><inertial><mass value="0"/>'
            '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>\n'
        )
        parts.append(
            f'  <joint name="module_{k}_body_to_output" type="fixed">'
            f'<parent link="module_{k}_body"/><child link="module_{k}_output"/>'
            f'<origin xyz="{PITCH!r} 0 0" rpy="{math.pi / 2!r} 0 0"/></joint>\n'
        )
        if k < n_joints:
            parts.append(
                f'  <joint name="joint_{k + 1}" type="revolute"><parent link="module_{k}_output"/>'
                f'<child link="module_{k + 1}_body"/><origin xyz="0 0 0" rpy="0 0 0"/>'
                f'<axis xyz="0 1 0"/>{_limit()}</joint>\n'
            )
    if tail_dummy:
        parts.append(f'  <link name="tail_dummy">{_inertial(1.0, "0 0 0", 1.0, 1.0, 1.0)}</link>\n')
        parts.append(
            '  <joint name="tail_dummy_joint" type="fixed">'
            f'<parent link="module_{n_joints}_output"/><child link="tail_dummy"/></joint>\n'
        )
    parts.append("</robot>\n")
    return "".join(parts)


def snake_roles(n_joints: int = 16, first: str = "lateral") -> dict[str, str]:
    """The true roles of :func:`snake_urdf`'s joints."""
    other = "vertical" if first == "lateral" else "lateral"
    return {f"joint_{k}": first if k % 2 else other for k in range(1, n_joints + 1)}


SEGMENTS = 8  # centipede spine joints (9 segments)
SEG = (0.05, 0.04, 0.03)  # [m] segment box
SEG_MASS = 0.12  # [kg]
THIGH = (0.012, 0.04, 0.01)  # [m] thigh box (along y)
THIGH_MASS = 0.01  # [kg]
SHANK_MASS = 0.008  # [kg]
SHANK_LENGTH = 0.05  # [m]
HEAD_MASS = 0.1  # [kg]


def _box_inertial(mass: float, size: tuple[float, float, float], xyz: str) -> str:
    a, b, c = size
    return _inertial(
        mass,
        xyz,
        mass * (b * b + c * c) / 12,
        mass * (a * a + c * c) / 12,
        mass * (a * a + b * b) / 12,
    )


def write_binary_stl(path: Path, vertices: np.ndarray, faces: list[tuple[int, int, int]]) -> None:
    """A binary STL file of a triangle mesh."""
    data = bytearray(80) + struct.pack("<I", len(faces))
    for face in faces:
        data += struct.pack("<3f", 0.0, 0.0, 0.0)
        for i in face:
            data += struct.pack("<3f", *vertices[i])
        data += struct.pack("<H", 0)
    path.write_bytes(bytes(data))


def shank_mesh() -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """A tapered square bar along +y, 5 cm (the shank), as a closed triangle mesh."""
    w0, w1 = 0.005, 0.002
    v = []
    for y, w in ((0.0, w0), (SHANK_LENGTH, w1)):
        v += [(-w, y, -w), (w, y, -w), (w, y, w), (-w, y, w)]
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7)]
    for i in range(4):
        j = (i + 1) % 4
        faces += [(i, j, j + 4), (i, j + 4, i + 4)]
    return np.array(v), faces


HEAD_VERTICES = np.array(  # [m] a wedge-shaped head, OBJ
    [[0, -0.02, -0.015], [0, 0.02, -0.015], [0, 0.02, 0.015], [0, -0.02, 0.015], [-0.03, 0, 0]]
)
HEAD_FACES = [(1, 2, 3), (1, 3, 4), (1, 5, 2), (2, 5, 3), (3, 5, 4), (4, 5, 1)]


def write_head_obj(path: Path) -> None:
    """The head wedge as an OBJ file."""
    lines = ["v " + " ".join(repr(float(x)) for x in row) for row in HEAD_VERTICES]
    lines += [f"f {a} {b} {c}" for a, b, c in HEAD_FACES]
    path.write_text("\n".join(lines) + "\n")


def centipede_urdf(spine_prismatic: bool = False) -> str:
    """A centipede tree (module docstring); its spine joint 4 is prismatic if asked."""
    a, b, c = SEG
    parts = ['<?xml version="1.0"?>\n<robot name="test_centipede">\n']
    parts.append(
        f'  <link name="head">{_box_inertial(HEAD_MASS, SEG, f"{a / 2!r} 0 0")}'
        f'<collision><origin xyz="{a / 2!r} 0 0"/><geometry><box size="{a!r} {b!r} {c!r}"/>'
        '</geometry></collision><collision><geometry><mesh filename="meshes/head.obj"/>'
        "</geometry></collision></link>\n"
    )
    for k in range(SEGMENTS + 1):
        seg = "head" if k == 0 else f"seg_{k}"
        if k > 0:
            parts.append(
                f'  <link name="{seg}">{_box_inertial(SEG_MASS, SEG, f"{a / 2!r} 0 0")}'
                f'<collision><origin xyz="{a / 2!r} 0 0"/><geometry><box size="{a!r} {b!r} {c!r}"/>'
                "</geometry></collision></link>\n"
            )
            kind = "prismatic" if spine_prismatic and k == 4 else "revolute"
            axis = "0 1 0" if k % 2 else "0 0 1"
            parent = "head" if k == 1 else f"seg_{k - 1}"
            parts.append(
                f'  <joint name="spine_{k}" type="{kind}"><parent link="{parent}"/>'
                f'<child link="{seg}"/><origin xyz="{a + 0.005!r} 0 0"/><axis xyz="{axis}"/>'
                f"{_limit()}</joint>\n"
            )
        for side, sign in (("l", 1.0), ("r", -1.0)):
            thigh, shank = f"thigh_{k}_{side}", f"shank_{k}_{side}"
            tw, tl, tt = THIGH
            parts.append(
                f'  <link name="{thigh}">'
                f"{_box_inertial(THIGH_MASS, THIGH, f'0 {sign * tl / 2!r} 0')}"
                f'<collision><origin xyz="0 {sign * tl / 2!r} 0"/>'
                f'<geometry><box size="{tw!r} {tl!r} {tt!r}"/></geometry></collision></link>\n'
                f'  <link name="{shank}">'
                f"{_box_inertial(SHANK_MASS, (0.008, SHANK_LENGTH, 0.008), f'0 {sign * 0.02!r} 0')}"
                f'<collision><origin rpy="0 0 {0.0 if sign > 0 else math.pi!r}"/><geometry>'
                '<mesh filename="package://centipede/meshes/shank.stl"/></geometry></collision>'
                "</link>\n"
            )
            parts.append(
                f'  <joint name="hip_{k}_{side}" type="revolute"><parent link="{seg}"/>'
                f'<child link="{thigh}"/><origin xyz="{a / 2!r} {sign * b / 2!r} {-c / 4!r}"/>'
                f'<axis xyz="0 0 1"/>{_limit()}</joint>\n'
                f'  <joint name="knee_{k}_{side}" type="revolute"><parent link="{thigh}"/>'
                f'<child link="{shank}"/><origin xyz="0 {sign * tl!r} 0" '
                f'rpy="{-sign * 0.6!r} 0 0"/><axis xyz="1 0 0"/>{_limit()}</joint>\n'
            )
    parts.append("</robot>\n")
    return "".join(parts)


def centipede_roles() -> dict[str, str]:
    """The true roles of :func:`centipede_urdf`'s spine."""
    return {f"spine_{k}": "vertical" if k % 2 else "lateral" for k in range(1, SEGMENTS + 1)}


def write_robots(folder: Path) -> tuple[Path, Path, Path]:
    """Both robots and the centipede's meshes into ``folder``: the snake's and the centipede's
    URDF paths and the centipede's ``--mesh-dir``."""
    (folder / "meshes").mkdir(parents=True, exist_ok=True)
    write_head_obj(folder / "meshes" / "head.obj")
    mesh_dir = folder / "packages"
    (mesh_dir / "centipede" / "meshes").mkdir(parents=True, exist_ok=True)
    write_binary_stl(mesh_dir / "centipede" / "meshes" / "shank.stl", *shank_mesh())
    snake, centipede = folder / "snake.urdf", folder / "centipede.urdf"
    snake.write_text(snake_urdf())
    centipede.write_text(centipede_urdf())
    return snake, centipede, mesh_dir


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python examples/urdf_robots.py DIR")
    for path in write_robots(Path(sys.argv[1])):
        print(f"wrote {path}")  # the two URDFs, then the centipede's --mesh-dir
