"""The optimal-gait command: outputs, schedule, JSON, and one-line errors."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from optimize.cli import main
from reduced.gait import Gait
from reduced.protocol import SUCCESS_P_SR, TRIALS, p_sr
from reduced.robot import load_robot

ATOL_DEG = 1e-3  # [deg] schedule.csv is written with 3 decimals
RATE = 20.0  # [Hz]
ATOL_A = 1e-12  # [rad] the reported A* is the gait's own amplitude (and its seeds')
FIELDS = ("family", "A_star_rad", "xi", "rights_in_rollout")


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
    assert record["P_sr"] == pytest.approx(p_sr(record["replica_rolls_per_cycle"]))
    assert len(record["replica_seeds"]) == len(record["replica_rolls_per_cycle"]) == TRIALS
    assert record["P_sr"] >= SUCCESS_P_SR
    assert record["parameters"]["A_rad"] == pytest.approx(record["A_star_rad"], abs=ATOL_A)
    assert record["A_star_deg"] == pytest.approx(math.degrees(record["A_star_rad"]))


def test_schedule_plays_the_optimum_in_degrees(run: tuple[dict, Path]) -> None:
    """schedule.csv: time at the rate, one column per servo, the gait's angles in degrees."""
    record, out = run
    model = load_robot(None, 0.11)
    with (out / "schedule.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["time_s", *model.joint_names]
    data = np.array(rows[1:], dtype=float)
    np.testing.assert_allclose(np.diff(data[:, 0]), 1.0 / RATE, atol=1e-4)
    assert data[-1, 0] == pytest.approx(record["period_s"])
    expected = np.degrees(Gait.two_wave(record["A_star_rad"], 0.0).angles(data[:, 0], model.roles))
    np.testing.assert_allclose(data[:, 1:], expected, atol=ATOL_DEG)


def test_gait_json_and_plots_are_written(run: tuple[dict, Path]) -> None:
    """gait.json holds the same optimum; both plots exist."""
    record, out = run
    saved = json.loads((out / "gait.json").read_text())
    assert saved["A_star_rad"] == record["A_star_rad"]
    for name in ("joint_angles.png", "barrier.png"):
        assert (out / name).stat().st_size > 1000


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


@pytest.mark.slow
def test_validate_runs_pybullet_trials(tmp_path: Path) -> None:
    """--validate adds the PyBullet trials' rolls per cycle and P_sr."""
    pytest.importorskip("validation.sim", reason="validation package not available")
    argv = ["--leg", "11", "--xi", "0", "--torque-fraction", "none", "--out", str(tmp_path)]
    record = _json_run([*argv, "--validate"])
    assert len(record["validation"]["rolls_per_cycle"]) == record["validation"]["trials"]


def test_default_torque_limit_is_held_on_every_replica(tmp_path: Path) -> None:
    """Limbless, ξ = 0, default limit (1/5 of stall): the optimum rights and the peak torque
    over its replicas' rest states is within the limit, which sets A* (the free optimum's
    small wave cantilevers the body and needs about twice the limit)."""
    record = _json_run(["--leg", "0", "--xi", "0", "--out", str(tmp_path)])
    assert record["rights_in_rollout"] is True
    stall = float(load_robot(None, 0.0).effort_limit.max())
    assert record["torque_limit_Nm"] == pytest.approx(0.2 * stall)
    assert record["torque_within_limit_in_rollout"] is True
    assert record["torque_peak_Nm"] <= record["torque_limit_Nm"]
    assert max(record["torque_peak_per_joint_Nm"]) == pytest.approx(record["torque_peak_Nm"])
    assert record["torque_binds"] is True
