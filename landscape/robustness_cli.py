"""``landscape robustness``: the quasi-static margins of a cell or of a grid (parse, run, print)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from reduced.cli.options import (
    grid_from_args,
    margin_arguments,
    margin_values,
    protocol_arguments,
    protocol_from_args,
    quiet_argument,
    robots_arguments,
    robots_from_args,
)

if TYPE_CHECKING:
    from reduced.experiment.robustness import Axis
    from reduced.model.robot import RobotModel
    from reduced.protocol import Grid, Protocol

Values = tuple[float, ...] | None  # --values [axis unit], None for the bisection

DEFAULT_OUT = "robustness-predicted"  # --map's folder when --out is not given
SIDE = "predicted (quasi-static)"


def add_robustness(sub: argparse._SubParsersAction) -> None:
    """The ``robustness`` subcommand of ``landscape``."""
    from landscape.cli import steps_argument
    from landscape.predicted_margins import AXES, UNSUPPORTED
    from reduced.experiment.robustness import AXES as ALL_AXES
    from reduced.experiment.robustness import describe
    from reduced.protocol import TRIALS

    axes = describe([a for a in ALL_AXES.values() if a.name in AXES])
    p = sub.add_parser(
        "robustness",
        help="quasi-static robustness margin of a cell along one perturbation axis",
        description="The predicted margin of one cell: the most severe value of one "
        "perturbation, added to the protocol's, at which the rollout's P_sr stays ≥ 0.5 (every "
        "milder evaluated value righting too), by bisection on the axis's range or among "
        f"--values, as validate robustness does. Axes: {axes}. A trial counts at torque "
        "fraction f only while its rest states' joint torques stay within f × stall, on a "
        "slope θ only inside the friction cone tan θ ≤ μ (the floor's nominal μ × the trial's "
        "friction scale) and if it does not roll away. Not here: "
        f"{', '.join(UNSUPPORTED)} (a body at rest on a level floor never slides). --map does "
        "every cell of a grid into DIR/robustness_<axis>.csv and robustness_<axis>_leg<L>cm.png. "
        "Legs in "
        "centimetres, amplitudes in radians (pi/4, 45deg).",
    )
    robots_arguments(p)
    margin_arguments(
        p,
        None,  # the refused axes get their reason from the command
        DEFAULT_OUT,
        "slopes ≤ 45 deg, roll 0 … 180 deg, jitter 0 … π rad, torque fraction in (0, 1]",
        "every cell of --amplitudes × --xis, for each --leg (default 0 and 11)",
    )
    protocol_arguments(p, TRIALS)
    steps_argument(p)
    quiet_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_robustness)


def _cmd_robustness(args: argparse.Namespace) -> int:
    from landscape.predicted_margins import quasi_static_axis
    from reduced.cli.runner import UsageError, json_safe, output_folder
    from reduced.model.limits import check_amplitudes

    axis = quasi_static_axis(args.axis)
    values = margin_values(args, axis.check)
    proto = protocol_from_args(args)
    if args.map:
        out, grid = output_folder(args.out or DEFAULT_OUT), grid_from_args(args)
        robots = robots_from_args(args)
        for _, model in robots:
            check_amplitudes(model, grid.amplitudes, "--amplitudes")
        result = _run_map(robots, out, grid, proto, axis, values, args)
    else:
        if args.leg and len(args.leg) > 1:
            raise UsageError("one --leg for one cell (--map takes several)")
        default_leg = None if args.leg or args.robot is not None else [0.0]
        model = robots_from_args(args, default_leg)[0][1]
        check_amplitudes(model, [args.amplitude], "--amplitude")
        result = _run_cell(model, args, proto, axis, values)
    if args.json:
        print(json.dumps(json_safe(result)))
    else:
        _print(result, args.map)
    return 0


def _run_cell(
    model: RobotModel, args: argparse.Namespace, proto: Protocol, axis: Axis, values: Values
) -> dict[str, Any]:
    """One cell's margin as plain data (the JSON)."""
    from landscape.predicted_margins import cell_margins
    from reduced.protocol import Cell

    start = time.perf_counter()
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


def _run_map(
    robots: list[tuple[float, RobotModel]],
    out: Path,
    grid: Grid,
    proto: Protocol,
    axis: Axis,
    values: Values,
    args: argparse.Namespace,
) -> dict[str, Any]:
    """Every leg's map: one CSV of all legs' rows, one heatmap per leg."""
    from landscape.predicted_margins import margin_map
    from reduced.cli.progress import progress_bar
    from reduced.cli.runner import writing
    from reduced.experiment.robustness_report import CSV_COLUMNS, csv_line, save_margin_heatmap
    from reduced.run.lock import folder_lock

    start = time.perf_counter()
    maps, rows = [], [",".join(CSV_COLUMNS)]
    csv = out / f"robustness_{axis.name}.csv"
    with folder_lock(out), progress_bar(len(robots), "legs", args.quiet, "leg") as bar:
        for leg, model in robots:
            records, wall = margin_map(model, grid, proto, axis, values, args.steps_per_cycle)
            rows += [csv_line(leg, r, axis.severe) for r in records]
            png = out / f"robustness_{axis.name}_leg{leg:g}cm.png"
            with writing(out):
                save_margin_heatmap(records, leg, axis, (grid.amplitudes, grid.xis), png, SIDE)
            maps.append(
                {
                    "out": str(out),
                    "csv": str(csv),
                    "png": str(png),
                    "axis": axis.name,
                    "unit": axis.unit,
                    "meaning": axis.meaning,
                    "leg_cm": leg,
                    "cells": len(records),
                    "ran": len(records),
                    "resumed": 0,
                    "failed": [],
                    "margins": [
                        {"leg_cm": leg, **{k: r[k] for k in ("A_rad", "xi", "margin", "censored")}}
                        for r in records
                    ],
                    "protocol": proto.constants(),
                    "steps_per_cycle": args.steps_per_cycle,
                    "run_wall_s": wall,
                }
            )
            bar.update()
        with writing(out):
            csv.write_text("\n".join(rows) + "\n")
    return {"side": "predicted", "maps": maps, "elapsed_s": time.perf_counter() - start}


def _print(result: dict[str, Any], is_map: bool) -> None:
    from landscape.predicted_margins import note
    from reduced.experiment.robustness_report import map_lines, margin_lines

    if is_map:
        for summary in result["maps"]:
            print("\n".join(map_lines(summary)))
        print(f"{result['elapsed_s']:.1f} s")
    else:
        print("\n".join(margin_lines(result, note(result["axis"]))))
