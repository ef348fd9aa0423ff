"""``landscape diagram``: outputs, JSON, bad input, the design chart, a real subprocess."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import pytest

from landscape.cli import main
from reduced.diagram.table import CSV_HEADER

SMALL = ["--amplitudes", "pi/24,pi/4", "--xis", "0,1", "--trials", "1", "--steps-per-cycle", "48"]


def test_diagram_writes_csv_heatmaps_and_json(tmp_path, capsys) -> None:
    """Both legs' cells, A* per leg and ξ, the tidy CSV and one PNG per leg."""
    out = tmp_path / "d"
    code = main(["diagram", "--leg", "0", "--leg", "11", *SMALL, "--out", str(out), "--json"])
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert len(result["cells"]) == 2 * 2 * 2
    assert set(result["cells"][0]) == {"leg_cm", "A", "xi", "P_sr"}
    assert set(result["A_star"]) == {"0", "11"}
    assert result["A_star"]["0"]["0"] == pytest.approx(math.pi / 24)
    with (out / "diagram.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_HEADER
    assert len(rows) == 1 + 8
    for leg in ("0", "11"):
        assert (out / f"heatmap_leg{leg}cm.png").read_bytes()[:4] == b"\x89PNG"


def test_diagram_prints_a_star(tmp_path, capsys) -> None:
    """The readable summary prints A*(ξ) per leg in rad and degrees."""
    assert main(["diagram", "--leg", "0", *SMALL, "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "0.1309 rad (7.5°)" in text
    assert "none" in text


@pytest.mark.parametrize(
    "argv",
    [
        ["--leg", "-2"],
        ["--amplitudes", "pi/0"],
        ["--xis", "1:0:0.1"],
        ["--trials", "0"],
        ["--replicas", "two"],
        ["--amplitudes", "45"],
        ["--amplitudes", "3"],
        ["--workers", "0"],
        ["--leg", "0", "--leg-sweep", "0:11:11"],
        ["--robot", "missing.urdf", "--leg", "3"],
        ["--start", "upright"],
        ["--start-phase", "quarter"],
        ["--start-phase", "1/0"],
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, argv: list[str]) -> None:
    """Bad input: exit status 2, one line on stderr, no output directory."""
    out = tmp_path / "never"
    assert main(["diagram", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("error:")
    assert not out.exists()


def test_amplitude_beyond_the_joint_limit_names_it(tmp_path, capsys) -> None:
    """--amplitudes 45 (radians) is refused with the joint limit and the degree hint."""
    assert main(["diagram", "--leg", "11", "--amplitudes", "15,30", "--xis", "0"]) == 2
    err = capsys.readouterr().err
    assert "±2.094 rad (120.0°)" in err and "did you mean 15deg" in err


def test_replicas_is_an_alias_of_trials(tmp_path, capsys) -> None:
    """--replicas (one release) gives the --trials result and a deprecation note."""
    argv = ["diagram", "--leg", "0", "--amplitudes", "pi/24", "--xis", "0", "--json"]
    assert main([*argv, "--trials", "2", "--out", str(tmp_path / "a")]) == 0
    new = json.loads(capsys.readouterr().out)
    assert main([*argv, "--replicas", "2", "--out", str(tmp_path / "b")]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["cells"] == new["cells"]
    assert new["trials"] == new["replicas"] == 2
    assert "--replicas is deprecated, use --trials" in captured.err


def test_workers_give_the_in_process_rows(tmp_path, capsys) -> None:
    """--workers 2 runs the cells as jobs in 2 processes and writes the same diagram.csv."""
    argv = [
        "diagram",
        "--leg",
        "0",
        "--amplitudes",
        "pi/24,pi/4",
        "--xis",
        "0,0.6",
        "--trials",
        "2",
    ]
    assert main([*argv, "--out", str(tmp_path / "one")]) == 0
    assert main([*argv, "--workers", "2", "--out", str(tmp_path / "two")]) == 0
    one = (tmp_path / "one" / "diagram.csv").read_bytes()
    assert one == (tmp_path / "two" / "diagram.csv").read_bytes()


def test_leg_between_0_and_1_gets_a_note(tmp_path, capsys) -> None:
    """--leg 0.11 is accepted as 0.11 cm, with one note that 11 cm may be meant."""
    argv = ["diagram", "--leg", "0.11", "--amplitudes", "pi/24", "--xis", "0", "--trials", "1"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "0.11 cm — did you mean 11 cm?" in err


def test_leg_sweep_default_folder_is_not_the_diagram_folder(tmp_path, monkeypatch) -> None:
    """Without --out, a design chart goes to ./landscape-design-chart-out and a diagram to
    ./landscape-diagram-out (the rule ./<tool>-<subcommand>-out)."""
    monkeypatch.chdir(tmp_path)
    assert main(["diagram", "--leg-sweep", "0:11:11", *SMALL]) == 0
    assert main(["diagram", "--leg", "0", *SMALL]) == 0
    assert (tmp_path / "landscape-design-chart-out" / "design_chart.csv").exists()
    assert (tmp_path / "landscape-diagram-out" / "diagram.csv").exists()
    assert not (tmp_path / "landscape-diagram-out" / "design_chart.csv").exists()


def test_the_old_default_folder_is_still_found(tmp_path, monkeypatch, capsys) -> None:
    """A ./diagram-out left by 0.2 (and no ./landscape-diagram-out) is written again, with a
    note naming the new default; once the new folder exists it wins."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "diagram-out").mkdir()
    assert main(["diagram", "--leg", "0", *SMALL]) == 0
    assert (tmp_path / "diagram-out" / "diagram.csv").exists()
    assert "./landscape-diagram-out" in capsys.readouterr().err
    (tmp_path / "landscape-diagram-out").mkdir()
    assert main(["diagram", "--leg", "0", *SMALL]) == 0
    assert (tmp_path / "landscape-diagram-out" / "diagram.csv").exists()


def test_diagram_into_a_folder_in_use_exits_2_and_writes_nothing(holder, tmp_path, capsys) -> None:
    """A diagram into a folder another process holds exits 2 with one line naming the folder
    and that process, and writes nothing into it; once free, the same command runs."""
    out = tmp_path / "out"
    argv = ["diagram", "--leg", "0", *SMALL, "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error:")
    assert str(out) in err and f"process {holder.pid}" in err
    assert [p.name for p in out.iterdir()] == [".lock"]
    holder.communicate("\n", timeout=30)
    assert main(argv) == 0
    assert (out / "diagram.csv").exists()


def test_leg_sweep_writes_the_design_chart(tmp_path, capsys) -> None:
    """--leg-sweep writes design_chart.csv/.png and reports A* per swept leg."""
    out = tmp_path / "sweep"
    argv = ["diagram", "--leg-sweep", "0:11:11", *SMALL, "--out", str(out), "--json"]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert [row["leg_cm"] for row in result["design_chart"]] == [0.0, 11.0]
    assert result["design_chart"][0]["A_star_best"] == pytest.approx(math.pi / 24)
    with (out / "design_chart.csv").open() as f:
        header = next(csv.reader(f))
    assert header == ["leg_cm", "A_star_one_shot_rad", "A_star_best_rad", "best_xi"]
    assert (out / "design_chart.png").read_bytes()[:4] == b"\x89PNG"


def test_subprocess_json(tmp_path) -> None:
    """``python -m landscape diagram --json`` as a real process prints one JSON object."""
    argv = [sys.executable, "-m", "landscape", "diagram", "--leg", "0", "--amplitudes", "pi/24"]
    argv += ["--xis", "1", "--trials", "1", "--steps-per-cycle", "48"]
    proc = subprocess.run(
        [*argv, "--out", str(tmp_path), "--json"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["A_star"]["0"]["1"] is None


def test_start_options_reach_the_protocol(tmp_path, capsys) -> None:
    """--start and --start-phase (any angle notation) are the protocol's, in the JSON."""
    argv = ["diagram", "--leg", "11", *SMALL, "--out", str(tmp_path), "--json"]
    assert main([*argv, "--start", "straight", "--start-phase", "90deg"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["protocol"]["start"] == "straight"
    assert data["protocol"]["start_phase"] == pytest.approx(math.pi / 2)
