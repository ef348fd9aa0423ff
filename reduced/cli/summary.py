"""``python -m reduced``: summary of the robot model; writes the URDF it builds."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from reduced.cli.options import robot_arguments, robot_from_args
from reduced.cli.runner import OneLineParser, UsageError, run_main
from reduced.model.robot import RobotModel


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
