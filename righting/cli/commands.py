"""What ``righting plan`` does once its arguments are parsed: build the plan, save it, return
its ladder for :mod:`righting.cli.printing` or ``--json``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from reduced.cli.options import robot_from_args
from reduced.cli.runner import output_folder
from reduced.run.folder import writing

PLAN_FILE = "plan.json"


def _summary(plan: Any, path: Path) -> dict[str, Any]:
    """The plan's ladder as plain data, with the file written."""
    return {
        "file": str(path),
        "version": plan.version,
        "leg_cm": plan.leg_cm,
        "urdf_sha256": plan.urdf_sha256,
        "attempts": [
            {
                "strategy": a.strategy,
                "A_rad": a.A_lat,
                "xi": a.xi,
                "period_s": a.period_s,
                "direction": a.direction,
                "deadline_s": a.deadline_s,
                "predicted": a.predicted,
                "reason": a.reason,
            }
            for a in plan.attempts
        ],
    }


def plan(args: argparse.Namespace) -> dict[str, Any]:
    """The plan of the robot the options select, written to ``--out``."""
    from righting.planner import build_plan

    out = Path(args.out)
    folder = output_folder(out.parent if str(out.parent) else ".", "--out")
    built = build_plan(robot_from_args(args))
    with writing(folder, hold=False):  # one file, written whole
        built.save(out)
    return _summary(built, out)
