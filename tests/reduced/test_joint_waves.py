"""Per-joint harmonics: the fit reproduces a gait, velocities are the angles' derivative."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.joint_waves import JointWaves

ROLES = ("vertical", "lateral", "vertical", "lateral", "vertical")
ATOL_ANGLE = 1e-12  # [rad] the fit of a sum of harmonics is exact to rounding
RTOL_FD = 1e-6  # central differences of the angles against the velocities
STEP = 1e-5  # [s] finite-difference step
TIMES = np.linspace(0.0, 7.3, 57)  # [s]


@pytest.mark.parametrize(
    "gait",
    [Gait.two_wave(0.6, 0.0), Gait(0.5, 0.2, 0.7, 3.0, 0.4), Gait(1.2, 0.9, -1.1, 5.0)],
)
def test_fit_reproduces_a_two_wave_gait(gait: Gait) -> None:
    """The harmonics fitted to a two-wave gait (one harmonic) give its angles and velocities
    at any time, its phase offset included."""
    waves = JointWaves.fit(gait, ROLES)
    assert len(waves.amplitudes) == 1 and waves.period == gait.period
    np.testing.assert_allclose(
        waves.angles(TIMES, ROLES), gait.angles(TIMES, ROLES), atol=ATOL_ANGLE
    )
    np.testing.assert_allclose(
        waves.velocities(TIMES, ROLES), gait.velocities(TIMES, ROLES), atol=ATOL_ANGLE
    )


def test_second_harmonic_velocities_are_the_derivative() -> None:
    """With a second harmonic and a phase offset, velocities are the time derivative of the
    angles (central differences)."""
    waves = JointWaves(((0.3, 0.1), (0.2, -0.4)), ((0.5, 1.0), (-2.0, 0.3)), 2.5, 0.7)
    roles = ROLES[:2]
    fd = (waves.angles(TIMES + STEP, roles) - waves.angles(TIMES - STEP, roles)) / (2 * STEP)
    np.testing.assert_allclose(waves.velocities(TIMES, roles), fd, rtol=RTOL_FD, atol=1e-9)


def test_dict_round_trip() -> None:
    """to_dict / from_dict give back the same gait."""
    waves = JointWaves.fit(Gait(0.5, 0.2, 0.7, 3.0), ROLES)
    assert JointWaves.from_dict(waves.to_dict()) == waves


class _Offset:
    """A gait with a constant term: no sum of harmonics."""

    period = 4.0

    def angles_at_phase(self, phase: np.ndarray, roles: tuple[str, ...]) -> np.ndarray:
        return 0.1 + 0.2 * np.sin(np.asarray(phase))[:, None] * np.ones(len(roles))


@pytest.mark.parametrize(
    "bad",
    [
        lambda: JointWaves.fit(_Offset(), ROLES),
        lambda: JointWaves(((0.1, 0.2),), ((0.0,),)),
        lambda: JointWaves(((math.nan,),), ((0.0,),)),
        lambda: JointWaves.from_dict({"amplitudes_rad": [[0.1], [0.2, 0.3]], "phases_rad": []}),
        lambda: JointWaves.from_dict({"amplitudes_rad": [0.1]}),
        lambda: JointWaves(((0.1,),), ((0.0,),)).angles(0.0, ROLES),
    ],
)
def test_bad_input_raises_invalid_value(bad: Callable[[], object]) -> None:
    """A gait with a constant term, mismatched shapes, NaN, a broken dict or the wrong number
    of roles raise InvalidValue."""
    with pytest.raises(InvalidValue):
        bad()


FD_SAMPLES = 200_000  # phases per cycle of the finite-difference reference of the peak speed
RTOL_PEAK_FD = 1e-6  # the sampled maximum of central differences lies this close below it
RTOL_PEAK = 1e-12  # exact peaks (analytic, a fitted two-wave gait)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_peak_speed_is_the_largest_finite_difference_speed(seed: int) -> None:
    """For random harmonics (up to 4, one joint at rest), the exact peak speed bounds the
    central differences of the angles over a dense cycle from above, and their largest value
    reaches it."""
    rng = np.random.default_rng(seed)
    K, n = int(rng.integers(1, 5)), 3
    a = rng.uniform(0.0, 0.5, (K, n))
    a[:, 2] = 0.0
    waves = JointWaves(tuple(map(tuple, a)), tuple(map(tuple, rng.uniform(-3, 3, (K, n)))),
                       float(rng.uniform(1.0, 6.0)), float(rng.uniform(-1, 1)))  # fmt: skip
    t = np.linspace(0.0, waves.period, FD_SAMPLES, endpoint=False)
    h = waves.period / FD_SAMPLES
    fd = (waves.angles(t + h, ROLES[:n]) - waves.angles(t - h, ROLES[:n])) / (2 * h)
    sampled = float(np.abs(fd).max())
    peak = waves.peak_speed()
    assert sampled <= peak * (1 + RTOL_PEAK_FD)
    assert sampled >= peak * (1 - RTOL_PEAK_FD)


def test_peak_speed_of_known_waves() -> None:
    """q = sin φ + ¼ sin 2φ peaks at φ = 0 with q̇ = 1.5 ω (its two terms in phase there);
    a fitted two-wave gait has the two-wave peak max(A_lat, A_vert)·ω; a gait at rest 0."""
    waves = JointWaves(((1.0,), (0.25,)), ((0.0,), (0.0,)), 2.0)
    assert waves.peak_speed() == pytest.approx(1.5 * math.pi, rel=RTOL_PEAK)
    gait = Gait(0.5, 0.8, 0.7, 3.0, 0.4)
    fitted = JointWaves.fit(gait, ROLES)
    assert fitted.peak_speed() == pytest.approx(gait.peak_speed(), rel=RTOL_PEAK)
    assert JointWaves(((0.0, 0.0),), ((0.0, 0.0),)).peak_speed() == 0.0
