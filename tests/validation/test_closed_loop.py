"""Closed-loop righting in PyBullet: seeded tip-overs, the summary, the command's errors."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from reduced.model.robot import RobotModel
from validation.cli import main
from validation.closed_loop import Run, run_baseline, run_controller, summarise
from validation.sim import SimConfig, Simulator
from validation.tipover import KINDS, MAX_SLOPE_RAD, tip_over


def test_tip_overs_are_seeded_and_within_their_ranges() -> None:
    """The same seed and trial give the same tip-over; every kind occurs; slopes stay within
    20° and below the floor's sliding angle; friction within ±30 %."""
    tips = [tip_over(0, k, 0.4) for k in range(60)]
    assert tips == [tip_over(0, k, 0.4) for k in range(60)]
    assert tips != [tip_over(1, k, 0.4) for k in range(60)]
    assert {t.kind for t in tips} == set(KINDS)
    for t in tips:
        assert 0.7 <= t.friction_scale <= 1.3
        slope = math.hypot(t.floor_roll, t.floor_pitch)
        assert slope <= min(MAX_SLOPE_RAD, math.atan(0.4 * t.friction_scale)) + 1e-12
        assert (slope > 0) == (t.kind == "slope")


def _run(tipped: bool, success: bool, ttr: float, cause: str = "ok") -> Run:
    return Run(tipped, 3.0 if tipped else 0.0, success, cause, ttr, 5.0, 2.0, 1.0, 1.2, 1, 0.0)


def test_summary_counts_rates_over_tipped_starts() -> None:
    """Rates and times are over the tipped starts (times over the successes); upright starts
    only count when turned over; failures are counted by cause."""
    runs = [
        _run(True, True, 1.0),
        _run(True, True, 3.0),
        _run(True, False, math.nan, "not-righted"),
        _run(False, True, math.nan),
        _run(False, False, math.nan, "turned-over"),
    ]
    s = summarise(runs, "x_")
    assert s["x_success_rate"] == pytest.approx(2 / 3)
    assert s["x_time_to_right_median_s"] == pytest.approx(2.0)
    assert s["x_time_to_right_p95_s"] == pytest.approx(2.9)
    assert s["x_failures"] == {"not-righted": 1}
    assert s["x_upright_turned_over"] == 1


def test_a_plan_for_another_robot_is_refused(tmp_path: Path, capsys) -> None:
    """``validate righting --plan`` with a plan of another robot exits 2 naming the field."""
    from righting.cli import main as righting_main

    plan = tmp_path / "plan.json"
    assert righting_main(["plan", "--leg", "11", "--out", str(plan)]) == 0
    capsys.readouterr()
    assert main(["righting", "--leg", "0", "--plan", str(plan), "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "urdf_sha256" in err[0]


def test_a_broken_plan_file_exits_2(tmp_path: Path, capsys) -> None:
    """A plan file with a bad field stops the command with one line naming it."""
    from righting.cli import main as righting_main

    plan = tmp_path / "plan.json"
    assert righting_main(["plan", "--leg", "11", "--out", str(plan)]) == 0
    data = json.loads(plan.read_text())
    data["detection"]["dwell_s"] = -1
    plan.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["righting", "--leg", "11", "--plan", str(plan), "--trials", "1"]) == 2
    assert "detection.dwell_s" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("trial", [0, 2, 9])
def test_closed_loop_rights_the_legged_robot(legged: RobotModel, trial: int) -> None:
    """Seeded tip-overs of the 11 cm robot (slope, slope, drop; all inverted after falling):
    the controller rights each and settles, the baseline runs from the very same state."""
    from righting.planner import build_plan

    plan, config = build_plan(legged), SimConfig()
    tip = tip_over(0, trial, config.friction)
    with Simulator(legged, config) as sim:
        mine = run_controller(sim, plan, tip, config)
        base = run_baseline(sim, tip, config, plan.attempts[0].period_s)
    assert mine.started_tipped and base.start_delta_rad == pytest.approx(mine.start_delta_rad)
    assert mine.success and mine.cause == "ok" and mine.attempts >= 1
    assert 0 < mine.time_to_right_s < mine.duration_s and mine.work_J > 0


@pytest.mark.slow
@pytest.mark.parametrize("trial", [0, 9])
def test_closed_loop_rights_the_limbless_robot(limbless: RobotModel, trial: int) -> None:
    """Limbless tip-overs (on its side off a slope, inverted after a drop): righted, settled
    and back in watch with one attempt of the plan's first gait."""
    from righting.planner import build_plan

    plan, config = build_plan(limbless), SimConfig()
    tip = tip_over(0, trial, config.friction)
    with Simulator(limbless, config) as sim:
        mine = run_controller(sim, plan, tip, config)
    assert mine.started_tipped and mine.success and mine.attempts == 1


@pytest.mark.slow
def test_closed_loop_leaves_an_upright_robot_alone(legged: RobotModel) -> None:
    """A push-off the step that lands upright: the controller never acts, no work is done
    beyond holding, and the robot is still upright."""
    from righting.planner import build_plan

    plan, config = build_plan(legged), SimConfig()
    tip = tip_over(0, 1, config.friction)
    with Simulator(legged, config) as sim:
        mine = run_controller(sim, plan, tip, config)
    assert not mine.started_tipped and mine.success and mine.attempts == 0
