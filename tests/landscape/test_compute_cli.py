"""``landscape compute``: files, summary fields, JSON output, bad input, and a real subprocess."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from landscape.barrier import straight
from landscape.cli import main
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel

FILES = [
    "landscape.csv",
    "rest_states.csv",
    "barriers.csv",
    "summary.json",
    "straight_landscape.png",
    "gait_landscape.png",
    "energy_map.png",
    "barrier_phase.png",
]
PHASES = 8


@pytest.fixture(scope="module")
def legged_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """One `landscape compute --leg 11` run with few phases, and what it printed."""
    out = tmp_path_factory.mktemp("legged") / "out"
    from contextlib import redirect_stdout
    from io import StringIO

    buf = StringIO()
    with redirect_stdout(buf):
        code = main(
            ["compute", "--leg", "11", "--phases", str(PHASES), "--grid", "5000", "--out", str(out)]
        )
    assert code == 0
    return out, buf.getvalue()


def test_compute_writes_every_file(legged_run: tuple[Path, str]) -> None:
    """CSV tables, summary.json and the four PNG plots are written to --out."""
    out, _ = legged_run
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
    assert all((out / name).stat().st_size > 0 for name in FILES)


def test_summary_json_holds_the_documented_fields(legged_run: tuple[Path, str]) -> None:
    """summary.json has mass, the straight barrier and rest states, and the gait minimum."""
    out, _ = legged_run
    info = json.loads((out / "summary.json").read_text())
    model = RobotModel.from_morphology(Morphology.reference(11.0))
    assert info["mass_kg"] == pytest.approx(model.total_mass)
    assert info["straight"]["barrier_J"] == pytest.approx(straight(model).barrier.barrier_J)
    kinds = {s["kind"] for s in info["straight"]["rest_states"]}
    assert {"upright", "inverted"} <= kinds
    for s in info["straight"]["rest_states"]:
        assert set(s) >= {"kind", "energy_J", "roll_rad"}
    assert 0 <= info["gait"]["min_barrier_phase_rad"] < 2 * math.pi
    assert info["gait"]["min_barrier_J"] < info["straight"]["barrier_J"]


def test_csv_tables_are_tidy(legged_run: tuple[Path, str]) -> None:
    """landscape.csv has 360 rolls for the straight body and for each phase."""
    out, _ = legged_run
    with (out / "landscape.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["shape", "phase_rad", "gamma_rad", "energy_J", "pitch_rad"]
    assert len(rows) == 360 * (1 + PHASES)
    with (out / "barriers.csv").open() as fh:
        barriers = list(csv.DictReader(fh))
    assert len(barriers) == 1 + PHASES and barriers[0]["shape"] == "straight"


def test_summary_is_printed_readably(legged_run: tuple[Path, str]) -> None:
    """The printed summary gives mass, rest states, the barrier in J, mJ and mm, the gait min."""
    _, text = legged_run
    for piece in (
        "total mass 792.1 g",
        "upright",
        "inverted",
        "856.5 mJ",
        "CoM lift 110.2 mm",
        "minimum barrier",
    ):
        assert piece in text


def test_json_flag_prints_the_summary(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """--json prints one JSON object equal to summary.json."""
    out = tmp_path / "o"
    assert (
        main(
            [
                "compute",
                "--phases",
                "2",
                "--grid",
                "2000",
                "--amplitude",
                "45deg",
                "--out",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads((out / "summary.json").read_text())
    assert printed["gait"]["A_lat_rad"] == pytest.approx(math.pi / 4)


@pytest.mark.parametrize(
    "argv",
    [
        ["--leg", "-1"],
        ["--amplitude", "pi/x"],
        ["--phases", "0"],
        ["--phases", "two"],
        ["--xi", "nan"],
        ["--robot", "missing.urdf"],
        ["--grid", "10"],
        ["--leg", "11", "--amplitude", "45"],
        ["--leg", "11", "--amplitude", "3"],
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """Bad input: exit status 2, one line on stderr, no output directory."""
    out = tmp_path / "never"
    assert main(["compute", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_amplitude_beyond_the_joint_limit_names_it(tmp_path: Path, capsys) -> None:
    """landscape compute --amplitude 45 names the ±120° joint limit and suggests 45deg."""
    assert main(["compute", "--leg", "11", "--amplitude", "45", "--out", str(tmp_path / "n")]) == 2
    err = capsys.readouterr().err
    assert "±2.094 rad" in err and "did you mean 45deg?" in err


def test_compute_runs_as_a_subprocess(tmp_path: Path) -> None:
    """`python -m landscape compute --leg 0 --json` works as a real process."""
    out = tmp_path / "sub"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "landscape",
            "compute",
            "--leg",
            "0",
            "--phases",
            "4",
            "--grid",
            "2000",
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["mass_kg"] == pytest.approx(0.75)
    assert info["straight"]["barrier_J"] == pytest.approx(
        0.75 * 9.81 * 0.035 * (math.sqrt(2) - 1) / 2, abs=1e-12
    )
