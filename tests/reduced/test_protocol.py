"""The shared protocol: roll counting on synthetic γ(t), P_sr, seeded perturbations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.errors import InvalidField, InvalidValue
from reduced.protocol import (
    CAPTURE,
    CYCLES,
    GRID_AMPLITUDES_TUPLE,
    PHASE_OFFSET_MAX,
    PITCH_OFFSET_MAX,
    ROLL_OFFSET_MAX,
    STANDARD,
    Grid,
    Protocol,
    count_rolls,
    first_righting_sample,
    p_sr,
    perturbation,
    roll_states,
    trial_seed,
)

PHASE = np.linspace(0.0, 2.0 * math.pi * CYCLES, 1201)  # gait phase ωt [rad]
ATOL_P = 1e-12


def _clean(phase: np.ndarray) -> np.ndarray:
    """One roll per cycle from inverted, γ decreasing with the phase."""
    return math.pi - phase


def _rocking(phase: np.ndarray) -> np.ndarray:
    """Rocking about inverted by ±(π − CAPTURE − 0.1): never reaches upright's capture band."""
    return math.pi + (math.pi - CAPTURE - 0.1) * np.sin(phase)


def _startup(phase: np.ndarray) -> np.ndarray:
    """At rest for a quarter cycle, then following the phase: ¾ roll in the first cycle."""
    return math.pi - np.maximum(phase - math.pi / 2.0, 0.0)


def _roll_and_back(phase: np.ndarray) -> np.ndarray:
    """A full roll through upright in the first half, undone in the second half."""
    half = phase[-1] / 2.0
    return math.pi - 2.0 * math.pi * (1.0 - np.abs(phase - half) / half)


def _half_and_back(phase: np.ndarray) -> np.ndarray:
    """Half a roll (to upright) and back to inverted."""
    return math.pi - math.pi * np.sin(phase / CYCLES / 2.0)


@pytest.mark.parametrize(
    ("series", "rightings"),
    [
        (_clean, -CYCLES),
        (_rocking, 0),
        (_startup, -CYCLES),
        (_roll_and_back, 0),
        (_half_and_back, 0),
    ],
    ids=["clean", "rocking", "startup-three-quarters", "roll-and-back", "half-and-back"],
)
def test_count_rolls_synthetic(series, rightings: int) -> None:
    """Net rightings of synthetic γ(t): rocking and undone rolls count nothing, a start-up
    lag of a quarter roll still counts one roll per cycle."""
    count = count_rolls(series(PHASE), CYCLES)
    assert count.rightings == rightings
    assert count.start_state == 1
    assert count.succeeded() == (abs(rightings) == CYCLES)
    assert count.rolls_per_cycle == pytest.approx(rightings / CYCLES)


@pytest.mark.parametrize("series", [_clean, _startup, _rocking, _roll_and_back])
def test_count_rolls_mirrored_sense(series) -> None:
    """Mirroring γ about the inverted state (γ → 2π − γ) negates the net rightings."""
    gamma = series(PHASE)
    assert count_rolls(2.0 * math.pi - gamma).rightings == -count_rolls(gamma).rightings


def test_net_roll_and_rolls_per_cycle_of_clean_rolls() -> None:
    """Three clean rolls over three cycles credit |Δγ_net| = 6π and one roll per cycle."""
    count = count_rolls(math.pi + PHASE, CYCLES)
    assert count.rightings == CYCLES
    assert count.net_roll == pytest.approx(2.0 * math.pi * CYCLES)
    assert count.rolls_per_cycle == pytest.approx(1.0)


def test_roll_states_hysteresis() -> None:
    """The state keeps its value while γ is outside every capture band."""
    gamma = np.array([math.pi, math.pi / 2.0, CAPTURE / 2.0, math.pi / 2.0, -math.pi])
    assert roll_states(gamma).tolist() == [1, 1, 0, 0, -1]


@pytest.mark.parametrize("bad", [np.array([]), np.array([0.0, np.nan])])
def test_count_rolls_rejects_bad_series(bad: np.ndarray) -> None:
    """Empty or undefined γ samples are refused (unwrap first)."""
    with pytest.raises(ValueError, match="gamma"):
        count_rolls(bad)


@pytest.mark.parametrize(
    ("rolls", "expected"),
    [([1.0, 1.0, 1.0, 1.0, 1.0], 1.0), ([1.0, -1.0, 0.0, 0.5, 0.0], 0.5), ([3.0, 2.0], 1.0)],
)
def test_p_sr_mean_abs_clipped(rolls: list[float], expected: float) -> None:
    """P_sr is the mean |rolls per cycle| over trials, clipped to [0, 1]."""
    assert p_sr(rolls) == pytest.approx(expected, abs=ATOL_P)


