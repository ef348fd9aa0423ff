"""The predicted behaviour diagram: cells, P_sr, A*(ξ), the tidy CSV, legs and A*."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from landscape.diagram import design_chart, minimal_righting_amplitude, predict_diagram
from reduced.diagram.table import CSV_HEADER, Diagram
from reduced.errors import InvalidValue
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_AMPLITUDES, Grid, Protocol, p_sr, perturbation, trial_seed

AMPLITUDES = GRID_AMPLITUDES[::3]  # π/24, π/6, 7π/24, 5π/12 [rad]
XIS = np.array([0.0, 0.5, 1.0])


@pytest.fixture(scope="module")
def diagram(limbless, legged) -> Diagram:
    """A small two-leg diagram with two trials per cell (a coarser step: plumbing only)."""
    robots = [(0.0, limbless), (11.0, legged)]
    return predict_diagram(
        robots, Grid(tuple(AMPLITUDES), tuple(XIS)), Protocol(trials=2, seed=4), steps_per_cycle=96
    )


def test_cells_follow_the_protocol(diagram: Diagram) -> None:
    """Seeds come from trial_seed of each cell, P_sr is p_sr of the trials' rolls."""
    assert diagram.p_sr.shape == (2, len(AMPLITUDES), len(XIS))
    for (i, j, k), value in np.ndenumerate(diagram.p_sr):
        leg, a, xi = diagram.legs_cm[i], diagram.amplitudes[j], diagram.xis[k]
        seeds = [trial_seed(4, leg, a, xi, r) for r in range(2)]
        assert diagram.seeds[i, j, k].tolist() == seeds
        assert value == pytest.approx(p_sr(diagram.rolls[i, j, k]))


def test_limbless_rolling_column_rights_and_legs_need_more(diagram: Diagram) -> None:
    """ξ = 0 rights the limbless body at the smallest amplitude; 11 cm legs need more."""
    a_star = diagram.minimal_amplitudes()
    assert a_star[0, 0] == pytest.approx(AMPLITUDES[0])
    assert a_star[1, 0] > a_star[0, 0]


def test_a_star_is_the_lowest_righting_amplitude() -> None:
    """A*(ξ) is the smallest A with P_sr ≥ 0.5, None where no amplitude rights."""
    p = np.array([[[0.0, 0.0], [0.4, 0.0], [0.6, 0.0], [1.0, 0.2]]])
    amps = np.array([0.1, 0.2, 0.3, 0.4])
    zeros = np.zeros((*p.shape, 1))
    d = Diagram(np.array([3.0]), amps, np.array([0.0, 0.7]), p, zeros.astype(int), zeros)
    assert d.a_star() == {"3": {"0": 0.3, "0.7": None}}
    assert d.cells()[2] == {"leg_cm": 3.0, "A": 0.2, "xi": 0.0, "P_sr": 0.4}


def test_csv_is_tidy(diagram: Diagram, tmp_path) -> None:
    """One row per trial with the contract's header; P_sr repeated on each row of a cell."""
    path = tmp_path / "diagram.csv"
    diagram.write_csv(path)
    with path.open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_HEADER
    assert len(rows) - 1 == diagram.rolls.size
    first = dict(zip(CSV_HEADER, rows[1], strict=True))
    assert float(first["A_rad"]) == diagram.amplitudes[0]
    assert int(first["seed"]) == diagram.seeds[0, 0, 0, 0]
    assert float(first["P_sr"]) == diagram.p_sr[0, 0, 0]


def test_minimal_amplitude_does_not_decrease_with_leg_length() -> None:
    """A*(ξ = 0) is non-decreasing over leg lengths 0, 5, 11 cm (None = no righting)."""
    values = []
    for leg in (0.0, 5.0, 11.0):
        model = RobotModel.from_morphology(Morphology.reference(leg))
        a = minimal_righting_amplitude(
            model, 0.0, GRID_AMPLITUDES[:8], Protocol(trials=1), leg_cm=leg
        )
        values.append(math.inf if a is None else a)
    assert values == sorted(values)
    assert values[0] < values[-1]


def test_trials_use_the_protocol_perturbations(limbless) -> None:
    """Trial k of a cell is run from perturbation(trial_seed(seed, leg, A, ξ, k))."""
    from landscape.rollout import rollouts
    from reduced.gait import Gait

    a, xi = float(AMPLITUDES[3]), 0.5
    grid, protocol = Grid((a,), (xi,)), Protocol(trials=2, seed=9)
    d = predict_diagram([(0.0, limbless)], grid, protocol, steps_per_cycle=96)
    perts = [[perturbation(trial_seed(9, 0.0, a, xi, k)) for k in range(2)]]
    runs = rollouts(limbless, [Gait.two_wave(a, xi)], perts, steps_per_cycle=96)[0]
    assert d.rolls[0, 0, 0].tolist() == [r.count.rolls_per_cycle for r in runs]


def test_design_chart_reads_the_diagram(limbless, legged) -> None:
    """The design chart's best A* is the lowest A*(ξ) of each leg, at its ξ; the one-shot A*
    is an amplitude of the grid or none."""
    models = {0.0: limbless, 11.0: legged}
    grid = Grid(tuple(AMPLITUDES[:4]), (0.0, 0.5))
    chart, d = design_chart(models.__getitem__, [0.0, 11.0], grid, Protocol(trials=1))
    a_star = d.minimal_amplitudes()
    np.testing.assert_array_equal(chart.best, np.nanmin(a_star, axis=1))
    for i, xi in enumerate(chart.best_xi):
        if not math.isnan(xi):
            assert a_star[i, list(d.xis).index(xi)] == chart.best[i]
    assert all(math.isnan(a) or a in AMPLITUDES for a in chart.one_shot)
    assert chart.records()[0]["leg_cm"] == 0.0


@pytest.mark.parametrize(
    ("build", "name"),
    [
        (lambda: Grid((-0.1,), (0.0,)), "amplitudes"),
        (lambda: Grid((0.3,), ()), "xis"),
        (lambda: Protocol(trials=0), "trials"),
        (lambda: Protocol(cycles=0.0), "cycles"),
    ],
)
def test_bad_grids_are_refused(build, name: str) -> None:
    """Negative amplitudes, empty grids, zero trials or cycles raise InvalidValue."""
    with pytest.raises(InvalidValue, match=name):
        build()


def test_amplitudes_beyond_the_joint_limits_are_refused(limbless) -> None:
    """An amplitude past the robot's ±120° joint range is bad input, not a number to compute
    with; a value above 2π suggests the degree notation."""
    with pytest.raises(InvalidValue, match=r"±2\.094 rad.*did you mean 15deg"):
        predict_diagram([(0.0, limbless)], Grid((15.0,), (0.0,)))
    with pytest.raises(InvalidValue, match=r"±2\.094 rad"):
        predict_diagram([(0.0, limbless)], Grid((3.0,), (0.0,)))
