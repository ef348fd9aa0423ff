"""``validate``: PyBullet trials, the simulated behaviour diagram, comparison, sidewinding."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from reduced.cli import (
    OneLineParser,
    UsageError,
    grid_arguments,
    grid_from_args,
    robot_arguments,
    robot_from_args,
    robots_arguments,
    robots_from_args,
    run_main,
)
from reduced.engine import SCHEDULER_HELP, LocalEngine, cpu_count, make_engine
from reduced.gait import DEFAULT_PERIOD
from reduced.protocol import GRID_XIS, TRIALS
from reduced.robot import load_robot
from reduced.units import parse_angle, parse_float
from validation import commands
from validation.options import (
    UNITS,
    cycles_period,
    positive_int,
    sim_arguments,
    sim_config,
    writable,
)
from validation.store import json_safe


def _print_json(data: dict) -> None:
    print(json.dumps(json_safe(data)))


# ---- validate run -------------------------------------------------------------------------
def _cmd_run(args: argparse.Namespace) -> int:
    if (args.gait is None) == (args.amplitude is None):
        raise UsageError("give either --amplitude (a two-wave cell) or --gait (a saved gait)")
    if args.gait is not None:
        return _cmd_run_gait(args)
    model = robot_from_args(args)
    amplitude = parse_angle(args.amplitude, "--amplitude")
    xi = parse_float("0" if args.xi is None else args.xi, "--xi")
    args.period = str(DEFAULT_PERIOD) if args.period is None else args.period
    cycles, period = cycles_period(args)
    config = sim_config(args)
    gif = None if args.gif is None else writable(args.gif, "--gif")
    result = commands.run_cell(
        model,
        model.leg_cm,
        amplitude,
        xi,
        args.trials,
        cycles,
        period,
        args.seed,
        config,
        LocalEngine(args.workers),
        gif,
    )
    if args.json:
        _print_json(result)
    else:
        commands.print_run(result)
    return 0


def _cmd_run_gait(args: argparse.Namespace) -> int:
    if args.xi is not None:
        raise UsageError("--xi is the gait's own with --gait")
    record = commands.read_gait(Path(args.gait))
    if args.leg is None and args.robot is None:  # the reference robot it was made for
        args.leg = str(record["leg_cm"])
    model = robot_from_args(args)
    given = args.period
    args.period = str(DEFAULT_PERIOD) if given is None else given
    cycles, period = cycles_period(args)
    config = sim_config(args)
    gif = None if args.gif is None else writable(args.gif, "--gif")
    result = commands.run_gait(
        model,
        record,
        args.trials,
        cycles,
        None if given is None else period,
        args.seed,
        config,
        LocalEngine(args.workers),
        gif,
    )
    if args.json:
        _print_json(result)
    else:
        commands.print_run(result)
    return 0


def _add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="trials of one grid cell or of a saved gait",
        description="Run the trials of one "
        "cell (inverted start, protocol of reduced.protocol), or of the gait optimal-gait "
        "saved, and print rolls per cycle and P_sr. " + UNITS,
    )
    robot_arguments(p)
    p.add_argument(
        "--amplitude",
        default=None,
        metavar="A",
        help="wave amplitude A = A_lat = A_vert [rad] (0.785, pi/4, 45deg)",
    )
    p.add_argument("--xi", default=None, help="spatial frequency ξ (default 0: rolling gait)")
    p.add_argument(
        "--gait",
        default=None,
        metavar="FILE",
        help="instead of --amplitude: play DIR/gait.json of optimal-gait (any family; or DIR) "
        "on the robot it was made for (default its leg length), seeded as its rollout "
        "replicas, at its own period unless --period is given",
    )
    sim_arguments(p, TRIALS)
    p.set_defaults(period=None)
    p.add_argument(
        "--workers",
        type=positive_int,
        default=1,
        help="worker processes for the trials (default 1)",
    )
    p.add_argument(
        "--gif",
        default=None,
        metavar="PATH",
        help="render trial 0 as an animated GIF (headless TinyRenderer)",
    )
    p.set_defaults(func=_cmd_run)


# ---- validate sweep -----------------------------------------------------------------------
def _cmd_sweep(args: argparse.Namespace) -> int:
    models = dict(robots_from_args(args))
    amplitudes, xis = grid_from_args(args)
    cycles, period = cycles_period(args)
    config = sim_config(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {args.out} is not a directory")
    with make_engine(args.workers, args.scheduler) as engine:
        summary = commands.run_sweep(
            models,
            out,
            amplitudes,
            xis,
            args.trials,
            cycles,
            period,
            args.seed,
            config,
            engine,
            progress=None if args.quiet else sys.stderr,
        )
    if args.json:
        _print_json(summary)
    else:
        commands.print_sweep(summary)
    return 0


def _add_sweep(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="the simulated behaviour diagram",
        description="Sweep the "
        "behaviour diagram grid in parallel, resumably (a rerun skips finished "
        "trials). Writes DIR/trials.csv, DIR/diagram.csv, DIR/meta.json and one "
        "P_sr heatmap per leg. " + UNITS,
    )
    robots_arguments(p)
    grid_arguments(p)
    sim_arguments(p, TRIALS)
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help=f"worker processes (default: CPU count = {cpu_count()})",
    )
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help=SCHEDULER_HELP)
    p.add_argument(
        "--out", default="simulated", metavar="DIR", help="output directory (default ./simulated)"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=_cmd_sweep)


# ---- validate compare ---------------------------------------------------------------------
def _cmd_compare(args: argparse.Namespace) -> int:
    out = Path(args.out if args.out is not None else args.simulated)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} is not a directory")
    result = commands.run_compare(args.predicted, args.simulated, out)
    if args.json:
        _print_json(result)
    else:
        commands.print_compare(result)
    return 0


def _add_compare(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="predicted vs simulated diagrams",
        description="Read "
        "DIR/diagram.csv of both sides; print per leg length the fraction of "
        "cells in the same success class (P_sr ≥ 0.5) and the boundary offset "
        "(minimal righting amplitude, simulated − predicted) in grid steps per "
        "ξ; plot the heatmaps side by side.",
    )
    p.add_argument("--predicted", required=True, metavar="DIR", help="quasi-static diagram dir")
    p.add_argument("--simulated", required=True, metavar="DIR", help="PyBullet diagram dir")
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="where to write the plots and agreement.json (default: --simulated)",
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_compare)


# ---- validate sidewind --------------------------------------------------------------------
def _cmd_sidewind(args: argparse.Namespace) -> int:
    model = robot_from_args(args)
    a_vert = parse_angle(args.a_vert, "--a-vert")
    a_lat = parse_angle(args.a_lat, "--a-lat")
    xi = parse_float(args.xi, "--xi")
    cycles, period = cycles_period(args)
    config = sim_config(args)
    plot = None if args.plot is None else writable(args.plot, "--plot")
    models = {model.leg_cm: model}
    if args.xi_sweep and args.robot is None and model.morphology.legs.length > 0:
        models[0.0] = load_robot(None, 0.0)
    xis = list(GRID_XIS) if args.xi_sweep else [xi]
    result = commands.run_sidewind(
        models,
        a_lat,
        a_vert,
        xis,
        args.trials,
        cycles,
        period,
        args.seed,
        config,
        LocalEngine(args.workers),
        plot,
    )
    if args.json:
        _print_json(result)
    else:
        commands.print_sidewind(result)
    return 0


def _add_sidewind(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sidewind",
        help="lateral displacement from an upright start",
        description="Limbed sidewinding: the two-wave gait with unequal "
        "amplitudes from an upright start; prints the CoM's lateral displacement "
        "per cycle in body lengths (across the mean horizontal body axis). " + UNITS,
    )
    robot_arguments(p)
    p.add_argument(
        "--a-vert", default="pi/9", metavar="A", help="vertical amplitude [rad] (default pi/9)"
    )
    p.add_argument(
        "--a-lat", default="pi/3", metavar="A", help="lateral amplitude [rad] (default pi/3)"
    )
    p.add_argument("--xi", default="0.6", help="spatial frequency ξ (default 0.6)")
    p.add_argument(
        "--xi-sweep",
        action="store_true",
        help="curve over ξ = 0 … 1.5 (step 0.1), legged and limbless",
    )
    sim_arguments(p, 1)
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help=f"worker processes (default: CPU count = {cpu_count()})",
    )
    p.add_argument("--plot", default=None, metavar="PNG", help="save the ξ curve as a PNG")
    p.set_defaults(func=_cmd_sidewind)


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``validate`` argument parser."""
    parser = OneLineParser(
        prog="validate",
        description="PyBullet validation of the quasi-static predictions: trials, the simulated "
        "behaviour diagram, predicted-vs-simulated comparison, sidewinding. " + UNITS,
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    _add_run(sub)
    _add_sweep(sub)
    _add_compare(sub)
    _add_sidewind(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``validate`` console script."""
    return run_main(get_argument_parser(), argv)
