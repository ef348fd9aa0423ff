"""What ``validate sensitivity``, ``robustness``, ``recommend`` and ``righting`` do once their
arguments are parsed: the studies over simulated trials, each result as plain data for
:mod:`validation.cli.printing` or ``--json``."""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from reduced.cli import options
from reduced.cli.progress import progress_bar
from reduced.cli.runner import default_folder, output_folder
from reduced.protocol import Cell, Protocol
from reduced.run.job import Job, RobotRef
from validation.cli.commands import run_context
from validation.cli.options import sim_config, writable


# ---- sensitivity --------------------------------------------------------------------------------
def sensitivity(args: argparse.Namespace) -> dict[str, Any]:
    """The simulated sensitivity study: a sweep per value, summarised against the baseline."""
    from reduced.experiment.sensitivity_report import write_outputs
    from validation.simulated_sensitivity import plan, read_predicted, simulate_sensitivity

    out = output_folder(default_folder(args.out, "validate-sensitivity"))
    grid, protocol, config = (
        options.grid_from_args(args),
        options.protocol_from_args(args),
        sim_config(args),
    )
    robots = options.robots_from_args(args)
    plan(args.param, robots, grid, protocol, config, args.allow_overspeed)  # before any file
    predicted = None if args.boundary is None else read_predicted(Path(args.boundary))
    start = time.perf_counter()
    with options.engine_from_args(args) as engine:
        study = simulate_sensitivity(
            args.param, robots, out, grid, protocol, config, run=run_context(args, engine),
            predicted=predicted,
        )  # fmt: skip
    return write_outputs(
        study, out, side="simulated", robot=args.robot, protocol=protocol, started=start,
        config=asdict(config), boundary=args.boundary,
    )  # fmt: skip


# ---- robustness ---------------------------------------------------------------------------------
def robustness(args: argparse.Namespace) -> dict[str, Any]:
    """One cell's simulated margin, or (``--map``) every cell's, resumably, into ``--out``."""
    from reduced.experiment.robustness import axis_named
    from reduced.model.limits import check_gait
    from validation.margin_map import robustness_map
    from validation.simulated_margins import cell_margin
    from validation.sweep import check_sweep

    axis = axis_named(args.axis)
    values = options.margin_values(args, axis.check)
    model, proto, config = (
        options.robot_from_args(args),
        options.protocol_from_args(args),
        sim_config(args),
    )
    if args.map:
        out = output_folder(default_folder(args.out, "validate-robustness"))
        grid = options.grid_from_args(args)
        check_sweep({model.leg_cm: model}, grid, proto, args.allow_overspeed, "--amplitudes")
        with options.engine_from_args(args) as engine:
            return robustness_map(
                model, out, grid, proto, config, axis=axis.name, values=values,
                run=run_context(args, engine),
            )  # fmt: skip
    cell = Cell.two_wave(model.leg_cm, args.amplitude, 0.0 if args.xi is None else args.xi)
    check_gait(model, proto.gait(cell), args.allow_overspeed)
    start = time.perf_counter()
    expected = len(values) if values is not None else math.ceil(math.log2(len(axis.grid()))) + 2
    with (
        options.engine_from_args(args) as engine,
        progress_bar(expected, f"{axis.name} values", args.quiet, "value") as bar,
    ):
        margin = cell_margin(
            model, cell, proto, config, axis, values=values, engine=engine,
            on_value=lambda _: bar.update(),
        )  # fmt: skip
    return {
        **margin.to_dict(),
        "cell": {"leg_cm": cell.leg_cm, "A_rad": cell.A_lat, "xi": cell.xi},
        "protocol": proto.constants(),
        "config": asdict(config),
        "elapsed_s": time.perf_counter() - start,
    }


