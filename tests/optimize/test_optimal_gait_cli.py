"""The optimal-gait command: outputs, schedule, JSON, and one-line errors."""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from optimize.cli import main
from reduced.gait import Gait
from reduced.joint_waves import JointWaves, read_gait_file
from reduced.model.loading import load_robot
from reduced.protocol import SUCCESS_P_SR, TRIALS, p_sr

ATOL_DEG = 1e-3  # [deg] schedule.csv is written with 3 decimals
RATE = 20.0  # [Hz]
ATOL_A = 1e-12  # [rad] the reported A* is the gait's own amplitude (and its seeds')
FIELDS = (
    "family",
    "A_star_rad",
    "xi",
    "rights_in_rollout",
    "joint_waves",
    "leg_cm",
    "robot_sha256",
)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("og")
    args = ["--leg", "11", "--xi", "0", "--torque-fraction", "none", "--rate", str(RATE)]
    return _json_run([*args, "--out", str(out)]), out


def _json_run(argv: list[str]) -> dict:
    from contextlib import redirect_stdout
    from io import StringIO

    buf = StringIO()
    with redirect_stdout(buf):
        assert main([*argv, "--json"]) == 0
    lines = buf.getvalue().splitlines()
    assert len(lines) == 1
    return json.loads(lines[0])


def test_json_has_the_promised_fields(run: tuple[dict, Path]) -> None:
    """--json prints one object with family, A_star_rad, xi, rights_in_rollout."""
    record, _ = run
    for field in FIELDS:
        assert field in record
    assert record["family"] == "two-wave"
    assert record["rights_in_rollout"] is True
    assert record["P_sr"] == pytest.approx(p_sr(record["trial_rolls_per_cycle"]))
    assert len(record["trial_seeds"]) == len(record["trial_rolls_per_cycle"]) == TRIALS
    assert record["replica_seeds"] == record["trial_seeds"]  # the 0.1.0 name, one release
    assert record["P_sr"] >= SUCCESS_P_SR
    assert record["parameters"]["A_rad"] == pytest.approx(record["A_star_rad"], abs=ATOL_A)
    assert record["A_star_deg"] == pytest.approx(math.degrees(record["A_star_rad"]))


