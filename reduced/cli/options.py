"""Command-line options every console script shares, parsed by argparse ``type=`` functions.

Each ``type=`` function is built on :mod:`reduced.model.units`, so a handler receives values
(radians, centimetres, :class:`~reduced.protocol.Grid`, :class:`~reduced.protocol.Protocol`), never
strings; a value that does not parse is one line and exit status 2. Limits that depend on the
robot (joint range, servo speed) are checked by the library once the robot is known
(:mod:`reduced.model.limits`).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from reduced.cli.runner import UsageError
from reduced.cli.types import (
    Alias,
    angle,
    angle_list,
    int_within,
    leg_cm,
    number,
    number_list,
    positive,
    positive_int,
    positive_or_zero,
    typed,
)
from reduced.gait import INDEX_FROM, PHASE_INDEX, VERTICAL_SIGN
from reduced.model.import_options import parse_dorsal_axis, parse_lock, parse_roles, parse_spine
from reduced.protocol import CYCLES, GRID_LEGS_CM, STARTS, Grid, Protocol
from reduced.run.engine import Engine, cpu_count, make_engine

if TYPE_CHECKING:
    from reduced.model.robot import RobotModel

INSTALL_CLUSTER = "pip install 'selfright[cluster]'"
SCHEDULER_HELP = (
    "run the jobs on this dask.distributed scheduler instead of local processes "
    f"(same results; needs {INSTALL_CLUSTER})"
)


# ---- the robot ----------------------------------------------------------------------------
def _robot_file_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot",
        metavar="FILE",
        help="robot morphology (.toml, SI units) or URDF (.urdf) instead of the reference robot",
    )
    parser.add_argument(
        "--roles",
        type=typed(parse_roles, "roles"),
        metavar="NAME=ROLE,...",
        help="joint roles (vertical|lateral) of a URDF's spine (default: from each joint's axis)",
    )
    parser.add_argument("--base-link", help="head link of a URDF (default: its root)")
    parser.add_argument(
        "--mesh-dir",
        metavar="DIR",
        help="folder of a URDF's package:// and relative mesh files (then the URDF's folder)",
    )
    parser.add_argument(
        "--dorsal-axis",
        type=typed(parse_dorsal_axis, "dorsal axis"),
        metavar="±x|±y|±z",
        help="dorsal axis of a URDF's base link (default +z)",
    )
    parser.add_argument(
        "--spine",
        type=typed(parse_spine, "spine"),
        metavar="J1,J2,...",
        help="a URDF's spine joints from the base link outward (default: its longest chain of "
        "revolute joints); every other joint is locked",
    )
    parser.add_argument(
        "--lock",
        type=typed(parse_lock, "lock"),
        metavar="NAME=ANGLE,...",
        help="angles of a URDF's locked (non-spine) joints [rad, any angle notation; default 0]",
    )


def robot_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that select one robot."""
    parser.add_argument(
        "--leg",
        type=leg_cm,
        metavar="CM",
        help="leg length in centimetres (0 = limbless; default 0 for the reference robot)",
    )
    _robot_file_arguments(parser)


def robot_from_args(args: argparse.Namespace) -> RobotModel:
    """The robot model the shared options select."""
    from reduced.model.loading import load_robot  # Pinocchio: only once a robot is loaded

    leg_m = None if args.leg is None else args.leg / 100.0
    return load_robot(args.robot, leg_m, args.roles, args.base_link, **_urdf_options(args))


def _urdf_options(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "mesh_dir": args.mesh_dir,
        "spine": args.spine,
        "lock": args.lock,
        "dorsal_axis": args.dorsal_axis,
    }


def robots_arguments(parser: argparse.ArgumentParser) -> None:
    """Options selecting one robot per leg length: repeatable ``--leg`` plus the robot file."""
    parser.add_argument(
        "--leg",
        type=leg_cm,
        action="append",
        metavar="CM",
        help="leg length in centimetres, repeatable (default: 0 and 11 for the reference "
        "robot, the robot's own with --robot)",
    )
    _robot_file_arguments(parser)


def robots_from_args(
    args: argparse.Namespace, legs_cm: Sequence[float] | None = None
) -> list[tuple[float, RobotModel]]:
    """(leg label [cm], model) per leg length: ``legs_cm``, else ``--leg``, else the defaults.

    The defaults are the protocol's leg lengths for the reference robot and the file's own legs
    (0 cm for a URDF) for ``--robot``.
    """
    from reduced.model.loading import load_robot  # Pinocchio: only once a robot is loaded

    if legs_cm is None and args.leg:
        legs_cm = list(args.leg)
    if legs_cm is None:
        if args.robot is not None:
            model = load_robot(args.robot, None, args.roles, args.base_link, **_urdf_options(args))
            return [(model.leg_cm, model)]
        legs_cm = [float(v) for v in GRID_LEGS_CM]
    options = _urdf_options(args)
    models = [
        load_robot(args.robot, leg / 100.0, args.roles, args.base_link, **options)
        for leg in legs_cm
    ]
    return [(model.leg_cm, model) for model in models]


