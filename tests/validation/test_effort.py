"""The servos' work, peak torque and time to right of PyBullet trials against physics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from reduced import protocol
from reduced.gait import Gait
from reduced.model.floor import GRAVITY
from reduced.model.robot import RobotModel
from validation.sim import SimConfig, Simulator

ATOL_WORK_STILL = 1e-3  # [J] work of servos holding a body at rest (contact jitter: 7e-5 J); a
# righting costs ~1 J limbless
RTOL_LIFT = 0.03  # work of a slow lift against its potential-energy gain (contact losses)
RTOL_STEP = 0.03  # work at 240 Hz against 480 Hz physics
LIFT_ANGLE = -1.0  # [rad] of the second-to-last vertical joint: raises the tail modules
LIFT_PERIOD = 8.0  # [s] a slow lift (peak joint speed 0.2 rad/s): no kinetic energy to speak of
MIN_LIFT_GAIN = 0.1  # [J] the lift raises the CoM this much at least (a lift, not a jiggle)


@dataclass(frozen=True)
class Lift:
    """One joint moving 0 → ``angle`` [rad] along a half cosine over ``period`` [s], then held;
    the other joints held straight (a GaitLike for the simulator)."""

    joint: int
    angle: float  # [rad]
    period: float  # [s]
    phase: float = 0.0  # [rad]

    @property
    def omega(self) -> float:
        """2π / period [rad/s]."""
        return 2.0 * math.pi / self.period

    def _progress(self, t: np.ndarray | float) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float)) + self.phase / self.omega
        return np.clip(t / self.period, 0.0, 1.0)

    def angles(self, t: np.ndarray | float, roles: tuple[str, ...]) -> np.ndarray:
        """Joint angles [rad] (len(t), n)."""
        s = self._progress(t)
        q = np.zeros((len(s), len(roles)))
        q[:, self.joint] = self.angle * (1.0 - np.cos(math.pi * s)) / 2.0
        return q

    def velocities(self, t: np.ndarray | float, roles: tuple[str, ...]) -> np.ndarray:
        """Joint velocities [rad/s] (len(t), n)."""
        s = self._progress(t)
        v = np.zeros((len(s), len(roles)))
        v[:, self.joint] = self.angle * math.pi / (2.0 * self.period) * np.sin(math.pi * s)
        return v

    def angles_at_phase(self, phase: np.ndarray | float, roles: tuple[str, ...]) -> np.ndarray:
        """Joint angles [rad] at phases ωt [rad]."""
        return self.angles(np.atleast_1d(phase) / self.omega, roles)

    def peak_speed(self) -> float:
        """Largest commanded speed [rad/s]."""
        return abs(self.angle) * math.pi / (2.0 * self.period)


class CoMProbe:
    """Observer noting Pinocchio's CoM [m] of the simulated state at the gait's first step."""

    every = 10**9  # called at step 0 only

    def __init__(self) -> None:
        self.com: np.ndarray | None = None

    def __call__(self, sim: Simulator, t: float) -> None:
        """Pinocchio's CoM of the PyBullet state now."""
        self.com = pinocchio_com(sim)


def pinocchio_com(sim: Simulator) -> np.ndarray:
    """RobotModel.com (Pinocchio) of the simulated joint angles and head pose [m]."""
    R, o, _ = sim.state.frames()
    return sim.model.com(sim.state.joint_angles(), R[0], o[0])


def _lift(model: RobotModel) -> Lift:
    vertical = [j for j, role in enumerate(model.roles) if role == "vertical"]
    return Lift(vertical[-2], LIFT_ANGLE, LIFT_PERIOD)


@pytest.fixture(scope="module")
def sim(limbless: RobotModel) -> Simulator:
    """A simulator of the limbless robot."""
    with Simulator(limbless) as simulator:
        yield simulator


@pytest.mark.parametrize("inverted", [True, False])
def test_still_body_costs_no_work_and_never_rights(sim: Simulator, inverted: bool) -> None:
    """A zero-amplitude gait held still costs no work (within ATOL_WORK_STILL), and a trial that
    never rights has no time, work to right or work per righting (NaN)."""
    trial = sim.trial(Gait.two_wave(0.0), cycles=1, inverted=inverted)
    assert trial.valid and trial.count.rightings == 0
    assert 0.0 <= trial.work_J < ATOL_WORK_STILL
    assert math.isnan(trial.time_to_right_s)
    assert math.isnan(trial.work_to_right_J)
    assert math.isnan(trial.work_per_righting_J)


def test_slow_lift_work_is_the_potential_energy_gain(sim: Simulator) -> None:
    """Slowly raising the tail with one vertical joint costs the CoM's potential-energy gain
    m g Δh (Pinocchio's CoM of the start and end states), at least that and within RTOL_LIFT."""
    probe = CoMProbe()
    trial = sim.trial(_lift(sim.model), cycles=1, inverted=False, observer=probe)
    gain = sim.model.total_mass * GRAVITY * (pinocchio_com(sim)[2] - probe.com[2])
    assert trial.valid
    assert gain > MIN_LIFT_GAIN
    assert trial.work_J >= gain
    assert trial.work_J == pytest.approx(gain, rel=RTOL_LIFT)


@pytest.mark.parametrize("what", ["lift", "roll"])
def test_work_does_not_depend_on_the_physics_step(limbless: RobotModel, what: str) -> None:
    """The work of a slow lift and of a righting roll (A = π/4, ξ = 0) is the same at 240 and
    480 Hz physics within RTOL_STEP: it is summed every step, not every sample."""
    work = []
    for timestep in (1.0 / 240.0, 1.0 / 480.0):
        with Simulator(limbless, SimConfig(timestep=timestep)) as simulator:
            gait = _lift(limbless) if what == "lift" else Gait.two_wave(math.pi / 4)
            trial = simulator.trial(gait, cycles=1, inverted=what == "roll")
        assert trial.valid
        work.append(trial.work_J)
    assert work[1] == pytest.approx(work[0], rel=RTOL_STEP)


def test_time_to_right_is_the_first_counted_righting(sim: Simulator) -> None:
    """The time to right is the sample at which the count of γ up to it first holds a
    righting (found here by counting every prefix), within one sample; the work to right is
    part of the trial's, and the work per righting is the work over the |rightings|."""
    trial = sim.trial(Gait.two_wave(math.pi / 4), cycles=1)
    assert trial.succeeded()
    counts = [protocol.count_rolls(trial.gamma[: i + 1], 1).rightings for i in range(len(trial.t))]
    first = next(i for i, n in enumerate(counts) if n != 0)
    sample = sim.config.sample_every * sim.config.timestep  # [s]
    assert abs(trial.time_to_right_s - trial.t[first]) <= sample
    assert 0.0 < trial.time_to_right_s < trial.t[-1]
    assert 0.0 < trial.work_to_right_J < trial.work_J
    assert trial.work_per_righting_J == trial.work_J / abs(trial.count.rightings)
    assert 0.0 < trial.peak_torque_Nm <= float(sim.model.effort_limit.max())
