"""What a gait may ask of the servos and the joints: the one overspeed comparison (the slowest
servo decides) and the reach of a gait within the joint limits."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.gait import Gait
from reduced.joint_waves import JointWaves
from reduced.model.limits import SPEED_RTOL, check_reach, check_speed, no_load_speed, overspeed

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


LIMITED = SimpleNamespace(  # lateral joints reach −1.2 … 1.0 rad, vertical ones ±0.5 rad
    roles=ROLES,
    joint_names=("v1", "l1", "v2"),
    joint_lower=np.array([-0.5, -1.2, -0.5]),
    joint_upper=np.array([0.5, 1.0, 0.5]),
)


class Sampled:
    """A gait seen only through its joint angles (what check_reach samples)."""

    def __init__(self, gait: Gait) -> None:
        self.angles_at_phase = gait.angles_at_phase


def _reach(gait: object) -> str | None:
    try:
        check_reach(LIMITED, gait)
    except InvalidValue as err:
        return str(err)
    return None


@pytest.mark.parametrize(
    ("A_lat", "A_vert", "xi"),
    [(1.0, 0.5, 0.3), (0.2, 0.1, 1.0), (1.0 + 1e-13, 0.5, 0.0), (1.1, 0.1, 0.5), (0.3, 0.6, 0.2),
     (-1.05, 0.2, 0.4), (0.9, -0.7, 1.5)],
)  # fmt: skip
def test_a_two_wave_gait_is_within_reach_exactly_when_its_sampled_angles_are(
    A_lat: float, A_vert: float, xi: float
) -> None:
    """A two-wave gait, checked by its amplitudes against each role's range, is refused
    exactly when its joint angles sampled over the cycle leave the joint limits, with the
    same message (the lateral joints' range is asymmetric: 1.1 rad is beyond it)."""
    gait = Gait(A_lat, A_vert, xi)
    assert _reach(gait) == _reach(Sampled(gait))
    assert (_reach(gait) is None) == (abs(A_lat) <= 1.0 + 1e-12 and abs(A_vert) <= 0.5 + 1e-12)
