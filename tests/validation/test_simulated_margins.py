"""Robustness margins: the search on hand-made P_sr, the axes in PyBullet, the command."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.experiment.robustness import AXES, JitteredGait
from reduced.gait import Gait
from reduced.model.floor import GRAVITY
from reduced.model.loading import load_robot
from reduced.protocol import Cell, Perturbation, Protocol
from validation.cli import main
from validation.sim import REVISION, SimConfig, Simulator, gravity
from validation.simulated_margins import axis_jobs, evaluate_value
from validation.state import quat_matrices
from validation.trial_jobs import cell_jobs, run_job

ATOL_ANGLE = 1e-12  # [rad] (and [rad/s]) the same waves evaluated two ways
ATOL_TILT = math.radians(1.0)  # [rad] a body at rest on the floor, its up vs the floor normal
RTOL_SLIDE = 0.02  # sliding acceleration on a frictionless floor vs g sin θ
FRICTIONLESS = 1e-4  # floor μ
STUCK = 1e-3  # [m] drift of a body held by friction over the run
FAST = Protocol(trials=2, cycles=1)
CELL = Cell.two_wave(0.0, math.pi / 4, 0.0)


@pytest.fixture(scope="module")
def limbless():
    return load_robot(None, 0.0)


def test_sim_config_refuses_steep_floors_and_bad_torque_fractions() -> None:
    """SimConfig refuses a floor tilt beyond 45° and a torque fraction outside (0, 1], and its
    fingerprint names the robustness fields only when they are set, and the simulation's
    revision."""
    for fields in ({"floor_roll": math.radians(46)}, {"floor_pitch": -1.0},
                   {"torque_fraction": 0.0}, {"torque_fraction": 1.5}):  # fmt: skip
        with pytest.raises(InvalidValue):
            SimConfig(**fields)
    assert "torque_fraction" not in SimConfig().fingerprint()
    assert set(asdict(SimConfig())) - set(SimConfig().fingerprint()) == {
        "floor_roll",
        "floor_pitch",
        "torque_fraction",
    }
    assert SimConfig().fingerprint()["revision"] == REVISION
    assert SimConfig(torque_fraction=0.5).fingerprint()["torque_fraction"] == 0.5


def test_equal_jitter_offsets_are_a_phase_shift(limbless) -> None:
    """A jittered gait whose joints are all shifted by the same c plays the plain gait of phase
    offset c: the offsets enter each joint's wave argument, angles and velocities alike."""
    roles = limbless.roles
    c, t = 0.3, np.linspace(0.0, 4.0, 17)
    jittered = JitteredGait(math.pi / 4, math.pi / 4, 0.5, offsets=(c,) * len(roles))
    shifted = Gait(math.pi / 4, math.pi / 4, 0.5, phase=c)
    np.testing.assert_allclose(jittered.angles(t, roles), shifted.angles(t, roles), atol=ATOL_ANGLE)
    np.testing.assert_allclose(
        jittered.velocities(t, roles), shifted.velocities(t, roles), atol=ATOL_ANGLE
    )
    assert not np.allclose(
        jittered.angles(t, roles), Gait(math.pi / 4, math.pi / 4, 0.5).angles(t, roles)
    )


# ---- the axes in PyBullet ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "mild"),
    [("slope", 0.0), ("slope-across", 0.0), ("roll", 0.0), ("torque", 1.0), ("phase", 0.0),
     ("friction", SimConfig().friction)],
)  # fmt: skip
def test_unperturbed_value_is_the_plain_cell(limbless, name: str, mild: float) -> None:
    """At the unperturbed value (0° slope or roll, full torque, no jitter, the default μ) every
    trial is the plain cell's trial with the same seed: same rolls, tracking, settling and
    steps."""
    axis = AXES[name]
    plain = [asdict(run_job(j)) for j in cell_jobs(limbless, CELL, FAST, SimConfig())]
    perturbed = [
        asdict(run_job(j)) for j in axis_jobs(limbless, CELL, FAST, SimConfig(), axis, mild)
    ]
    for row in plain + perturbed:
        row.pop("wall_s")
    assert perturbed == plain
    evaluation = evaluate_value(limbless, CELL, FAST, SimConfig(), axis, mild)
    assert evaluation.rolls_per_cycle == [r["rolls_per_cycle"] for r in plain]
    assert evaluation.p_sr == evaluation.p_sr_valid


