"""What ``optimal-gait`` does once its arguments are parsed: search, write the files of the
gait, return its record (gait.json) for :mod:`optimize.cli.printing` or ``--json``."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from contextlib import suppress

from tqdm import tqdm

from optimize.nlp import SolverFailure
from optimize.optimum import Optimum
from optimize.schedule import (
    optimum_record,
    plot_barrier,
    plot_joint_angles,
    write_gait_json,
    write_schedule,
)
from optimize.search import Searcher
from reduced.cli.emit import Result
from reduced.cli.options import (
    conventions_from_args,
    robot_from_args,
)
from reduced.cli.progress import progress_bar
from reduced.cli.runner import default_folder, output_folder
from reduced.errors import InvalidValue, SelfRightError
from reduced.model.robot import RobotModel
from reduced.model.units import parse_float
from reduced.protocol import GRID_XIS
from reduced.run.folder import writing


def torque_fraction(text: str) -> float | None:
    """``--torque-fraction``: a fraction of stall in (0, 1], or ``none`` (no limit)."""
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


def optimal_gait(args: argparse.Namespace) -> Result:
    """The optimum of the family, written into ``--out`` as gait.json, schedule.csv and plots;
    the record of gait.json (with the schedule's row count) as the result."""
    out = output_folder(default_folder(args.out, "optimal-gait"))
    model = robot_from_args(args)
    opt = _search(args, model, args.torque_fraction)
    record = optimum_record(opt, model)
    with writing(out):
        write_gait_json(record, out / "gait.json")
        record["schedule_rows"] = write_schedule(opt, model, out / "schedule.csv", args.rate, 1)
        plot_joint_angles(opt, model, out / "joint_angles.png")
        plot_barrier(opt, model, out / "barrier.png")
    if args.validate:
        print(
            f"note: --validate is deprecated: run `validate run --gait {out / 'gait.json'}`",
            file=sys.stderr,
        )
    return Result(record, out=out)
