r"""Robustness margins of a cell: how far one perturbation may go before the cell stops righting.

The **margin** of a cell along an axis is the most severe value of that perturbation at which
the cell's P_sr (the protocol's trials, :func:`reduced.protocol.p_sr`) is still
≥ :data:`~reduced.protocol.SUCCESS_P_SR`, every milder value evaluated righting too. Here a
trial that the health check invalidates counts as *not righting* (0 rolls) instead of being
left out as in the diagram: the perturbations' own failure modes are such states — a body
tumbling down a slope faster than 3 m/s is ``runaway``, servos too weak to follow the gait are
``tracking`` — and leaving them out would rest the margin on the few trials that survived.
The diagram's P_sr over the valid trials is reported beside it (``p_sr_valid``). The axes
(:data:`reduced.experiment.robustness.AXES`) are all expressed here: the slopes tilt gravity rather
than the plane (:func:`validation.sim.gravity`), the friction is the floor's nominal μ (each trial
still scales it by the protocol's 1 ± 10 %), the torque fraction scales the servos' force
limit, and the roll and the phase jitter change the trial's start and gait (the trial jobs'
``roll_extra`` and ``phase_jitter``, :class:`validation.trial_jobs.TrialConfig`).

The axes, the search and the jitter are physics-free and shared with the quasi-static side
(:mod:`reduced.experiment.robustness`); this module evaluates a value in PyBullet
(:func:`evaluate_value`) and searches a cell's margin (:func:`cell_margin`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace

from reduced.experiment.robustness import (
    SLOPES,
    Axis,
    Evaluation,
    Margin,
    floor_tilt,
    search_margin,
)
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Protocol, p_sr
from reduced.run.engine import Engine, LocalEngine
from validation.sim import SimConfig
from validation.store import cell_p_sr
from validation.trial_jobs import TrialJob, cell_jobs, run_job


def axis_jobs(
    model: RobotModel, cell: Cell, proto: Protocol, config: SimConfig, axis: Axis, value: float
) -> list[TrialJob]:
    """The protocol's trials of ``cell`` with the axis at ``value`` [axis unit]: the floor
    tilt, friction and torque fraction in the simulation settings, the extra initial roll and
    the phase jitter in each trial's config."""
    value = axis.check(value)
    extra: dict[str, float] = {}
    if axis.name in SLOPES:
        roll, pitch = floor_tilt(axis.name, value)
        config = replace(config, floor_roll=roll, floor_pitch=pitch)
    elif axis.name == "friction":
        config = replace(config, friction=value)
    elif axis.name == "torque":
        config = replace(config, torque_fraction=value)
    elif axis.name == "roll":
        extra["roll_extra"] = math.radians(value)
    else:
        extra["phase_jitter"] = value
    jobs = cell_jobs(model, cell, proto, config)
    return [replace(j, config=replace(j.config, **extra)) for j in jobs]


def evaluate_value(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    value: float,
    *,
    engine: Engine | None = None,
) -> Evaluation:
    """Run the cell's trials with the axis at ``value`` [axis unit]; their P_sr."""
    jobs = axis_jobs(model, cell, proto, config, axis, value)
    rows = sorted((engine or LocalEngine(1)).map_unordered(run_job, jobs), key=lambda r: r.trial)
    return Evaluation(
        value=float(value),
        p_sr=p_sr([r.rolls_per_cycle if r.valid else 0.0 for r in rows]),
        p_sr_valid=cell_p_sr(rows),
        trials=len(rows),
        valid_trials=sum(r.valid for r in rows),
        rolls_per_cycle=[r.rolls_per_cycle if r.valid else math.nan for r in rows],
    )


def cell_margin(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    *,
    values: Sequence[float] | None = None,
    engine: Engine | None = None,
    on_value: Callable[[Evaluation], None] | None = None,
) -> Margin:
    """The margin of ``cell`` along ``axis`` in PyBullet (:func:`search_margin`).

    Args:
        model: The robot (labelled ``cell.leg_cm``).
        cell: The cell; its gait must be within the robot's limits.
        proto: Trials, cycles, seed, perturbation size, period and conventions.
        config: Simulation settings the axis modifies.
        axis: The axis.
        values: Exactly these values [axis unit] instead of the bisection.
        engine: Executor of each value's trials (default: serial).
        on_value: Called with each evaluation as it is done (progress).
    """

    def evaluate(value: float) -> Evaluation:
        result = evaluate_value(model, cell, proto, config, axis, value, engine=engine)
        if on_value is not None:
            on_value(result)
        return result

    return search_margin(axis, evaluate, values)
