"""``python -m reduced``: summary of the robot model; writes the URDF it builds."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from reduced.errors import SelfRightError
from reduced.model import RobotModel
from reduced.protocol import GRID_AMPLITUDES, GRID_LEGS_CM, GRID_XIS
from reduced.robot import load_robot, parse_roles
from reduced.units import parse_angle_list, parse_leg_cm, parse_list


class UsageError(SelfRightError):
    """Bad command-line usage."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        """Raise instead of printing usage, so ``main`` prints one line and returns 2."""
        raise UsageError(f"{self.prog}: {message}")


def run_main(parser: argparse.ArgumentParser, argv: list[str] | None) -> int:
    """Parse ``argv`` and call ``args.func(args)``; selfright errors become one line and 2."""
    try:
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except SelfRightError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def _robot_file_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot",
        default=None,
        metavar="FILE",
        help="robot morphology (.toml, SI units) or URDF (.urdf) instead of the reference robot",
    )
    parser.add_argument(
        "--roles",
        default=None,
        metavar="NAME=ROLE,...",
        help="joint roles (vertical|lateral) of a URDF whose names are not vertical_k/lateral_k",
    )
    parser.add_argument("--base-link", default=None, help="head link of a URDF (default: its root)")


def robot_arguments(parser: argparse.ArgumentParser) -> None:
    """The robot-selection options every command shares."""
    parser.add_argument(
        "--leg",
        type=str,
        default=None,
        metavar="CM",
        help="leg length in centimetres (0 = limbless; default 0 for the reference robot)",
    )
    _robot_file_arguments(parser)


def robot_from_args(args: argparse.Namespace) -> RobotModel:
    """The robot model the shared options select."""
    leg_m = None if args.leg is None else parse_leg_cm(args.leg) / 100.0
    roles = None if args.roles is None else parse_roles(args.roles)
    return load_robot(args.robot, leg_m, roles, args.base_link)


def robots_arguments(parser: argparse.ArgumentParser) -> None:
    """Options selecting one robot per leg length: repeatable ``--leg`` plus the robot file."""
    parser.add_argument(
        "--leg",
        action="append",
        metavar="CM",
        help="leg length in centimetres, repeatable (default: 0 and 11 for the reference "
        "robot, the robot's own with --robot)",
    )
    _robot_file_arguments(parser)


def robots_from_args(
    args: argparse.Namespace, legs_cm: list[float] | None = None
) -> list[tuple[float, RobotModel]]:
    """(leg label [cm], model) per leg length: ``legs_cm``, else ``--leg``, else the defaults.

    The defaults are the protocol's leg lengths for the reference robot and the file's own legs
    (0 cm for a URDF) for ``--robot``.
    """
    roles = None if args.roles is None else parse_roles(args.roles)
    if legs_cm is None and args.leg:
        legs_cm = [parse_leg_cm(text) for text in args.leg]
    if legs_cm is None:
        if args.robot is not None:
            model = load_robot(args.robot, None, roles, args.base_link)
            return [(model.leg_cm, model)]
        legs_cm = [float(v) for v in GRID_LEGS_CM]
    models = [load_robot(args.robot, leg / 100.0, roles, args.base_link) for leg in legs_cm]
    return [(model.leg_cm, model) for model in models]


def grid_arguments(parser: argparse.ArgumentParser) -> None:
    """``--amplitudes`` and ``--xis``: a sub-grid of the behaviour diagram."""
    parser.add_argument(
        "--amplitudes",
        default=None,
        metavar="LIST",
        help="amplitude sub-grid [rad]: a,b,c or START:STOP:STEP in any angle notation, "
        "e.g. pi/24:pi/2:pi/24 (the default grid) or 15deg,30deg",
    )
    parser.add_argument(
        "--xis",
        default=None,
        metavar="LIST",
        help="ξ sub-grid: a,b,c or START:STOP:STEP (default 0:1.5:0.1; negative values as "
        "--xis=-1.5:0:0.1)",
    )


def grid_from_args(args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray]:
    """Amplitudes [rad] and ξ values selected by :func:`grid_arguments` (default: full grid)."""
    amplitudes = (
        GRID_AMPLITUDES
        if args.amplitudes is None
        else parse_angle_list(args.amplitudes, "--amplitudes")
    )
    xis = GRID_XIS if args.xis is None else parse_list(args.xis, "--xis")
    return amplitudes, xis


def summary(model: RobotModel) -> dict[str, Any]:
    """Plain-data summary of a robot model (SI units; straight body, head frame)."""
    q0 = np.zeros(model.n_joints)
    com = model.com(q0)
    pts = model.body_points(q0)
    out: dict[str, Any] = {
        "n_links": model.n_links,
        "mass_kg": model.total_mass,
        "body_length_m": model.body_length,
        "com_m": [float(x) for x in com],
        "com_height_upright_m": float(com[2] - pts[:, 2].min()),
        "com_height_inverted_m": float(pts[:, 2].max() - com[2]),
        "links": [
            {"name": n, "mass_kg": float(m)}
            for n, m in zip(model.link_names, model.link_masses, strict=True)
        ],
        "joints": [
            {
                "name": n,
                "role": r,
                "effort_Nm": float(e),
                "velocity_rad_s": float(v),
                "lower_rad": float(lo),
                "upper_rad": float(up),
            }
            for n, r, e, v, lo, up in zip(
                model.joint_names,
                model.roles,
                model.effort_limit,
                model.velocity_limit,
                model.joint_lower,
                model.joint_upper,
                strict=True,
            )
        ],
    }
    morph = model.morphology
    if morph is not None:
        out["legs"] = {
            "length_m": morph.legs.length,
            "tilt_rad": morph.legs.tilt,
            "bar_mass_kg": morph.legs.bar_mass if morph.leg_links else 0.0,
            "links": [model.link_names[k] for k in morph.leg_links],
        }
    return out


def _print_summary(info: dict[str, Any], urdf_path: Path) -> None:
    com = info["com_m"]
    print(f"robot: {info['n_links']} links, {len(info['joints'])} revolute joints")
    print(f"total mass      {info['mass_kg'] * 1000:8.1f} g")
    print(f"body length     {info['body_length_m'] * 1000:8.1f} mm (straight)")
    print(f"CoM (head frame) x={com[0] * 1000:.1f} y={com[1] * 1000:.1f} z={com[2] * 1000:.1f} mm")
    print(
        f"CoM height      {info['com_height_upright_m'] * 1000:8.1f} mm upright, "
        f"{info['com_height_inverted_m'] * 1000:.1f} mm inverted (straight body on flat ground)"
    )
    if "legs" in info:
        legs = info["legs"]
        if legs["links"]:
            print(
                f"legs            {legs['length_m'] * 100:.1f} cm, "
                f"tilt {legs['tilt_rad']:.3f} rad, "
                f"{legs['bar_mass_kg'] * 1000:.2f} g per bar, on {len(legs['links'])} links"
            )
        else:
            print("legs            none (limbless)")
    print(
        "links:  " + "  ".join(f"{ln['name']} {ln['mass_kg'] * 1000:.1f} g" for ln in info["links"])
    )
    print("joints (head to tail):")
    for j, joint in enumerate(info["joints"], start=1):
        print(
            f"  {j:2d} {joint['name']:<12} {joint['role']:<8} ±{joint['upper_rad']:.3f} rad, "
            f"{joint['effort_Nm']:.2f} N·m, {joint['velocity_rad_s']:.2f} rad/s"
        )
    print(f"URDF written to {urdf_path}")


def _cmd_summary(args: argparse.Namespace) -> int:
    model = robot_from_args(args)
    info = summary(model)
    path = Path(args.urdf)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(model.urdf)
    except OSError as err:
        raise UsageError(f"cannot write URDF {path}: {err.strerror}") from err
    info["urdf"] = str(path)
    if args.json:
        print(json.dumps(info))
    else:
        _print_summary(info, path)
    return 0


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``python -m reduced`` argument parser."""
    parser = OneLineParser(
        prog="python -m reduced",
        description="Summary of the robot model (masses [kg]/[g], lengths [m]/[mm], angles [rad], "
        "torques [N·m]) and the URDF it builds.",
    )
    robot_arguments(parser)
    parser.add_argument(
        "--urdf",
        default="selfright.urdf",
        metavar="PATH",
        help="where to write the URDF (default: ./selfright.urdf)",
    )
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    parser.set_defaults(func=_cmd_summary)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m reduced``."""
    return run_main(get_argument_parser(), argv)