def test_perturbation_seeded_and_bounded() -> None:
    """A trial's perturbation is a function of its seed and stays inside the documented bands;
    the seed does not depend on how the cell's numbers were typed."""
    seed = trial_seed(7, 11.0, math.pi / 4, 0.3, 2)
    assert seed == trial_seed(7, 11.0, 0.7853981633974483, 0.30000000001, 2)
    assert seed != trial_seed(7, 11.0, math.pi / 4, 0.3, 3)
    a, b = perturbation(seed), perturbation(seed)
    assert a == b
    assert abs(a.roll_offset) <= ROLL_OFFSET_MAX
    assert abs(a.pitch_offset) <= PITCH_OFFSET_MAX
    assert abs(a.phase_offset) <= PHASE_OFFSET_MAX


@pytest.mark.parametrize(
    ("end", "cycles", "expected"),
    [
        (math.pi, 0.5, False),
        (2 * math.pi, 0.5, True),
        (4 * math.pi, 3.0, False),
        (6 * math.pi, 3.0, True),
    ],
)
def test_success_needs_one_righting_per_cycle_or_part_cycle(
    end: float, cycles: float, expected: bool
) -> None:
    """A half-cycle (one-shot) run succeeds with one righting; three cycles need three."""
    gamma = np.linspace(math.pi, end, 200)
    assert count_rolls(gamma, cycles=cycles).succeeded() is expected


def test_start_defaults_are_the_settled_start_at_phase_zero() -> None:
    """The standard protocol starts settled at ωt = 0, and the metadata says so."""
    assert (STANDARD.start, STANDARD.start_phase) == ("settled", 0.0)
    constants = Protocol(start="straight", start_phase=math.pi / 2).constants()
    assert constants["start"] == "straight"
    assert constants["start_phase"] == math.pi / 2


@pytest.mark.parametrize(
    "fields",
    [
        {"start": "upright"},
        {"start": ""},
        {"start_phase": math.nan},
        {"start_phase": math.inf},
        {"start_phase": "pi/2"},
        {"start_phase": True},
    ],
)
def test_bad_start_is_refused(fields: dict) -> None:
    """A start state outside settled|straight, or a non-finite start phase, is InvalidValue."""
    with pytest.raises(InvalidValue, match="start"):
        Protocol(**fields)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("trials", 0),
        ("trials", 2.5),
        ("cycles", -1.0),
        ("cycles", math.inf),
        ("seed", 1.5),
        ("seed", True),
        ("perturbation_scale", -0.1),
        ("period", 0.0),
        ("index_from", "middle"),
        ("phase_index", 1),
        ("vertical_sign", 0),
        ("start", None),
        ("start_phase", math.nan),
    ],
)
def test_each_protocol_field_is_refused_by_name(field: str, value: object) -> None:
    """Every field outside its declared range is one InvalidField naming exactly it (the gait
    conventions as a Gait names them)."""
    with pytest.raises(InvalidField) as err:
        Protocol(**{field: value})
    assert err.value.field == field


def test_protocol_normalises_its_numbers() -> None:
    """Whole floats become the integers they are, numbers become floats: a protocol made from
    command-line text equals the one made in Python."""
    proto = Protocol(trials=3.0, seed=np.int64(7), cycles=3, start_phase=1)
    assert proto == Protocol(trials=3, seed=7, cycles=3.0, start_phase=1.0)
    assert type(proto.trials) is int and type(proto.seed) is int and type(proto.cycles) is float


def test_grid_is_sorted_and_names_each_value_once() -> None:
    """A grid given unsorted, with repeats or as arrays holds its sorted distinct floats."""
    grid = Grid(np.array([0.5, 0.1, 0.5]), [1.0, 0.0, 1.0])
    assert grid.amplitudes == (0.1, 0.5) and grid.xis == (0.0, 1.0)
    assert Grid().amplitudes == GRID_AMPLITUDES_TUPLE
    with pytest.raises(InvalidField, match="amplitudes"):
        Grid(((0.1, 0.2),), (0.0,))


@pytest.mark.parametrize(
    ("series", "righted"),
    [(_clean, True), (_rocking, False), (_startup, True), (_roll_and_back, True)],
    ids=["clean", "rocking", "startup-three-quarters", "roll-and-back"],
)
def test_first_righting_sample_is_where_the_count_first_holds_one(series, righted: bool) -> None:
    """The first righting sample is the first whose count of γ up to it is non-zero (here
    found by counting every prefix); none for rocking, and a roll undone later still has it."""
    gamma = series(PHASE)
    prefix = [count_rolls(gamma[: i + 1], CYCLES).rightings for i in range(len(gamma))]
    expected = next((i for i, n in enumerate(prefix) if n != 0), None)
    assert first_righting_sample(gamma) == expected
    assert (expected is not None) == righted


def test_first_righting_sample_from_upright_needs_a_full_roll() -> None:
    """From an upright start, passing inverted is no righting; the next upright state is."""
    gamma = np.linspace(0.0, 2.0 * math.pi, 9)  # states 0, 0, 0, 0, 1, 1, 1, 1, 2 (π/4 bands)
    assert first_righting_sample(gamma) == 8
    assert first_righting_sample(-gamma) == 8
    assert first_righting_sample(gamma[:8]) is None
