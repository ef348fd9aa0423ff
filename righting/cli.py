"""``righting``: make the plan the on-robot righting controller runs (``righting plan``)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from reduced.cli.options import robot_arguments, robot_from_args
from reduced.cli.runner import OneLineParser, output_folder, run_main, writing
from reduced.model.units import format_angle

PLAN_FILE = "plan.json"


def _summary(plan: object, path: Path) -> dict:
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


def _cmd_plan(args: argparse.Namespace) -> int:
    from reduced.cli.runner import json_safe
    from righting.planner import build_plan

    out = Path(args.out)
    folder = output_folder(out.parent if str(out.parent) else ".", "--out")
    model = robot_from_args(args)
    plan = build_plan(model)
    with writing(folder):
        plan.save(out)
    result = _summary(plan, out)
    if args.json:
        print(json.dumps(json_safe(result)))
        return 0
    print(f"righting plan, legs {plan.leg_cm:g} cm: {len(plan.attempts)} attempts")
    for i, a in enumerate(result["attempts"]):
        ttr = a["predicted"].get("time_to_right_s")
        when = "n/a" if ttr is None else f"{ttr:.2f} s"
        print(
            f"  {i}. {a['strategy']:<10} A {format_angle(a['A_rad'])}, ξ {a['xi']:g}, "
            f"{a['direction']}, deadline {a['deadline_s']:.1f} s (predicted time to right "
            f"{when}): {a['reason']}"
        )
    print(f"wrote {out}")
    return 0


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``righting`` argument parser."""
    parser = OneLineParser(
        prog="righting",
        description="Automatic self-righting: the plan the on-robot controller "
        "(righting.controller) runs, made from the toolkit's predictions. Units: --leg in "
        "centimetres; angles [rad]; times [s].",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    p = sub.add_parser(
        "plan",
        help="build plan.json from the predicted diagram, A*(ξ), torques and times to right",
        description="Predicts a small grid of candidate gaits (amplitudes π/12 … π/2, ξ 0 … 0.8 "
        "and the one-shot strategy) with their P_sr, time to right, work and peak torque, from "
        "the straight body inverted and on a side; picks per ξ the amplitude A*(ξ) + π/12 that "
        "rights every predicted trial within 0.8 × stall torque, the first attempt by the "
        "shortest predicted time to right and an escalation ladder (larger amplitude, another "
        "ξ, the other strategy, the other roll direction), and writes the versioned plan "
        "(JSON).",
    )
    robot_arguments(p)
    p.add_argument(
        "--out", default=PLAN_FILE, metavar="FILE", help=f"plan file (default ./{PLAN_FILE})"
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_plan)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``righting`` console script."""
    return run_main(get_argument_parser(), argv)
