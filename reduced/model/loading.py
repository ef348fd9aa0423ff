"""Loading "the robot" however the user names it: reference morphology, TOML or URDF file."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from reduced.errors import InvalidRobot
from reduced.model.imported import import_file
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel


def load_robot(
    robot: str | Path | None = None,
    leg_m: float | None = None,
    roles: dict[str, str] | None = None,
    base_link: str | None = None,
    *,
    mesh_dir: str | Path | None = None,
    spine: tuple[str, ...] | None = None,
    lock: dict[str, float] | None = None,
    dorsal_axis: np.ndarray | None = None,
) -> RobotModel:
    """The robot model from a file or the reference morphology.

    Args:
        robot: ``None`` for the reference robot, a ``.toml`` morphology or a ``.urdf`` file.
        leg_m: Leg length [m]; overrides the morphology's (not allowed with a URDF).
        roles: Joint roles of a URDF's spine (default: inferred from the joint axes).
        base_link: Head link of a URDF (default: its root link).
        mesh_dir: Folder of a URDF's ``package://`` and relative mesh paths.
        spine: A URDF's spine joints, base outward (default: its longest chain).
        lock: Angles [rad] of a URDF's locked joints (default 0 for every joint off the spine).
        dorsal_axis: Dorsal axis of a URDF's base link, unit vector of its frame (default +z).

    A URDF's placeholder inertias are reported on stderr, one line per kind, and so are the
    joints whose axis was reversed (:mod:`reduced.model.imported`).
    """
    urdf_only = {"--mesh-dir": mesh_dir, "--spine": spine, "--lock": lock}
    urdf_only["--dorsal-axis"] = dorsal_axis
    is_urdf = robot is not None and Path(robot).suffix.lower() == ".urdf"
    given = [option for option, value in urdf_only.items() if value is not None]
    if given and not is_urdf:
        raise InvalidRobot(given[0], "applies to a URDF robot (--robot FILE.urdf)")
    if robot is None:
        morph = Morphology.reference()
    else:
        path = Path(robot)
        suffix = path.suffix.lower()
        if suffix == ".urdf":
            if leg_m is not None:
                raise InvalidRobot(str(path), "--leg applies to generated robots, not to a URDF")
            imported = import_file(
                path, mesh_dir, roles=roles, base_link=base_link, spine=spine, lock=lock,
                dorsal_axis=dorsal_axis,
            )  # fmt: skip
            for line in imported.warnings:
                print(line, file=sys.stderr)
            if imported.reversed:
                print(
                    f"note: joints {', '.join(imported.reversed)} turn about their reversed axis "
                    "(positive angles bend every joint of a role the same way)",
                    file=sys.stderr,
                )
            return RobotModel.from_imported(imported)
        if suffix != ".toml":
            raise InvalidRobot(str(path), "robot file must end in .toml or .urdf")
        morph = Morphology.from_toml(path)
    if leg_m is not None:
        morph = morph.with_leg_length(leg_m)
    return RobotModel.from_morphology(morph)
