"""Recommended gaits: the cheapest, fastest and most robust righting cell of a diagram."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.table import Diagram
from reduced.experiment.robustness_report import read_margins
from validation.cli import main
from validation.recommend import choices, recommend

AMPS, XIS = np.array([0.5, 0.7]), np.array([0.0, 0.5])


def _diagram() -> Diagram:
    """Leg 11 cm: three cells right; (0.5, 0) does not."""
    p_sr = np.array([[[0.2, 1.0], [1.0, 0.6]]])
    work = np.array([[[9.0, 3.0], [2.0, 2.0]]])  # [J] per righting
    time = np.array([[[9.0, 1.0], [2.0, 3.0]]])  # [s] to right
    measures = {"work_per_righting_J": work, "time_to_right_s": time}
    return Diagram(np.array([11.0]), AMPS, XIS, p_sr, measures=measures)


def _write_margins(folder: Path) -> None:
    head = (
        "leg_cm,A_rad,xi,axis,unit,margin,censored,resolution,evaluations,non_monotone,P_sr_mildest"
    )
    rows = {
        "slope": [(0.5, 0.5, 12.0), (0.7, 0.0, 12.0), (0.7, 0.5, 9.0)],
        "torque": [(0.5, 0.5, 0.5), (0.7, 0.0, 0.4), (0.7, 0.5, 0.3)],
    }
    for axis, cells in rows.items():
        unit = "deg" if axis == "slope" else "fraction of stall"
        lines = [head] + [
            f"11,{a!r},{x!r},{axis},{unit},{m!r},false,1,5,0,1.0" for a, x, m in cells
        ]
        lines.append(f"0,0.5,0.5,{axis},{unit},99,false,1,5,0,1.0")  # another leg: ignored
        (folder / f"robustness_{axis}.csv").write_text("\n".join(lines) + "\n")


def test_cheapest_fastest_and_most_robust(tmp_path: Path) -> None:
    """Only righting cells compete; the cheapest has the least work per righting (a tie goes
    to the smaller amplitude), the fastest the least time; the most robust the steepest slope
    margin, then the lowest torque fraction."""
    _write_margins(tmp_path)
    margins = read_margins(tmp_path, 11.0)
    assert sorted(margins) == ["slope", "torque"]
    picks = recommend(choices(_diagram(), 11.0, margins))
    assert (picks["cheapest"].amplitude, picks["cheapest"].xi) == (0.7, 0.0)  # 2 J, smaller |ξ|
    assert (picks["fastest"].amplitude, picks["fastest"].xi) == (0.5, 0.5)
    robust = picks["most_robust"]
    assert (robust.amplitude, robust.xi) == (0.7, 0.0)  # 12° like (0.5, 0.5), torque 0.4 < 0.5
    assert robust.margins["slope"]["margin"] == 12.0


def test_without_margin_maps_there_is_no_most_robust(tmp_path: Path) -> None:
    """No robustness_<axis>.csv: cheapest and fastest only."""
    picks = recommend(choices(_diagram(), 11.0, read_margins(tmp_path, 11.0)))
    assert picks["most_robust"] is None and picks["cheapest"] is not None


def test_cli_writes_the_json(tmp_path: Path, capsys) -> None:
    """`validate recommend --json` prints and writes recommended_leg<L>cm.json."""
    sim = tmp_path / "sim"
    sim.mkdir()
    d = _diagram()
    rows = ["leg_cm,A_rad,xi,P_sr,work_per_righting_J,time_to_right_s"]
    for j, a in enumerate(AMPS):
        for k, x in enumerate(XIS):
            w = float(d.measures["work_per_righting_J"][0, j, k])
            t = float(d.measures["time_to_right_s"][0, j, k])
            rows.append(f"11,{float(a)!r},{float(x)!r},{float(d.p_sr[0, j, k])!r},{w!r},{t!r}")
    (sim / "diagram.csv").write_text("\n".join(rows) + "\n")
    _write_margins(tmp_path)
    code = main(["recommend", "--leg", "11", "--simulated", str(sim),
                 "--robustness", str(tmp_path), "--json"])  # fmt: skip
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    saved = json.loads((sim / "recommended_leg11cm.json").read_text())
    assert saved["cheapest"] == printed["cheapest"]
    assert printed["most_robust"]["A_rad"] == 0.7 and printed["margin_axes"] == ["slope", "torque"]
    assert math.isclose(printed["fastest"]["median_time_to_right_s"], 1.0)


def test_a_diagram_without_measures_exits_2(tmp_path: Path, capsys) -> None:
    """A sweep from before the measures: exit 2, one line, nothing written."""
    (tmp_path / "diagram.csv").write_text("leg_cm,A_rad,xi,P_sr\n11,0.5,0,1.0\n")
    code = main(["recommend", "--leg", "11", "--simulated", str(tmp_path)])
    assert code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "recommended_leg11cm.json").exists()


def test_a_garbled_margin_map_exits_2_naming_it(tmp_path: Path, capsys) -> None:
    """A margin CSV with a field that is no number stops the command with one line naming
    the file, the line and the column; nothing is written."""
    sim = tmp_path / "sim"
    sim.mkdir()
    (sim / "diagram.csv").write_text(
        "leg_cm,A_rad,xi,P_sr,work_per_righting_J,time_to_right_s\n11,0.5,0.0,1.0,2.0,1.0\n"
    )
    _write_margins(tmp_path)
    path = tmp_path / "robustness_slope.csv"
    path.write_text(path.read_text().replace(",12.0,", ",12..0,", 1))
    code = main(["recommend", "--leg", "11", "--simulated", str(sim),
                 "--robustness", str(tmp_path)])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}: line 2 margin = '12..0'" in err[0]
    assert not (sim / "recommended_leg11cm.json").exists()


@pytest.mark.parametrize("leg", ["-1", "abc"])
def test_bad_leg_exits_2(leg: str, capsys) -> None:
    """A negative or non-numeric --leg: exit 2 with one line."""
    assert main(["recommend", "--leg", leg]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
