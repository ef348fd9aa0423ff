"""``optimal-gait``: the smallest righting gait of a family, as a schedule a robot can play."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from contextlib import suppress
from pathlib import Path
from typing import Any

from tqdm import tqdm

from optimize.families import FAMILIES
from optimize.nlp import SolverFailure
from optimize.schedule import (
    optimum_record,
    plot_barrier,
    plot_joint_angles,
    write_gait_json,
    write_schedule,
)
from optimize.search import TORQUE_FRACTION, Optimum, Searcher
from reduced.cli.options import (
    convention_arguments,
    conventions_from_args,
    robot_arguments,
    robot_from_args,
)
from reduced.cli.progress import progress_bar
from reduced.cli.runner import OneLineParser, output_folder, run_main, writing
from reduced.cli.types import number, positive, typed
from reduced.errors import InvalidValue, SelfRightError
from reduced.gait import DEFAULT_PERIOD
from reduced.model.robot import RobotModel
from reduced.model.units import format_angle, parse_float
from reduced.protocol import GRID_XIS


def _fraction(text: str) -> float | None:
    if text.strip().lower() in ("none", "0"):
        return None
    value = parse_float(text, "--torque-fraction")
    if not 0 < value <= 1:
        raise InvalidValue("--torque-fraction", text, "must be in (0, 1] or 'none'")
    return value


class TorqueLimitTooLow(SelfRightError):
    """No gait of the family rights under the torque limit (IPOPT's status in the message)."""


class _StageBars:
    """``progress(stage, done, total)`` of :class:`optimize.search.Searcher` as one tqdm bar
    per stage (scan batches, NLPs, refinement rounds out of at most
    :data:`optimize.confirm.MAX_ROUNDS`), each closed when the next begins."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.stage: str | None = None
        self.bar: tqdm | None = None

    def __call__(self, stage: str, done: int, total: int) -> None:
        if stage != self.stage or self.bar is None:
            self.close()
            self.stage = stage
            self.bar = progress_bar(total, stage, self.quiet, "step")
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        """Close the current bar (if any)."""
        if self.bar is not None:
            self.bar.close()
        self.bar = None


def _search(args: argparse.Namespace, model: RobotModel, fraction: float | None) -> Optimum:
    bars = _StageBars(args.quiet)
    try:
        return _search_with(args, model, fraction, bars)
    finally:
        bars.close()


def _search_with(
    args: argparse.Namespace, model: RobotModel, fraction: float | None, bars: _StageBars
) -> Optimum:
    conventions = conventions_from_args(args)
    free = Searcher(model, None, args.period, args.seed, bars, conventions)
    searcher = (
        free
        if fraction is None
        else Searcher(model, fraction, args.period, args.seed, bars, conventions)
    )
    found: list[Optimum] = []

    def free_best() -> Optimum:
        """The two-wave optimum without torque limit (searched once)."""
        if not found:
            xi = args.xi
            found.append(free.two_wave(xi) if xi is not None else free.best_two_wave()[0])
        return found[0]

    def two_wave() -> Optimum:
        if args.xi is not None:
            return searcher.two_wave(args.xi)
        return searcher.best_two_wave(GRID_XIS)[0]

    try:
        if args.family == "two-wave":
            return two_wave()
        # a richer family starts from the two-wave optimum within the limit (never worse than
        # it), else from the one without the limit
        base = None
        if fraction is not None:
            with suppress(SolverFailure):
                base = two_wave()
        if base is None or not base.meets_limits:
            base = free_best()
        return searcher.free_form(args.family, base)
    except SolverFailure as err:
        if fraction is None:
            raise
        message = _torque_message(args, model, free_best, fraction, err.status)
        raise TorqueLimitTooLow(message) from err


def _torque_message(
    args: argparse.Namespace,
    model: RobotModel,
    free_best: Callable[[], Optimum],
    fraction: float,
    status: str,
) -> str:
    """Why the torque limit fails: the limit, what the best gait without it needs, IPOPT."""
    stall = float(model.effort_limit.max())
    why = status if status.startswith("no ") else f"IPOPT: {status}"  # ours, else IPOPT's
    if status == "no two-wave gait rights in the rollout":
        why = "no gait the search tried within it rights in the rollout"
    head = (
        f"no {args.family} gait rights under the torque limit {fraction:g} × stall = "
        f"{fraction * stall:.3f} N·m ({why})"
    )
    try:
        opt = free_best()
    except SolverFailure:
        return head
    if not opt.rights_in_rollout:
        return head
    need = float(opt.torque_peak_Nm.max())
    raise_to = (
        f"--torque-fraction {math.ceil(100 * need / stall) / 100:g} admits it (a larger wave "
        "may need less)"
        if need <= stall
        else "more than stall: only --torque-fraction none finds it"
    )
    return (
        f"{head}; the best two-wave gait without the limit (A = {opt.peak_rad:.3f} rad, "
        f"ξ = {opt.family.xi:g}) needs {need:.3f} N·m = {need / stall:.2f} × stall on its "
        f"trials' rest states: {raise_to}"
    )


def _print(record: dict[str, Any], out: Path) -> None:
    print(f"family          {record['family']}   ξ = {record['xi']:.3f}")
    print(
        f"A* (peak)       {format_angle(record['A_star_rad'])}"
        f"   (NLP {format_angle(record['nlp_A_rad'])}, {record['refine_rounds']} rollout rounds)"
    )
    for name, value in record["parameters"].items():
        if name in ("xi", "A_rad"):  # ξ is on the family line, the two-wave A is A*
            continue
        if isinstance(value, list):
            unit = "rad" if name.endswith("_rad") else ""
            print(f"  {name:<22} " + " ".join(f"{v:7.3f}" for v in value) + f" {unit}")
        else:
            print(f"  {name:<22} {format_angle(value)}")
    rp = record["righting_phase_rad"]
    fold = record["nlp_fold_phase_rad"]
    print(
        "fold (NLP)      "
        + ("none" if fold is None else f"ωt = {fold:.3f} rad")
        + "; rollout upright at ωt = "
        + ("never" if rp is None else f"{rp:.3f} rad")
    )
    limit = record["torque_limit_Nm"]
    verdict = "no limit"
    if limit is not None:
        held = "held" if record["torque_within_limit_in_rollout"] else "EXCEEDED"
        binds = "it sets A*" if record["torque_binds"] else "A* is not torque-bound"
        verdict = f"limit {limit:.3f} N·m: {held}; {binds}"
    print(
        f"peak torque     {record['torque_peak_Nm']:.3f} N·m (quasi-static, every trial's rest "
        f"states) vs {verdict}"
    )
    print(f"peak speed      {record['peak_speed_rad_s']:.3f} rad/s at T = {record['period_s']:g} s")
    if record["fallback_to_two_wave"]:
        fam = record["family"]
        print(f"note            no better {fam} gait found: the two-wave optimum it contains")
    verdict = "rights" if record["rights_in_rollout"] else "does NOT right"
    rolls = " ".join(f"{r:.2f}" for r in record["trial_rolls_per_cycle"])
    print(
        f"rollout         {verdict}: P_sr = {record['P_sr']:.2f} over "
        f"{len(record['trial_seeds'])} trials (rolls per cycle {rolls})"
    )
    print(f"written         {out / 'gait.json'}, {out / 'schedule.csv'}, plots in {out}")


def _cmd(args: argparse.Namespace) -> int:
    model = robot_from_args(args)
    opt = _search(args, model, args.torque_fraction)
    record = optimum_record(opt, model)
    out = output_folder(args.out)
    with writing(out):
        write_gait_json(record, out / "gait.json")
        record["schedule_rows"] = write_schedule(opt, model, out / "schedule.csv", args.rate, 1)
        plot_joint_angles(opt, model, out / "joint_angles.png")
        plot_barrier(opt, model, out / "barrier.png")
    if args.json:
        print(json.dumps(record))
    else:
        _print(record, out)
    sys.stdout.flush()
    if args.validate:
        print(
            f"note: --validate is deprecated: run `validate run --gait {out / 'gait.json'}`",
            file=sys.stderr,
        )
    return 0


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``optimal-gait`` argument parser."""
    parser = OneLineParser(
        prog="optimal-gait",
        description="Minimal-amplitude righting gait by CasADi/IPOPT, confirmed by the exact "
        "quasi-static rollout. Angles in [rad] (and [deg] where said), torques [N·m], --leg in cm.",
    )
    robot_arguments(parser)
    parser.add_argument(
        "--family",
        choices=FAMILIES,
        default="two-wave",
        help="gait family (default two-wave: A_lat = A_vert = A)",
    )
    parser.add_argument(
        "--xi",
        type=number("--xi"),
        default=None,
        metavar="X",
        help="spatial frequency ξ (default: the best of the grid 0…1.5)",
    )
    convention_arguments(parser)
    parser.add_argument(
        "--torque-fraction",
        type=typed(_fraction, "torque fraction"),
        default=TORQUE_FRACTION,
        metavar="F",
        help=f"torque limit as a fraction of stall, or 'none' (default {TORQUE_FRACTION:g}: "
        "the stall torque)",
    )
    parser.add_argument(
        "--period",
        type=positive("--period"),
        default=DEFAULT_PERIOD,
        metavar="S",
        help=f"gait period T in seconds (default {DEFAULT_PERIOD:g})",
    )
    parser.add_argument(
        "--rate",
        type=positive("--rate"),
        default=50.0,
        metavar="HZ",
        help="schedule.csv sample rate in Hz (default 50)",
    )
    parser.add_argument(
        "--out",
        default="optimal-gait",
        metavar="DIR",
        help="output directory for gait.json, schedule.csv and plots",
    )
    parser.add_argument("--json", action="store_true", help="print the optimum as one JSON object")
    parser.add_argument(
        "--validate",
        action="store_true",
        help="deprecated: run `validate run --gait DIR/gait.json` for PyBullet trials",
    )
    parser.add_argument("--seed", type=int, default=0, help="base seed of the rollout trials")
    parser.add_argument("--quiet", action="store_true", help="no progress bars on stderr")
    parser.set_defaults(func=_cmd)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``optimal-gait`` console script."""
    return run_main(get_argument_parser(), argv)
