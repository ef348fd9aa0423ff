"""The ``optimal-gait`` argument parser."""

from __future__ import annotations

import argparse

from optimize.cli import commands, printing
from optimize.families import FAMILIES
from optimize.search import TORQUE_FRACTION
from reduced.cli.options import (
    convention_arguments,
    json_argument,
    out_argument,
    period_argument,
    robot_arguments,
    xi_argument,
)
from reduced.cli.runner import command_parser, run_main
from reduced.cli.types import positive, typed
from reduced.gait import DEFAULT_PERIOD


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``optimal-gait`` argument parser."""
    parser = command_parser(
        "optimal-gait",
        "Minimal-amplitude righting gait by CasADi/IPOPT, confirmed by the exact quasi-static "
        "rollout. Angles in [rad] (and [deg] where said), torques [N·m], --leg in cm.",
    )
    robot_arguments(parser)
    parser.add_argument(
        "--family",
        choices=FAMILIES,
        default="two-wave",
        help="gait family (default two-wave: A_lat = A_vert = A)",
    )
    xi_argument(parser, None, "spatial frequency ξ (default: the best of the grid 0…1.5)")
    convention_arguments(parser)
    parser.add_argument(
        "--torque-fraction",
        type=typed(commands.torque_fraction, "torque fraction"),
        default=TORQUE_FRACTION,
        metavar="F",
        help=f"torque limit as a fraction of stall, or 'none' (default {TORQUE_FRACTION:g}: "
        "the stall torque)",
    )
    period_argument(parser, DEFAULT_PERIOD)
    parser.add_argument(
        "--rate",
        type=positive("--rate"),
        default=50.0,
        metavar="HZ",
        help="schedule.csv sample rate in Hz (default 50)",
    )
    out_argument(parser, "optimal-gait", also=": gait.json, schedule.csv and the plots")
    json_argument(parser, "the optimum")
    parser.add_argument(
        "--validate",
        action="store_true",
        help="deprecated: run `validate run --gait DIR/gait.json` for PyBullet trials",
    )
    parser.add_argument("--seed", type=int, default=0, help="base seed of the rollout trials")
    parser.add_argument("--quiet", action="store_true", help="no progress bars on stderr")
    parser.set_defaults(func=commands.optimal_gait, text=printing.optimum_lines)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``optimal-gait`` console script."""
    return run_main(get_argument_parser(), argv)
