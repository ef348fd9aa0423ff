"""Morphology: defaults, TOML round trip, rejection of bad values with the field named."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from reduced.errors import InvalidMorphology
from reduced.model.morphology import Legs, Morphology, ServoModule


def test_reference_layout() -> None:
    """The reference robot has 9 servos, 10 links and alternating roles starting vertical."""
    m = Morphology.reference(11.0)
    assert m.n_links == 10
    assert m.roles == ("vertical", "lateral") * 4 + ("vertical",)
    assert m.leg_links == tuple(range(9))
    assert m.legs.length == pytest.approx(0.11)
    assert Morphology.reference(0.0).leg_links == ()


def test_bar_mass_from_density() -> None:
    """A leg bar weighs density × volume."""
    legs = Legs(length=0.11, width=0.006, thickness=0.003, density=1180.0)
    assert legs.bar_mass == pytest.approx(1180.0 * 0.11 * 0.006 * 0.003, rel=1e-12)


@pytest.mark.parametrize(
    "morph",
    [
        Morphology(),
        Morphology.reference(11.0),
        Morphology(
            n_servos=5, first_role="lateral", legs=Legs(length=0.07, tilt=0.3, modules=(0, 2))
        ),
    ],
)
def test_toml_round_trip(morph: Morphology, tmp_path: Path) -> None:
    """to_toml then from_toml gives an equal morphology."""
    path = tmp_path / "robot.toml"
    path.write_text(morph.to_toml())
    assert Morphology.from_toml(path) == morph


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("[module]\nmass = 0.0\n", "module.mass"),
        ("[module]\nlength = -0.05\n", "module.length"),
        ("[module]\nheight = nan\n", "module.height"),
        ('[module]\nmass = "heavy"\n', "module.mass"),
        ("[legs]\nlength = -0.1\n", "legs.length"),
        ("[legs]\ntilt = 1.7\n", "legs.tilt"),
        ("[legs]\ndensity = 0\n", "legs.density"),
        ("[legs]\nmodules = [0, 12]\n", "legs.modules"),
        ('[legs]\ncolour = "red"\n', "legs.colour"),
        ("wheels = 4\n", "wheels"),
        ("n_servos = 1\n", "n_servos"),
        ("n_servos = 2.5\n", "n_servos"),
        ('first_role = "diagonal"\n', "first_role"),
        ("tail_mass = inf\n", "tail_mass"),
    ],
)
def test_bad_values_rejected(text: str, field: str, tmp_path: Path) -> None:
    """Unknown keys, wrong types and non-physical values raise with the field named."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InvalidMorphology) as info:
        Morphology.from_toml(path)
    assert info.value.field == field
    assert field in str(info.value)


def test_pitch_shorter_than_box_rejected() -> None:
    """Adjacent module boxes may not overlap in the straight pose."""
    with pytest.raises(InvalidMorphology, match=r"module\.pitch"):
        ServoModule(length=0.07, pitch=0.065)


def test_tilt_limit_is_inclusive() -> None:
    """A tilt of exactly 90° is allowed, beyond is not."""
    assert Legs(length=0.1, tilt=math.pi / 2).tilt == math.pi / 2
    with pytest.raises(InvalidMorphology):
        Legs(length=0.1, tilt=-math.pi / 2 - 1e-6)


def test_unreadable_file(tmp_path: Path) -> None:
    """A missing or malformed file is a morphology error, not an OSError."""
    with pytest.raises(InvalidMorphology, match="cannot be read"):
        Morphology.from_toml(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[module\n")
    with pytest.raises(InvalidMorphology, match="not valid TOML"):
        Morphology.from_toml(bad)
