"""What each ``landscape`` subcommand does once its arguments are parsed: call the library
(which writes the files), and return the result as plain data for :mod:`landscape.cli.printing`
or ``--json``."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from reduced.cli.emit import Result
from reduced.cli.options import (
    conventions_from_args,
    engine_from_args,
    grid_from_args,
    margin_values,
    protocol_from_args,
    robot_from_args,
    robots_from_args,
)
from reduced.cli.runner import UsageError, default_folder, output_folder

if TYPE_CHECKING:
    from landscape.plot_process import PlotProcess

CHART_FOLDER = "landscape-design-chart"  # --leg-sweep's command name for its default folder


def _robot_name(args: argparse.Namespace) -> str:
    return "reference" if args.robot is None else str(args.robot)


# ---- compute ------------------------------------------------------------------------------------
def compute(args: argparse.Namespace) -> Result:
    """The landscape of one robot; its files written into ``--out``."""
    from landscape.compute import compute as compute_landscape
    from landscape.outputs import write_outputs
    from landscape.plot_process import PlotProcess
    from reduced.gait import Gait

    out = output_folder(default_folder(args.out, "landscape-compute"))
    model = robot_from_args(args)
    gait = Gait.two_wave(args.amplitude, args.xi, **conventions_from_args(args))
    with PlotProcess() as plots:  # matplotlib loads in a child while this one computes
        report = compute_landscape(model, gait, args.phases, args.grid)
        paths = write_outputs(report, out, plots)
    return Result(report.summary(), out=out, files=paths)  # the JSON is summary.json


# ---- diagram ------------------------------------------------------------------------------------
def _sweep_legs(args: argparse.Namespace) -> list[float]:
    """Leg lengths [cm] of ``--leg-sweep``."""
    from reduced.errors import InvalidValue

    if args.leg:
        raise UsageError("landscape diagram: use --leg or --leg-sweep, not both")
    if args.efficiency:
        raise UsageError("landscape diagram: --efficiency is for a diagram, not with --leg-sweep")
    if args.leg_sweep.min() < 0:
        raise InvalidValue("--leg-sweep", args.leg_sweep.tolist(), "leg lengths must be ≥ 0 cm")
    return [float(v) for v in args.leg_sweep]


def diagram(args: argparse.Namespace) -> dict[str, Any]:
    """The predicted diagram (or design chart) and its files."""
    from landscape.plot_process import PlotProcess

    legs = None if args.leg_sweep is None else _sweep_legs(args)
    command = "landscape-diagram" if legs is None else CHART_FOLDER
    out = output_folder(default_folder(args.out, command))
    # matplotlib loads in a child while this process loads the robots and computes
    with PlotProcess("landscape.diagram_plots") as plots:
        return _diagram(args, legs, out, plots)


def _diagram(
    args: argparse.Namespace, legs: list[float] | None, out: Path, plots: PlotProcess
) -> dict[str, Any]:
    """:func:`diagram` once its folder is known and its plotting process started."""
    from landscape.diagram import design_chart, predict_diagram
    from landscape.outputs import write_diagram
    from reduced.cli.progress import progress_bar, progress_callback
    from reduced.model.limits import check_amplitudes

    grid, protocol = grid_from_args(args), protocol_from_args(args)
    robots = robots_from_args(args, legs)
    for _, model in robots:  # before anything is computed or written
        check_amplitudes(model, grid.amplitudes, "--amplitudes")
    start = time.perf_counter()
    chart = None
    with engine_from_args(args) as engine, progress_bar(1, "predicting", args.quiet) as bar:
        jobs = None if engine.serial else engine
        report = progress_callback(bar)
        if legs is not None:
            by_leg = dict(zip(legs, (model for _, model in robots), strict=True))
            chart, result = design_chart(
                by_leg.__getitem__, legs, grid, protocol, jobs,
                steps_per_cycle=args.steps_per_cycle, progress=report,
            )  # fmt: skip
        else:
            result = predict_diagram(
                robots, grid, protocol, jobs, steps_per_cycle=args.steps_per_cycle,
                progress=report, efficiency=args.efficiency,
            )  # fmt: skip
    elapsed = time.perf_counter() - start
    summary = {
        "robot": _robot_name(args),
        "legs_cm": result.legs_cm.tolist(),
        "amplitudes_rad": result.amplitudes.tolist(),
        "xis": result.xis.tolist(),
        "trials": protocol.trials,
        "replicas": protocol.trials,
        "cycles": protocol.cycles,
        "seed": protocol.seed,
        "steps_per_cycle": args.steps_per_cycle,
        "protocol": protocol.constants(),
        "A_star": result.a_star(),
    }
    if chart is not None:
        summary["design_chart"] = chart.records()
    files = write_diagram(
        out, result, summary, chart=chart, efficiency=args.efficiency, plots=plots
    )
    return {**summary, "cells": result.cells(), "files": files, "elapsed_s": elapsed}


# ---- sensitivity --------------------------------------------------------------------------------
def sensitivity(args: argparse.Namespace) -> dict[str, Any]:
    """The predicted sensitivity study and its files."""
    from landscape.predicted_sensitivity import plan, predict_sensitivity
    from reduced.cli.progress import progress_bar, progress_callback
    from reduced.experiment.sensitivity_report import write_outputs

    out = output_folder(default_folder(args.out, "landscape-sensitivity"))
    grid, protocol = grid_from_args(args), protocol_from_args(args)
    robots = robots_from_args(args)
    plan(args.param, robots, grid, protocol)  # every value checked before anything runs
    start = time.perf_counter()
    with (
        engine_from_args(args) as engine,
        progress_bar(1, "sensitivity", args.quiet, "cell") as bar,
    ):
        study = predict_sensitivity(
            args.param, robots, grid, protocol, engine, steps_per_cycle=args.steps_per_cycle,
            progress=progress_callback(bar),
        )  # fmt: skip
    return write_outputs(
        study, out, side="predicted", robot=args.robot, protocol=protocol, started=start,
        steps_per_cycle=args.steps_per_cycle,
    )  # fmt: skip


# ---- robustness ---------------------------------------------------------------------------------
def robustness(args: argparse.Namespace) -> dict[str, Any]:
    """One cell's predicted margin, or (``--map``) every cell's into ``--out``."""
    from landscape.predicted_margins import cell_margins, margin_maps, quasi_static_axis
    from reduced.model.limits import check_amplitudes
    from reduced.protocol import Cell

    axis = quasi_static_axis(args.axis)
    values = margin_values(args, axis.check)
    proto = protocol_from_args(args)
    start = time.perf_counter()
    if args.map:
        out = output_folder(default_folder(args.out, "landscape-robustness"))
        grid = grid_from_args(args)
        robots = robots_from_args(args)
        for _, model in robots:
            check_amplitudes(model, grid.amplitudes, "--amplitudes")
        maps = margin_maps(
            robots, out, grid, proto, axis, values=values, steps_per_cycle=args.steps_per_cycle,
            quiet=args.quiet,
        )  # fmt: skip
        return {"side": "predicted", "maps": maps, "elapsed_s": time.perf_counter() - start}
    if args.leg and len(args.leg) > 1:
        raise UsageError("one --leg for one cell (--map takes several)")
    default_leg = None if args.leg or args.robot is not None else [0.0]
    model = robots_from_args(args, default_leg)[0][1]
    check_amplitudes(model, [args.amplitude], "--amplitude")
    cell = Cell.two_wave(model.leg_cm, args.amplitude, 0.0 if args.xi is None else args.xi)
    (margin,) = cell_margins(model, [cell], proto, axis, values, args.steps_per_cycle)
    return {
        **margin.to_dict(),
        "side": "predicted",
        "cell": {"leg_cm": cell.leg_cm, "A_rad": cell.A_lat, "xi": cell.xi},
        "protocol": proto.constants(),
        "steps_per_cycle": args.steps_per_cycle,
        "elapsed_s": time.perf_counter() - start,
    }
