"""The ``righting`` argument parser."""

from __future__ import annotations

import argparse

from reduced.cli.options import json_argument, robot_arguments
from reduced.cli.runner import command_parser, run_main
from righting.cli import commands, printing


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``righting`` argument parser."""
    return command_parser(
        "righting",
        "Automatic self-righting: the plan the on-robot controller (righting.controller) runs, "
        "made from the toolkit's predictions. Units: --leg in centimetres; angles [rad]; times "
        "[s].",
        _plan,
    )


def _plan(sub: argparse._SubParsersAction) -> None:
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
        "--out",
        default=commands.PLAN_FILE,
        metavar="FILE",
        help=f"plan file (default ./{commands.PLAN_FILE})",
    )
    json_argument(p)
    p.set_defaults(func=commands.plan, text=printing.plan_lines)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``righting`` console script."""
    return run_main(get_argument_parser(), argv)
