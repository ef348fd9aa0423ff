"""The righting NLP: its constraints hold, and A*(ξ) agrees with the exact rollout."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from landscape.diagram import minimal_righting_amplitude, predict_diagram
from optimize.nlp import CONTINUITY, FOLD_ROLL, SolverFailure
from optimize.search import Optimum, Searcher
from reduced.gait import Gait
from reduced.protocol import SUCCESS_P_SR, TRIALS, Grid

AGREEMENT = math.pi / 48  # [rad] NLP A* vs the brute-force rollout search
BISECTION_AMPLITUDES = math.pi / 96 * np.arange(1, 33)  # [rad] fine grid of the reference
ATOL_GRAD = 1e-6  # [m/rad] stationarity at the NLP's samples
RTOL_FOLD = 1e-6  # det H at the fold, relative to the largest det along the branch
ATOL_PEAK = 1e-6  # [rad]
ATOL_ROLLS = 1e-12  # rolls per cycle are counts / 3: equal or off by ≥ 1/3
COARSE_GRID = [(0.0, 0.5), (0.11, 0.2), (0.11, 0.4)]  # (leg [m], ξ) of the slow agreement runs


@pytest.mark.parametrize(
    ("leg_m", "xi"),
    [
        pytest.param(0.0, 0.0, id="limbless"),
        pytest.param(0.11, 0.0, id="legged"),
        *(pytest.param(leg, xi, marks=pytest.mark.slow) for leg, xi in COARSE_GRID),
    ],
)
def test_a_star_agrees_with_rollout_search(
    two_wave_of: Callable[[float, float], Optimum],
    searcher_of: Callable[..., Searcher],
    leg_m: float,
    xi: float,
) -> None:
    """A*(ξ) from the NLP, confirmed by rollout, is within π/48 of the brute-force search (at
    more points of the (leg, ξ) grid in the slow run)."""
    opt = two_wave_of(leg_m, xi)
    model = searcher_of(leg_m).model
    reference = minimal_righting_amplitude(model, xi, amplitudes=BISECTION_AMPLITUDES)
    assert opt.rights_in_rollout
    assert reference is not None
    assert abs(opt.peak_rad - reference) <= AGREEMENT


def test_nlp_solution_satisfies_its_constraints(
    legged_optimum: Optimum, searcher_of: Callable[..., Searcher]
) -> None:
    """At the optimum the branch is stationary, continuous, folds, and has left the capture band."""
    calc = searcher_of(0.11).calc
    sol = legged_optimum.nlp
    Z = sol.branches[0]
    phases = np.linspace(sol.start_phases[0], sol.fold_phases[0], len(Z))
    gait = Gait.two_wave(float(sol.theta[0]), 0.0)
    Q = gait.angles_at_phase(phases, calc.robot.model.roles)
    grads, dets = [], []
    for q, z in zip(Q, Z, strict=True):
        g, det, _ = calc.conditions(q, z)
        grads.append(np.abs(np.array(g)).max())
        dets.append(float(det))
    assert max(grads) < ATOL_GRAD
    assert abs(dets[-1]) <= RTOL_FOLD * max(dets)
    assert min(dets[:-1]) >= -RTOL_FOLD * max(dets)
    assert np.abs(np.diff(Z, axis=0)).max() <= CONTINUITY + 1e-9
    assert abs(Z[-1, 0] - math.pi) >= FOLD_ROLL - 1e-9
    assert abs(Z[0, 0] - math.pi) <= FOLD_ROLL + 1e-9
    assert sol.peak == pytest.approx(float(sol.theta[0]), abs=ATOL_PEAK)


def test_optimum_is_minimal_in_the_rollout(
    legged_optimum: Optimum, searcher_of: Callable[..., Searcher]
) -> None:
    """The predicted diagram's cells (protocol trials) right at A* and not π/48 below it."""
    model = searcher_of(0.11).model
    a = legged_optimum.peak_rad
    diagram = predict_diagram([(11.0, model)], Grid((a - AGREEMENT, a), (0.0,)))
    assert diagram.p_sr[0, 1, 0] >= SUCCESS_P_SR > diagram.p_sr[0, 0, 0]


def test_rights_in_rollout_is_the_diagram_cell(
    legged_optimum: Optimum, searcher_of: Callable[..., Searcher]
) -> None:
    """The optimum's trials are the diagram cell (11 cm, A*, ξ = 0): same seeds, same rolls."""
    model = searcher_of(0.11).model
    diagram = predict_diagram([(11.0, model)], Grid((legged_optimum.peak_rad,), (0.0,)))
    verdict = legged_optimum.verdict
    assert len(verdict.runs) == TRIALS
    assert verdict.seeds == [int(x) for x in diagram.seeds[0, 0, 0]]
    assert verdict.rolls_per_cycle == pytest.approx(list(diagram.rolls[0, 0, 0]), abs=ATOL_ROLLS)
    assert verdict.p_sr == pytest.approx(float(diagram.p_sr[0, 0, 0]), abs=ATOL_ROLLS)
    assert legged_optimum.rights_in_rollout == (verdict.p_sr >= SUCCESS_P_SR)


def test_longer_legs_never_lower_a_star(two_wave_of: Callable[[float, float], Optimum]) -> None:
    """A*(ξ = 0) does not decrease with the leg length (0, 5.5 and 11 cm)."""
    stars = [two_wave_of(leg, 0.0).peak_rad for leg in (0.0, 0.055, 0.11)]
    assert stars == sorted(stars)


def test_infeasible_torque_limit_raises_solver_failure(
    searcher_of: Callable[..., Searcher],
) -> None:
    """A torque limit no gait can meet ends in our SolverFailure with IPOPT's status."""
    with pytest.raises(SolverFailure) as info:
        searcher_of(0.11, 0.01).two_wave(0.0)
    assert info.value.status
    assert info.value.status in str(info.value)
