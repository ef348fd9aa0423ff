"""The public-style snake and the centipede tree through every command, end to end: the
summary, the landscape, the predicted diagram, a PyBullet run and the optimal-gait search."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from landscape.cli import main as landscape_main
from optimize.cli import main as optimal_gait_main
from reduced.cli.parser import main as reduced_main
from reduced.protocol import GRID_AMPLITUDES
from validation.cli import main as validate_main

A_STAR_TOL = 1e-9  # [rad] grid amplitudes compared


@pytest.fixture(params=["snake", "centipede"])
def robot_argv(request, snake_file: Path, centipede_files: tuple[Path, Path]) -> list[str]:
    """``--robot`` (and ``--mesh-dir``) options of each test robot."""
    if request.param == "snake":
        return ["--robot", str(snake_file)]
    path, mesh_dir = centipede_files
    return ["--robot", str(path), "--mesh-dir", str(mesh_dir)]


def test_every_command_runs_on_the_test_robots(
    robot_argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """python -m reduced, landscape compute, landscape diagram on a few cells, validate run
    and optimal-gait --xi 0 all succeed on both robots, and their JSON describes the same
    robot (the mass of the summary is the one the simulation and the search ran)."""
    assert reduced_main([*robot_argv, "--urdf", str(tmp_path / "r.urdf"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert landscape_main(["compute", *robot_argv, "--out", str(tmp_path / "lc"), "--json"]) == 0
    computed = json.loads(capsys.readouterr().out)
    argv = ["diagram", *robot_argv, "--amplitudes", "pi/6,pi/3", "--xis", "0,0.4"]
    assert landscape_main([*argv, "--trials", "2", "--out", str(tmp_path / "d"), "--quiet"]) == 0
    capsys.readouterr()
    argv = ["run", *robot_argv, "--amplitude", "pi/4", "--xi", "0", "--trials", "1", "--json"]
    assert validate_main(argv) == 0
    run = json.loads(capsys.readouterr().out)
    argv = [*robot_argv, "--xi", "0", "--out", str(tmp_path / "og"), "--json"]
    assert optimal_gait_main(argv) == 0
    optimum = json.loads(capsys.readouterr().out)
    assert (tmp_path / "r.urdf").exists() and (tmp_path / "og" / "schedule.csv").exists()
    assert computed["mass_kg"] == pytest.approx(summary["mass_kg"])
    assert run["valid_trials"] == 1 and run["trials"][0]["health"] == "ok"
    assert optimum["A_star_rad"] > 0.0 and optimum["rights_in_rollout"]


def test_straight_cylinder_snake_rights_at_every_grid_amplitude(
    snake_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The snake's straight barrier is zero (a neutral rest set), so its rolling gait
    (ξ = 0) rights at every grid amplitude in prediction: A*(0) is the grid's first."""
    argv = ["diagram", "--robot", str(snake_file), "--xis", "0", "--json", "--quiet"]
    assert landscape_main([*argv, "--out", str(tmp_path / "d")]) == 0
    cells = json.loads(capsys.readouterr().out)["cells"]
    assert len(cells) == len(GRID_AMPLITUDES)
    assert all(c["P_sr"] >= 0.5 for c in cells)


@pytest.mark.slow
def test_straight_cylinder_snake_rights_at_every_grid_amplitude_in_pybullet(
    snake_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """In PyBullet too the snake's rolling gait rights at every grid amplitude (60 trials)."""
    argv = ["sweep", "--robot", str(snake_file), "--xis", "0", "--json", "--quiet"]
    assert validate_main([*argv, "--out", str(tmp_path / "s")]) == 0
    summary = json.loads(capsys.readouterr().out)
    (leg,) = summary["legs"]
    assert leg["righting_cells"] == len(GRID_AMPLITUDES)
    assert leg["boundary_A_rad"] == [pytest.approx(float(GRID_AMPLITUDES[0]), abs=A_STAR_TOL)]
