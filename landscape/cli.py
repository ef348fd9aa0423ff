"""``landscape``: quasi-static landscapes (``compute``) and behaviour diagrams (``diagram``)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from landscape.robustness_cli import add_robustness
from reduced.cli.options import (
    convention_arguments,
    engine_arguments,
    grid_arguments,
    grid_from_args,
    protocol_arguments,
    protocol_from_args,
    quiet_argument,
    robot_arguments,
    robots_arguments,
    robots_from_args,
)
from reduced.cli.runner import OneLineParser, run_main
from reduced.cli.types import angle, int_within, number, number_list

if TYPE_CHECKING:
    from reduced.model.robot import RobotModel
    from reduced.protocol import Grid, Protocol
    from reduced.run.engine import Engine


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``landscape`` argument parser."""
    parser = OneLineParser(
        prog="landscape",
        description="Quasi-static energy landscapes, barriers and predicted self-righting "
        "behaviour diagrams. Energies in [J], lengths [m] (--leg in cm), angles [rad].",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    _add_compute(sub)
    _add_diagram(sub)
    _add_sensitivity(sub)
    add_robustness(sub)
    return parser


# ---- landscape compute --------------------------------------------------------------------------
def _add_compute(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compute",
        help="landscape, rest states and barriers of one robot",
        description="Quasi-static energy landscape of one robot: rest states, the mountain-pass "
        "barrier inverted → upright of the straight body, and the barrier along one cycle of the "
        "two-wave gait. Energies [J] (printed also in mJ), heights [m] (printed in mm), angles "
        "[rad]; --leg in centimetres.",
    )
    robot_arguments(p)
    p.add_argument(
        "--amplitude",
        type=angle("--amplitude"),
        default=math.pi / 4,
        metavar="A",
        help="gait amplitude A_lat = A_vert: radians (0.785), pi/4-style or 45deg (default pi/4; "
        "within the joint limits)",
    )
    p.add_argument(
        "--xi",
        type=number("--xi"),
        default=0.0,
        help="spatial frequency ξ (default 0: the rolling gait)",
    )
    convention_arguments(p)
    p.add_argument(
        "--phases",
        type=int_within(1, 4096),
        default=64,
        metavar="N",
        help="gait phases over one cycle ωt ∈ [0, 2π) (default 64)",
    )
    p.add_argument(
        "--grid",
        type=int_within(1000, 1_000_000),
        default=40000,
        metavar="N",
        help="points of the sphere grid that checks the exact barrier (default 40000)",
    )
    p.add_argument(
        "--out",
        default="landscape-out",
        metavar="DIR",
        help="output directory (default ./landscape-out)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=_cmd_compute)


def _cmd_compute(args: argparse.Namespace) -> int:
    import json

    from landscape.compute import compute
    from landscape.outputs import write_outputs
    from landscape.plot_process import PlotProcess
    from reduced.cli.options import conventions_from_args, robot_from_args
    from reduced.cli.runner import output_folder, writing
    from reduced.gait import Gait

    out = output_folder(args.out)
    model = robot_from_args(args)
    gait = Gait.two_wave(args.amplitude, args.xi, **conventions_from_args(args))
    with PlotProcess() as plots:  # matplotlib loads in a child while this one computes
        report = compute(model, gait, args.phases, args.grid)
        with writing(out):
            paths = write_outputs(report, out, plots)
    info = report.summary()
    if args.json:
        print(json.dumps(info))
    else:
        _print_compute(info, out, len(paths))
    return 0


def _print_compute(info: dict, out: object, n_files: int) -> None:
    from reduced.model.units import format_angle

    st, gait = info["straight"], info["gait"]
    leg = "user robot" if info["leg_m"] is None else f"legs {info['leg_m'] * 100:g} cm"
    print(f"robot: {leg}, total mass {info['mass_kg'] * 1000:.1f} g")
    print("straight body, rest states (U = m g h, h the CoM height):")
    for s in st["rest_states"]:
        print(
            f"  {s['kind']:<8} {s['energy_J'] * 1000:9.1f} mJ  h {s['height_m'] * 1000:6.1f} mm"
            f"  roll {s['roll_rad']:+.3f} rad  pitch {s['pitch_rad']:+.3f} rad"
            + ("  (neutral: rolls at no cost)" if s["neutral"] else "")
        )
    if st["barrier_J"] is None:
        print("straight barrier inverted → upright: none (no upright rest state)")
    else:
        print(
            f"straight barrier inverted → upright: {st['barrier_J']:.4f} J = "
            f"{st['barrier_mJ']:.1f} mJ = CoM lift {st['lift_m'] * 1000:.1f} mm"
        )
    if "saddle" in st:
        sd = st["saddle"]
        print(
            f"  saddle at roll {sd['roll_rad']:+.3f} rad, pitch {sd['pitch_rad']:+.3f} rad; "
            f"roll-only barrier (pitch relaxed) {st['roll_barrier_J'] * 1000:.1f} mJ"
        )
    if "grid_check" in st:
        gc = st["grid_check"]
        print(
            f"  sphere-grid check ({gc['points']} points): {gc['barrier_J'] * 1000:.1f} mJ "
            f"(grid resolution {gc['resolution_J'] * 1000:.1f} mJ)"
        )
    print(
        f"gait A_lat {format_angle(gait['A_lat_rad'])}, A_vert {format_angle(gait['A_vert_rad'])}, "
        f"ξ {gait['xi']:g}, {gait['phases']} phases over one cycle:"
    )
    low = gait["min_barrier_J"]
    low_text = "∞ (never an upright rest state)" if low is None else f"{low * 1000:.1f} mJ"
    print(f"  minimum barrier {low_text} at ωt = {gait['min_barrier_phase_rad']:.4f} rad")
    print(f"wrote {n_files} files to {out}")


# ---- landscape diagram --------------------------------------------------------------------------
DIAGRAM_OUT = "diagram-out"
CHART_OUT = "design-chart-out"


def _add_diagram(sub: argparse._SubParsersAction) -> None:
    from reduced.protocol import TRIALS

    p = sub.add_parser(
        "diagram",
        help="quasi-static predicted behaviour diagram",
        description="Predicted self-righting probability P_sr over the (A, ξ) grid by the "
        "quasi-static rollout, per leg length: writes DIR/diagram.csv (one row per trial), "
        "one P_sr heatmap per leg (heatmap_leg<L>cm.png) with the minimal righting amplitude "
        "A*(ξ) drawn as a boundary, and prints A*(ξ) [rad and deg]. Amplitudes in radians, "
        "pi/8-style or degrees (45deg), within the joint limits; legs in centimetres.",
    )
    robots_arguments(p)
    p.add_argument(
        "--leg-sweep",
        type=number_list("--leg-sweep"),
        metavar="START:STOP:STEP",
        help="design chart over these leg lengths [cm]: A* versus leg length for the "
        f"one-shot gait and for the best ξ (design_chart.csv, .png; default --out ./{CHART_OUT}); "
        "not with --leg",
    )
    protocol_arguments(p, TRIALS)
    grid_arguments(p)
    steps_argument(p)
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help=f"output directory (default ./{DIAGRAM_OUT}, or ./{CHART_OUT} with --leg-sweep)",
    )
    p.add_argument(
        "--efficiency",
        action="store_true",
        help="also predict each trial's servo work, peak torque and time to right (columns "
        "time_to_right_s, work_J, work_to_right_J, peak_torque_Nm, work_per_righting_J of "
        "diagram.csv; work_leg<L>cm.png and time_leg<L>cm.png maps of the cells' medians); "
        "not with --leg-sweep",
    )
    engine_arguments(p, default_workers=1)
    quiet_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_diagram)


