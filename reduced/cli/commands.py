"""What ``python -m reduced`` does once its arguments are parsed: the robot's summary, the URDF."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from reduced.cli.options import robot_from_args
from reduced.cli.runner import UsageError

if TYPE_CHECKING:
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


def robot_summary(args: argparse.Namespace) -> dict[str, Any]:
    """The summary of the robot the options select, with the URDF written to ``--urdf``."""
    model = robot_from_args(args)
    info = summary(model)
    path = Path(args.urdf)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(model.urdf)
    except OSError as err:
        raise UsageError(f"cannot write URDF {path}: {err.strerror}") from err
    info["urdf"] = str(path)
    return info
