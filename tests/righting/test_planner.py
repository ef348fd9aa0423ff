"""The planner's rule on the reference robots, and the ``righting`` command line."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from reduced.model.robot import RobotModel
from righting.cli import main
from righting.plan import load_plan
from righting.planner import MARGIN_RAD, TORQUE_FRACTION, build_plan


@pytest.fixture(scope="module")
def legged_plan(legged: RobotModel):
    """The plan of the 11 cm robot (a second or two)."""
    return build_plan(legged)


def test_first_attempt_is_the_quickest_candidate(legged_plan) -> None:
    """The first attempt has the shortest predicted time to right of all usable candidates."""
    usable = [c for c in legged_plan.table if "A_rad" in c]
    quickest = min(c["time_to_right_s"] for c in usable)
    assert legged_plan.attempts[0].predicted["time_to_right_s"] == quickest


def test_amplitudes_keep_the_margin_and_the_torque(legged_plan, legged: RobotModel) -> None:
    """Every candidate's amplitude is at least A* + margin (or the largest usable one), each
    predicted trial rights there, and its predicted peak torque is within the cap."""
    cap = TORQUE_FRACTION * float(legged.effort_limit.min())
    for c in legged_plan.table:
        if "A_rad" not in c:
            continue
        assert c["A_rad"] >= c["A_star_rad"] - 1e-12
        assert c["P_sr"] == pytest.approx(1.0) and c["peak_torque_Nm"] <= cap
        if c["A_rad"] < c["A_star_rad"] + MARGIN_RAD - 1e-9:
            assert c["A_rad"] == max(
                o["A_rad"] for o in legged_plan.table if o.get("xi") == c["xi"] and "A_rad" in o
            )


def test_ladder_escalates_as_documented(legged_plan) -> None:
    """Second rung: same ξ, larger amplitude; last rung: the first in the other direction;
    every start phase with a prediction of its own."""
    first, second, last = legged_plan.attempts[0], legged_plan.attempts[1], legged_plan.attempts[-1]
    assert second.xi == first.xi and second.A_lat > first.A_lat
    assert (last.direction, last.xi, last.A_lat) == ("reverse", first.xi, first.A_lat)
    assert len({a.strategy for a in legged_plan.attempts}) >= 2  # the other strategy too
    for a in legged_plan.attempts:
        assert len(a.start_phases_rad) == len(a.phase_times_s) >= 1


def test_cli_writes_a_valid_plan(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """``righting plan --leg 11 --out FILE --json`` writes a plan that loads, and says so."""
    out = tmp_path / "plan.json"
    assert main(["plan", "--leg", "11", "--out", str(out), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["file"] == str(out) and result["leg_cm"] == 11
    assert load_plan(out).attempts[0].strategy == result["attempts"][0]["strategy"]


def test_cli_bad_input_is_one_line(tmp_path: Path) -> None:
    """A bad option, run as a real command, exits 2 with one line and writes nothing."""
    out = tmp_path / "plan.json"
    proc = subprocess.run(
        [sys.executable, "-m", "righting", "plan", "--leg", "-3", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_limbless_plan_starts_with_a_wave(limbless: RobotModel) -> None:
    """From the straight start the controller meets, the limbless robot's first attempt is a
    travelling or rolling wave (the one-shot's curl is predicted slower or not to right from a
    side), every one-shot rung starts at ψ = 0, and every deadline is finite."""
    plan = build_plan(limbless)
    assert plan.attempts[0].strategy in ("sequential", "rolling")
    shots = [a for a in plan.attempts if a.strategy == "one-shot"]
    assert all(a.start_phases_rad == (0.0,) for a in shots)
    assert all(math.isfinite(a.deadline_s) for a in plan.attempts)
