"""The ``validate`` command: JSON outputs, GIF, one-line errors with nothing written."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from validation.cli import main

ATOL_ROLLS = 0.05  # the two play the same commands to 1e-15 rad; PyBullet may round apart


def test_run_json(capsys: pytest.CaptureFixture[str]) -> None:
    """``validate run --json`` prints P_sr and per-trial rolls, validity and seeds."""
    code = main(
        ["run", "--leg", "0", "--amplitude", "pi/4", "--trials", "2", "--cycles", "1", "--json"]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["P_sr"] == 1.0
    assert len(data["trials"]) == 2
    assert {"rolls_per_cycle", "valid", "seed"} <= set(data["trials"][0])


def test_run_json_has_the_effort_of_each_trial_and_its_medians(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``validate run --json`` gives each trial's work, peak torque and time to right and the
    cell's medians of them; the text output prints the medians before P_sr."""
    argv = ["run", "--leg", "0", "--amplitude", "pi/4", "--trials", "2", "--cycles", "1"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    measures = ("time_to_right_s", "work_J", "work_to_right_J", "peak_torque_Nm")
    for trial in data["trials"]:
        assert all(trial[name] > 0.0 for name in measures)
        assert trial["work_per_righting_J"] == trial["work_J"]  # one righting in one cycle
    works = sorted(t["work_per_righting_J"] for t in data["trials"])
    assert data["median_work_per_righting_J"] == pytest.approx(sum(works) / 2)
    assert main(argv) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[-2].startswith("medians: work per righting ")


def test_run_shows_tracking_failures(capsys: pytest.CaptureFixture[str]) -> None:
    """Servos with almost no position gain miss the gait: each trial row and the count line say
    ``tracking`` and no trial counts towards P_sr."""
    argv = ["run", "--leg", "0", "--amplitude", "pi/4", "--trials", "2", "--cycles", "1"]
    assert main([*argv, "--kp", "1e-5", "--kd", "0"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert sum("tracking: joint error" in line for line in lines) == 2
    assert lines[-1].startswith("P_sr = nan over 0 valid trials")
    assert lines[-1].endswith("; invalid: 2 tracking")


def test_run_gif(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--gif`` writes an animated GIF of trial 0 of the ``--gif-size`` asked for."""
    from PIL import Image

    gif = tmp_path / "roll.gif"
    argv = ["run", "--amplitude", "pi/4", "--trials", "1", "--cycles", "0.5", "--gif", str(gif)]
    code = main([*argv, "--gif-size", "320x200"])
    assert code == 0
    with Image.open(gif) as image:
        assert image.format == "GIF"
        assert image.size == (320, 200)
        assert image.n_frames == 20  # 2 s at 10 frames per second
    assert str(gif) in capsys.readouterr().out


def test_sidewind_json(capsys: pytest.CaptureFixture[str]) -> None:
    """``validate sidewind --json`` prints the lateral displacement per cycle."""
    code = main(["sidewind", "--leg", "11", "--cycles", "1", "--workers", "1", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert isinstance(data["lateral_bl_per_cycle"], float)
    assert data["A_vert_rad"] == pytest.approx(3.141592653589793 / 9)


def test_sidewind_straight_start_lies_straight_upright(capsys: pytest.CaptureFixture[str]) -> None:
    """The straight start applies to sidewinding's upright start too: it runs, and says so."""
    argv = ["sidewind", "--leg", "11", "--cycles", "0.25", "--trials", "1", "--workers", "1"]
    assert main([*argv, "--start", "straight", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["protocol"]["start"] == "straight"
    assert data["curves"][0]["valid_trials"] == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--amplitude", "quarter"],
        ["run", "--amplitude", "pi/4", "--trials", "0"],
        ["run", "--amplitude", "pi/4", "--friction", "-1"],
        ["run", "--amplitude", "pi/4", "--leg", "-3"],
        ["run", "--amplitude", "pi/4", "--gif", "x.gif", "--gif-size", "640"],
        ["sweep", "--xis", "1:0:0.1"],
        ["sweep", "--amplitudes", "pi/4,abc"],
        ["sidewind", "--a-lat", "1/0"],
        ["compare", "--predicted", "nowhere", "--simulated", "nowhere"],
        ["run", "--leg", "11", "--amplitude", "45", "--trials", "1", "--cycles", "1"],
        ["run", "--leg", "11", "--amplitude", "3", "--trials", "1", "--cycles", "1"],
        ["run", "--leg", "11", "--amplitude", "pi/4", "--period", "1e-9", "--trials", "1"],
        ["sweep", "--leg", "0", "--amplitudes", "15,30", "--xis", "0", "--out", "s"],
        ["sweep", "--leg", "0", "--amplitudes", "pi/4", "--xis", "0", "--period", "0.1"],
        ["sidewind", "--a-lat", "150deg"],
        ["run", "--amplitude", "pi/4", "--replicas", "0"],
        ["run", "--amplitude", "pi/4", "--start", "upright"],
        ["sweep", "--start-phase", "abc"],
        ["sidewind", "--start", "lying"],
    ],
)
def test_bad_input_exits_2_with_one_line(
    argv: list[str],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Bad input: exit status 2, one line on stderr, nothing written."""
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error:")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("argv", "needles"),
    [
        (["--amplitude", "45"], ["±2.094 rad (120.0°)", "did you mean 45deg?"]),
        (["--amplitude", "3"], ["±2.094 rad (120.0°)"]),
        (["--amplitude", "pi/4", "--period", "1e-9"], ["rad/s, above their no-load", "5.969"]),
    ],
)
def test_run_names_the_limit_it_exceeds(
    argv: list[str], needles: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    """An amplitude past the joint limit names the limit (and the degree notation when it is
    above 2π); a gait faster than the servos names both speeds. Exit 2, one line."""
    assert main(["run", "--leg", "11", *argv, "--trials", "1", "--cycles", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    for needle in needles:
        assert needle in err


def test_allow_overspeed_runs_and_marks_the_result(capsys: pytest.CaptureFixture[str]) -> None:
    """--allow-overspeed runs a gait above the servos' no-load speed, warns once on stderr and
    marks the JSON result (peak and no-load speed, overspeed true)."""
    argv = ["run", "--leg", "0", "--amplitude", "pi/4", "--period", "0.5", "--trials", "1"]
    assert main([*argv, "--cycles", "0.5", "--allow-overspeed", "--json"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["overspeed"] is True
    assert data["peak_speed_rad_s"] == pytest.approx(math.pi / 4 * 2 * math.pi / 0.5)
    assert data["peak_speed_rad_s"] > data["no_load_speed_rad_s"]
    assert "warning: peak commanded joint speed" in captured.err


def test_run_within_the_limits_is_not_marked(capsys: pytest.CaptureFixture[str]) -> None:
    """The default period keeps A = π/2 under the no-load speed: overspeed false."""
    argv = ["run", "--leg", "0", "--amplitude", "pi/2", "--trials", "1", "--cycles", "0.25"]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["overspeed"] is False
    assert data["peak_speed_rad_s"] == pytest.approx(math.pi**2 / 4)


def test_sweep_then_compare_with_itself(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A tiny sweep writes its files; comparing it with itself agrees fully."""
    out = tmp_path / "sim"
    argv = "sweep --leg 0 --amplitudes pi/4 --xis 0 --trials 1 --cycles 0.5 --workers 1 --quiet"
    assert main([*argv.split(), "--out", str(out)]) == 0
    assert {"trials.csv", "diagram.csv", "meta.json", "diagram_leg0cm.png"} <= {
        p.name for p in out.iterdir()
    }
    assert {"work_leg0cm.png", "time_leg0cm.png"} <= {p.name for p in out.iterdir()}
    capsys.readouterr()
    assert main(["compare", "--predicted", str(out), "--simulated", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["legs"][0]["same_class"] == 1.0
    assert data["legs"][0]["invalid_by_state"] == {}
    assert (out / "compare_leg0cm.png").exists()


def test_console_script_help() -> None:
    """``python -m validation --help`` runs as a real process and explains the units."""
    done = subprocess.run(
        [sys.executable, "-m", "validation", "run", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "[rad]" in done.stdout and "centimetres" in done.stdout


TINY_SWEEP = ["sweep", "--leg", "0", "--amplitudes", "pi/4", "--xis", "0,1", "--trials", "1"]
TINY_SWEEP += ["--cycles", "0.5", "--workers", "1", "--quiet"]


def test_sweep_into_a_folder_in_use_exits_2_and_writes_nothing(
    holder: subprocess.Popen, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A sweep into a folder another process holds exits 2 with one line naming the folder
    and that process, and writes nothing into it."""
    out = tmp_path / "out"
    assert main([*TINY_SWEEP, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error:")
    assert str(out) in err and f"process {holder.pid}" in err
    assert [p.name for p in out.iterdir()] == [".lock"]


def test_two_sweeps_at_once_store_each_trial_once(tmp_path: Path) -> None:
    """Two ``validate sweep`` processes started at once into one folder: one runs (the other
    exits 2 naming it, or finds the trials done) and the journal holds each trial once."""
    argv = [sys.executable, "-m", "validation", *TINY_SWEEP, "--out", str(tmp_path)]
    procs = [subprocess.Popen(argv, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errors = [proc.communicate(timeout=600)[1] for proc in procs]
    codes = sorted(proc.returncode for proc in procs)
    assert codes in ([0, 0], [0, 2]), errors
    lines = (tmp_path / "trials.csv").read_text().splitlines()
    assert len(lines) == 1 + 2
    if codes == [0, 2]:
        assert any(str(tmp_path) in e and "in use by process" in e for e in errors)


@pytest.fixture(scope="module")
def saved_gait(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The gait.json optimal-gait writes for the limbless robot, ξ = 0, no torque limit."""
    from optimize.cli import main as optimal_gait

    out = tmp_path_factory.mktemp("og")
    argv = ["--leg", "0", "--xi", "0", "--torque-fraction", "none", "--out", str(out), "--quiet"]
    assert optimal_gait(argv) == 0
    return out / "gait.json"


def test_run_gait_plays_a_saved_gait_as_its_cell(
    saved_gait: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``validate run --gait`` plays gait.json with its rollout trials' seeds; a two-wave
    gait gives the rows of ``validate run --amplitude A*`` (same seeds, same trials)."""
    capsys.readouterr()
    record = json.loads(saved_gait.read_text())
    tiny = ["--trials", "1", "--cycles", "1", "--json"]
    assert main(["run", "--gait", str(saved_gait.parent), *tiny]) == 0
    played = json.loads(capsys.readouterr().out)
    assert played["family"] == "two-wave" and played["gait"] == str(saved_gait)
    assert played["period_s"] == record["period_s"]
    assert played["trials"][0]["seed"] == record["trial_seeds"][0]
    amplitude = repr(record["A_star_rad"])
    assert main(["run", "--leg", "0", "--amplitude", amplitude, *tiny]) == 0
    cell = json.loads(capsys.readouterr().out)
    assert played["trials"][0]["seed"] == cell["trials"][0]["seed"]
    assert played["trials"][0]["rolls_per_cycle"] == pytest.approx(
        cell["trials"][0]["rolls_per_cycle"], abs=ATOL_ROLLS
    )


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "case",
    ["missing", "not-json", "no-joint-waves", "other-leg", "with-amplitude", "bad-waves"],
)
def test_bad_gait_file_exits_2_with_one_line(
    case: str, saved_gait: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A missing, non-JSON or incomplete gait file, a robot other than its own, --gait with
    --amplitude, or malformed harmonics: exit 2 and one line on stderr."""
    record = json.loads(saved_gait.read_text())
    extra: list[str] = []
    if case == "missing":
        path = tmp_path / "none.json"
    elif case == "not-json":
        path = _write(tmp_path / "g.json", "{")
    elif case == "no-joint-waves":
        del record["joint_waves"]
        path = _write(tmp_path / "g.json", json.dumps(record))
    elif case == "bad-waves":
        record["joint_waves"]["amplitudes_rad"] = [[0.1, 0.2]]
        path = _write(tmp_path / "g.json", json.dumps(record))
    else:
        path = saved_gait
        extra = ["--leg", "11"] if case == "other-leg" else ["--amplitude", "pi/4"]
    capsys.readouterr()
    assert main(["run", "--gait", str(path), *extra, "--trials", "1", "--cycles", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error:")