def steps_argument(parser: argparse.ArgumentParser) -> None:
    """``--steps-per-cycle``: the rollout's shapes per gait cycle."""
    from landscape.rollout import STEPS_PER_CYCLE

    parser.add_argument(
        "--steps-per-cycle",
        type=int_within(4),
        default=STEPS_PER_CYCLE,
        metavar="M",
        help=f"rollout shapes per gait cycle (default {STEPS_PER_CYCLE})",
    )


def _sweep_legs(args: argparse.Namespace) -> list[float]:
    """Leg lengths [cm] of ``--leg-sweep``."""
    from reduced.cli.runner import UsageError
    from reduced.errors import InvalidValue

    if args.leg:
        raise UsageError("landscape diagram: use --leg or --leg-sweep, not both")
    if args.efficiency:
        raise UsageError("landscape diagram: --efficiency is for a diagram, not with --leg-sweep")
    if args.leg_sweep.min() < 0:
        raise InvalidValue("--leg-sweep", args.leg_sweep.tolist(), "leg lengths must be ≥ 0 cm")
    return [float(v) for v in args.leg_sweep]


def _cmd_diagram(args: argparse.Namespace) -> int:
    from reduced.cli.options import engine_from_args
    from reduced.cli.runner import output_folder
    from reduced.model.limits import check_amplitudes
    from reduced.run.lock import folder_lock

    legs = None if args.leg_sweep is None else _sweep_legs(args)
    out = output_folder(args.out or (DIAGRAM_OUT if legs is None else CHART_OUT))
    grid, protocol = grid_from_args(args), protocol_from_args(args)

    def robot(leg: float) -> RobotModel:
        return robots_from_args(args, [leg])[0][1]

    robots = robots_from_args(args, legs)
    for _, model in robots:  # before the folder is made or locked
        check_amplitudes(model, grid.amplitudes, "--amplitudes")
    with engine_from_args(args) as engine, folder_lock(out):  # one run at a time per folder
        jobs = None if args.scheduler is None and (args.workers or 1) == 1 else engine
        return _run_diagram(args, out, grid, protocol, legs, robot, robots, jobs)


