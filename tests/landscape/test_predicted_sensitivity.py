"""``landscape sensitivity``: one value equals the plain diagram, shared work, files, bad input."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from landscape.cli import main
from landscape.diagram import predict_diagram
from landscape.predicted_sensitivity import predict_sensitivity
from reduced.experiment.params import parse_param
from reduced.experiment.sensitivity import CSV_HEADER
from reduced.model.morphology import Legs, Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol

GRID = Grid((math.pi / 6, math.pi / 4, math.pi / 3), (0.0, 1.0))
PROTO = Protocol(trials=2)
STEPS = 48
SMALL = [
    "--amplitudes",
    "pi/6,pi/4,pi/3",
    "--xis",
    "0,1",
    "--trials",
    "2",
    "--steps-per-cycle",
    str(STEPS),
]


def _robot(leg_cm: float, **legs: float) -> RobotModel:
    return RobotModel.from_morphology(Morphology(legs=Legs(length=leg_cm / 100, **legs)))


def test_one_parameter_one_value_equals_the_plain_diagram() -> None:
    """legs.mount = 1 on the 11 cm robot predicts exactly the diagram of that robot."""
    study = predict_sensitivity(
        [parse_param("legs.mount=1")], [(11.0, _robot(11))], GRID, PROTO, steps_per_cycle=STEPS
    )
    plain = predict_diagram([(11.0, _robot(11, mount=1.0))], GRID, PROTO, steps_per_cycle=STEPS)
    (entry,) = study.entries
    np.testing.assert_array_equal(entry.diagram.rolls, plain.rolls)
    np.testing.assert_array_equal(entry.diagram.seeds, plain.seeds)


def test_a_value_equal_to_the_baseline_is_the_baseline() -> None:
    """The reference value gives the baseline's diagram and zero shifts everywhere."""
    study = predict_sensitivity(
        [parse_param("perturbation_scale=1,2")],
        [(0.0, _robot(0))],
        GRID,
        PROTO,
        steps_per_cycle=STEPS,
    )
    same = study.results()[0]
    assert same["value"] == 1.0
    assert all(s in (0, None) for s in same["shift_A_steps"].values())
    assert study.entries[0].diagram is study.baseline[0.0]
    assert study.entries[1].diagram is not study.baseline[0.0]


def test_cli_writes_csv_json_and_plots(tmp_path, capsys) -> None:
    """The CSV has one row per (param, value, leg, ξ); JSON results carry the promised keys."""
    out = tmp_path / "s"
    argv = [
        "sensitivity",
        "--leg",
        "0",
        "--leg",
        "11",
        "--param",
        "legs.tilt=10deg",
        "--param",
        "perturbation_scale=2",
        *SMALL,
        "--out",
        str(out),
        "--json",
        "--workers",
        "1",
        "--quiet",
    ]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    keys = {"param", "value", "leg_cm", "A_star", "max_righting_xi", "fractional_cells"}
    assert all(keys <= set(r) for r in result["results"])
    assert [(r["param"], r["leg_cm"]) for r in result["results"]] == [
        ("legs.tilt", 11.0),
        ("perturbation_scale", 0.0),
        ("perturbation_scale", 11.0),
    ]
    assert result["skipped"][0]["param"] == "legs.tilt"
    with (out / "sensitivity.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_HEADER and len(rows) == 1 + 3 * 2
    for name in ("overlay_legs_tilt.png", "overlay_perturbation_scale.png", "tornado.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert json.loads((out / "sensitivity.json").read_text())["results"] == result["results"]


def test_cli_a_star_equals_landscape_diagram(tmp_path, capsys) -> None:
    """A protocol parameter's one value gives the A* of `landscape diagram` with that option."""
    main(
        [
            "sensitivity",
            "--leg",
            "11",
            "--param",
            "perturbation_scale=3",
            *SMALL,
            "--out",
            str(tmp_path / "s"),
            "--json",
            "--workers",
            "1",
            "--quiet",
        ]
    )
    study = json.loads(capsys.readouterr().out)
    main(
        [
            "diagram",
            "--leg",
            "11",
            "--perturbation-scale",
            "3",
            *SMALL,
            "--out",
            str(tmp_path / "d"),
            "--json",
            "--quiet",
        ]
    )
    plain = json.loads(capsys.readouterr().out)
    assert study["results"][0]["A_star"] == plain["A_star"]["11"]


@pytest.mark.parametrize(
    ("param", "message"),
    [
        ("nope=1", "unknown parameter"),
        ("legs.mount=2", "legs.mount"),
        ("module.width=-0.01", "module.width"),
        ("legs.tilt=", "empty"),
        ("friction=0.5", "does not depend on friction"),
        ("period=8", "does not depend on period"),
        ("index_from=middle", "index_from"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path, capsys, param: str, message: str
) -> None:
    """Unknown names, rejected values, empty lists and rollout-independent fields: exit 2."""
    out = tmp_path / "s"
    code = main(["sensitivity", "--leg", "11", "--param", param, *SMALL, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not out.exists()
