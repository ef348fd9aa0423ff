"""The ``landscape`` argument parser: ``compute``, ``diagram``, ``sensitivity``, ``robustness``."""

from __future__ import annotations

import argparse
import math

from landscape.cli import commands, printing
from landscape.rollout_settings import STEPS_PER_CYCLE
from reduced.cli.options import (
    amplitude_argument,
    convention_arguments,
    engine_arguments,
    grid_arguments,
    json_argument,
    margin_arguments,
    out_argument,
    protocol_arguments,
    quiet_argument,
    robot_arguments,
    robots_arguments,
    xi_argument,
)
from reduced.cli.runner import command_parser, run_main
from reduced.cli.types import int_within, number_list, typed
from reduced.experiment.params import parse_param
from reduced.protocol import TRIALS

PARAM_HELP = (
    "parameter and its values, repeatable: a morphology TOML key (legs.length [m], legs.tilt "
    "[rad, any angle notation], legs.mount [0 ventral … 1 dorsal edge], legs.modules as "
    "all|0-8|0+2+4, module.width [m], module.mass [kg], tail_mass, …) or a protocol field "
    "(perturbation_scale, cycles, trials, seed, index_from, phase_index, vertical_sign); values "
    "a,b,c or START:STOP:STEP"
)


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``landscape`` argument parser."""
    return command_parser(
        "landscape",
        "Quasi-static energy landscapes, barriers and predicted self-righting behaviour "
        "diagrams. Energies in [J], lengths [m] (--leg in cm), angles [rad].",
        _add_compute,
        _add_diagram,
        _add_sensitivity,
        _add_robustness,
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``landscape`` console script."""
    return run_main(get_argument_parser(), argv)


def _steps_argument(parser: argparse.ArgumentParser) -> None:
    """``--steps-per-cycle``: the rollout's shapes per gait cycle."""
    parser.add_argument(
        "--steps-per-cycle",
        type=int_within(4),
        default=STEPS_PER_CYCLE,
        metavar="M",
        help=f"rollout shapes per gait cycle (default {STEPS_PER_CYCLE})",
    )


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
    amplitude_argument(p, math.pi / 4, "gait amplitude A_lat = A_vert: radians (0.785), "
                       "pi/4-style or 45deg (default pi/4; within the joint limits)")  # fmt: skip
    xi_argument(p, 0.0, "spatial frequency ξ (default 0: the rolling gait)")
    convention_arguments(p)
    for flag, kind, default, what in (
        ("--phases", int_within(1, 4096), 64, "gait phases over one cycle ωt ∈ [0, 2π)"),
        ("--grid", int_within(1000, 1_000_000), 40000, "points of the sphere grid that checks "
         "the exact barrier"),
    ):  # fmt: skip
        p.add_argument(
            flag, type=kind, default=default, metavar="N", help=f"{what} (default {default})"
        )
    out_argument(p, "landscape-compute")
    json_argument(p, "the summary")
    p.set_defaults(func=commands.compute, text=printing.compute_lines)


def _add_diagram(sub: argparse._SubParsersAction) -> None:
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
        "one-shot gait and for the best ξ (design_chart.csv, .png; default --out "
        f"./{commands.CHART_FOLDER}-out); not with --leg",
    )
    protocol_arguments(p, TRIALS)
    grid_arguments(p)
    _steps_argument(p)
    chart = f", or ./{commands.CHART_FOLDER}-out with --leg-sweep"
    out_argument(p, "landscape-diagram", also=chart)
    p.add_argument(
        "--efficiency",
        action="store_true",
        help="also predict each trial's servo work, peak torque and time to right (columns "
        "time_to_right_s, work_J, work_to_right_J, peak_torque_Nm, work_per_righting_J of "
        "diagram.csv; work_leg<L>cm.png and time_leg<L>cm.png maps of the cells' medians); "
        "not with --leg-sweep",
    )
    engine_arguments(p)
    quiet_argument(p)
    json_argument(p)
    p.set_defaults(func=commands.diagram, text=printing.diagram_lines)


def _add_sensitivity(sub: argparse._SubParsersAction) -> None:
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
    _steps_argument(p)
    out_argument(p, "landscape-sensitivity")
    engine_arguments(p)
    quiet_argument(p)
    json_argument(p)
    p.set_defaults(func=commands.sensitivity, text=printing.sensitivity_lines)


def _add_robustness(sub: argparse._SubParsersAction) -> None:
    from landscape.predicted_margins import AXES, UNSUPPORTED
    from reduced.experiment.robustness import AXES as ALL_AXES
    from reduced.experiment.robustness import describe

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
        "Legs in centimetres, amplitudes in radians (pi/4, 45deg).",
    )
    robots_arguments(p)
    margin_arguments(
        p,
        None,  # the refused axes get their reason from the command
        "landscape-robustness",
        "slopes ≤ 45 deg, roll 0 … 180 deg, jitter 0 … π rad, torque fraction in (0, 1]",
        "every cell of --amplitudes × --xis, for each --leg (default 0 and 11)",
    )
    protocol_arguments(p, TRIALS)
    _steps_argument(p)
    quiet_argument(p)
    json_argument(p)
    p.set_defaults(func=commands.robustness, text=printing.robustness_lines)
