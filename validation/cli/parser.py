"""The ``validate`` argument parser: ``run``, ``sweep``, ``compare``, ``sidewind``,
``sensitivity``, ``robustness``, ``recommend``, ``righting``."""

from __future__ import annotations

import argparse
import math

from reduced.cli.options import (
    amplitude_argument,
    engine_arguments,
    grid_arguments,
    json_argument,
    margin_arguments,
    out_argument,
    quiet_argument,
    robot_arguments,
    robots_arguments,
    xi_argument,
)
from reduced.cli.runner import command_parser, run_main
from reduced.cli.types import angle, positive_int, positive_or_zero, typed
from reduced.experiment.params import parse_param
from reduced.protocol import TRIALS
from validation.cli import commands, printing, studies
from validation.cli.options import UNITS, gif_size_argument, sim_arguments

RIGHTING_TRIALS = 200  # validate righting's default number of seeded tip-overs


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``validate`` argument parser."""
    description = (
        "PyBullet validation of the quasi-static predictions: trials, the simulated behaviour "
        "diagram, predicted-vs-simulated comparison, sidewinding. " + UNITS
    )
    subcommands = (_run, _sweep, _compare, _sidewind, _sensitivity, _robustness, _recommend)
    return command_parser("validate", description, *subcommands, _righting)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``validate`` console script."""
    return run_main(get_argument_parser(), argv)


def _run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="trials of one grid cell or of a saved gait",
        description="Run the trials of one "
        "cell (inverted start, protocol of reduced.protocol), or of the gait optimal-gait "
        "saved, and print rolls per cycle and P_sr. " + UNITS,
    )
    robot_arguments(p)
    amplitude_argument(p, None, "wave amplitude A = A_lat = A_vert [rad] (0.785, pi/4, "
                       "45deg; within the joint limits)")  # fmt: skip
    xi_argument(p, None, "spatial frequency ξ (default 0: rolling)")
    p.add_argument(
        "--gait",
        metavar="FILE",
        help="instead of --amplitude: play DIR/gait.json of optimal-gait (any family; or DIR) "
        "on the robot it was made for (default its leg length), seeded as its rollout "
        "trials, at its own period unless --period is given",
    )
    sim_arguments(p, TRIALS)
    p.set_defaults(period=None)
    engine_arguments(p)
    p.add_argument(
        "--gif",
        metavar="PATH",
        help="draw trial 0 as an animated GIF that plays in real time (10 frames per "
        "simulated second)",
    )
    gif_size_argument(p)
    quiet_argument(p)
    p.set_defaults(func=commands.run, text=printing.run_lines)


def _sweep(sub: argparse._SubParsersAction) -> None:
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
    out_argument(p, "validate-sweep")
    quiet_argument(p)
    p.set_defaults(func=commands.sweep, text=printing.sweep_lines)


def _compare(sub: argparse._SubParsersAction) -> None:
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
        metavar="DIR",
        help="where to write the plots and agreement.json (default: --simulated)",
    )
    json_argument(p)
    p.set_defaults(func=commands.compare, text=printing.compare_lines)


def _sidewind(sub: argparse._SubParsersAction) -> None:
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
    xi_argument(p, 0.6, "spatial frequency ξ (default 0.6)")
    p.add_argument(
        "--xi-sweep",
        action="store_true",
        help="curve over ξ = 0 … 1.5 (step 0.1), legged and limbless",
    )
    sim_arguments(p, 1)
    engine_arguments(p)
    p.add_argument("--plot", metavar="PNG", help="save the ξ curve as a PNG")
    quiet_argument(p)
    p.set_defaults(func=commands.sidewind, text=printing.sidewind_lines)


def _sensitivity(sub: argparse._SubParsersAction) -> None:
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
        metavar="PREDICTED_DIR",
        help="run only the cells within one grid step of A of each value's predicted "
        "boundary, read from the sensitivity.json that landscape sensitivity wrote there with "
        "the same --param options",
    )
    sim_arguments(p, TRIALS)
    engine_arguments(p)
    out_argument(p, "validate-sensitivity")
    quiet_argument(p)
    p.set_defaults(func=studies.sensitivity, text=printing.sensitivity_lines)


def _robustness(sub: argparse._SubParsersAction) -> None:
    from reduced.experiment.robustness import AXES, describe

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
        "validate-robustness",
        "slopes ≤ 45 deg, μ > 0, torque fraction in (0, 1]",
        "every cell of --amplitudes × --xis",
    )
    sim_arguments(p, TRIALS)
    engine_arguments(p)
    quiet_argument(p)
    p.set_defaults(func=studies.robustness, text=printing.robustness_lines)


def _recommend(sub: argparse._SubParsersAction) -> None:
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
        metavar="DIR",
        help="validate sweep's folder (default ./validate-sweep-out)",
    )
    p.add_argument(
        "--robustness",
        metavar="DIR",
        help="validate robustness --map's folder (default ./validate-robustness-out; optional)",
    )
    p.add_argument("--out", metavar="DIR", help="where to write the JSON (default: --simulated)")
    json_argument(p)
    p.set_defaults(func=studies.recommend, text=printing.recommend_lines)


def _righting(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "righting",
        help="the righting controller in closed loop on seeded tip-overs, against the baseline",
        description="Seeded tip-overs produced physically (drops from 10–30 cm in random "
        "orientations, push-offs from a 5–10 cm step, slopes up to 20° within the floor's "
        "sliding angle; friction ±30 %), then the righting controller (righting.controller) "
        "on a simulated IMU (noise, bias) and encoders with 20 ms latency, and from the same "
        "state the open-loop baseline (rolling gait, A = π/4, 3 cycles, random phase). "
        "Reports success rate, time to right (median, p95), work, peak torque and failures "
        "by cause for both. Units: --leg in centimetres; times [s]; work [J]; torque [N·m].",
    )
    robot_arguments(p)
    p.add_argument(
        "--plan",
        metavar="FILE",
        help="plan.json of righting plan (default: built for the robot now)",
    )
    p.add_argument(
        "--trials",
        type=positive_int,
        default=RIGHTING_TRIALS,
        help=f"tip-overs (default {RIGHTING_TRIALS})",
    )
    p.add_argument("--seed", type=int, default=0, help="base seed of the tip-overs (default 0)")
    p.add_argument("--gif", metavar="FILE", help="render trial 0's controller run")
    gif_size_argument(p)
    json_argument(p)
    engine_arguments(p)
    quiet_argument(p)
    p.set_defaults(func=studies.righting, text=printing.righting_lines)