# ---- the grid and the protocol ------------------------------------------------------------
def grid_arguments(parser: argparse.ArgumentParser) -> None:
    """``--amplitudes`` and ``--xis``: a sub-grid of the behaviour diagram."""
    parser.add_argument(
        "--amplitudes",
        type=angle_list("--amplitudes"),
        metavar="LIST",
        help="amplitude sub-grid [rad]: a,b,c or START:STOP:STEP in any angle notation, "
        "e.g. pi/24:pi/2:pi/24 (the default grid) or 15deg,30deg; within the joint limits",
    )
    parser.add_argument(
        "--xis",
        type=number_list("--xis"),
        metavar="LIST",
        help="ξ sub-grid: a,b,c or START:STOP:STEP (default 0:1.5:0.1; negative values as "
        "--xis=-1.5:0:0.1)",
    )


def grid_from_args(args: argparse.Namespace) -> Grid:
    """The grid :func:`grid_arguments` selects (default: the full protocol grid)."""
    default = Grid()
    amplitudes = default.amplitudes if args.amplitudes is None else tuple(args.amplitudes)
    xis = default.xis if args.xis is None else tuple(args.xis)
    return Grid(amplitudes, xis)


def protocol_arguments(
    parser: argparse.ArgumentParser, trials: int, cycles: bool = True, period: float | None = None
) -> None:
    """``--trials`` (alias ``--replicas``), ``--seed``, ``--perturbation-scale``, the gait
    conventions, the start state (``--start``, ``--start-phase``), and ``--cycles``/``--period``
    if asked."""
    parser.add_argument(
        "--trials",
        type=positive_int,
        default=trials,
        metavar="N",
        help=f"seeded trials per cell (default {trials})",
    )
    parser.add_argument(
        "--replicas",
        type=positive_int,
        dest="trials",
        action=Alias,
        new="--trials",
        metavar="N",
        help="deprecated alias of --trials (one release)",
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="base seed of the trials' perturbations (default 0)"
    )
    parser.add_argument(
        "--perturbation-scale",
        type=positive_or_zero("--perturbation-scale"),
        default=1.0,
        metavar="X",
        help="multiplier of every perturbation half-width (roll ±5°, pitch ±2°, phase ±15°, "
        "friction ±10%%; default 1, 0 = the nominal trial)",
    )
    convention_arguments(parser)
    start_arguments(parser)
    if cycles:
        parser.add_argument(
            "--cycles",
            type=positive("--cycles"),
            default=float(CYCLES),
            metavar="N",
            help=f"gait cycles per trial (default {CYCLES})",
        )
    if period is not None:
        period_argument(parser, period, "; its peak joint speed A·2π/T must stay within the "
                        "servos' no-load speed")  # fmt: skip


def period_argument(parser: argparse.ArgumentParser, default: float, note: str = "") -> None:
    """``--period S``: the gait period T [s] (``note`` continues the help)."""
    help_ = f"gait period T [s] (default {default:g}){note}"
    parser.add_argument(
        "--period", type=positive("--period"), default=default, metavar="S", help=help_
    )


def amplitude_argument(parser: argparse.ArgumentParser, default: float | None, help_: str) -> None:
    """``--amplitude A``: a wave amplitude A = A_lat = A_vert [rad] in any angle notation."""
    parser.add_argument(
        "--amplitude", type=angle("--amplitude"), default=default, metavar="A", help=help_
    )


def xi_argument(parser: argparse.ArgumentParser, default: float | None, help_: str) -> None:
    """``--xi X``: the spatial frequency ξ of a cell."""
    parser.add_argument("--xi", type=number("--xi"), default=default, metavar="X", help=help_)


def convention_arguments(parser: argparse.ArgumentParser) -> None:
    """The gait conventions (``reduced.gait``): ``--index-from``, ``--phase-index``,
    ``--vertical-sign``."""
    parser.add_argument(
        "--index-from",
        choices=INDEX_FROM,
        default="head",
        help="gait convention: the end joint 1 is, so a ξ > 0 wave travels towards it "
        "(default head)",
    )
    parser.add_argument(
        "--phase-index",
        choices=PHASE_INDEX,
        default="role",
        help="gait convention: a joint's phase index is its index within its role (default) "
        "or its position along the chain in lateral-joint spacings (joint j at j/2)",
    )
    parser.add_argument(
        "--vertical-sign",
        type=int_within(-1, 1),
        choices=VERTICAL_SIGN,
        default=1,
        help="gait convention: +1 (default) a positive vertical angle flexes the body "
        "ventrally, -1 dorsally",
    )


