"""Predicted servo work, peak torque and time to right of quasi-static trials."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from landscape.cli import main
from landscape.diagram import predict_diagram
from landscape.efficiency import trial_measures
from landscape.energy import Shapes, energy
from landscape.rollout import rollout
from reduced.diagram.table import CSV_HEADER, TRIAL_MEASURES, Diagram, cell_median
from reduced.gait import Gait
from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD, Cell, Grid, Perturbation, first_righting_sample

RTOL_LIFT = 1e-3  # quasi-static joint work of a lift without tipping = its ΔU (virtual work)
RTOL_STEP = 0.03  # work at M and 2M shapes per cycle (measured: 1.2–1.7 %)


@dataclass(frozen=True)
class _Lift:
    """One joint bending monotonically from 0 to ``amplitude`` [rad] over half a cycle."""

    joint: int
    amplitude: float
    period: float = 8.0  # [s]
    phase: float = 0.0

    @property
    def omega(self) -> float:
        return 2.0 * math.pi / self.period

    def angles_at_phase(self, psi: np.ndarray, roles: list[str]) -> np.ndarray:
        psi = np.atleast_1d(np.asarray(psi, dtype=float)) + self.phase
        q = np.zeros((len(psi), len(roles)))
        q[:, self.joint] = self.amplitude * 0.5 * (1.0 - np.cos(psi))
        return q

    def angles(self, t: np.ndarray, roles: list[str]) -> np.ndarray:
        return self.angles_at_phase(self.omega * np.atleast_1d(t), roles)


@pytest.mark.parametrize("which", [-1, -2])
@pytest.mark.parametrize("amplitude", [1.0, -1.0])
@pytest.mark.parametrize("model", ["limbless", "legged"])
def test_work_of_a_slow_lift_is_its_potential_energy_gain(
    model: str, amplitude: float, which: int, request
) -> None:
    """One vertical joint lifting an end of the body lying on its back, no tipping: the
    servos' quasi-static work Σ|τ̄ Δq| is the CoM's potential-energy gain m g Δh (the
    torque model and the work integral checked by energy conservation)."""
    robot: RobotModel = request.getfixturevalue(model)
    joint = [i for i, r in enumerate(robot.roles) if r == "vertical"][which]
    gait, still = _Lift(joint, amplitude), Perturbation.none()
    run = rollout(robot, gait, cycles=0.5, perturbation=still, steps_per_cycle=384)
    assert np.ptp(run.gamma) < 1e-9  # it lies on its back throughout
    shapes = Shapes.from_angles(robot, run.shapes(gait, robot.roles, 0.0))
    U = energy(shapes.points, run.up[:, None, :], robot.total_mass)[:, 0]
    work = trial_measures(robot, gait, run, still)["work_J"]
    assert U[-1] > U[0]
    assert work == pytest.approx(U[-1] - U[0], rel=RTOL_LIFT)


def test_a_gait_of_zero_amplitude_does_no_work(legged: RobotModel) -> None:
    """A = 0 holds the body still: no work, and no righting to time or share work over."""
    gait = Gait.two_wave(0.0, 0.0)
    run = rollout(legged, gait)
    values = trial_measures(legged, gait, run, Perturbation.none())
    assert values["work_J"] == 0.0
    assert values["peak_torque_Nm"] > 0.0  # it still holds its own weight
    for name in ("time_to_right_s", "work_to_right_J", "work_per_righting_J"):
        assert math.isnan(values[name])


@pytest.mark.parametrize("model", ["limbless", "legged"])
def test_work_and_time_to_right_of_a_rolling_trial(model: str, request) -> None:
    """A rolling trial: time to right is t at the first counted righting, the work up to it
    is part of the whole, the work per righting is the whole over the rightings, and the work
    hardly depends on the rollout's step."""
    robot: RobotModel = request.getfixturevalue(model)
    cell = Cell.two_wave(0.0, math.pi / 3, 0.0)
    gait, pert = STANDARD.gait(cell), STANDARD.perturbations(cell)[0]
    run = rollout(robot, gait, perturbation=pert)
    values = trial_measures(robot, gait, run, pert)
    first = first_righting_sample(run.gamma)
    assert first is not None
    assert values["time_to_right_s"] == run.t[first]
    assert 0.0 < values["work_to_right_J"] < values["work_J"]
    rightings = abs(run.count.rightings)
    assert values["work_per_righting_J"] == pytest.approx(values["work_J"] / rightings)
    fine = rollout(robot, gait, perturbation=pert, steps_per_cycle=384)
    assert trial_measures(robot, gait, fine, pert)["work_J"] == pytest.approx(
        values["work_J"], rel=RTOL_STEP
    )


def test_predicted_diagram_with_efficiency_writes_the_measures(tmp_path, legged) -> None:
    """With efficiency the diagram holds every trial's measures and the cells' medians, and
    its CSV adds the measure columns; without, the CSV keeps its header exactly."""
    grid = Grid((math.pi / 4, math.pi / 3), (0.0, 0.5))
    d = predict_diagram([(11.0, legged)], grid, efficiency=True)
    assert d.trial_measures.shape == (1, 2, 2, STANDARD.trials, len(TRIAL_MEASURES))
    work = d.trial_measures[0, 1, 0, :, TRIAL_MEASURES.index("work_per_righting_J")]
    assert d.measures["work_per_righting_J"][0, 1, 0] == cell_median(list(work))
    d.write_csv(tmp_path / "with.csv")
    back = Diagram.read_csv(tmp_path / "with.csv")
    np.testing.assert_array_equal(back.measures["work_J"], d.measures["work_J"])
    plain = predict_diagram([(11.0, legged)], grid)
    plain.write_csv(tmp_path / "plain.csv")
    header = (tmp_path / "plain.csv").read_text().splitlines()[0]
    assert header == ",".join(CSV_HEADER)
    np.testing.assert_array_equal(plain.rolls, d.rolls)


def test_efficiency_cli_writes_the_maps_and_refuses_a_design_chart(tmp_path, capsys) -> None:
    """`landscape diagram --efficiency` writes the work and time maps; with --leg-sweep it
    exits 2 with one line."""
    out = tmp_path / "d"
    code = main(
        ["diagram", "--leg", "11", "--amplitudes", "pi/4", "--xis", "0", "--efficiency",
         "--out", str(out), "--quiet"]
    )  # fmt: skip
    assert code == 0
    assert (out / "work_leg11cm.png").exists() and (out / "time_leg11cm.png").exists()
    capsys.readouterr()
    code = main(["diagram", "--leg-sweep", "0:4:4", "--efficiency", "--out", str(tmp_path / "c")])
    assert code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (tmp_path / "c").exists()
