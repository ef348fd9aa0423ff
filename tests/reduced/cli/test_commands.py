"""``python -m reduced``: summary, JSON, URDF output and bad input."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reduced.cli.options import robots_arguments, robots_from_args
from reduced.cli.parser import main
from reduced.model.morphology import Legs, Morphology
from reduced.model.robot import RobotModel


def test_summary_json_fields(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--json prints one object with mass, length, CoM and joints head to tail; URDF written."""
    urdf = tmp_path / "out" / "r.urdf"
    assert main(["--leg", "11", "--urdf", str(urdf), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    ref = RobotModel.from_morphology(Morphology.reference(11.0))
    assert info["mass_kg"] == pytest.approx(ref.total_mass)
    assert info["body_length_m"] == pytest.approx(ref.body_length)
    assert len(info["com_m"]) == 3
    assert [j["name"] for j in info["joints"]] == list(ref.joint_names)
    assert [j["role"] for j in info["joints"]] == list(ref.roles)
    assert urdf.read_text() == ref.urdf


def test_text_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The readable summary names the mass, body length and joint roles."""
    assert main(["--leg", "0", "--urdf", str(tmp_path / "r.urdf")]) == 0
    out = capsys.readouterr().out
    assert "total mass" in out and "750.0 g" in out
    assert "vertical_5" in out and "limbless" in out


def test_robot_toml_and_urdf(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--robot takes a morphology TOML (with --leg overriding its legs) or a URDF."""
    toml = tmp_path / "r.toml"
    toml.write_text(Morphology(n_servos=5, legs=Legs(length=0.05)).to_toml())
    out_urdf = tmp_path / "r.urdf"
    assert main(["--robot", str(toml), "--leg", "0", "--urdf", str(out_urdf), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert len(info["joints"]) == 5 and info["legs"]["links"] == []
    assert main(["--robot", str(out_urdf), "--urdf", str(tmp_path / "again.urdf"), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["mass_kg"] == pytest.approx(info["mass_kg"])


@pytest.mark.parametrize(
    "argv",
    [
        ["--leg", "-2"],
        ["--leg", "eleven"],
        ["--robot", "missing.toml"],
        ["--robot", "x.stl"],
        ["--frobnicate"],
    ],
)
def test_bad_input_exit_2_nothing_written(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Bad input exits 2 with one line on stderr and writes no URDF."""
    urdf = tmp_path / "r.urdf"
    assert main([*argv, "--urdf", str(urdf)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:")
    assert not urdf.exists()


def test_leg_below_1_cm_gets_a_note(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--leg 0.11 is 0.11 cm (accepted) with one note on stderr: did you mean 11 cm?"""
    assert main(["--leg", "0.11", "--urdf", str(tmp_path / "r.urdf"), "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "note: --leg 0.11 cm — did you mean 11 cm?\n"
    assert json.loads(captured.out)["legs"]["length_m"] == pytest.approx(0.0011)


def test_subprocess(tmp_path: Path) -> None:
    """A real ``python -m reduced`` run succeeds, and a bad one exits 2 without a traceback."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[3])}
    ok = subprocess.run(
        [sys.executable, "-m", "reduced", "--leg", "11", "--urdf", "r.urdf"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert ok.returncode == 0, ok.stderr
    assert "URDF written" in ok.stdout and (tmp_path / "r.urdf").exists()
    bad = subprocess.run(
        [sys.executable, "-m", "reduced", "--leg", "x"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    limit = subprocess.run(
        [sys.executable, "-m", "landscape", "compute", "--leg", "11", "--amplitude", "45"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert limit.returncode == 2 and limit.stderr.count("\n") == 1
    assert "did you mean 45deg?" in limit.stderr and not (tmp_path / "landscape-out").exists()


def test_robots_from_args_defaults_and_labels(tmp_path: Path) -> None:
    """One robot per --leg, the protocol's legs by default, a robot file's own legs otherwise."""
    parser = argparse.ArgumentParser()
    robots_arguments(parser)
    default = robots_from_args(parser.parse_args([]))
    assert [leg for leg, _ in default] == [0.0, 11.0]
    assert default[1][1].morphology == Morphology.reference(11.0)
    chosen = robots_from_args(parser.parse_args(["--leg", "5.5", "--leg", "0"]))
    assert [leg for leg, _ in chosen] == [5.5, 0.0]
    toml = tmp_path / "r.toml"
    toml.write_text(Morphology(legs=Legs(length=0.07)).to_toml())
    [(leg, model)] = robots_from_args(parser.parse_args(["--robot", str(toml)]))
    assert leg == 7.0 and model.leg_cm == 7.0
    urdf = tmp_path / "r.urdf"
    urdf.write_text(model.urdf)
    [(leg, mine)] = robots_from_args(parser.parse_args(["--robot", str(urdf)]))
    assert leg == 0.0 and mine.morphology is None
