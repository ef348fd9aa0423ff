"""Quasi-static robustness margins: the plain cell at the mildest value, the torque margin by
hand, monotone margins on a real cell, and the ``landscape robustness`` command."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from landscape.cli import main
from landscape.efficiency import trial_measures
from landscape.predicted_margins import Evaluator, cell_margins, peak_torques
from landscape.trials import cell_rolls, trial_rollouts
from reduced.experiment.robustness import AXES
from reduced.experiment.robustness_report import CSV_COLUMNS
from reduced.model.floor import FLOOR_FRICTION
from reduced.model.loading import load_robot
from reduced.protocol import Cell, Protocol, p_sr

RTOL_TORQUE = 1e-12  # the same rest torques computed two ways
PROTO = Protocol(trials=3)
CELL = Cell.two_wave(11.0, math.pi / 4, 0.0)
TINY = ["--leg", "11", "--amplitude", "pi/4", "--xi", "0", "--trials", "2"]


@pytest.fixture(scope="module")
def legged():
    return load_robot(None, 0.11)


@pytest.mark.parametrize(
    ("name", "mild"),
    [("roll", 0.0), ("phase", 0.0), ("torque", 1.0), ("slope", 0.0), ("slope-across", 0.0)],
)
@pytest.mark.parametrize("amplitude", [math.pi / 8, math.pi / 4])
def test_mildest_value_is_the_plain_rollout(legged, name: str, mild: float, amplitude: float):
    """0 extra roll, 0 jitter and a level floor give exactly the plain rollout's rolls and
    P_sr of the cell, trial for trial; at full torque so does every trial within the stall
    torque."""
    cell = Cell.two_wave(11.0, amplitude, 0.3)
    plain = cell_rolls(legged, [cell], PROTO).rolls[0]
    (evaluation,) = Evaluator(legged, PROTO, AXES[name])([(cell, mild)])
    if name == "torque":
        within = [v == v for v in evaluation.rolls_per_cycle]
        assert evaluation.p_sr == p_sr(
            [r if ok else 0.0 for r, ok in zip(plain, within, strict=True)]
        )
    else:
        assert evaluation.rolls_per_cycle == plain.tolist()
        assert evaluation.p_sr == p_sr(plain)
        assert evaluation.valid_trials == PROTO.trials


def test_torque_margin_is_the_hand_computation(legged) -> None:
    """The torque margin is the lowest grid fraction f at which the trials whose predicted
    peak rest torque (efficiency.trial_measures) is within f × stall give P_sr ≥ 0.5, the
    others counting 0 rolls; the per-joint peaks agree with that peak."""
    gait = PROTO.gait(CELL)
    _, (runs,) = trial_rollouts(legged, [gait], [CELL], PROTO)
    perts = PROTO.perturbations(CELL)
    peak = [
        trial_measures(legged, gait, r, p)["peak_torque_Nm"]
        for r, p in zip(runs, perts, strict=True)
    ]
    per_joint = peak_torques(legged, gait, runs, PROTO, CELL)
    np.testing.assert_allclose(per_joint.max(axis=1), peak, rtol=RTOL_TORQUE)
    stall = float(legged.effort_limit.max())
    assert np.all(legged.effort_limit == stall)  # one servo type: the scalar peak suffices
    rolls = [r.count.rolls_per_cycle for r in runs]
    axis = AXES["torque"]
    expected = None
    for f in axis.grid():  # mildest (1.0) first
        if p_sr([r if pk <= f * stall else 0.0 for r, pk in zip(rolls, peak, strict=True)]) < 0.5:
            break
        expected = float(f)
    (margin,) = cell_margins(legged, [CELL], PROTO, axis, axis.grid().tolist())
    assert margin.margin == expected
    assert expected is not None and expected < 1.0  # the check bites: some fraction fails


def test_slope_counts_only_inside_the_friction_cone(legged) -> None:
    """On a slope a trial counts only while tan θ ≤ μ·(its friction scale): at 25° every
    trial is outside (μ ≤ 0.44, arctan 0.44 = 23.7°); at 21° exactly the trials whose cone
    is wider (here one of three: arctan μ·scale = 22.1°, 20.5°, 20.4°)."""
    axis = AXES["slope"]
    scales = [q.friction_scale for q in PROTO.perturbations(CELL)]
    inside = [math.tan(math.radians(21.0)) <= FLOOR_FRICTION * f for f in scales]
    assert 0 < sum(inside) < len(inside)  # the check bites both ways
    steep, mild = Evaluator(legged, PROTO, axis)([(CELL, 25.0), (CELL, 21.0)])
    assert steep.valid_trials == 0 and steep.p_sr == 0.0
    assert mild.valid_trials == sum(inside)
    assert [r == r for r in mild.rolls_per_cycle] == inside


@pytest.mark.parametrize("name", ["roll", "phase", "torque", "slope"])
def test_margins_are_monotone_in_the_perturbation(legged, name: str) -> None:
    """On a real cell the rollout's P_sr falls, never rises, with the severity over a sweep of
    a few values, and neither the sweep nor the bisection reports a non-monotone pair."""
    axis = AXES[name]
    values = {
        "roll": [0, 90, 150, 165, 180],
        "phase": [0, 0.5, 1.0, 1.5],
        "torque": [1, 0.6, 0.4, 0.3],
        "slope": [0, 10, 15, 22, 24, 30],
    }[name]
    swept, searched = (cell_margins(legged, [CELL], PROTO, axis, v)[0] for v in (values, None))
    assert swept.non_monotone == [] and searched.non_monotone == []
    order = [e.p_sr for e in sorted(swept.evaluated, key=lambda e: axis.severe * e.value)]
    assert order == sorted(order, reverse=True)
    assert order[0] > order[-1]  # the sweep reaches values that cost righting


@pytest.mark.parametrize(
    "extra",
    [["--axis", "friction"], ["--axis", "slope", "--values", "50"],
     ["--axis", "slope-across", "--values", "-1"],
     ["--axis", "spin"], ["--axis", "torque", "--values", "0"],
     ["--axis", "torque", "--values", "1.5"], ["--axis", "roll", "--values", "-5"],
     ["--axis", "phase", "--values", "4"], ["--axis", "roll", "--amplitude", "3"]],
)  # fmt: skip
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, extra
) -> None:
    """An axis the rollout cannot express (named with the reason), an unknown axis, a value
    outside the axis's domain or an amplitude beyond the joints: exit 2, one line, no file."""
    monkeypatch.chdir(tmp_path)
    assert main(["robustness", *TINY, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    if extra == ["--axis", "friction"]:
        assert "friction" in err[0] and "never slides" in err[0]
    on_grid = ["--amplitudes" if x == "--amplitude" else x for x in extra]
    assert main(["robustness", "--map", "--leg", "0", "--xis", "0", *on_grid]) == 2
    assert list(tmp_path.iterdir()) == []


def test_json_fields(capsys: pytest.CaptureFixture[str]) -> None:
    """--json prints validate robustness's fields, the evaluated values ascending."""
    assert main(["robustness", *TINY, "--axis", "torque", "--values", "1,0.5", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert {"axis", "unit", "meaning", "margin", "censored", "resolution", "range", "evaluated",
            "non_monotone", "cell", "protocol", "elapsed_s"} <= set(r)  # fmt: skip
    assert [e["value"] for e in r["evaluated"]] == [0.5, 1.0]
    assert set(r["evaluated"][0]) == {
        "value", "p_sr", "p_sr_valid", "trials", "valid_trials", "rights", "rolls_per_cycle"
    }  # fmt: skip
    assert r["resolution"] is None and r["cell"]["leg_cm"] == 11.0


def test_map_writes_the_csv_and_the_heatmaps(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--map writes one CSV row per leg and cell with validate's columns and one margin
    heatmap per leg; its JSON lists each leg's margins."""
    argv = ["robustness", "--map", "--leg", "0", "--leg", "11", "--axis", "roll"]
    grid = ["--amplitudes", "pi/4,pi/2", "--xis", "0,0.5", "--trials", "2"]
    assert main([*argv, *grid, "--out", str(tmp_path), "--json", "--quiet"]) == 0
    r = json.loads(capsys.readouterr().out)
    csv = (tmp_path / "robustness_roll.csv").read_text().splitlines()
    assert csv[0] == ",".join(CSV_COLUMNS)
    assert len(csv) == 1 + 2 * 4
    assert {line.split(",")[0] for line in csv[1:]} == {"0", "11"}
    for leg in ("0", "11"):
        png = tmp_path / f"robustness_roll_leg{leg}cm.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [len(m["margins"]) for m in r["maps"]] == [4, 4]
    assert r["maps"][1]["png"].endswith("robustness_roll_leg11cm.png")


def test_unsupported_axis_as_a_subprocess(tmp_path: Path) -> None:
    """Run as a real program, an axis the rollout cannot express exits 2 with one line on
    stderr naming the axis, and writes nothing."""
    argv = [sys.executable, "-m", "landscape", "robustness", "--map", "--axis", "friction"]
    done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, check=False)
    assert done.returncode == 2 and done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1 and "'friction'" in done.stderr
    assert list(tmp_path.iterdir()) == []
