"""``validate``: PyBullet trials, the simulated behaviour diagram, comparison, sidewinding."""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace

from reduced.cli.options import (
    engine_arguments,
    engine_from_args,
    grid_arguments,
    grid_from_args,
    margin_arguments,
    margin_values,
    protocol_from_args,
    quiet_argument,
    robot_arguments,
    robot_from_args,
    robots_arguments,
    robots_from_args,
)
from reduced.cli.runner import OneLineParser, UsageError, output_folder, run_main
from reduced.cli.types import angle, number, positive_int
from reduced.joint_waves import read_gait_file
from reduced.model.limits import check_gait
from reduced.model.loading import load_robot
from reduced.protocol import GRID_XIS, TRIALS, Cell
from reduced.run.engine import LocalEngine
from validation import cli_righting, cli_studies, commands
from validation.options import UNITS, gif_size_argument, sim_arguments, sim_config, writable
from validation.store import json_safe
from validation.sweep import check_sweep


def _print_json(data: dict) -> None:
    print(json.dumps(json_safe(data)))


# ---- validate run -------------------------------------------------------------------------
def _cmd_run(args: argparse.Namespace) -> int:
    if (args.gait is None) == (args.amplitude is None):
        raise UsageError("give either --amplitude (a two-wave cell) or --gait (a saved gait)")
    if args.gait is not None:
        return _cmd_run_gait(args)
    model = robot_from_args(args)
    cell = Cell.two_wave(model.leg_cm, args.amplitude, 0.0 if args.xi is None else args.xi)
    gif = None if args.gif is None else writable(args.gif, "--gif")
    result = commands.run_cell(
        model,
        cell,
        protocol_from_args(args),
        sim_config(args),
        LocalEngine(args.workers),
        gif,
        args.allow_overspeed,
        args.gif_size,
        args.quiet,
    )
    if args.json:
        _print_json(result)
    else:
        commands.print_run(result)
    return 0


def _cmd_run_gait(args: argparse.Namespace) -> int:
    if args.xi is not None:
        raise UsageError("--xi is the gait's own with --gait")
    record = read_gait_file(args.gait)
    if args.leg is None and args.robot is None:  # the reference robot it was made for
        model = load_robot(None, float(record["leg_cm"]) / 100.0)
    else:
        model = robot_from_args(args)
    period = record["period_s"] if args.period is None else args.period
    protocol = replace(protocol_from_args(args), period=period)
    gif = None if args.gif is None else writable(args.gif, "--gif")
    result = commands.run_gait(
        model,
        record,
        protocol,
        sim_config(args),
        LocalEngine(args.workers),
        gif,
        args.gif_size,
        args.allow_overspeed,
        args.quiet,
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
        type=angle("--amplitude"),
        default=None,
        metavar="A",
        help="wave amplitude A = A_lat = A_vert [rad] (0.785, pi/4, 45deg; within the joint "
        "limits)",
    )
    p.add_argument(
        "--xi", type=number("--xi"), default=None, help="spatial frequency ξ (default 0: rolling)"
    )
    p.add_argument(
        "--gait",
        default=None,
        metavar="FILE",
        help="instead of --amplitude: play DIR/gait.json of optimal-gait (any family; or DIR) "
        "on the robot it was made for (default its leg length), seeded as its rollout "
        "trials, at its own period unless --period is given",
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
        help="draw trial 0 as an animated GIF that plays in real time (10 frames per "
        "simulated second)",
    )
    gif_size_argument(p)
    quiet_argument(p)
    p.set_defaults(func=_cmd_run)


# ---- validate sweep -----------------------------------------------------------------------
def _cmd_sweep(args: argparse.Namespace) -> int:
    out = output_folder(args.out)
    models = dict(robots_from_args(args))
    grid, protocol = grid_from_args(args), protocol_from_args(args)
    check_sweep(models, grid, protocol, args.allow_overspeed, "--amplitudes")  # before any file
    with engine_from_args(args) as engine:
        summary = commands.run_sweep(
            models,
            out,
            grid,
            protocol,
            sim_config(args),
            engine,
            args.quiet,
            args.allow_overspeed,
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
        "trials). Writes DIR/trials.csv, DIR/diagram.csv, DIR/meta.json and per leg "
        "the P_sr heatmap and the maps of the median work per righting [J] and time to "
        "right [s]. " + UNITS,
    )
    robots_arguments(p)
    grid_arguments(p)
    sim_arguments(p, TRIALS)
    engine_arguments(p)
    p.add_argument(
        "--out", default="simulated", metavar="DIR", help="output directory (default ./simulated)"
    )
    quiet_argument(p)
    p.set_defaults(func=_cmd_sweep)


