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
limit, and the roll and the phase jitter change the trial's start and gait (:class:`AxisJob`).

The axes, the search and the jitter are physics-free and shared with the quasi-static side
(:mod:`reduced.experiment.robustness`); this module evaluates a value in PyBullet
(:func:`evaluate_value`) and searches a cell's margin (:func:`cell_margin`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace

from reduced.experiment.robustness import (
    SLOPES,
    Axis,
    Evaluation,
    JitteredGait,
    Margin,
    floor_tilt,
    jitter_offsets,
    search_margin,
)
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Perturbation, Protocol, p_sr
from reduced.run.engine import Engine, LocalEngine
from validation.sim import SimConfig
from validation.store import cell_p_sr
from validation.sweep import TrialJob, cell_jobs, run_job


@dataclass(frozen=True)
class AxisJob(TrialJob):
    """A protocol trial with an extra initial roll and a phase jitter (the floor tilt, friction
    and torque fraction travel in ``config``).

    Attributes:
        roll_extra: Roll added to the trial's seeded roll offset [rad].
        phase_jitter: Jitter amplitude J of :func:`jitter_offsets` [rad].
    """

    roll_extra: float = 0.0  # [rad]
    phase_jitter: float = 0.0  # [rad]

    def gait(self) -> JitteredGait:
        """The cell's gait with the trial's per-joint phase offsets."""
        base = super().gait()
        offsets = jitter_offsets(self.seed, len(self.roles), self.phase_jitter)
        return JitteredGait(
            **{f.name: getattr(base, f.name) for f in fields(base)}, offsets=offsets
        )

    def perturbation(self) -> Perturbation:
        """The trial's seeded perturbation, its roll offset increased by ``roll_extra``."""
        pert = super().perturbation()
        return replace(pert, roll_offset=pert.roll_offset + self.roll_extra)


def axis_jobs(
    model: RobotModel, cell: Cell, proto: Protocol, config: SimConfig, axis: Axis, value: float
) -> list[AxisJob]:
    """The protocol's trials of ``cell`` with the axis at ``value`` [axis unit]."""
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
    base = cell_jobs(model, cell, proto, config)
    return [AxisJob(**{f.name: getattr(j, f.name) for f in fields(j)}, **extra) for j in base]


def evaluate_value(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    value: float,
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
        result = evaluate_value(model, cell, proto, config, axis, value, engine)
        if on_value is not None:
            on_value(result)
        return result

    return search_margin(axis, evaluate, values)
