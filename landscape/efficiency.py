r"""Predicted efficiency of a trial: servo work, peak torque and time to right, quasi-statically.

The quasi-static counterpart of the PyBullet trial's measures (:mod:`validation.effort`), over
the same span (a straight start's ramp, then the gait), by the same definitions:

- ``time_to_right_s``: the rollout's time t at the first sample at which a righting is counted
  (:func:`reduced.protocol.first_righting_sample`; the phase ωt there over ω); NaN when none.
- ``work_J``: the servos' work :math:`\sum_k \sum_j |\bar\tau_{kj}\,\Delta q_{kj}|` over the
  rollout's consecutive samples, Δq the joint step and τ̄ the mean of the joint torques that
  hold the two samples' rest states (:func:`landscape.statics.rest_torques`: gravity and the
  floor's elastic-plate shares). Quasi-statically ∫τ·dq is the potential-energy rise of the
  shape changes; the energy a tipping releases is not returned to the servos.
- ``work_to_right_J``: the same up to the first righting (NaN when none).
- ``peak_torque_Nm``: the largest |τ_j| over the samples' rest states.
- ``work_per_righting_J``: ``work_J`` / |net rightings| (NaN when none).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from landscape.rollout import Rollout
from landscape.statics import rest_torques
from reduced.diagram.table import TRIAL_MEASURES
from reduced.gait import GaitLike
from reduced.model.robot import RobotModel
from reduced.protocol import Perturbation, first_righting_sample


def holding_torques(
    model: RobotModel, gait: GaitLike, run: Rollout, perturbation: Perturbation
) -> tuple[np.ndarray, np.ndarray]:
    """A rollout's shapes, joint angles (T, n) [rad] (:meth:`Rollout.shapes`), and the joint
    torques (T, n) [N·m] that hold its rest state at each sample
    (:func:`landscape.statics.rest_torques`)."""
    Q = run.shapes(gait, model.roles, perturbation.phase_offset)
    return Q, rest_torques(model, Q, run.up)


def trial_measures(
    model: RobotModel, gait: GaitLike, run: Rollout, perturbation: Perturbation
) -> dict[str, float]:
    """The :data:`reduced.diagram.table.TRIAL_MEASURES` of one rollout (module docstring)."""
    Q, tau = holding_torques(model, gait, run, perturbation)
    steps = np.abs(0.5 * (tau[1:] + tau[:-1]) * np.diff(Q, axis=0)).sum(axis=1)  # [J]
    work = float(steps.sum())
    first = first_righting_sample(run.gamma)
    rightings = abs(run.count.rightings)
    values = {
        "time_to_right_s": math.nan if first is None else float(run.t[first]),
        "work_J": work,
        "work_to_right_J": math.nan if first is None else float(steps[:first].sum()),
        "peak_torque_Nm": float(np.abs(tau).max()),
        "work_per_righting_J": work / rightings if rightings else math.nan,
    }
    return {name: values[name] for name in TRIAL_MEASURES}


def cell_measures(
    model: RobotModel,
    gaits: Sequence[GaitLike],
    perturbations: Sequence[Sequence[Perturbation]],
    runs: Sequence[Sequence[Rollout]],
) -> np.ndarray:
    """Measures (C, R, M) of every cell's trials, M = len(TRIAL_MEASURES) in that order."""
    return np.array(
        [
            [
                list(trial_measures(model, gait, run, p).values())
                for run, p in zip(rs, ps, strict=True)
            ]
            for gait, ps, rs in zip(gaits, perturbations, runs, strict=True)
        ],
        dtype=float,
    ).reshape(len(gaits), -1, len(TRIAL_MEASURES))