# ---- validate compare ---------------------------------------------------------------------
def _cmd_compare(args: argparse.Namespace) -> int:
    out = output_folder(args.out if args.out is not None else args.simulated)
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
    plot = None if args.plot is None else writable(args.plot, "--plot")
    models = {model.leg_cm: model}
    if args.xi_sweep and args.robot is None and model.leg_cm > 0:
        models[0.0] = load_robot(None, 0.0)
    xis = list(GRID_XIS) if args.xi_sweep else [args.xi]
    result = commands.run_sidewind(
        models,
        args.a_lat,
        args.a_vert,
        xis,
        protocol_from_args(args),
        sim_config(args),
        LocalEngine(args.workers),
        plot,
        args.allow_overspeed,
        args.quiet,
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
        "--a-vert",
        type=angle("--a-vert"),
        default=math.pi / 9,
        metavar="A",
        help="vertical amplitude [rad] (default pi/9)",
    )
    p.add_argument(
        "--a-lat",
        type=angle("--a-lat"),
        default=math.pi / 3,
        metavar="A",
        help="lateral amplitude [rad] (default pi/3)",
    )
    p.add_argument(
        "--xi", type=number("--xi"), default=0.6, help="spatial frequency ξ (default 0.6)"
    )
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
        help="worker processes (default: CPU count)",
    )
    p.add_argument("--plot", default=None, metavar="PNG", help="save the ξ curve as a PNG")
    quiet_argument(p)
    p.set_defaults(func=_cmd_sidewind)


# ---- validate robustness ------------------------------------------------------------------
def _cmd_robustness(args: argparse.Namespace) -> int:
    from reduced.experiment.robustness import axis_named
    from validation.margin_map import DEFAULT_OUT, robustness_map

    axis = axis_named(args.axis)
    values = margin_values(args, axis.check)
    model, proto, config = robot_from_args(args), protocol_from_args(args), sim_config(args)
    if args.map:
        out, grid = output_folder(args.out or DEFAULT_OUT), grid_from_args(args)
        check_sweep({model.leg_cm: model}, grid, proto, args.allow_overspeed, "--amplitudes")
        with engine_from_args(args) as engine:
            result = robustness_map(
                model, out, grid, proto, config, axis.name, values, engine, args.quiet
            )
        show = commands.print_robustness_map
    else:
        cell = Cell.two_wave(model.leg_cm, args.amplitude, 0.0 if args.xi is None else args.xi)
        check_gait(model, proto.gait(cell), args.allow_overspeed)
        with engine_from_args(args) as engine:
            result = commands.run_robustness(
                model, cell, proto, config, axis, values, engine, args.quiet
            )
        show = commands.print_robustness
    if args.json:
        _print_json(result)
    else:
        show(result)
    return 0


def _add_robustness(sub: argparse._SubParsersAction) -> None:
    from reduced.experiment.robustness import AXES, describe
    from validation.margin_map import DEFAULT_OUT

    p = sub.add_parser(
        "robustness",
        help="robustness margin of a cell along one perturbation axis",
        description="The margin of one cell: the most severe value of one perturbation, added "
        "to the protocol's, at which P_sr stays ≥ 0.5 (every milder evaluated value righting "
        "too; an invalid trial counts as not righting), by bisection on the axis's range "
        "assuming monotonicity (non-monotone evaluated neighbours are reported), or among "
        f"--values. Axes: {describe(AXES.values())}. Slopes tilt gravity against the floor. "
        "--map does every cell of a grid, resumably, into DIR/robustness_<axis>.csv. " + UNITS,
    )
    robot_arguments(p)
    margin_arguments(
        p,
        tuple(AXES),
        DEFAULT_OUT,
        "slopes ≤ 45 deg, μ > 0, torque fraction in (0, 1]",
        "every cell of --amplitudes × --xis",
    )
    sim_arguments(p, TRIALS)
    engine_arguments(p)
    quiet_argument(p)
    p.set_defaults(func=_cmd_robustness)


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
    cli_studies.add_sensitivity(sub)
    _add_robustness(sub)
    cli_studies.add_recommend(sub)
    cli_righting.add_righting(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``validate`` console script."""
    return run_main(get_argument_parser(), argv)
