"""Options shared by the ``validate`` subcommands: trial protocol and simulation settings.

The servo gains are spelt as ``--param`` and :class:`validation.sim.SimConfig` spell them,
``--position-gain`` and ``--velocity-gain``; 0.2's ``--kp`` and ``--kd`` are accepted this
release with a note.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from reduced.cli.options import json_argument, protocol_arguments
from reduced.cli.runner import UsageError
from reduced.cli.types import Alias, number, positive, positive_int
from reduced.gait import DEFAULT_PERIOD
from validation.render import HEIGHT, WIDTH
from validation.sim import SimConfig

UNITS = (
    "Units: amplitudes [rad] as 0.785, pi/4 or 45deg; --leg in centimetres; times [s]; "
    "lateral displacement in body lengths per cycle."
)


def sim_arguments(parser: argparse.ArgumentParser, trials: int) -> None:
    """Protocol (trials, cycles, period, seed) and simulation options, plus ``--json``."""
    d = SimConfig()
    protocol_arguments(parser, trials, cycles=True, period=DEFAULT_PERIOD)
    parser.add_argument(
        "--allow-overspeed",
        action="store_true",
        help="run a gait whose peak joint speed exceeds the servos' no-load speed (warned "
        "about and marked in the results) instead of refusing it",
    )
    parser.add_argument(
        "--timestep",
        type=positive("--timestep"),
        default=d.timestep,
        metavar="S",
        help=f"physics step [s] (default 1/240 = {d.timestep:.6f})",
    )
    parser.add_argument(
        "--friction",
        type=positive("--friction"),
        default=d.friction,
        metavar="MU",
        help=f"floor friction coefficient (default {d.friction}, acrylic/ABS "
        "on a hard floor; scaled per trial by the perturbation)",
    )
    for name, parse, default, what in (
        ("position", positive("--position-gain"), d.position_gain, "position"),
        ("velocity", number("--velocity-gain"), d.velocity_gain, "velocity"),
    ):
        parser.add_argument(
            f"--{name}-gain",
            type=parse,
            default=default,
            metavar="K",
            help=f"servo {what} gain (PyBullet POSITION_CONTROL; default {default:g})",
        )
        parser.add_argument(
            "--kp" if name == "position" else "--kd",
            type=parse,
            dest=f"{name}_gain",
            action=Alias,
            new=f"--{name}-gain",
            metavar="K",
            help=f"deprecated alias of --{name}-gain (one release)",
        )
    parser.add_argument(
        "--solver-iterations",
        type=positive_int,
        default=d.solver_iterations,
        help=f"constraint solver iterations per step (default {d.solver_iterations})",
    )
    json_argument(parser)


def sim_config(args: argparse.Namespace) -> SimConfig:
    """The simulation settings the options select."""
    return SimConfig(
        timestep=args.timestep,
        friction=args.friction,
        position_gain=args.position_gain,
        velocity_gain=args.velocity_gain,
        solver_iterations=args.solver_iterations,
    )


def image_size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels, each ≥ 16 (argparse type)."""
    width, sep, height = text.lower().partition("x")
    if not (sep and width.isdigit() and height.isdigit()):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT in pixels, got {text!r}")
    if int(width) < 16 or int(height) < 16:
        raise argparse.ArgumentTypeError(f"must be at least 16x16 px, got {text!r}")
    return int(width), int(height)


def gif_size_argument(parser: argparse.ArgumentParser) -> None:
    """``--gif-size WxH``: the size of a rendered GIF in pixels."""
    parser.add_argument(
        "--gif-size",
        type=image_size,
        default=(WIDTH, HEIGHT),
        metavar="WxH",
        help=f"GIF size in pixels (default {WIDTH}x{HEIGHT})",
    )


def writable(path: str, what: str) -> Path:
    """A file path whose directory exists (checked before any work is done)."""
    out = Path(path)
    if out.exists() and out.is_dir():
        raise UsageError(f"{what} {path} is a directory")
    if not out.parent.exists():
        raise UsageError(f"{what} {path}: directory {out.parent} does not exist")
    return out
