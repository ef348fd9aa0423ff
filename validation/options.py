"""Options shared by the ``validate`` subcommands: trial protocol and simulation settings."""

from __future__ import annotations

import argparse
from pathlib import Path

from reduced.cli import UsageError
from reduced.gait import DEFAULT_PERIOD
from reduced.protocol import CYCLES
from reduced.units import parse_float
from validation.sim import SimConfig

UNITS = (
    "Units: amplitudes [rad] as 0.785, pi/4 or 45deg; --leg in centimetres; times [s]; "
    "lateral displacement in body lengths per cycle."
)


def positive_int(text: str) -> int:
    """An integer ≥ 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from err
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be ≥ 1, got {value}")
    return value


def sim_arguments(parser: argparse.ArgumentParser, trials: int) -> None:
    """Protocol (trials, cycles, period, seed) and simulation options, plus ``--json``."""
    d = SimConfig()
    parser.add_argument(
        "--trials",
        type=positive_int,
        default=trials,
        help=f"seeded trials per cell (default {trials})",
    )
    parser.add_argument(
        "--cycles",
        default=str(CYCLES),
        metavar="N",
        help=f"gait cycles per trial (default {CYCLES})",
    )
    parser.add_argument(
        "--period",
        default=str(DEFAULT_PERIOD),
        metavar="S",
        help=f"gait period T [s] (default {DEFAULT_PERIOD})",
    )
    parser.add_argument("--seed", type=int, default=0, help="base seed of the trials (default 0)")
    parser.add_argument(
        "--timestep",
        default=None,
        metavar="S",
        help=f"physics step [s] (default 1/240 = {d.timestep:.6f})",
    )
    parser.add_argument(
        "--friction",
        default=str(d.friction),
        metavar="MU",
        help=f"floor friction coefficient (default {d.friction}, acrylic/ABS "
        "on a hard floor; scaled per trial by the perturbation)",
    )
    parser.add_argument(
        "--kp",
        default=str(d.position_gain),
        help=f"servo position gain (default {d.position_gain})",
    )
    parser.add_argument(
        "--kd",
        default=str(d.velocity_gain),
        help=f"servo velocity gain (default {d.velocity_gain})",
    )
    parser.add_argument(
        "--solver-iterations",
        type=positive_int,
        default=d.solver_iterations,
        help=f"constraint solver iterations per step (default {d.solver_iterations})",
    )
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")


def sim_config(args: argparse.Namespace) -> SimConfig:
    """The simulation settings the options select."""
    base = SimConfig()
    timestep = base.timestep if args.timestep is None else parse_float(args.timestep, "--timestep")
    return SimConfig(
        timestep=timestep,
        friction=parse_float(args.friction, "--friction"),
        position_gain=parse_float(args.kp, "--kp"),
        velocity_gain=parse_float(args.kd, "--kd"),
        solver_iterations=args.solver_iterations,
    )


def cycles_period(args: argparse.Namespace) -> tuple[float, float]:
    """Gait cycles (> 0) and period [s] (> 0) from the options."""
    cycles = parse_float(args.cycles, "--cycles")
    period = parse_float(args.period, "--period")
    if cycles <= 0:
        raise UsageError(f"--cycles must be > 0, got {args.cycles}")
    if period <= 0:
        raise UsageError(f"--period must be > 0 s, got {args.period}")
    return cycles, period


def image_size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels, each ≥ 16 (argparse type)."""
    width, sep, height = text.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit()):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, got {text!r}")
    if int(width) < 16 or int(height) < 16:
        raise argparse.ArgumentTypeError(f"must be at least 16x16 px, got {text!r}")
    return int(width), int(height)


def writable(path: str, what: str) -> Path:
    """A file path whose directory exists (checked before any work is done)."""
    out = Path(path)
    if out.exists() and out.is_dir():
        raise UsageError(f"{what} {path} is a directory")
    if not out.parent.exists():
        raise UsageError(f"{what} {path}: directory {out.parent} does not exist")
    return out
