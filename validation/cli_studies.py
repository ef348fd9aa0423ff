"""``validate sensitivity`` and ``validate recommend``: studies over the simulated diagram."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from reduced.cli.options import (
    engine_arguments,
    engine_from_args,
    grid_arguments,
    grid_from_args,
    protocol_from_args,
    quiet_argument,
    robots_arguments,
    robots_from_args,
)
from reduced.cli.runner import output_folder, writing
from reduced.cli.types import positive_or_zero
from reduced.protocol import TRIALS
from validation.options import UNITS, sim_arguments, sim_config
from validation.store import json_safe

# ---- validate sensitivity -----------------------------------------------------------------
SENSITIVITY_OUT = "sensitivity-sim"


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    import time

    from reduced.experiment.sensitivity import report_lines, write_outputs
    from validation.simulated_sensitivity import plan, read_predicted, simulate_sensitivity

    out = output_folder(args.out)
    grid, protocol, config = grid_from_args(args), protocol_from_args(args), sim_config(args)
    robots = robots_from_args(args)
    plan(args.param, robots, grid, protocol, config, args.allow_overspeed)  # before any file
    predicted = None if args.boundary is None else read_predicted(Path(args.boundary))
    start = time.perf_counter()
    with engine_from_args(args) as engine:
        study = simulate_sensitivity(
            args.param,
            robots,
            out,
            grid,
            protocol,
            config,
            engine,
            predicted,
            args.quiet,
            args.allow_overspeed,
        )
    extra = {
        "side": "simulated",
        "robot": "reference" if args.robot is None else str(args.robot),
        "protocol": protocol.constants(),
        "config": config.__dict__,
        "boundary": args.boundary,
        "elapsed_s": time.perf_counter() - start,
    }
    with writing(out):
        result = write_outputs(study, out, json_safe(extra))
    if args.json:
        print(json.dumps(json_safe(result)))
    else:
        print("\n".join(report_lines(result)))
    return 0


def add_sensitivity(sub: argparse._SubParsersAction) -> None:
    from reduced.cli.types import typed
    from reduced.experiment.params import parse_param

    p = sub.add_parser(
        "sensitivity",
        help="how the simulated diagram's boundary moves with each parameter",
        description="The simulated counterpart of landscape sensitivity: one resumable sweep "
        "per --param value (DIR/<param>=<value>/, the baseline in DIR/baseline/), summarised "
        "against the baseline as A*(ξ), the largest righting ξ, fractional cells and the "
        "boundary shift in grid steps; same files (sensitivity.csv, sensitivity.json, "
        "overlay_<param>.png, tornado.png). Keep it to minutes with --amplitudes/--xis or "
        "--boundary. " + UNITS,
    )
    robots_arguments(p)
    p.add_argument(
        "--param",
        type=typed(parse_param, "parameter"),
        action="append",
        required=True,
        metavar="NAME=V1,V2,…",
        help="parameter and its values, repeatable: as landscape sensitivity's (morphology "
        "TOML keys, protocol fields such as perturbation_scale or period [s]) plus the "
        "simulation fields (friction, position_gain, velocity_gain, timestep [s], …)",
    )
    grid_arguments(p)
    p.add_argument(
        "--boundary",
        default=None,
        metavar="PREDICTED_DIR",
        help="run only the cells within one grid step of A of each value's predicted "
        "boundary, read from the sensitivity.json that landscape sensitivity wrote there with "
        "the same --param options",
    )
    sim_arguments(p, TRIALS)
    engine_arguments(p)
    p.add_argument(
        "--out",
        default=SENSITIVITY_OUT,
        metavar="DIR",
        help=f"study directory (default ./{SENSITIVITY_OUT})",
    )
    quiet_argument(p)
    p.set_defaults(func=_cmd_sensitivity)


# ---- validate recommend -------------------------------------------------------------------
def _cmd_recommend(args: argparse.Namespace) -> int:
    from reduced.diagram.table import Diagram
    from reduced.experiment.robustness_report import read_margins
    from reduced.run.files import write_atomic
    from validation.recommend import choices, recommend

    leg = float(args.leg)
    diagram = Diagram.read_csv(args.simulated)
    margins = read_margins(args.robustness, leg) if Path(args.robustness).is_dir() else {}
    picks = recommend(choices(diagram, leg, margins))
    result = {
        "leg_cm": leg,
        "simulated": str(args.simulated),
        "robustness": str(args.robustness),
        "margin_axes": sorted(margins),
        **{name: None if c is None else c.record() for name, c in picks.items()},
    }
    out = output_folder(args.out if args.out is not None else args.simulated)
    path = out / f"recommended_leg{leg:g}cm.json"
    with writing(out):
        write_atomic(path, json.dumps(json_safe(result), indent=2) + "\n")
    result["file"] = str(path)
    if args.json:
        print(json.dumps(json_safe(result)))
    else:
        _print_recommend(result)
    return 0


def _print_recommend(result: dict) -> None:
    from reduced.model.units import format_angle

    print(f"recommended gaits, legs {result['leg_cm']:g} cm (simulated, {result['simulated']}):")
    for name, what in (("cheapest", "lowest work per righting"), ("fastest", "quickest to right"),
                       ("most_robust", "largest margins")):  # fmt: skip
        c = result[name]
        if c is None:
            why = "no margin map" if name == "most_robust" else "no cell rights"
            print(f"  {name:<12} none ({why})")
            continue
        margins = ", ".join(
            f"{ax} {m['margin']:g} {m['unit']}{' (censored)' if m['censored'] else ''}"
            for ax, m in c["margins"].items()
        )
        print(
            f"  {name:<12} A {format_angle(c['A_rad'])}, ξ {c['xi']:g} ({what}): P_sr "
            f"{c['P_sr']:.2f}, work/righting {c['median_work_per_righting_J']:.2f} J, time to "
            f"right {c['median_time_to_right_s']:.2f} s"
            + (f"; margins: {margins}" if margins else "")
        )
    print(f"wrote {result['file']}")


def add_recommend(sub: argparse._SubParsersAction) -> None:
    """``validate recommend``."""
    p = sub.add_parser(
        "recommend",
        help="the cheapest, fastest and most robust righting gait of one leg length",
        description="Reads a simulated diagram (validate sweep: P_sr and the trials' work and "
        "time to right) and the margin maps of validate robustness --map "
        "(robustness_<axis>.csv), and recommends, among the cells that right (P_sr ≥ 0.5): "
        "the cheapest (lowest median work per righting), the fastest (lowest median time to "
        "right) and the most robust (steepest slope margin, then the lowest torque fraction). "
        "Writes recommended_leg<L>cm.json.",
    )
    p.add_argument(
        "--leg",
        type=positive_or_zero("--leg"),
        required=True,
        metavar="CM",
        help="leg length [cm] of the diagram to read",
    )
    p.add_argument(
        "--simulated",
        default="simulated",
        metavar="DIR",
        help="validate sweep's folder (default ./simulated)",
    )
    p.add_argument(
        "--robustness",
        default="robustness",
        metavar="DIR",
        help="validate robustness --map's folder (default ./robustness; optional)",
    )
    p.add_argument(
        "--out", default=None, metavar="DIR", help="where to write the JSON (default: --simulated)"
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_recommend)
