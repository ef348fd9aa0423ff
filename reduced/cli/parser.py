"""The ``python -m reduced`` argument parser."""

from __future__ import annotations

import argparse

from reduced.cli import commands, printing
from reduced.cli.options import json_argument, robot_arguments
from reduced.cli.runner import command_parser, run_main


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``python -m reduced`` argument parser."""
    parser = command_parser(
        "python -m reduced",
        "Summary of the robot model (masses [kg]/[g], lengths [m]/[mm], angles [rad], torques "
        "[N·m]) and the URDF it builds.",
    )
    robot_arguments(parser)
    parser.add_argument(
        "--urdf",
        default="selfright.urdf",
        metavar="PATH",
        help="where to write the URDF (default: ./selfright.urdf)",
    )
    json_argument(parser, "the summary")
    parser.set_defaults(func=commands.robot_summary, text=printing.summary_lines)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m reduced``."""
    return run_main(get_argument_parser(), argv)
