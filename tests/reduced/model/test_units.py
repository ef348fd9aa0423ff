"""Parsing of angles, leg lengths and grids typed on command lines."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.model.units import parse_angle, parse_angle_list, parse_leg_cm, parse_list
from reduced.protocol import GRID_AMPLITUDES, GRID_XIS


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("0.785", 0.785),
        ("0.785rad", 0.785),
        ("pi/4", math.pi / 4),
        ("PI/4", math.pi / 4),
        ("3pi/4", 3 * math.pi / 4),
        ("3*pi/4", 3 * math.pi / 4),
        ("-pi/6", -math.pi / 6),
        ("pi", math.pi),
        ("2pi", 2 * math.pi),
        ("π/3", math.pi / 3),
        ("45deg", math.pi / 4),
        ("45°", math.pi / 4),
        ("-7.5 deg", -math.radians(7.5)),
        ("1e-1", 0.1),
    ],
)
def test_angle_notations(text: str, value: float) -> None:
    """Radians, pi-fractions and degrees all parse to radians."""
    assert parse_angle(text) == pytest.approx(value, abs=1e-15)


@pytest.mark.parametrize(
    "text", ["__import__('os')", "pi/0", "1/4", "pi*pi", "45 degrees", "", "nan"]
)
def test_bad_angles_rejected_never_evaluated(text: str) -> None:
    """Anything that is not one of the notations is rejected, never evaluated."""
    with pytest.raises(InvalidValue):
        parse_angle(text)


def test_ranges_reproduce_the_protocol_grid() -> None:
    """START:STOP:STEP includes STOP and reproduces the behaviour-diagram grid."""
    np.testing.assert_allclose(parse_angle_list("pi/24:pi/2:pi/24"), GRID_AMPLITUDES, atol=1e-12)
    np.testing.assert_allclose(parse_list("0:1.5:0.1"), GRID_XIS, atol=1e-12)
    np.testing.assert_allclose(parse_angle_list("15deg,pi/4"), [math.pi / 12, math.pi / 4])


@pytest.mark.parametrize("text", ["1:0:0.1", "0:1:0", "0:1", "a,b", ",", "0:1:-1"])
def test_bad_lists_rejected(text: str) -> None:
    """Malformed or empty ranges and lists are rejected."""
    with pytest.raises(InvalidValue):
        parse_list(text)


def test_leg_length_in_cm() -> None:
    """Leg lengths are centimetres ≥ 0."""
    assert parse_leg_cm("11") == 11.0
    with pytest.raises(InvalidValue, match="≥ 0"):
        parse_leg_cm("-1")