@pytest.mark.parametrize(
    ("field", "horizontal", "downhill"), [("floor_roll", 1, -1), ("floor_pitch", 0, 1)]
)
def test_tilted_floor_is_tilted(limbless, field: str, horizontal: int, downhill: int) -> None:
    """A straight body on a floor tilted by 20°: its up makes 20° with the up of gravity and its
    roll γ (measured from the floor) stays 0; with μ = 1 > tan 20° it stays put, on a frictionless
    floor it slides downhill (−y for a roll-wise tilt, +x for a pitch-wise one) at g sin θ."""
    theta = math.radians(20.0)
    for mu in (1.0, FRICTIONLESS):
        config = replace(SimConfig(settle_max=0.5), friction=mu, **{field: theta})
        with Simulator(limbless, config) as sim:
            trial = sim.trial(Gait(0.0, 0.0), Perturbation.none(), cycles=0.25, inverted=False)
            _, orientation = sim.p.getBasePositionAndOrientation(
                sim.body, physicsClientId=sim.client
            )
        up = quat_matrices(np.asarray(orientation))[:, 2]
        g_up = -np.asarray(gravity(config)) / GRAVITY
        assert math.acos(float(np.clip(up @ g_up, -1, 1))) == pytest.approx(theta, abs=ATOL_TILT)
        path = trial.com[:, horizontal]
        if mu == 1.0:
            assert np.ptp(path) < STUCK
            assert np.abs(trial.gamma).max() < ATOL_TILT
        else:
            accel = 2 * np.polyfit(trial.t, path, 2)[0]  # [m/s²]
            assert accel == pytest.approx(downhill * GRAVITY * math.sin(theta), rel=RTOL_SLIDE)


# ---- the command ------------------------------------------------------------------------------
TINY = ["--leg", "0", "--amplitude", "pi/4", "--trials", "1", "--cycles", "1", "--workers", "1"]


@pytest.mark.parametrize(
    "extra",
    [["--axis", "slope", "--values", "50"], ["--axis", "friction", "--values", "0"],
     ["--axis", "torque", "--values", "0"], ["--axis", "torque", "--values", "1.5"],
     ["--axis", "wind"], ["--axis", "slope", "--values", "46", "--map", "--out", "maps"]],
)  # fmt: skip
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], extra
) -> None:
    """A slope beyond 45°, μ ≤ 0, a torque fraction ≤ 0 or > 1, an unknown axis: exit status 2,
    one line on stderr, no file or folder made."""
    monkeypatch.chdir(tmp_path)
    argv = ["robustness", *TINY, *extra]
    if "--map" in extra:
        argv = [a for a in argv if a not in ("--amplitude", "pi/4")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error:")
    assert list(tmp_path.iterdir()) == []


def test_json_fields(capsys: pytest.CaptureFixture[str]) -> None:
    """``--json`` prints the axis, unit, margin, resolution, the evaluated values with P_sr and
    trials, the cell and the protocol."""
    assert main(["robustness", *TINY, "--axis", "torque", "--values", "1,0.6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"axis", "unit", "margin", "evaluated", "resolution", "cell", "protocol"} <= set(data)
    assert (data["axis"], data["unit"], data["resolution"]) == ("torque", "fraction of stall", None)
    assert [e["value"] for e in data["evaluated"]] == [0.6, 1.0]
    assert all({"value", "p_sr", "trials"} <= set(e) for e in data["evaluated"])
    assert data["cell"] == {"leg_cm": 0.0, "A_rad": math.pi / 4, "xi": 0.0}
    assert data["protocol"]["trials"] == 1
    assert data["margin"] in (None, 0.6, 1.0)


def test_map_writes_the_csv_and_resumes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--map`` writes one CSV row per cell with its margin and the margin heatmap; a rerun
    with the same settings runs nothing and writes the same CSV."""
    argv = ["robustness", "--leg", "0", "--axis", "roll", "--values", "0,30", "--map"]
    argv += ["--amplitudes", "pi/6,pi/4", "--xis", "0", "--trials", "1", "--cycles", "1"]
    argv += ["--workers", "1", "--out", str(tmp_path), "--json", "--quiet"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    csv = (tmp_path / "robustness_roll.csv").read_text().splitlines()
    assert csv[0].startswith("leg_cm,A_rad,xi,axis,unit,margin")
    assert len(csv) == 3 and first["ran"] == 2
    assert (
        Path(first["png"]) == tmp_path / "robustness_roll_leg0cm.png"
        and Path(first["png"]).stat().st_size
    )
    assert main(argv) == 0
    again = json.loads(capsys.readouterr().out)
    assert (again["ran"], again["resumed"]) == (0, 2)
    assert (tmp_path / "robustness_roll.csv").read_text().splitlines() == csv
