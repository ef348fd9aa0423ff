"""Gait families reproduce the two-wave gait they contain; richer optima are never worse."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from optimize.families import FAMILIES, Family, FamilyGait
from optimize.search import Optimum, Searcher
from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.model.loading import load_robot

ATOL_ANGLE = 1e-12  # [rad]
ATOL_PEAK = 1e-4  # [rad] dense sampling of the peak
ROLES = load_robot(None, 0.0).roles
PHASES = np.linspace(0.0, 2 * math.pi, 37)


@pytest.mark.parametrize("name", FAMILIES)
@pytest.mark.parametrize(("amplitude", "xi"), [(0.3, 0.0), (math.pi / 5, 0.7), (0.5, -1.2)])
def test_family_contains_the_two_wave_gait(name: str, amplitude: float, xi: float) -> None:
    """Each family's embedding of (A, ξ) gives reduced.gait's two-wave joint angles."""
    family = Family(name, ROLES, xi)
    gait = FamilyGait(family, tuple(family.from_two_wave(amplitude, xi)))
    expected = Gait.two_wave(amplitude, xi).angles_at_phase(PHASES, ROLES)
    np.testing.assert_allclose(gait.angles_at_phase(PHASES, ROLES), expected, atol=ATOL_ANGLE)
    lo, hi = family.bounds(math.pi / 2)
    theta = family.from_two_wave(amplitude, xi)
    assert np.all(lo <= theta) and np.all(theta <= hi)


@pytest.mark.parametrize("name", FAMILIES)
@pytest.mark.parametrize(
    "conventions",
    [
        {"index_from": "tail"},
        {"phase_index": "position"},
        {"vertical_sign": -1},
        {"index_from": "tail", "phase_index": "position", "vertical_sign": -1},
    ],
)
def test_family_follows_the_gait_conventions(name: str, conventions: dict) -> None:
    """Under any gait convention, each family's embedding of (A, ξ) gives reduced.gait's
    two-wave joint angles under the same convention."""
    amplitude, xi = 0.4, 0.7
    family = Family(name, ROLES, xi, **conventions)
    gait = FamilyGait(family, tuple(family.from_two_wave(amplitude, xi)))
    expected = Gait.two_wave(amplitude, xi, **conventions).angles_at_phase(PHASES, ROLES)
    np.testing.assert_allclose(gait.angles_at_phase(PHASES, ROLES), expected, atol=ATOL_ANGLE)


@pytest.mark.parametrize("name", FAMILIES)
def test_velocities_equal_central_differences(name: str) -> None:
    """ω ∂q/∂φ of a gait with every parameter nonzero equals the central difference in time."""
    h, atol_fd = 1e-6, 1e-8  # [s], [rad/s]
    family = Family(name, ROLES, 0.4)
    rng = np.random.default_rng(3)
    theta = family.from_two_wave(0.4) + rng.uniform(0.01, 0.2, family.n_params)
    gait = FamilyGait(family, tuple(theta), period=3.0, phase=0.3)
    t = np.linspace(0.0, 6.0, 41)
    fd = (gait.angles(t + h, ROLES) - gait.angles(t - h, ROLES)) / (2 * h)
    np.testing.assert_allclose(gait.velocities(t, ROLES), fd, atol=atol_fd)


@pytest.mark.parametrize("name", FAMILIES)
def test_peak_amplitude_and_speed_match_the_two_wave_gait(name: str) -> None:
    """Peak amplitude and peak speed of an embedded gait are A and A·ω."""
    family = Family(name, ROLES, 0.4)
    gait = FamilyGait(family, tuple(family.from_two_wave(0.6)), period=3.0)
    reference = Gait.two_wave(0.6, 0.4, period=3.0)
    assert gait.peak_amplitude() == pytest.approx(0.6, abs=ATOL_PEAK)
    assert gait.peak_speed() == pytest.approx(reference.peak_speed(), rel=1e-3)


def _rich_theta(family: Family) -> np.ndarray:
    """θ of ``family`` with every parameter nonzero (seeded)."""
    rng = np.random.default_rng(3)
    return family.from_two_wave(0.4) + rng.uniform(0.01, 0.2, family.n_params)


@pytest.mark.parametrize("name", FAMILIES)
def test_scaling_the_amplitudes_scales_every_joint_angle(name: str) -> None:
    """Family.scaled multiplies q(φ) by the scale at every phase, and the peak with it."""
    scale = 0.7
    family = Family(name, ROLES, 0.4)
    theta = _rich_theta(family)
    scaled = family.scaled(theta, scale)
    q = FamilyGait(family, tuple(theta)).angles_at_phase(PHASES, ROLES)
    q_scaled = FamilyGait(family, tuple(scaled)).angles_at_phase(PHASES, ROLES)
    np.testing.assert_allclose(q_scaled, scale * q, atol=ATOL_ANGLE)
    assert family.peak(scaled) == pytest.approx(scale * family.peak(theta), rel=1e-12)


@pytest.mark.parametrize("name", FAMILIES)
def test_peak_is_the_largest_joint_angle(name: str) -> None:
    """Family.peak is max |q_j(φ)| over the cycle (exact for single sinusoids: never below
    any sampled angle)."""
    family = Family(name, ROLES, 0.4)
    theta = _rich_theta(family)
    dense = np.linspace(0.0, 2 * math.pi, 4001)
    sampled = np.abs(FamilyGait(family, tuple(theta)).angles_at_phase(dense, ROLES)).max()
    assert family.peak(theta) == pytest.approx(sampled, abs=ATOL_PEAK)
    if family.single_sinusoid:
        assert family.peak(theta) >= sampled - ATOL_ANGLE


def test_phase_offset_shifts_the_gait() -> None:
    """A gait's phase offset φ0 shifts it like reduced.gait's phase."""
    family = Family("per-joint", ROLES, 0.3)
    gait = FamilyGait(family, tuple(family.from_two_wave(0.4)), phase=0.7)
    expected = Gait.two_wave(0.4, 0.3, phase=0.7).angles(np.array([0.0, 1.3]), ROLES)
    np.testing.assert_allclose(gait.angles(np.array([0.0, 1.3]), ROLES), expected, atol=ATOL_ANGLE)


def test_unknown_family_is_rejected() -> None:
    """A family name outside FAMILIES raises InvalidValue."""
    with pytest.raises(InvalidValue, match="family"):
        Family("zigzag", ROLES)


def test_separate_family_is_never_worse_than_two_wave(
    legged_optimum: Optimum, searcher_of: Callable[..., Searcher]
) -> None:
    """The separate-amplitude optimum rights in the rollout with a peak ≤ the two-wave A*."""
    found = searcher_of(0.11).free_form("separate", legged_optimum)
    assert found.rights_in_rollout
    assert found.peak_rad <= legged_optimum.peak_rad + ATOL_PEAK


@pytest.mark.slow
@pytest.mark.parametrize("name", ["per-joint", "harmonic"])
def test_free_form_families_are_never_worse(
    legged_optimum: Optimum, searcher_of: Callable[..., Searcher], name: str
) -> None:
    """Per-joint and harmonic optima right in the rollout with a peak ≤ the two-wave A*."""
    found = searcher_of(0.11).free_form(name, legged_optimum)
    assert found.rights_in_rollout
    assert found.peak_rad <= legged_optimum.peak_rad + ATOL_PEAK
