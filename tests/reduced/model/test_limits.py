"""The one overspeed comparison: the slowest servo decides, and every check agrees with it."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.joint_waves import JointWaves
from reduced.model.limits import SPEED_RTOL, check_speed, no_load_speed, overspeed

SERVOS = SimpleNamespace(velocity_limit=np.array([6.0, 5.0, 7.0]))  # [rad/s], joint 1 slowest
ROLES = ("vertical", "lateral", "vertical")


@pytest.mark.parametrize(
    ("peak", "over"),
    [(4.9, False), (5.0, False), (5.0 * (1 + SPEED_RTOL / 2), False), (5.0 * (1 + 1e-9), True),
     (6.5, True)],
)  # fmt: skip
def test_overspeed_is_the_slowest_servo_and_check_speed_refuses_exactly_it(
    peak: float, over: bool
) -> None:
    """A peak speed at the slowest servo's no-load speed (within rounding) is within it, a
    hair above is not; check_speed raises exactly when overspeed says so, naming the period."""
    assert no_load_speed(SERVOS) == 5.0
    assert overspeed(SERVOS, peak) is over
    if over:
        with pytest.raises(InvalidValue, match=r"period '2 s'.*use a period ≥"):
            check_speed(SERVOS, peak, 2.0)
    else:
        check_speed(SERVOS, peak, 2.0)


@pytest.mark.parametrize(
    ("period", "over"), [(2 * math.pi * 1.2 / 5.0 * 0.999, True), (2 * math.pi * 1.2 / 4.9, False)]
)
def test_a_saved_gait_and_its_two_wave_gait_are_judged_alike(period: float, over: bool) -> None:
    """The two-wave gait and the harmonics fitted to it have one peak speed, so at a period
    [s] putting A·ω just above the slowest servo both are over and just below both are
    within."""
    gait = Gait(1.2, 0.4, 0.3, period)
    waves = JointWaves.fit(gait, ROLES)
    assert overspeed(SERVOS, gait.peak_speed()) is over
    assert overspeed(SERVOS, waves.peak_speed()) is over