def _run_diagram(
    args: argparse.Namespace,
    out: Path,
    grid: Grid,
    protocol: Protocol,
    legs: list[float] | None,
    robot: Callable[[float], RobotModel],
    robots: list[tuple[float, RobotModel]],
    engine: Engine | None,
) -> int:
    """Predict the diagram (or design chart), write its files and print it (folder locked)."""
    import json
    import time

    from landscape.diagram import design_chart, predict_diagram
    from landscape.diagram_plots import plot_design_chart, plot_efficiency, plot_heatmap
    from reduced.cli.progress import progress_bar, progress_callback
    from reduced.cli.runner import writing

    start = time.perf_counter()
    chart = None
    with progress_bar(1, "predicting", args.quiet) as bar:
        report = progress_callback(bar)
        if legs is not None:
            chart, diagram = design_chart(
                robot, legs, grid, protocol, engine, args.steps_per_cycle, report
            )
        else:
            diagram = predict_diagram(
                robots, grid, protocol, engine, args.steps_per_cycle, report, args.efficiency
            )
    elapsed = time.perf_counter() - start
    files = [out / "diagram.csv"] + [out / f"heatmap_leg{leg:g}cm.png" for leg in diagram.legs_cm]
    if chart is not None:
        files += [out / "design_chart.csv", out / "design_chart.png"]
    with writing(out):
        diagram.write_csv(files[0])
        for i in range(len(diagram.legs_cm)):
            plot_heatmap(diagram, i, files[1 + i])
        if chart is not None:
            chart.write_csv(files[-2])
            plot_design_chart(chart, files[-1])
        if args.efficiency:
            for i in range(len(diagram.legs_cm)):
                files += plot_efficiency(diagram, i, out)
    result = {
        "robot": "reference" if args.robot is None else str(args.robot),
        "legs_cm": diagram.legs_cm.tolist(),
        "amplitudes_rad": diagram.amplitudes.tolist(),
        "xis": diagram.xis.tolist(),
        "trials": protocol.trials,
        "replicas": protocol.trials,
        "cycles": protocol.cycles,
        "seed": protocol.seed,
        "steps_per_cycle": args.steps_per_cycle,
        "protocol": protocol.constants(),
        "cells": diagram.cells(),
        "A_star": diagram.a_star(),
        "files": [str(f) for f in [*files, out / "meta.json"]],
    }
    if chart is not None:
        result["design_chart"] = chart.records()
    meta = {k: v for k, v in result.items() if k != "cells"}
    with writing(out):
        (out / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    if args.json:
        print(json.dumps(result))
    else:
        _print_diagram(result, elapsed)
    return 0


def _print_diagram(result: dict, elapsed: float) -> None:
    from reduced.model.units import format_angle as _angle_text

    legs = [f"{leg:g}" for leg in result["legs_cm"]]
    if result["robot"].lower().endswith(".urdf"):
        print(f"robot {result['robot']}: its own legs, labelled leg 0 cm in the outputs")
    print(
        f"predicted diagram: legs {', '.join(legs)} cm; {len(result['amplitudes_rad'])} "
        f"amplitudes × {len(result['xis'])} ξ; {result['trials']} trials × "
        f"{result['cycles']:g} cycles; {result['steps_per_cycle']} steps/cycle; {elapsed:.1f} s"
    )
    print("minimal righting amplitude A*(ξ) = lowest grid A with P_sr ≥ 0.5:")
    print("    ξ" + "".join(f"{'leg ' + leg + ' cm':>22}" for leg in legs))
    for xi in result["xis"]:
        cells = [_angle_text(result["A_star"][leg][f"{xi:g}"]) for leg in legs]
        print(f"{xi:5g}" + "".join(f"{c:>22}" for c in cells))
    for row in result.get("design_chart", []):
        best = _angle_text(row["A_star_best"])
        if row["best_xi"] is not None:
            best += f" at ξ = {row['best_xi']:g}"
        print(
            f"design chart: leg {row['leg_cm']:g} cm: A* one-shot "
            f"{_angle_text(row['A_star_one_shot'])}, best ξ {best}"
        )
    print("wrote " + ", ".join(result["files"]))


# ---- landscape sensitivity ----------------------------------------------------------------------
SENSITIVITY_OUT = "sensitivity-out"
PARAM_HELP = (
    "parameter and its values, repeatable: a morphology TOML key (legs.length [m], legs.tilt "
    "[rad, any angle notation], legs.mount [0 ventral … 1 dorsal edge], legs.modules as "
    "all|0-8|0+2+4, module.width [m], module.mass [kg], tail_mass, …) or a protocol field "
    "(perturbation_scale, cycles, trials, seed, index_from, phase_index, vertical_sign); values "
    "a,b,c or START:STOP:STEP"
)


def _add_sensitivity(sub: argparse._SubParsersAction) -> None:
    from reduced.cli.types import typed
    from reduced.experiment.params import parse_param
    from reduced.protocol import TRIALS

    p = sub.add_parser(
        "sensitivity",
        help="how the predicted diagram's boundary moves with each parameter",
        description="Quasi-static sensitivity of the predicted behaviour diagram: for each "
        "--param value and leg length, A*(ξ) [rad], the largest ξ at which any amplitude "
        "rights, the number of fractional cells (0 < P_sr < 1) and the boundary shift against "
        "the baseline (the robot and protocol unchanged) in grid steps of A per ξ and of ξ. "
        "Writes DIR/sensitivity.csv (one row per param, value, leg, ξ), DIR/sensitivity.json, "
        "one A*(ξ) overlay per parameter (overlay_<param>.png) and tornado.png. Legs in "
        "centimetres; legs.* parameters are skipped on the limbless robot.",
    )
    robots_arguments(p)
    p.add_argument(
        "--param",
        type=typed(parse_param, "parameter"),
        action="append",
        required=True,
        metavar="NAME=V1,V2,…",
        help=PARAM_HELP,
    )
    protocol_arguments(p, TRIALS)
    grid_arguments(p)
    steps_argument(p)
    p.add_argument(
        "--out",
        default=SENSITIVITY_OUT,
        metavar="DIR",
        help=f"output directory (default ./{SENSITIVITY_OUT})",
    )
    engine_arguments(p, default_workers=None)
    quiet_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_sensitivity)


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    import json
    import time

    from landscape.predicted_sensitivity import plan, predict_sensitivity
    from reduced.cli.options import engine_from_args
    from reduced.cli.progress import progress_bar, progress_callback
    from reduced.cli.runner import output_folder, writing
    from reduced.experiment.sensitivity import report_lines, write_outputs
    from reduced.run.lock import folder_lock

    out = output_folder(args.out)
    grid, protocol = grid_from_args(args), protocol_from_args(args)
    robots = robots_from_args(args)
    plan(args.param, robots, grid, protocol)  # every value checked before the folder is made
    start = time.perf_counter()
    with engine_from_args(args) as engine, folder_lock(out):
        with progress_bar(1, "sensitivity", args.quiet, "cell") as bar:
            study = predict_sensitivity(
                args.param,
                robots,
                grid,
                protocol,
                engine,
                args.steps_per_cycle,
                progress_callback(bar),
            )
        extra = {
            "side": "predicted",
            "robot": "reference" if args.robot is None else str(args.robot),
            "protocol": protocol.constants(),
            "steps_per_cycle": args.steps_per_cycle,
            "elapsed_s": time.perf_counter() - start,
        }
        with writing(out):
            result = write_outputs(study, out, extra)
    if args.json:
        print(json.dumps(result))
    else:
        print("\n".join(report_lines(result)))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``landscape`` console script."""
    return run_main(get_argument_parser(), argv)
