"""plan.json: a round trip keeps every field; a bad field is refused by name."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from righting.plan import PLAN_VERSION, InvalidPlan, Plan, load_plan, plan_from_json


def test_round_trip_keeps_every_field(plan: Plan, tmp_path: Path) -> None:
    """Saved and loaded, the plan is the same plan, arrays and attempts included."""
    back = load_plan(plan.save(tmp_path / "plan.json"))
    assert back.to_json() == plan.to_json()
    assert back.attempts == plan.attempts
    np.testing.assert_array_equal(back.robot.joint_rotations, plan.robot.joint_rotations)


def _broken(plan: Plan, path: tuple, value: object) -> dict:
    data = json.loads(json.dumps(plan.to_json()))
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("version",), 2, "version"),
        (("robot",), KeyError, "robot"),
        (("robot", "joint_axes"), [[0.0, 0.0, 2.0]] * 9, "robot.joint_axes"),
        (
            ("robot", "joint_rotations"),
            [[[2.0, 0, 0], [0, 1, 0], [0, 0, 1]]] * 9,
            "robot.joint_rotations",
        ),
        (("robot", "roles"), ["vertical"] * 8, "robot.roles"),
        (("robot", "velocity_limit"), [0.0] * 9, "robot.velocity_limit"),
        (("neutral",), [5.0] * 9, "neutral"),
        (("speed_fraction",), 1.5, "speed_fraction"),
        (("detection", "tipped_rad"), 0.1, "detection.tipped_rad"),
        (("detection", "dwell_s"), "long", "detection.dwell_s"),
        (("attempts",), [], "attempts"),
        (("attempts", 0, "xi"), 0.0, "attempts[0].xi"),
        (("attempts", 1, "A_lat"), 3.0, "attempts[1].A_lat"),
        (("attempts", 0, "period_s"), 0.1, "attempts[0].period_s"),
        (("attempts", 0, "direction"), "left", "attempts[0].direction"),
        (("attempts", 0, "phase_times_s"), [1.0], "attempts[0].phase_times_s"),
        (("attempts", 0, "start_phases_rad", 1), math.inf, "attempts[0].start_phases_rad[1]"),
        (("attempts", 0, "roll_sign"), 0, "attempts[0].roll_sign"),
    ],
)
def test_a_bad_field_is_named(plan: Plan, path: tuple, value: object, field: str) -> None:
    """Each kind of bad value raises InvalidPlan naming exactly the field at fault."""
    with pytest.raises(InvalidPlan) as err:
        plan_from_json(json.loads(json.dumps(_broken(plan, path, value))))
    assert err.value.name == f"plan field {field}"


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("robot", "dorsal_axes"), [[0.0, 0.0, 1.0]] * 9, "robot.dorsal_axes"),
        (("robot", "tail_link"), 3, "robot.tail_link"),
        (("robot", "n_lateral"), 5, "robot.n_lateral"),
        (("robot", "joint_lower"), [3.0] * 9, "robot.joint_lower"),
        (("attempts", 0, "strategy"), "rolling", "attempts[0].xi"),
        (("attempts", 1, "predicted", "P_sr"), "high", "attempts[1].predicted.P_sr"),
        (("unknown",), 1, "unknown"),
    ],
)
def test_a_bad_field_of_a_file_names_file_and_field(
    plan: Plan, tmp_path: Path, path: tuple, value: object, field: str
) -> None:
    """Read from a file, each bad field (the dorsal axes one per link, n + 1; the tail link n;
    N the lateral roles; lower ≤ upper; ξ = 0 for a rolling attempt; predictions numbers; no
    unknown keys) is one line: the file, the field, its value, what is allowed."""
    file = tmp_path / "plan.json"
    file.write_text(json.dumps(_broken(plan, path, value)))
    with pytest.raises(InvalidPlan) as err:
        load_plan(file)
    assert err.value.name == f"plan field {field}" and err.value.source == str(file)
    assert str(err.value).startswith(f"{file}: {field} = ") and "\n" not in str(err.value)


def test_unreadable_and_non_json_files(tmp_path: Path) -> None:
    """A missing file and a file that is not JSON are InvalidPlan errors too."""
    with pytest.raises(InvalidPlan, match="cannot be read"):
        load_plan(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(InvalidPlan, match="is not JSON"):
        load_plan(tmp_path / "bad.json")


def test_version_is_written(plan: Plan) -> None:
    """The file says which format it is."""
    assert plan.to_json()["version"] == PLAN_VERSION == 1
