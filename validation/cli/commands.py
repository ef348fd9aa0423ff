"""What ``validate run``, ``sweep``, ``compare`` and ``sidewind`` do once their arguments are
parsed: call the library (which writes the files) and return the result as plain data for
:mod:`validation.cli.printing` or ``--json``. The studies are :mod:`validation.cli.studies`."""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from reduced.cli.options import (
    engine_from_args,
    grid_from_args,
    protocol_from_args,
    robot_from_args,
    robots_from_args,
)
from reduced.cli.runner import UsageError, default_folder, output_folder
from reduced.gait import DEFAULT_PERIOD
from reduced.model.limits import no_load_speed, overspeed
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_XIS, SUCCESS_P_SR, Cell, Protocol
from reduced.run.job import RunContext
from validation.cli.options import sim_config, writable
from validation.health import invalid_by_state


def run_context(args: argparse.Namespace, engine: object) -> RunContext:
    """The run context the options select, on ``engine``."""
    return RunContext(engine, args.quiet, getattr(args, "allow_overspeed", False))


def speed_note(models: list[RobotModel], peak: float, allowed: bool) -> dict[str, Any]:
    """The run's peak commanded speed [rad/s], whether it exceeds a robot's servos
    (reduced.model.limits.overspeed), and the warning on stderr when it runs anyway."""
    limit = min(no_load_speed(m) for m in models)
    over = any(overspeed(m, peak) for m in models)
    if over and allowed:
        print(
            f"warning: peak commanded joint speed {peak:.3f} rad/s exceeds the servos' no-load "
            f"speed {limit:.3f} rad/s (--allow-overspeed): the joints will lag the gait",
            file=sys.stderr,
        )
    return {
        "peak_speed_rad_s": float(peak),
        "no_load_speed_rad_s": float(limit),
        "overspeed": bool(over),
    }


def _trials_record(
    out: dict[str, Any], amplitude: float, proto: Protocol, config: object
) -> dict[str, Any]:
    """A cell's result with the run's protocol and settings and its trials' health."""
    out.update(
        A_rad=amplitude,
        cycles=proto.cycles,
        period_s=proto.period,
        seed=proto.seed,
        protocol=proto.constants(),
        config=asdict(config),
    )
    out["valid_trials"] = sum(r["valid"] for r in out["trials"])
    out["invalid_by_state"] = invalid_by_state(r["health"] for r in out["trials"])
    return out


# ---- run ----------------------------------------------------------------------------------------
def run(args: argparse.Namespace) -> dict[str, Any]:
    """The trials of one cell (``--amplitude``) or of a saved gait (``--gait``)."""
    from validation.cell import run_cell, run_gait

    if (args.gait is None) == (args.amplitude is None):
        raise UsageError("give either --amplitude (a two-wave cell) or --gait (a saved gait)")
    gif = None if args.gif is None else writable(args.gif, "--gif")
    if args.gait is not None:
        return _run_gait(args, gif, run_gait)
    model = robot_from_args(args)
    cell = Cell.two_wave(model.leg_cm, args.amplitude, 0.0 if args.xi is None else args.xi)
    proto, config = protocol_from_args(args), sim_config(args)
    with engine_from_args(args) as engine:
        result = run_cell(
            model, cell, proto=proto, config=config, run=run_context(args, engine), gif=gif,
            gif_size=args.gif_size,
        )  # fmt: skip
    out = _trials_record(result.to_dict(), cell.A_lat, proto, config)
    out.update(speed_note([model], proto.gait(cell).peak_speed(), args.allow_overspeed))
    if gif is not None:
        out["gif"] = str(gif)
    return out


def _run_gait(args: argparse.Namespace, gif: Path | None, run_gait: Any) -> dict[str, Any]:
    """The trials of the saved gait of ``--gait`` on the robot it was made for."""
    from reduced.joint_waves import read_gait_file
    from reduced.model.loading import load_robot

    if args.xi is not None:
        raise UsageError("--xi is the gait's own with --gait")
    record = read_gait_file(Path(args.gait))
    if args.leg is None and args.robot is None:  # the reference robot it was made for
        model = load_robot(None, float(record["leg_cm"]) / 100.0)
    else:
        model = robot_from_args(args)
    if model.urdf_sha256 != record["urdf_sha256"] or model.leg_cm != record["leg_cm"]:
        raise UsageError(
            f"--gait {record['file']} was made for another robot (leg {record['leg_cm']:g} cm, "
            f"URDF sha256 {record['urdf_sha256'][:12]}…), not this one (leg "
            f"{model.leg_cm:g} cm, {model.urdf_sha256[:12]}…): pass its --leg or --robot"
        )
    waves, amplitude, xi = record["joint_waves"], record["A_star_rad"], record["xi"]
    if waves.n_joints != model.n_joints:
        raise UsageError(
            f"--gait {record['file']}: {waves.n_joints} joints, the robot has {model.n_joints}"
        )
    period = float(record.get("period_s") or DEFAULT_PERIOD) if args.period is None else args.period
    proto, config = replace(protocol_from_args(args), period=period), sim_config(args)
    cell = Cell.two_wave(model.leg_cm, amplitude, xi)
    with engine_from_args(args) as engine:
        result = run_gait(
            model, waves, cell, proto, config, run=run_context(args, engine), gif=gif,
            gif_size=args.gif_size,
        )  # fmt: skip
    out = _trials_record(result.to_dict(), amplitude, proto, config)
    out.update(gait=record["file"], family=record["family"])
    if gif is not None:
        out["gif"] = str(gif)
    return out


