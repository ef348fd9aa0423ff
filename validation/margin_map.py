"""The robustness margin of every cell of a grid, as resumable jobs on an engine.

One job is one cell's whole margin search (:func:`validation.simulated_margins.cell_margin`, its
trials run serially in the worker), so the cells run in parallel. Each finished cell is
journaled the moment it arrives as one line of ``DIR/robustness_<axis>.journal``
(:mod:`reduced.run.journal`: a CSV file with the columns ``A_rad, xi, margin_json``, the last
the JSON of :meth:`reduced.experiment.robustness.Margin.to_dict`); a rerun with the same
settings (checked against ``DIR/robustness_<axis>.meta.json``) skips the journaled cells, and
``DIR/robustness_<axis>.csv`` (:mod:`reduced.experiment.robustness_report`) and the heatmap
``DIR/robustness_<axis>_leg<L>cm.png`` are rewritten from the journal at the end. A cell whose
job fails is not journaled (a rerun tries it again) and is listed as failed.

A folder of an earlier release journaled its cells as JSON lines in
``DIR/robustness_<axis>.jsonl`` (a torn line skipped): its cells are read into the journal
once, at the next run, and the old file removed (0.3.0; this release only).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from reduced.cli.progress import progress_bar
from reduced.diagram.codec import COLUMN_SPECS
from reduced.experiment.robustness import axis_named
from reduced.experiment.robustness_report import map_csv, margin_key, save_margin_heatmap
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol
from reduced.run.engine import LocalEngine
from reduced.run.files import json_safe, write_atomic, write_json
from reduced.run.folder import writes
from reduced.run.job import Job, RobotRef, RunContext
from reduced.run.journal import Journal, Layout
from reduced.run.meta import check_settings
from reduced.schema import Instance
from validation.sim import SimConfig
from validation.simulated_margins import cell_margin


@dataclass(frozen=True)
class MarginConfig:
    """The simulator's side of one cell's margin search.

    Attributes:
        sim: Simulation settings (the axis modifies them per value).
        axis: Axis name (:data:`reduced.experiment.robustness.AXES`).
        values: Given values [axis unit], or ``None`` for the bisection.
    """

    sim: SimConfig
    axis: str
    values: tuple[float, ...] | None = None


MarginJob = Job[MarginConfig]  # one cell's margin search: Job(robot, (cell,), protocol, config)


def run_margin_job(job: MarginJob) -> dict[str, Any]:
    """The journal record of one cell: its (A [rad], ξ) and its margin as plain data (the
    search's trials run one after another in the worker)."""
    cell, cfg = job.cells[0], job.config
    axis = axis_named(cfg.axis)
    margin = cell_margin(job.robot.model(), cell, job.protocol, cfg.sim, axis, values=cfg.values)
    return {"A_rad": cell.A_lat, "xi": cell.xi, **margin.to_dict()}


def _encode(record: dict[str, Any]) -> dict[str, object]:
    margin = {k: v for k, v in record.items() if k not in ("A_rad", "xi")}
    return {
        "A_rad": record["A_rad"],
        "xi": record["xi"],
        "margin_json": json.dumps(json_safe(margin)),
    }


MARGINS = Layout(  # robustness_<axis>.journal: one line per cell
    columns={
        "A_rad": COLUMN_SPECS["A_rad"],
        "xi": COLUMN_SPECS["xi"],
        "margin_json": (json.loads, Instance(dict)),
    },
    encode=_encode,
    decode=lambda v: {"A_rad": v["A_rad"], "xi": v["xi"], **v["margin_json"]},
    key=lambda record: margin_key(record["A_rad"], record["xi"]),
)


def open_journal(out: Path, stem: str) -> Journal[dict[str, Any]]:
    """The map's journal ``out/<stem>.journal``, holding the cells of an earlier release's
    ``out/<stem>.jsonl`` (read once, then removed; a torn JSON line is skipped)."""
    journal = Journal(out / f"{stem}.journal", MARGINS)
    old = out / f"{stem}.jsonl"
    if old.exists():
        for line in old.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue  # torn by a kill mid-write
            journal.append(record)
        old.unlink()
    return journal


@writes("out")
def robustness_map(
    model: RobotModel,
    out: Path,
    grid: Grid,
    proto: Protocol,
    config: SimConfig,
    *,
    axis: str,
    values: tuple[float, ...] | None = None,
    run: RunContext | None = None,
) -> dict[str, Any]:
    """Run (or resume) the margins of every cell of ``grid`` along ``axis``; write the CSV and
    the heatmap.

    Args:
        model: The robot (its leg label enters the seeds).
        out: Output folder (``robustness_<axis>.{journal,meta.json,csv}``, the PNG).
        grid: The cells (amplitudes [rad] within the robot's joint limits, ξ).
        proto: The protocol.
        config: Simulation settings.
        axis: Axis name (validation.simulated_margins.AXES).
        values: Given values [axis unit] instead of the bisection.
        run: The engine of the cells (default: every CPU) and the progress bar.

    Returns:
        A summary: the files, the cells run now and before, the failed cells with their
        errors, the wall time [s].

    Raises:
        FolderLocked: Another run holds ``out`` (reduced.run.lock).
        InvalidValue: ``out`` holds a map of this axis with other settings.
    """
    out, run = Path(out), run or RunContext()
    spec = axis_named(axis)
    stem = f"robustness_{axis}"
    fingerprint = {
        "robot": model.urdf_sha256,
        "leg_cm": model.leg_cm,
        "config": config.fingerprint(),
        "protocol": proto.constants(),
        "axis": axis,
        "values": None if values is None else list(values),
        "resolution": spec.resolution,
        "range": [spec.lo, spec.hi],
    }
    check_settings(out / f"{stem}.meta.json", fingerprint, "margin map")
    meta = {
        "fingerprint": fingerprint,
        "grid": {"A_rad": list(grid.amplitudes), "xi": list(grid.xis)},
        "command": sys.argv,
        "started_unix": time.time(),
    }
    write_json(out / f"{stem}.meta.json", meta)
    journal = open_journal(out, stem)
    done = {margin_key(r["A_rad"], r["xi"]): r for r in journal.rows}
    robot, settings = RobotRef.of(model), MarginConfig(config, axis, values)
    cells = grid.cells(model.leg_cm)
    jobs = [
        Job(robot, (c,), proto, settings) for c in cells if margin_key(c.A_lat, c.xi) not in done
    ]
    failed = []
    wall0 = time.perf_counter()
    initial = len(cells) - len(jobs)
    with progress_bar(len(cells), "cells", run.quiet, "cell", initial=initial) as bar:
        for outcome in (run.engine or LocalEngine()).outcomes(run_margin_job, jobs):
            if outcome.ok:
                journal.append(outcome.result)
                done[margin_key(outcome.result["A_rad"], outcome.result["xi"])] = outcome.result
            else:
                cell = outcome.job.cells[0]
                failed.append({"A_rad": cell.A_lat, "xi": cell.xi, "error": outcome.error})
            bar.update()
    records = [done[k] for k in (margin_key(c.A_lat, c.xi) for c in cells) if k in done]
    csv = out / f"{stem}.csv"
    write_atomic(csv, map_csv(model.leg_cm, records, spec.severe))
    png = out / f"{stem}_leg{model.leg_cm:g}cm.png"
    grid_axes = (grid.amplitudes, grid.xis)
    save_margin_heatmap(records, model.leg_cm, spec, grid_axes, png, "simulated (PyBullet)")
    return {
        "out": str(out),
        "csv": str(csv),
        "png": str(png),
        "axis": axis,
        "unit": spec.unit,
        "meaning": spec.meaning,
        "leg_cm": model.leg_cm,
        "cells": len(cells),
        "ran": len(jobs) - len(failed),
        "resumed": len(cells) - len(jobs),
        "failed": failed,
        "margins": [{k: r[k] for k in ("A_rad", "xi", "margin", "censored")} for r in records],
        "protocol": proto.constants(),
        "config": asdict(config),
        "run_wall_s": time.perf_counter() - wall0,
    }
