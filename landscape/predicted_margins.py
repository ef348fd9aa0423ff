r"""Quasi-static robustness margins: the margin search of :mod:`reduced.experiment.robustness` on
rollouts.

A value of an axis is evaluated on the protocol's trials of the cell
(:meth:`reduced.protocol.Protocol.perturbations`, :meth:`~reduced.protocol.Protocol.gait`)
through :func:`landscape.rollout.rollouts`, every value the searches of a round need in one
batch (:func:`reduced.experiment.robustness.search_margins`). P_sr is :func:`reduced.protocol.p_sr`
of the trials' rolls per cycle. The axes the rollout expresses (:data:`AXES`):

- ``roll`` [deg]: each trial's seeded roll offset increased by the value, as in PyBullet;
- ``phase`` [rad]: the cell's gait as a :class:`reduced.experiment.robustness.JitteredGait`
  with trial k's offsets :func:`reduced.experiment.robustness.jitter_offsets` of its seed, as
  in PyBullet;
- ``torque`` [fraction f of stall]: the rollout itself does not depend on the servos'
  strength, so a trial counts its rolls only while the joint torques of its rest states
  (:func:`landscape.statics.rest_torques`, the model of ``peak_torque_Nm`` in
  :mod:`landscape.efficiency`) stay within f × the stall torque, joint by joint
  (``model.effort_limit``, compared as :mod:`optimize.confirm` does); a trial over the limit
  counts 0 rolls and is reported as not valid (``p_sr_valid`` is over the trials within it);
- ``slope`` and ``slope-across`` [deg]: the rollout on the tilted floor
  (:mod:`landscape.descent`, tilted as PyBullet's by :mod:`reduced.model.floor`); the model has no
  sliding, so a trial counts its rolls only inside the friction cone, tan θ ≤ μ (μ the floor's
  nominal :data:`reduced.model.floor.FLOOR_FRICTION` × the trial's seeded friction scale, as on the
  dynamic side), and only if it does not roll away down the slope; otherwise 0 rolls and not
  valid.

Every other trial is valid, and the mildest value is the plain rollout, trial for trial.

The rollout cannot express ``friction`` (:data:`UNSUPPORTED`): a body at rest on a level floor
never slides, whatever μ, and on a slope μ enters only through the cone above.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from landscape.efficiency import holding_torques
from landscape.rollout import STEPS_PER_CYCLE, Rollout, rollouts
from reduced.errors import InvalidValue
from reduced.experiment.robustness import (
    SLOPES,
    Axis,
    Evaluation,
    JitteredGait,
    Margin,
    axis_named,
    floor_tilt,
    jitter_offsets,
    search_margins,
)
from reduced.model.floor import FLOOR_FRICTION, slides
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Grid, Protocol, p_sr
from reduced.run.folder import writing

AXES = ("slope", "slope-across", "roll", "phase", "torque")  # the axes the rollout expresses
UNSUPPORTED = {
    "friction": "a body at rest on the rollout's level floor never slides, whatever μ (on a "
    "slope μ enters through the friction cone: see --axis slope)",
}
NOTES = {
    "torque": "(rollout: a trial over the torque limit counts as not righting; P_sr(valid) "
    "is within it)",
    "slope": "(rollout: a trial outside the friction cone (tan θ > μ) or rolling away counts "
    "as not righting; P_sr(valid) is over the others)",
}
NOTE_ALL_VALID = "(quasi-static rollout: every trial is valid, P_sr(valid) = P_sr)"


def note(axis: str) -> str:
    """The line printed under a margin's table of ``axis``: which trials count."""
    return NOTES.get("slope" if axis in SLOPES else axis, NOTE_ALL_VALID)


def quasi_static_axis(name: str) -> Axis:
    """The axis ``name`` if the rollout expresses it, else :class:`InvalidValue` saying why."""
    axis = axis_named(name)
    if name in UNSUPPORTED:
        raise InvalidValue(
            "--axis",
            name,
            f"not on the quasi-static side: {UNSUPPORTED[name]} (validate "
            "robustness has it; here: " + ", ".join(AXES) + ")",
        )
    return axis


def _evaluation(value: float, rolls: Sequence[float], within: Sequence[bool]) -> Evaluation:
    """P_sr of trials with ``rolls`` per cycle, a trial outside ``within`` counting 0."""
    kept = [r for r, ok in zip(rolls, within, strict=True) if ok]
    return Evaluation(
        value=float(value),
        p_sr=p_sr([r if ok else 0.0 for r, ok in zip(rolls, within, strict=True)]),
        p_sr_valid=p_sr(kept),
        trials=len(rolls),
        valid_trials=len(kept),
        rolls_per_cycle=[float(r) if ok else math.nan for r, ok in zip(rolls, within, strict=True)],
    )