def test_schedule_plays_the_optimum_in_degrees(run: tuple[dict, Path]) -> None:
    """schedule.csv: time at the rate, one column per servo, the gait's angles in degrees."""
    record, out = run
    model = load_robot(None, 0.11)
    with (out / "schedule.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["time_s", "vertical_1_deg", "lateral_1_deg"]
    assert rows[0] == ["time_s", *(f"{name}_deg" for name in model.joint_names)]
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(np.diff(data[:, 0]), 1.0 / RATE, atol=1e-4)
    assert data[-1, 0] == pytest.approx(record["period_s"])
    expected = np.degrees(Gait.two_wave(record["A_star_rad"], 0.0).angles(data[:, 0], model.roles))
    np.testing.assert_allclose(data[:, 1:], expected, atol=ATOL_DEG)


def test_gait_json_and_plots_are_written(run: tuple[dict, Path]) -> None:
    """gait.json holds the same optimum and the robot it is for; both plots exist."""
    record, out = run
    saved = json.loads((out / "gait.json").read_text())
    assert saved["A_star_rad"] == record["A_star_rad"]
    model = load_robot(None, 0.11)
    assert saved["leg_cm"] == 11.0 and saved["robot_sha256"] == model.urdf_sha256
    for name in ("joint_angles.png", "barrier.png"):
        assert (out / name).stat().st_size > 1000


def test_joint_waves_of_gait_json_replay_the_schedule(run: tuple[dict, Path]) -> None:
    """The per-joint harmonics in gait.json give schedule.csv's angles (what validate plays)."""
    _, out = run
    waves = JointWaves.from_dict(json.loads((out / "gait.json").read_text())["joint_waves"])
    data = np.loadtxt(out / "schedule.csv", delimiter=",", skiprows=1)
    model = load_robot(None, 0.11)
    played = np.degrees(waves.angles(data[:, 0], model.roles))
    np.testing.assert_allclose(played, data[:, 1:], atol=ATOL_DEG)


def test_gait_json_names_the_digest_as_plan_json_and_reads_back(run: tuple[dict, Path]) -> None:
    """gait.json holds the URDF's digest as urdf_sha256 (and, one release, robot_sha256); the
    reader validate run --gait uses takes the folder and gives the same waves and digest."""
    record, out = run
    model = load_robot(None, 0.11)
    assert record["urdf_sha256"] == record["robot_sha256"] == model.urdf_sha256
    back = read_gait_file(out)
    assert back["urdf_sha256"] == model.urdf_sha256 and back["A_star_rad"] == record["A_star_rad"]
    assert back["joint_waves"] == JointWaves.from_dict(record["joint_waves"])


def test_text_output_prints_a_star_once(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The summary states A* on one line only (the two-wave A is not repeated)."""
    argv = ["--leg", "0", "--xi", "0", "--torque-fraction", "none", "--out", str(tmp_path)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    a_star = json.loads((tmp_path / "gait.json").read_text())["A_star_rad"]
    assert text.count(f"{a_star:.4f} rad") == 1
    assert "A_rad" not in text


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bars_of_scan_nlp_refinement(
    quiet: bool, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """On a terminal, stderr shows a bar for the scan, the NLPs and the refinement rounds;
    --quiet silences them."""
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    argv = ["--leg", "0", "--xi", "0", "--torque-fraction", "none", "--out", str(tmp_path)]
    assert main([*argv, "--json"] + ["--quiet"] * quiet) == 0
    shown = [stage in err.getvalue() for stage in ("scan", "NLP", "refinement")]
    assert shown == [not quiet] * 3


@pytest.mark.parametrize(
    "argv",
    [
        ["--xi", "abc"],
        ["--torque-fraction", "2"],
        ["--family", "zigzag"],
        ["--leg", "-3"],
        ["--rate", "0"],
        ["--robot", "missing.urdf"],
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Bad input exits 2 with one line on stderr and writes nothing."""
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error:")
    assert not out.exists()


def test_ipopt_failure_is_one_line_with_status(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An infeasible torque limit ends with exit 2, one line: the limit against the torque the
    best gait without it needs, and IPOPT's status; no traceback."""
    out = tmp_path / "out"
    argv = ["--leg", "11", "--xi", "0", "--torque-fraction", "0.01", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "IPOPT" in err and "Traceback" not in err
    assert "torque limit 0.01 × stall" in err and "needs" in err and "× stall" in err
    assert not out.exists()


def test_console_script_runs_as_a_subprocess(tmp_path: Path) -> None:
    """python -m optimize prints one JSON object for the limbless robot."""
    cmd = [
        sys.executable,
        "-m",
        "optimize",
        "--leg",
        "0",
        "--xi",
        "0",
        "--torque-fraction",
        "none",
        "--out",
        str(tmp_path),
        "--json",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["rights_in_rollout"] is True
    assert (tmp_path / "schedule.csv").exists()


def test_validate_is_a_deprecated_alias_without_pybullet(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--validate still writes the gait, adds no trials, and names the command that plays it."""
    argv = ["--leg", "0", "--xi", "0", "--torque-fraction", "none", "--out", str(tmp_path)]
    record = _json_run([*argv, "--validate"])
    assert "validation" not in record and (tmp_path / "gait.json").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"note: --validate is deprecated: run `validate run --gait {tmp_path}/gait.json`"
    ]


@pytest.mark.parametrize(
    "argv",
    [
        pytest.param(["--xi", "0"], id="xi-0"),
        pytest.param([], id="grid-of-xi", marks=pytest.mark.slow),  # 20 s on 2 cores
    ],
)
def test_default_options_return_a_gait_for_11cm_legs(argv: list[str], tmp_path: Path) -> None:
    """With the default torque limit (the servo's stall torque, under which the seed paper's
    robot rights at π/4) the 11 cm robot gets a righting gait that holds it."""
    record = _json_run(["--leg", "11", *argv, "--out", str(tmp_path)])
    stall = float(load_robot(None, 0.11).effort_limit.max())
    assert record["torque_limit_Nm"] == pytest.approx(stall)
    assert record["rights_in_rollout"] is True and record["torque_within_limit_in_rollout"]
    assert record["A_star_rad"] <= math.pi / 4


def test_torque_limit_of_a_fifth_of_stall_is_held_on_every_trial(tmp_path: Path) -> None:
    """Limbless, ξ = 0, limit 1/5 of stall: the optimum rights and the peak torque over its
    trials' rest states is within the limit, which sets A* (the free optimum's small wave
    cantilevers the body and needs about twice the limit)."""
    record = _json_run(
        ["--leg", "0", "--xi", "0", "--torque-fraction", "0.2", "--out", str(tmp_path)]
    )
    assert record["rights_in_rollout"] is True
    stall = float(load_robot(None, 0.0).effort_limit.max())
    assert record["torque_limit_Nm"] == pytest.approx(0.2 * stall)
    assert record["torque_within_limit_in_rollout"] is True
    assert record["torque_peak_Nm"] <= record["torque_limit_Nm"]
    assert max(record["torque_peak_per_joint_Nm"]) == pytest.approx(record["torque_peak_Nm"])
    assert record["torque_binds"] is True
