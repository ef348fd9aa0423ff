"""``landscape``: quasi-static landscapes (``compute``) and behaviour diagrams (``diagram``)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from reduced.cli import (
    OneLineParser,
    grid_arguments,
    grid_from_args,
    robots_arguments,
    robots_from_args,
    run_main,
)

if TYPE_CHECKING:
    import numpy as np

    from reduced.engine import Engine
    from reduced.model import RobotModel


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
    return parser


# ---- landscape compute --------------------------------------------------------------------------
def _add_compute(sub: argparse._SubParsersAction) -> None:
    from reduced.cli import robot_arguments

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
        default="pi/4",
        metavar="A",
        help="gait amplitude A_lat = A_vert: radians (0.785), pi/4-style or 45deg (default pi/4)",
    )
    p.add_argument("--xi", default="0", help="spatial frequency ξ (default 0: the rolling gait)")
    p.add_argument(
        "--phases",
        default="64",
        metavar="N",
        help="gait phases over one cycle ωt ∈ [0, 2π) (default 64)",
    )
    p.add_argument(
        "--grid",
        default="40000",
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


def _int_option(text: str, name: str, lo: int, hi: int) -> int:
    from reduced.errors import InvalidValue

    try:
        value = int(str(text).strip())
    except ValueError as err:
        raise InvalidValue(name, text, "expected an integer") from err
    if not lo <= value <= hi:
        raise InvalidValue(name, text, f"must be within {lo} … {hi}")
    return value


def _cmd_compute(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from landscape.compute import compute, write_outputs
    from reduced.cli import UsageError, robot_from_args
    from reduced.gait import Gait
    from reduced.units import parse_angle, parse_float

    amplitude = parse_angle(args.amplitude, "--amplitude")
    xi = parse_float(args.xi, "--xi")
    phases = _int_option(args.phases, "--phases", 1, 4096)
    grid = _int_option(args.grid, "--grid", 1000, 1_000_000)
    model = robot_from_args(args)
    report = compute(model, Gait.two_wave(amplitude, xi), phases, grid)
    out = Path(args.out)
    try:
        paths = write_outputs(report, out)
    except OSError as err:
        raise UsageError(f"cannot write to {out}: {err.strerror or err}") from err
    info = report.summary()
    if args.json:
        print(json.dumps(info))
    else:
        _print_compute(info, out, len(paths))
    return 0


def _print_compute(info: dict, out: object, n_files: int) -> None:
    st, gait = info["straight"], info["gait"]
    leg = "user robot" if info["leg_m"] is None else f"legs {info['leg_m'] * 100:g} cm"
    print(f"robot: {leg}, total mass {info['mass_kg'] * 1000:.1f} g")
    print("straight body, rest states (U = m g h, h the CoM height):")
    for s in st["rest_states"]:
        print(
            f"  {s['kind']:<8} {s['energy_J'] * 1000:9.1f} mJ  h {s['height_m'] * 1000:6.1f} mm"
            f"  roll {s['roll_rad']:+.3f} rad  pitch {s['pitch_rad']:+.3f} rad"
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
        f"gait A_lat {gait['A_lat_rad']:.4f} rad, A_vert {gait['A_vert_rad']:.4f} rad, "
        f"ξ {gait['xi']:g}, {gait['phases']} phases over one cycle:"
    )
    low = gait["min_barrier_J"]
    low_text = "∞ (never an upright rest state)" if low is None else f"{low * 1000:.1f} mJ"
    print(f"  minimum barrier {low_text} at ωt = {gait['min_barrier_phase_rad']:.4f} rad")
    print(f"wrote {n_files} files to {out}")


# ---- landscape diagram --------------------------------------------------------------------------
def _add_diagram(sub: argparse._SubParsersAction) -> None:
    from landscape.rollout import STEPS_PER_CYCLE
    from reduced.engine import INSTALL_HINT
    from reduced.protocol import TRIALS

    p = sub.add_parser(
        "diagram",
        help="quasi-static predicted behaviour diagram",
        description="Predicted self-righting probability P_sr over the (A, ξ) grid by the "
        "quasi-static rollout, per leg length: writes DIR/diagram.csv (one row per replica), "
        "one P_sr heatmap per leg (heatmap_leg<L>cm.png) with the minimal righting amplitude "
        "A*(ξ) drawn as a boundary, and prints A*(ξ) [rad]. Amplitudes in radians, "
        "pi/8-style or degrees (45deg); legs in centimetres.",
    )
    robots_arguments(p)
    p.add_argument(
        "--leg-sweep",
        metavar="START:STOP:STEP",
        help="design chart over these leg lengths [cm]: A* versus leg length for the "
        "one-shot gait and for the best ξ (design_chart.csv, .png); not with --leg",
    )
    p.add_argument(
        "--replicas",
        type=int,
        default=TRIALS,
        help=f"perturbed replicas per cell (default {TRIALS})",
    )
    grid_arguments(p)
    p.add_argument("--seed", type=int, default=0, help="base seed of the replicas (default 0)")
    p.add_argument(
        "--steps-per-cycle",
        type=int,
        default=STEPS_PER_CYCLE,
        metavar="M",
        help=f"rollout shapes per gait cycle (default {STEPS_PER_CYCLE})",
    )
    p.add_argument(
        "--out",
        default="diagram-out",
        metavar="DIR",
        help="output directory (default ./diagram-out)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="run the cells, in chunks, on this dask.distributed scheduler instead of this "
        f"process (same results; needs {INSTALL_HINT})",
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_cmd_diagram)


class _ProgressBar:
    """A one-line progress bar on stderr."""

    def __call__(self, done: int, total: int) -> None:
        import sys

        filled = 40 * done // max(total, 1)
        percent = 100 * done // max(total, 1)
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (40 - filled)}] {percent:3d} %")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _sweep_legs(args: argparse.Namespace) -> list[float]:
    """Leg lengths [cm] of ``--leg-sweep``."""
    from reduced.cli import UsageError
    from reduced.errors import InvalidValue
    from reduced.units import parse_list

    if args.leg:
        raise UsageError("landscape diagram: use --leg or --leg-sweep, not both")
    legs = parse_list(args.leg_sweep, "--leg-sweep")
    if legs.min() < 0:
        raise InvalidValue("--leg-sweep", args.leg_sweep, "leg lengths must be ≥ 0 cm")
    return [float(v) for v in legs]


def _cmd_diagram(args: argparse.Namespace) -> int:
    from pathlib import Path

    from reduced.engine import DaskEngine
    from reduced.errors import InvalidValue
    from reduced.lock import folder_lock

    amplitudes, xis = grid_from_args(args)
    if args.replicas < 1:
        raise InvalidValue("--replicas", args.replicas, "must be ≥ 1")
    if args.steps_per_cycle < 4:
        raise InvalidValue("--steps-per-cycle", args.steps_per_cycle, "must be ≥ 4")
    legs = None if args.leg_sweep is None else _sweep_legs(args)
    robots = robots_from_args(args, legs)
    engine = None if args.scheduler is None else DaskEngine(args.scheduler)
    try:
        with folder_lock(Path(args.out)):  # for the whole run: a second one exits 2
            return _run_diagram(args, amplitudes, xis, legs, robots, engine)
    finally:
        if engine is not None:
            engine.close()


def _run_diagram(
    args: argparse.Namespace,
    amplitudes: np.ndarray,
    xis: np.ndarray,
    legs: list[float] | None,
    robots: list[tuple[float, RobotModel]],
    engine: Engine | None,
) -> int:
    """Predict the diagram (or design chart), write its files and print it (folder locked)."""
    import json
    import sys
    import time
    from pathlib import Path

    from landscape.diagram import design_chart, predict_diagram
    from landscape.diagram_plots import plot_design_chart, plot_heatmap
    from reduced.cli import UsageError
    from reduced.protocol import CYCLES

    def robot(leg: float) -> RobotModel:
        return robots_from_args(args, [leg])[0][1]

    bar = _ProgressBar() if sys.stderr.isatty() else None
    start = time.perf_counter()
    chart = None
    options = (amplitudes, xis, args.replicas, args.seed)
    if args.leg_sweep is not None:
        chart, diagram = design_chart(robot, legs, *options, args.steps_per_cycle, bar, engine)
    else:
        diagram = predict_diagram(robots, *options, CYCLES, args.steps_per_cycle, bar, engine)
    elapsed = time.perf_counter() - start
    out = Path(args.out)
    files = [out / "diagram.csv"] + [out / f"heatmap_leg{leg:g}cm.png" for leg in diagram.legs_cm]
    if chart is not None:
        files += [out / "design_chart.csv", out / "design_chart.png"]
    try:
        out.mkdir(parents=True, exist_ok=True)
        diagram.write_csv(files[0])
        for i in range(len(diagram.legs_cm)):
            plot_heatmap(diagram, i, files[1 + i])
        if chart is not None:
            chart.write_csv(files[-2])
            plot_design_chart(chart, files[-1])
    except OSError as err:
        raise UsageError(f"cannot write to {out}: {err.strerror or err}") from err
    result = {
        "robot": "reference" if args.robot is None else str(args.robot),
        "legs_cm": diagram.legs_cm.tolist(),
        "amplitudes_rad": diagram.amplitudes.tolist(),
        "xis": diagram.xis.tolist(),
        "replicas": args.replicas,
        "cycles": CYCLES,
        "seed": args.seed,
        "steps_per_cycle": args.steps_per_cycle,
        "cells": diagram.cells(),
        "A_star": diagram.a_star(),
        "files": [str(f) for f in files],
    }
    if chart is not None:
        result["design_chart"] = chart.records()
    if args.json:
        print(json.dumps(result))
    else:
        _print_diagram(result, elapsed)
    return 0


def _angle_text(value: float | None) -> str:
    import math

    return "none" if value is None else f"{value:.4f} ({math.degrees(value):.1f}°)"


def _print_diagram(result: dict, elapsed: float) -> None:
    legs = [f"{leg:g}" for leg in result["legs_cm"]]
    if result["robot"].lower().endswith(".urdf"):
        print(f"robot {result['robot']}: its own legs, labelled leg 0 cm in the outputs")
    print(
        f"predicted diagram: legs {', '.join(legs)} cm; {len(result['amplitudes_rad'])} "
        f"amplitudes × {len(result['xis'])} ξ; {result['replicas']} replicas × "
        f"{result['cycles']} cycles; {result['steps_per_cycle']} steps/cycle; {elapsed:.1f} s"
    )
    print("minimal righting amplitude A*(ξ) [rad (deg)] = lowest A with P_sr ≥ 0.5:")
    print("    ξ" + "".join(f"{'leg ' + leg + ' cm':>18}" for leg in legs))
    for xi in result["xis"]:
        cells = [_angle_text(result["A_star"][leg][f"{xi:g}"]) for leg in legs]
        print(f"{xi:5g}" + "".join(f"{c:>18}" for c in cells))
    for row in result.get("design_chart", []):
        best = _angle_text(row["A_star_best"])
        if row["best_xi"] is not None:
            best += f" at ξ = {row['best_xi']:g}"
        print(
            f"design chart: leg {row['leg_cm']:g} cm: A* one-shot "
            f"{_angle_text(row['A_star_one_shot'])}, best ξ {best}"
        )
    print("wrote " + ", ".join(result["files"]))


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``landscape`` console script."""
    return run_main(get_argument_parser(), argv)