def peak_torques(
    model: RobotModel, gait: object, runs: Sequence[Rollout], protocol: Protocol, cell: Cell
) -> np.ndarray:
    """Per trial, the largest |τ_j| [N·m] of each joint over its rest states (R, n)
    (:func:`landscape.efficiency.holding_torques`)."""
    return np.array(
        [
            np.abs(holding_torques(model, gait, run, p)[1]).max(axis=0)
            for run, p in zip(runs, protocol.perturbations(cell), strict=True)
        ]
    )


class Evaluator:
    """Evaluates (cell, value) pairs of one axis in batches of rollouts.

    Attributes:
        model: The robot.
        protocol: The protocol.
        axis: The axis (one of :data:`AXES`).
        steps_per_cycle: Shapes per cycle of the rollout.
    """

    def __init__(
        self,
        model: RobotModel,
        protocol: Protocol,
        axis: Axis,
        steps_per_cycle: int = STEPS_PER_CYCLE,
    ) -> None:
        quasi_static_axis(axis.name)
        self.model, self.protocol, self.axis = model, protocol, axis
        self.steps_per_cycle = steps_per_cycle
        self._plain: dict[Cell, tuple[list[float], np.ndarray]] = {}  # torque: rolls, peaks

    def _run(self, gaits: list, perturbations: list, tilts=None) -> list[list[Rollout]]:
        p, M = self.protocol, self.steps_per_cycle
        return rollouts(
            self.model,
            gaits,
            perturbations,
            p.cycles,
            steps_per_cycle=M,
            start=p.start,
            start_phase=p.start_phase,
            tilts=tilts,
        )

    def __call__(self, pairs: Sequence[tuple[Cell, float]]) -> list[Evaluation]:
        """The evaluation of each (cell, value [axis unit]) pair, in one batch of rollouts."""
        values = [self.axis.check(float(v)) for _, v in pairs]
        cells = [c for c, _ in pairs]
        if self.axis.name == "torque":
            return self._torque(cells, values)
        if self.axis.name in SLOPES:
            return self._slope(cells, values)
        p, n = self.protocol, self.model.n_joints
        if self.axis.name == "roll":
            gaits = [p.gait(c) for c in cells]
            perts = [
                [
                    replace(q, roll_offset=q.roll_offset + math.radians(v))
                    for q in p.perturbations(c)
                ]
                for c, v in zip(cells, values, strict=True)
            ]
            runs = self._run(gaits, perts)
        else:  # phase: one gait per trial
            gaits, perts = [], []
            for c, v in zip(cells, values, strict=True):
                base = p.gait(c)
                plain = {f.name: getattr(base, f.name) for f in fields(base)}
                for seed, q in zip(p.seeds(c), p.perturbations(c), strict=True):
                    gaits.append(JitteredGait(**plain, offsets=jitter_offsets(seed, n, v)))
                    perts.append([q])
            flat = self._run(gaits, perts)
            R = p.trials
            runs = [[r[0] for r in flat[i * R : (i + 1) * R]] for i in range(len(cells))]
        return [
            _evaluation(v, [r.count.rolls_per_cycle for r in rs], [True] * len(rs))
            for v, rs in zip(values, runs, strict=True)
        ]

    def _slope(self, cells: list[Cell], values: list[float]) -> list[Evaluation]:
        p = self.protocol
        tilts = [floor_tilt(self.axis.name, v) for v in values]
        perts = [p.perturbations(c) for c in cells]
        runs = self._run([p.gait(c) for c in cells], perts, tilts)
        out = []
        for v, tilt, rs, qs in zip(values, tilts, runs, perts, strict=True):
            within = [
                not r.runaway and not slides(*tilt, FLOOR_FRICTION * q.friction_scale)
                for r, q in zip(rs, qs, strict=True)
            ]
            out.append(_evaluation(v, [r.count.rolls_per_cycle for r in rs], within))
        return out

    def _torque(self, cells: list[Cell], values: list[float]) -> list[Evaluation]:
        new = list(dict.fromkeys(c for c in cells if c not in self._plain))
        if new:
            gaits = [self.protocol.gait(c) for c in new]
            runs = self._run(gaits, [self.protocol.perturbations(c) for c in new])
            for c, g, rs in zip(new, gaits, runs, strict=True):
                rolls = [r.count.rolls_per_cycle for r in rs]
                self._plain[c] = rolls, peak_torques(self.model, g, rs, self.protocol, c)
        stall = np.asarray(self.model.effort_limit, dtype=float)
        out = []
        for c, f in zip(cells, values, strict=True):
            rolls, peaks = self._plain[c]
            out.append(_evaluation(f, rolls, list(np.all(peaks <= f * stall, axis=1))))
        return out


