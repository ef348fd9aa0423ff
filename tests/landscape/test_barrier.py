"""Mountain-pass barriers: grid agreement, roll-only bound, legs and the gait cycle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.barrier import GaitBarriers, analyse, gait_barriers, straight
from landscape.energy import Shapes
from landscape.maps import roll_barrier
from landscape.sphere import grid_pass
from reduced.errors import InvalidValue
from reduced.gait import Gait, rolling
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel

GRID_POINTS = 40_000
ATOL_EXACT = 1e-12  # [J] the grid can never beat the exact minimax
ROLL_SAMPLING_TOL = 1e-9  # [J] the roll-only barrier samples γ, so it may miss its top by this


def _model(leg_cm: float) -> RobotModel:
    return RobotModel.from_morphology(Morphology.reference(leg_cm))


CASES = [
    (leg, a, ph)
    for leg in (0.0, 11.0)
    for a, ph in ((0.0, 0.0), (math.pi / 4, 0.8), (math.pi / 6, 3.3), (math.pi / 4, 2.0))
]


@pytest.mark.parametrize("leg_cm, amplitude, phase", CASES)
def test_exact_barrier_agrees_with_the_dense_sphere_grid(
    leg_cm: float, amplitude: float, phase: float
) -> None:
    """The merge level of a 40 000-point sphere grid is above the exact saddle by no more than
    the energy step across the grid edges at its saddle point."""
    model = _model(leg_cm)
    a = analyse(Shapes.from_angles(model, rolling(amplitude).angles_at_phase(phase, model.roles)))
    b = a.barrier
    assert b.start is not None and b.target is not None
    grid = grid_pass(a.graph.vertices, a.mass, b.start.up, b.target.up, GRID_POINTS)
    assert grid.level_J >= b.saddle_J - ATOL_EXACT
    assert grid.level_J - b.saddle_J <= grid.resolution_J


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
@pytest.mark.parametrize("phase", np.linspace(0.0, 2 * math.pi, 12, endpoint=False).tolist())
def test_roll_only_barrier_is_never_below_the_mountain_pass(leg_cm: float, phase: float) -> None:
    """Rolling with pitch relaxed is one family of paths: its barrier is ≥ the mountain pass."""
    model = _model(leg_cm)
    a = analyse(Shapes.from_angles(model, rolling(math.pi / 4).angles_at_phase(phase, model.roles)))
    b = a.barrier
    if b.start is None or b.target is None:
        pytest.skip("no inverted or no upright rest state at this phase")
    one_d = roll_barrier(
        a.graph, a.frame, a.mass, (b.start.roll_rad, b.start.energy_J), b.target.roll_rad
    )
    assert one_d >= b.barrier_J - ROLL_SAMPLING_TOL


def test_straight_barrier_grows_with_leg_length() -> None:
    """Longer legs lift the CoM higher when the body tips over their tips: monotone in L."""
    legs = np.arange(0.0, 12.0, 1.0)
    barriers = [straight(_model(leg)).barrier.barrier_J for leg in legs]
    assert np.all(np.diff(barriers) > 0)


def test_legs_raise_the_straight_barrier_by_an_order_of_magnitude() -> None:
    """Limbless tips over its 35 mm box edge (≈ 7 mm lift); 11 cm legs need ≈ 110 mm."""
    limbless, legged = straight(_model(0.0)).barrier, straight(_model(11.0)).barrier
    assert limbless.lift_m == pytest.approx(0.035 * (math.sqrt(2) - 1) / 2, abs=1e-12)
    assert legged.lift_m > 10 * limbless.lift_m
    assert 0.10 < legged.lift_m < 0.12  # [m] leg length plus half the box, less the rest height


def test_gait_lowers_the_legged_barrier_more_with_larger_amplitude() -> None:
    """Along the one-shot gait the body's curl lowers the legged barrier below the straight
    one, the more so the larger the amplitude."""
    model = _model(11.0)
    lows = [
        gait_barriers(model, rolling(a), 32).min_barrier_J
        for a in (math.pi / 12, math.pi / 6, math.pi / 4)
    ]
    assert lows[0] < straight(model).barrier.barrier_J
    assert np.all(np.diff(lows) < 0)


def test_rolling_gait_barrier_is_symmetric_about_half_cycle() -> None:
    """At ωt and 2π − ωt the rolling gait's shapes are mirror images: same barrier."""
    result = gait_barriers(_model(11.0), rolling(math.pi / 4), 16)
    np.testing.assert_allclose(result.barrier_J[1:], result.barrier_J[1:][::-1], atol=1e-9)
    assert result.min_barrier_J == result.barrier_J[int(np.argmin(result.barrier_J))]
    assert result.phase[1] == pytest.approx(2 * math.pi / 16)


def test_straight_gait_reproduces_the_straight_barrier() -> None:
    """A zero-amplitude gait keeps the body straight: its barrier is the straight one."""
    model = _model(11.0)
    result = gait_barriers(model, Gait.two_wave(0.0), 4)
    np.testing.assert_allclose(result.barrier_J, straight(model).barrier.barrier_J, atol=1e-12)


@pytest.mark.parametrize("phases", [0, -3, 2.5, True])
def test_gait_barriers_rejects_bad_phase_counts(phases: object) -> None:
    """The phase count must be a positive integer."""
    with pytest.raises(InvalidValue):
        gait_barriers(_model(0.0), rolling(math.pi / 4), phases)  # type: ignore[arg-type]


def test_lowest_phase_of_a_rounding_tie_is_the_first() -> None:
    """Barriers equal up to rounding (mirror-symmetric phases) are a tie: the first phase of
    the tie is reported, whichever of them rounding made lower."""
    phase = np.array([0.5, 1.0, 1.5, 2.0])
    barrier = np.array([0.3, 0.1 + 2e-16, 0.2, 0.1])
    scan = GaitBarriers(phase, barrier, np.zeros(4))
    assert scan.min_phase_rad == 1.0
    assert scan.min_barrier_J == 0.1