def start_arguments(parser: argparse.ArgumentParser) -> None:
    """The start state (``reduced.protocol``): ``--start`` and ``--start-phase``."""
    parser.add_argument(
        "--start",
        choices=STARTS,
        default="settled",
        help="start state: settled (default) = at rest inverted in the gait's starting posture; "
        "straight = at rest inverted with the straight body, then every joint moves linearly "
        "to that posture at the servos' no-load speed before the gait runs (a roll during that "
        "ramp counts)",
    )
    parser.add_argument(
        "--start-phase",
        type=angle("--start-phase"),
        default=0.0,
        metavar="ANGLE",
        help="gait phase ωt at which the run begins, any angle notation (default 0: the run "
        "covers ωt ∈ [0, 2π·cycles])",
    )


def conventions_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The gait conventions the options select, as :class:`reduced.gait.Gait` keywords."""
    return {
        "index_from": args.index_from,
        "phase_index": args.phase_index,
        "vertical_sign": args.vertical_sign,
    }


def protocol_from_args(args: argparse.Namespace) -> Protocol:
    """The protocol the options select (fields a command has no option for keep defaults)."""
    fields: dict[str, Any] = {"trials": args.trials, "seed": args.seed}
    if getattr(args, "index_from", None) is not None:
        fields.update(conventions_from_args(args))
    for name in ("cycles", "period", "perturbation_scale", "start", "start_phase"):
        if getattr(args, name, None) is not None:
            fields[name] = getattr(args, name)
    return Protocol(**fields)


# ---- where the work runs ------------------------------------------------------------------
def engine_arguments(parser: argparse.ArgumentParser) -> None:
    """``--workers`` (one default for every command: the CPUs this process may use) and
    ``--scheduler``."""
    parser.add_argument(
        "--workers",
        type=positive_int,
        help=f"worker processes on this machine (default: its CPUs, {cpu_count()} here)",
    )
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help=SCHEDULER_HELP)


def quiet_argument(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bar."""
    parser.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def engine_from_args(args: argparse.Namespace) -> Engine:
    """The engine ``--workers``/``--scheduler`` select (close it when done)."""
    if args.scheduler is not None and args.workers is not None:
        raise UsageError("--workers does not apply with --scheduler")
    return make_engine(args.workers, args.scheduler)


# ---- a robustness margin (validate robustness, landscape robustness) ------------------------
def margin_arguments(
    parser: argparse.ArgumentParser,
    axes: Sequence[str] | None,
    command: str,
    values_note: str,
    map_help: str,
) -> None:
    """``--axis`` (one of ``axes``; any name when None, for the command to refuse with its own
    reason), ``--values``, the one cell (``--amplitude``, ``--xi``) or ``--map`` over the grid
    (:func:`grid_arguments`) into ``--out``."""
    if axes is None:
        parser.add_argument("--axis", required=True, help="the perturbation axis")
    else:
        parser.add_argument("--axis", required=True, choices=tuple(axes), help="the axis")
    parser.add_argument(
        "--values",
        type=number_list("--values"),
        metavar="LIST",
        help="evaluate exactly these values, in the axis's unit (a,b,c or START:STOP:STEP; "
        f"{values_note}) instead of the bisection",
    )
    amplitude_argument(
        parser, None, "the cell's amplitude A = A_lat = A_vert [rad] (0.785, pi/4, 45deg)"
    )
    xi_argument(parser, None, "the cell's ξ (default 0)")
    parser.add_argument("--map", action="store_true", help=map_help)
    grid_arguments(parser)
    parser.add_argument("--out", metavar="DIR", help=f"--map's folder (default ./{command}-out)")


def margin_values(args: argparse.Namespace, check: Callable[[float], float]) -> Any:
    """The ``--values`` of :func:`margin_arguments`, each through the axis's ``check`` (None
    for the bisection), once the one-cell and ``--map`` options are known not to be mixed."""
    if args.map and (args.amplitude is not None or args.xi is not None):
        raise UsageError("--map runs the cells of --amplitudes/--xis, not --amplitude/--xi")
    if not args.map and args.amplitude is None:
        raise UsageError("give --amplitude (one cell) or --map (every cell of a grid)")
    if not args.map and (
        args.amplitudes is not None or args.xis is not None or args.out is not None
    ):
        raise UsageError("--amplitudes, --xis and --out apply with --map only")
    return None if args.values is None else tuple(check(float(v)) for v in args.values)


def out_argument(parser: argparse.ArgumentParser, command: str, also: str = "") -> None:
    """``--out DIR``: the command's folder, by default ``./<command>-out``
    (:func:`reduced.cli.runner.default_folder`; ``also``: what else the help says)."""
    parser.add_argument(
        "--out",
        metavar="DIR",
        help=f"output directory (default ./{command}-out{also})",
    )


def json_argument(parser: argparse.ArgumentParser, what: str = "the result") -> None:
    """``--json``: the result as one JSON object on stdout (reduced.cli.emit)."""
    parser.add_argument("--json", action="store_true", help=f"print {what} as one JSON object")
