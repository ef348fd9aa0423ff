"""Study parameters: NAME=V1,V2 parsed per field, applied to robot and protocol, bad input."""

from __future__ import annotations

import math
import re

import pytest

from reduced.errors import InvalidMorphology, InvalidValue
from reduced.experiment.params import apply, format_value, parse_param, reference_value
from reduced.model.morphology import Morphology
from reduced.protocol import STANDARD


@pytest.mark.parametrize(
    ("text", "name", "kind", "values"),
    [
        ("legs.length=0.09,0.11", "legs.length", "morphology", (0.09, 0.11)),
        ("legs.tilt=0,10deg", "legs.tilt", "morphology", (0.0, math.radians(10))),
        ("legs.mount=0:1:0.5", "legs.mount", "morphology", (0.0, 0.5, 1.0)),
        (
            "legs.modules=all,0-2,0+4+8,none",
            "legs.modules",
            "morphology",
            (None, (0, 1, 2), (0, 4, 8), ()),
        ),
        ("n_servos=7,9", "n_servos", "morphology", (7, 9)),
        ("legs.pairs=1,2", "legs.pairs", "morphology", (1, 2)),
        ("index_from=head,tail", "index_from", "protocol", ("head", "tail")),
        ("vertical_sign=1,-1", "vertical_sign", "protocol", (1, -1)),
        ("perturbation_scale=1,2,4", "perturbation_scale", "protocol", (1.0, 2.0, 4.0)),
        ("friction=0.3,0.6", "friction", "simulation", (0.3, 0.6)),
        ("self_collision=true,false", "self_collision", "simulation", (True, False)),
    ],
)
def test_parse_param_reads_each_kind_of_field(text, name, kind, values) -> None:
    """Names are TOML keys / protocol / simulation fields; values parse per field type."""
    param = parse_param(text)
    assert (param.name, param.kind, param.values) == (name, kind, values)


def test_repeated_values_are_refused() -> None:
    """10deg and pi/18 are the same angle: the list repeats a value."""
    with pytest.raises(InvalidValue, match="repeated"):
        parse_param("legs.tilt=10deg,pi/18")


def test_angle_fields_take_any_angle_notation() -> None:
    """legs.tilt in degrees and π fractions gives radians."""
    assert parse_param("legs.tilt=10deg,pi/12").values == pytest.approx(
        (math.radians(10), math.pi / 12)
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("legs.tilt", "NAME=V1"),
        ("nope=1,2", "unknown parameter"),
        ("legs.mount=", "empty"),
        ("legs.mount=,", "empty"),
        ("legs.length=a", "expected a number"),
        ("legs.modules=3-1", "backwards"),
        ("n_servos=7.5", "integer"),
        ("legs.pairs=1.5", "integer"),
    ],
)
def test_bad_parameter_text_names_the_problem(text, message) -> None:
    """Unknown names, empty lists and unparsable values raise InvalidValue saying so."""
    with pytest.raises(InvalidValue, match=message):
        parse_param(text)


def test_apply_changes_only_that_field() -> None:
    """A morphology value changes that field; a protocol value that protocol field."""
    morph = Morphology.reference(11)
    new, proto, sim = apply("legs.mount", 0.5, morph, STANDARD, {})
    assert new.legs.mount == 0.5 and new.legs.length == morph.legs.length
    assert proto == STANDARD and sim == {}
    _, proto, _ = apply("index_from", "tail", morph, STANDARD, {})
    assert proto.index_from == "tail" and proto.trials == STANDARD.trials
    assert apply("legs.modules", None, morph, STANDARD, {})[0] == morph
    assert reference_value("legs.length", morph, STANDARD, {}) == 0.11
    assert format_value((0, 2)) == "0+2" and format_value(None) == "all"


@pytest.mark.parametrize(
    ("name", "value", "error"),
    [
        ("legs.mount", 2.0, InvalidMorphology),
        ("module.width", -0.01, InvalidMorphology),
        ("legs.modules", (0, 20), InvalidMorphology),
        ("index_from", "middle", InvalidValue),
        ("trials", 0, InvalidValue),
    ],
)
def test_values_the_robot_or_protocol_rejects_raise_naming_the_field(name, value, error) -> None:
    """The morphology's and the protocol's own validation refuses the value."""
    with pytest.raises(error, match=re.escape(name)):
        apply(name, value, Morphology.reference(11), STANDARD, {})


def test_a_morphology_field_needs_a_generated_robot() -> None:
    """A URDF robot (no morphology) has no field to set."""
    with pytest.raises(InvalidValue, match="URDF"):
        apply("legs.tilt", 0.1, None, STANDARD, {})
