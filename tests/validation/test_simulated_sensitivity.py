"""``validate sensitivity``: per-value sweeps, resume, the boundary subset, bad input."""

from __future__ import annotations

import json
import math
from dataclasses import fields

import pytest

from reduced.experiment.params import SIMULATION_FIELDS, parse_param
from reduced.experiment.sensitivity import Variant
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol
from validation.cli import main
from validation.sim import SimConfig
from validation.simulated_sensitivity import boundary_cells

TINY = [
    "--leg",
    "0",
    "--amplitudes",
    "pi/24",
    "--xis",
    "0",
    "--trials",
    "1",
    "--cycles",
    "0.5",
    "--workers",
    "1",
    "--quiet",
]


def test_simulation_fields_are_simconfig_fields() -> None:
    """reduced.experiment.params knows every SimConfig field by name (it cannot import
    validation)."""
    assert tuple(f.name for f in fields(SimConfig)) == SIMULATION_FIELDS


def test_tiny_study_writes_one_sweep_per_value_and_resumes(tmp_path, capsys) -> None:
    """The baseline's value reuses DIR/baseline; another value has its folder; a rerun runs
    no trial again and reports the same results."""
    out = tmp_path / "sim"
    argv = ["sensitivity", "--param", "friction=0.4,0.8", *TINY, "--out", str(out), "--json"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["baseline", "friction=0.8"]
    assert [r["value"] for r in first["results"]] == [0.4, 0.8]
    assert set(first["results"][0]["A_star"]) == {"0"}
    for name in ("sensitivity.csv", "sensitivity.json", "overlay_friction.png", "tornado.png"):
        assert (out / name).exists()
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert again["results"] == first["results"]
    meta = json.loads((out / "friction=0.8" / "meta.json").read_text())
    assert meta["summary"]["ran"] == 0


def test_boundary_cells_are_within_one_step_of_the_predicted_a_star() -> None:
    """Per ξ, the predicted A* cell and its neighbours in A; none where nothing rights."""
    amps = tuple(math.pi / 24 * k for k in range(1, 7))
    grid = Grid(amps, (0.0, 0.5))
    model = RobotModel.from_morphology(Morphology.reference(11))
    variant = Variant("legs.tilt", 0.1, 11.0, 11.0, model, Protocol())
    predicted = {
        "baseline": [],
        "results": [
            {
                "param": "legs.tilt",
                "value": 0.1,
                "leg_cm": 11.0,
                "A_star": {"0": amps[3], "0.5": None},
            }
        ],
    }
    cells = boundary_cells(predicted, variant, grid, parse_param("legs.tilt=0.1"))[11.0]
    assert [(c.amplitude, c.xi) for c in cells] == [(amps[2], 0.0), (amps[3], 0.0), (amps[4], 0.0)]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--param", "nope=1"], "unknown parameter"),
        (["--param", "friction=-1"], "friction"),
        (["--param", "legs.mount=0.5", "--boundary", "missing-dir"], "sensitivity.json"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, extra, message) -> None:
    """Unknown names, values the settings reject and a missing prediction: exit 2, one line."""
    out = tmp_path / "sim"
    code = main(["sensitivity", *extra, *TINY, "--leg", "11", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
