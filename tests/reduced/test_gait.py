"""The two-wave gait equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.gait import DEFAULT_PERIOD, Gait, one_shot, role_indices, rolling, sequential
from reduced.morphology import Morphology

ROLES = Morphology.reference().roles
ATOL = 1e-12  # [rad]
T = np.linspace(0.0, 2 * DEFAULT_PERIOD, 97)  # [s]


def test_formula_at_a_known_point() -> None:
    """Lateral joint i: A_lat sin(ωt + 2πξi/N + φ0); vertical joint i: A_vert cos(…)."""
    gait = Gait(A_lat=0.4, A_vert=0.3, xi=0.7, period=2.0, phase=0.1)
    t = 0.37
    q = gait.angles(t, ROLES)[0]
    w = 2 * math.pi / 2.0
    assert q[1] == pytest.approx(0.4 * math.sin(w * t + 2 * math.pi * 0.7 * 1 / 4 + 0.1), abs=ATOL)
    assert q[8] == pytest.approx(0.3 * math.cos(w * t + 2 * math.pi * 0.7 * 5 / 4 + 0.1), abs=ATOL)


def test_rolling_gait_one_angle_per_kind() -> None:
    """ξ = 0: all vertical joints share one angle, all lateral joints another."""
    q = rolling(0.6).angles(T, ROLES)
    _, lat = role_indices(ROLES)
    assert q.shape == (len(T), 9)
    np.testing.assert_allclose(q[:, lat], q[:, [1]].repeat(lat.sum(), axis=1), atol=ATOL)
    np.testing.assert_allclose(q[:, ~lat], q[:, [0]].repeat((~lat).sum(), axis=1), atol=ATOL)


def test_rolling_is_sequential_at_zero_xi() -> None:
    """The rolling gait is the two-wave gait at ξ = 0; the sequential helper needs ξ ≠ 0."""
    np.testing.assert_allclose(
        rolling(0.5).angles(T, ROLES), Gait.two_wave(0.5, 0.0).angles(T, ROLES), atol=0
    )
    np.testing.assert_allclose(
        sequential(0.5, 1e-12).angles(T, ROLES), rolling(0.5).angles(T, ROLES), atol=1e-10
    )
    with pytest.raises(InvalidValue):
        sequential(0.5, 0.0)


def test_one_shot_is_half_a_cycle() -> None:
    """The one-shot strategy runs the rolling gait for T/2."""
    gait, duration = one_shot(math.pi / 4)
    assert gait.xi == 0.0
    assert duration == pytest.approx(gait.period / 2)


@pytest.mark.parametrize("xi", [0.3, 1.0, 1.5])
def test_wave_travels_and_reverses_with_xi(xi: float) -> None:
    """Lateral joint i+1 shows now what joint i shows ξT/N later (ξ > 0) or earlier (−ξ)."""
    period = 3.0
    lag = xi * period / 4
    _, lat = role_indices(ROLES)
    lat_cols = np.flatnonzero(lat)
    forward = Gait.two_wave(0.5, xi, period=period)
    backward = Gait.two_wave(0.5, -xi, period=period)
    for gait, shift in ((forward, lag), (backward, -lag)):
        now = gait.angles(T, ROLES)[:, lat_cols]
        shifted = gait.angles(T + shift, ROLES)[:, lat_cols]
        np.testing.assert_allclose(now[:, 1:], shifted[:, :-1], atol=1e-10)


def test_negative_xi_is_mirrored_time_reversal() -> None:
    """ξ → −ξ equals running time backwards with the lateral wave mirrored."""
    gait, mirror = Gait.two_wave(0.5, 0.6), Gait.two_wave(0.5, -0.6)
    _, lat = role_indices(ROLES)
    q, qm = gait.angles(T, ROLES), mirror.angles(-T, ROLES)
    np.testing.assert_allclose(qm[:, lat], -q[:, lat], atol=1e-12)
    np.testing.assert_allclose(qm[:, ~lat], q[:, ~lat], atol=1e-12)


@pytest.mark.parametrize("xi", [0.0, 0.4, 1.3])
def test_shapes_are_periodic(xi: float) -> None:
    """Shapes repeat after one period T."""
    gait = Gait(A_lat=0.7, A_vert=0.2, xi=xi, period=2.5)
    np.testing.assert_allclose(gait.angles(T, ROLES), gait.angles(T + 2.5, ROLES), atol=1e-12)


def test_default_period_keeps_servo_under_no_load_speed() -> None:
    """At the grid's largest amplitude π/2 the default period needs < half the no-load speed."""
    speed = Gait.two_wave(math.pi / 2).peak_speed()
    assert speed < 0.5 * Morphology().module.no_load_speed


@pytest.mark.parametrize(
    "kwargs", [{"A_lat": float("nan"), "A_vert": 0.1}, {"A_lat": 0.1, "A_vert": 0.1, "period": 0.0}]
)
def test_bad_gait_rejected(kwargs: dict[str, float]) -> None:
    """Non-finite amplitudes and non-positive periods are rejected."""
    with pytest.raises(InvalidValue):
        Gait(**kwargs)


@pytest.mark.parametrize(
    "gait",
    [
        Gait(A_lat=0.4, A_vert=0.3, xi=0.7, period=2.0, phase=0.1),
        rolling(0.6),
        Gait(0.2, 0.5, -1.2),
    ],
    ids=["sequential", "rolling", "negative-xi"],
)
def test_velocities_equal_central_differences(gait: Gait) -> None:
    """The analytic dq/dt equals the central difference of the angles (step 1e-6 s)."""
    h, rtol_fd = 1e-6, 1e-7  # [s], relative to the peak speed
    fd = (gait.angles(T + h, ROLES) - gait.angles(T - h, ROLES)) / (2 * h)
    v = gait.velocities(T, ROLES)
    assert v.shape == (len(T), len(ROLES))
    np.testing.assert_allclose(v, fd, atol=rtol_fd * gait.peak_speed())
    np.testing.assert_allclose(gait.velocities_at_phase(gait.phase_at(T), ROLES), v, atol=ATOL)
