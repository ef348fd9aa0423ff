"""The optimiser's torque checks: trial torques of the rollout's rest states, the torque limit."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from landscape.rollout import rollout
from landscape.statics import rest_torques
from optimize.confirm import trial_torques
from optimize.search import Searcher
from reduced.gait import Gait
from reduced.model.loading import load_robot
from reduced.protocol import perturbation, trial_seed


def test_trial_torques_use_the_trials_own_shapes() -> None:
    """The trial's shapes are the gait's at ωt + φ0: with that offset every sampled rest
    state touches the floor on at least three points (a face), as a rest state must."""
    model = load_robot(None, 0.0)
    gait = Gait(0.0736, 0.0736, 0.0)
    seed = trial_seed(0, 0.0, 0.0736, 0.0, 4)
    pert = perturbation(seed)
    assert abs(pert.phase_offset) > 0.01
    run = rollout(model, gait, perturbation=pert)
    Q = gait.angles_at_phase(run.phase + pert.phase_offset, model.roles)
    pts = model.body_points_batch(Q) - model.com_batch(Q)[:, None]
    along = np.einsum("spi,si->sp", pts, run.up)
    touching = (along <= along.min(axis=1, keepdims=True) + 1e-7).sum(axis=1)
    assert touching.min() >= 3
    peak = trial_torques(model, gait, [seed], [run])
    np.testing.assert_allclose(peak, np.abs(rest_torques(model, Q, run.up)).max(axis=0))


def test_torque_limit_binds_for_small_waves(searcher_of: Callable[..., Searcher]) -> None:
    """Limbless, ξ = 0: a slightly bowed body on its back cantilevers both halves, so under
    1/5 of stall the smallest wave that rights is much larger than without the limit, and it
    holds the limit on every trial's rest states."""
    free = searcher_of(0.0).two_wave(0.0)
    limited = searcher_of(0.0, 0.2).two_wave(0.0)
    assert free.torque_peak_Nm.max() > limited.torque_limit_Nm.max()
    assert limited.meets_limits
    assert np.all(limited.torque_peak_Nm <= limited.torque_limit_Nm)
    assert limited.peak_rad > 2 * free.peak_rad