# ---- sweep --------------------------------------------------------------------------------------
def sweep(args: argparse.Namespace) -> dict[str, Any]:
    """Run or resume the simulated diagram (with its plots); per leg the summary."""
    from reduced.diagram.table import Diagram
    from reduced.run.meta import read_meta
    from validation.store import DIAGRAM, META
    from validation.sweep import check_sweep
    from validation.sweep import sweep as run_sweep

    out = output_folder(default_folder(args.out, "validate-sweep"))
    models = dict(robots_from_args(args))
    grid, proto = grid_from_args(args), protocol_from_args(args)
    check_sweep(models, grid, proto, args.allow_overspeed, "--amplitudes")  # before any file
    with engine_from_args(args) as engine:
        rows = run_sweep(
            models, out, grid, proto, sim_config(args), run=run_context(args, engine), plots=True
        )
    diagram, meta = Diagram.read_csv(out / DIAGRAM), read_meta(out / META)
    legs = []
    for i, leg in enumerate(diagram.legs_cm.tolist()):
        mine = [r for r in rows if r.leg_cm == leg]
        p = diagram.p_sr[i]
        legs.append(
            {
                "leg_cm": leg,
                "cells": int(np.isfinite(p).sum()),
                "righting_cells": int((p >= SUCCESS_P_SR).sum()),
                "invalid_trials": sum(not r.valid for r in mine),
                "failed_trials": sum(r.failed for r in mine),
                "invalid_by_state": invalid_by_state(r.health for r in mine),
                "max_tracking_error_rad": max(
                    (r.tracking_error_rad for r in mine if not r.failed), default=math.nan
                ),
                "boundary_A_rad": [
                    None if j is None else float(diagram.amplitudes[j]) for j in diagram.boundary(i)
                ],
                "xi": [float(x) for x in diagram.xis],
                **meta["plots"][f"{leg:g}"],
            }
        )
    return {
        "out": str(out),
        "trials": len(rows),
        "expected": len(models) * len(grid.amplitudes) * len(grid.xis) * proto.trials,
        "legs": legs,
        "summary": meta.get("summary", {}),
    }


# ---- compare ------------------------------------------------------------------------------------
def compare(args: argparse.Namespace) -> dict[str, Any]:
    """Agreement per leg of the two diagrams, the plots and ``agreement.json``."""
    from validation.comparison import write_comparison

    out = output_folder(args.out if args.out is not None else args.simulated)
    return write_comparison(args.predicted, args.simulated, out)


# ---- sidewind -----------------------------------------------------------------------------------
def sidewind(args: argparse.Namespace) -> dict[str, Any]:
    """Lateral displacement per cycle from an upright start, per robot and ξ."""
    from reduced.model.loading import load_robot
    from validation.cell import run_cells
    from validation.simulated_plots import plot_sidewind

    model = robot_from_args(args)
    plot = None if args.plot is None else writable(args.plot, "--plot")
    models = {model.leg_cm: model}
    if args.xi_sweep and args.robot is None and model.leg_cm > 0:
        models[0.0] = load_robot(None, 0.0)
    xis = list(GRID_XIS) if args.xi_sweep else [args.xi]
    proto, config = protocol_from_args(args), sim_config(args)
    waves = [(args.a_lat, args.a_vert, float(x)) for x in xis]
    with engine_from_args(args) as engine:
        results = run_cells(
            models, waves, proto, config, run=run_context(args, engine), inverted=False
        )
    curves = [
        {
            "leg_cm": c.leg_cm,
            "xi": c.xi,
            "lateral_bl_per_cycle": c.mean_lateral(),
            "valid_trials": sum(r.valid for r in c.rows),
            "rolls_per_cycle": float(
                np.mean([r.rolls_per_cycle for r in c.rows if r.valid] or [math.nan])
            ),
            "trials": [asdict(r) for r in c.rows],
        }
        for c in results
    ]
    result: dict[str, Any] = {
        "A_lat_rad": args.a_lat,
        "A_vert_rad": args.a_vert,
        "cycles": proto.cycles,
        "period_s": proto.period,
        "seed": proto.seed,
        "protocol": proto.constants(),
        "curves": curves,
    }
    peak = proto.gait(Cell(0.0, args.a_lat, args.a_vert, 0.0)).peak_speed()
    result.update(speed_note(list(models.values()), peak, args.allow_overspeed))
    if len(xis) == 1 and len(models) == 1:
        result["lateral_bl_per_cycle"] = curves[0]["lateral_bl_per_cycle"]
        result["xi"] = curves[0]["xi"]
        result["leg_cm"] = curves[0]["leg_cm"]
    if plot is not None:
        result["plot"] = str(plot_sidewind(curves, args.a_lat, args.a_vert, plot))
    return result