# ---- recommend ----------------------------------------------------------------------------------
def recommend(args: argparse.Namespace) -> dict[str, Any]:
    """The cheapest, fastest and most robust righting cell of one leg, and its JSON file."""
    from reduced.diagram.table import Diagram
    from reduced.experiment.robustness_report import read_margins
    from reduced.run.files import write_json
    from reduced.run.folder import writing
    from validation.recommend import choices
    from validation.recommend import recommend as pick

    leg = float(args.leg)
    simulated = default_folder(args.simulated, "validate-sweep")
    margins_dir = default_folder(args.robustness, "validate-robustness")
    diagram = Diagram.read_csv(simulated)
    margins = read_margins(margins_dir, leg) if margins_dir.is_dir() else {}
    picks = pick(choices(diagram, leg, margins))
    result = {
        "leg_cm": leg,
        "simulated": str(simulated),
        "robustness": str(margins_dir),
        "margin_axes": sorted(margins),
        **{name: None if c is None else c.record() for name, c in picks.items()},
    }
    out = output_folder(args.out if args.out is not None else simulated)
    path = out / f"recommended_leg{leg:g}cm.json"
    with writing(out):
        write_json(path, result)
    return {**result, "file": str(path)}


# ---- righting -----------------------------------------------------------------------------------
def _plan(args: argparse.Namespace, model: object) -> tuple[object, str]:
    """The plan of ``--plan`` (checked against the robot) or one built now, and its origin."""
    from righting.plan import InvalidPlan, load_plan

    if args.plan is None:
        from righting.planner import build_plan

        return build_plan(model), "built by righting.planner"
    plan = load_plan(args.plan)
    if plan.urdf_sha256 != model.urdf_sha256 or plan.robot.joint_names != model.joint_names:
        raise InvalidPlan(
            "urdf_sha256", plan.urdf_sha256, "was made for another robot", source=str(args.plan)
        )
    return plan, str(args.plan)


def righting(args: argparse.Namespace) -> dict[str, Any]:
    """The righting controller in closed loop on seeded tip-overs, against the baseline."""
    from validation.closed_loop import (
        BUDGET_S,
        RightingConfig,
        run_controller,
        run_righting_job,
        summarise,
    )
    from validation.sim import SimConfig, Simulator
    from validation.tipover import tip_over

    gif = None if args.gif is None else writable(args.gif, "--gif")
    model = options.robot_from_args(args)
    plan, origin = _plan(args, model)
    config = SimConfig()
    period = plan.attempts[0].period_s
    tips = [tip_over(args.seed, k, config.friction) for k in range(args.trials)]
    robot, proto = RobotRef.of(model), Protocol(period=period)
    jobs = [
        Job(robot, (), proto, RightingConfig(config, plan, tip, k)) for k, tip in enumerate(tips)
    ]
    start = time.perf_counter()
    mine, base = [None] * len(jobs), [None] * len(jobs)
    with (
        options.engine_from_args(args) as engine,
        progress_bar(len(jobs), "trials", args.quiet) as bar,
    ):
        for k, controller_run, baseline_run in engine.map_unordered(run_righting_job, jobs):
            mine[k], base[k] = controller_run, baseline_run
            bar.update(1)
    kinds: dict[str, dict[str, int]] = {}
    for tip, m, b in zip(tips, mine, base, strict=True):
        entry = kinds.setdefault(tip.kind, {"trials": 0, "tipped": 0, "righted": 0, "base": 0})
        entry["trials"] += 1
        if m.started_tipped:
            entry["tipped"] += 1
            entry["righted"] += int(m.success)
            entry["base"] += int(b.success)
    result = {
        "leg_cm": model.leg_cm,
        "trials": args.trials,
        "seed": args.seed,
        "plan": origin,
        "first_attempt": {
            "strategy": plan.attempts[0].strategy,
            "A_rad": plan.attempts[0].A_lat,
            "xi": plan.attempts[0].xi,
        },
        "tipped_trials": sum(r.started_tipped for r in mine),
        "upright_trials": sum(not r.started_tipped for r in mine),
        "budget_s": BUDGET_S,
        **summarise(mine),
        **summarise(base, "baseline_"),
        "by_kind": {
            kind: {
                "trials": e["trials"],
                "tipped": e["tipped"],
                "success_rate": e["righted"] / e["tipped"] if e["tipped"] else None,
                "baseline_success_rate": e["base"] / e["tipped"] if e["tipped"] else None,
            }
            for kind, e in sorted(kinds.items())
        },
        "elapsed_s": time.perf_counter() - start,
    }
    if gif is not None:
        from validation.render import GifRecorder

        recorder = GifRecorder(config.timestep, period, *args.gif_size, cycles=1.0)
        with Simulator(model, config) as sim:
            run_controller(sim, plan, tips[0], config, recorder)
        recorder.save(gif, args.quiet)
        result["gif"] = str(gif)
    return result
