"""Loading "the robot" however the user names it: reference morphology, TOML or URDF file."""

from __future__ import annotations

from pathlib import Path

from reduced.errors import InvalidRobot, InvalidValue
from reduced.model import RobotModel
from reduced.morphology import ROLES, Morphology


def parse_roles(text: str) -> dict[str, str]:
    """Joint roles from ``name=role,name=role`` text (role ``vertical`` or ``lateral``)."""
    roles = {}
    for item in text.split(","):
        if not item.strip():
            continue
        name, sep, role = item.partition("=")
        if not sep or role.strip() not in ROLES or not name.strip():
            raise InvalidValue("--roles", item, f"expected NAME=ROLE with ROLE in {ROLES}")
        roles[name.strip()] = role.strip()
    return roles


def load_robot(
    robot: str | Path | None = None,
    leg_m: float | None = None,
    roles: dict[str, str] | None = None,
    base_link: str | None = None,
) -> RobotModel:
    """The robot model from a file or the reference morphology.

    Args:
        robot: ``None`` for the reference robot, a ``.toml`` morphology or a ``.urdf`` file.
        leg_m: Leg length [m]; overrides the morphology's (not allowed with a URDF).
        roles: Joint roles for a URDF whose joint names do not follow ``vertical_k``/``lateral_k``.
        base_link: Head link of a URDF (default: its root link).
    """
    if robot is None:
        morph = Morphology.reference()
    else:
        path = Path(robot)
        suffix = path.suffix.lower()
        if suffix == ".urdf":
            if leg_m is not None:
                raise InvalidRobot(str(path), "--leg applies to generated robots, not to a URDF")
            return RobotModel.from_urdf(path, roles, base_link)
        if suffix != ".toml":
            raise InvalidRobot(str(path), "robot file must end in .toml or .urdf")
        morph = Morphology.from_toml(path)
    if leg_m is not None:
        morph = morph.with_leg_length(leg_m)
    return RobotModel.from_morphology(morph)