def cell_margins(
    model: RobotModel,
    cells: Sequence[Cell],
    protocol: Protocol,
    axis: Axis,
    values: Sequence[float] | None = None,
    steps_per_cycle: int = STEPS_PER_CYCLE,
) -> list[Margin]:
    """The quasi-static margin of each cell along ``axis`` (one of :data:`AXES`), the cells'
    searches in lockstep, each round one batch of rollouts.

    Args:
        model: The robot (labelled ``cell.leg_cm``).
        cells: The cells; their amplitudes within the robot's joint limits.
        protocol: Trials, cycles, seed, perturbation size and conventions.
        axis: The axis.
        values: Exactly these values [axis unit] instead of the bisection.
        steps_per_cycle: Shapes per cycle of the rollout.
    """
    evaluate = Evaluator(model, protocol, axis, steps_per_cycle)
    return search_margins(
        axis, lambda asked: evaluate([(cells[i], v) for i, v in asked]), len(cells), values
    )


def margin_map(
    model: RobotModel,
    grid: Grid,
    protocol: Protocol,
    axis: Axis,
    values: Sequence[float] | None = None,
    steps_per_cycle: int = STEPS_PER_CYCLE,
) -> tuple[list[dict[str, Any]], float]:
    """The map records (:mod:`reduced.experiment.robustness_report`) of every cell of ``grid``
    and the wall time [s] they took."""
    start = time.perf_counter()
    cells = grid.cells(model.leg_cm)
    margins = cell_margins(model, cells, protocol, axis, values, steps_per_cycle)
    records = [
        {"A_rad": c.A_lat, "xi": c.xi, **m.to_dict()} for c, m in zip(cells, margins, strict=True)
    ]
    return records, time.perf_counter() - start


SIDE = "predicted (quasi-static)"  # the maps' side, as their heatmaps name it


def margin_maps(
    robots: Sequence[tuple[float, RobotModel]],
    out: Path,
    grid: Grid,
    protocol: Protocol,
    axis: Axis,
    *,
    quiet: bool = True,
    **options: Any,
) -> list[dict[str, Any]]:
    """Every robot's margin map along ``axis``, written into ``out``: one
    ``robustness_<axis>.csv`` of all legs' rows and one ``robustness_<axis>_leg<L>cm.png`` per
    leg (label [cm], robot); a summary per leg (the files, its cells' margins, the wall time).
    ``options`` are :func:`margin_map`'s (``values``, ``steps_per_cycle``)."""
    from reduced.cli.progress import progress_bar
    from reduced.experiment.robustness_report import CSV_COLUMNS, csv_line, save_margin_heatmap

    maps, rows = [], [",".join(CSV_COLUMNS)]
    csv = out / f"robustness_{axis.name}.csv"
    with writing(out), progress_bar(len(robots), "legs", quiet, "leg") as bar:
        for leg, model in robots:
            records, wall = margin_map(model, grid, protocol, axis, **options)
            rows += [csv_line(leg, r, axis.severe) for r in records]
            png = out / f"robustness_{axis.name}_leg{leg:g}cm.png"
            save_margin_heatmap(records, leg, axis, (grid.amplitudes, grid.xis), png, SIDE)
            maps.append(
                {
                    "out": str(out),
                    "csv": str(csv),
                    "png": str(png),
                    "axis": axis.name,
                    "unit": axis.unit,
                    "meaning": axis.meaning,
                    "leg_cm": leg,
                    "cells": len(records),
                    "ran": len(records),
                    "resumed": 0,
                    "failed": [],
                    "margins": [
                        {"leg_cm": leg, **{k: r[k] for k in ("A_rad", "xi", "margin", "censored")}}
                        for r in records
                    ],
                    "protocol": protocol.constants(),
                    "steps_per_cycle": options.get("steps_per_cycle", STEPS_PER_CYCLE),
                    "run_wall_s": wall,
                }
            )
            bar.update()
        csv.write_text("\n".join(rows) + "\n")
    return maps
