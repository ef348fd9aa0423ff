"""The on-robot controller: NumPy only, its kinematics and roll, and every rule of its states."""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Callable

import numpy as np
import pytest

from reduced.gait import Gait
from reduced.model.kinematics import Kinematics, chord_roll
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_angles, roll_frame, rotation_from_up, up_direction
from righting.controller import Controller, Imu
from righting.plan import Plan

ATOL_FK = 1e-12  # [m] and rotation entries, NumPy FK against Pinocchio
ATOL_ROLL = 1e-9  # [rad]
ATOL_SPEED = 1e-12  # [rad] per tick beyond the speed limit
G = 9.81  # [m/s²]
TICK = 1.0 / 80.0  # [s]


def imu_for(model: RobotModel, q: np.ndarray, gamma: float, noise: float = 0.0, rng=None) -> Imu:
    """The IMU reading of ``model`` at rest in shape q rolled to γ [rad] (gravity noise σ)."""
    R, o = model.link_placements(q)
    up = up_direction(gamma, 0.0, roll_frame(R, o[0], o[-1]))
    g = -G * up
    if noise:
        g = g + noise * rng.normal(size=3)
    return Imu(g, np.zeros(3))


def run(controller: Controller, readings, q: np.ndarray, t0: float = 0.0) -> list:
    """Targets of a run of ticks over the readings (the joints at q throughout)."""
    return [controller.step(imu, q, t0 + k * TICK) for k, imu in enumerate(readings)]


def test_runtime_imports_numpy_only(imported_by: Callable[[str], set[str]]) -> None:
    """Importing the controller pulls in none of Pinocchio, CasADi, PyBullet, Numba, SciPy,
    matplotlib or the toolkit's other packages, and of reduced only its NumPy-only kinematics
    and floor (through the lazy package modules)."""
    new = imported_by("import righting.controller")
    bad = {"pinocchio", "casadi", "pybullet", "numba", "scipy", "matplotlib", "landscape"}
    heavy = sorted(m for m in new if m.split(".")[0] in {*bad, "optimize", "validation"})
    ours = sorted(m for m in new if m.split(".")[0] == "reduced")
    assert heavy == []
    light = ["reduced", "reduced._imports", "reduced.model", "reduced.model.floor"]
    assert ours == sorted([*light, "reduced.model.kinematics"])


def test_reading_a_plan_needs_no_model(plan: Plan, tmp_path) -> None:
    """The robot reads its plan without Pinocchio, CasADi, PyBullet, Numba or SciPy: the plan
    reader's errors come from reduced.errors, whose package imports its model lazily."""
    path = tmp_path / "plan.json"
    plan.save(path)
    code = (
        "import sys\n"
        "from righting.plan import load_plan\n"
        f"load_plan({str(path)!r})\n"
        "bad = {'pinocchio', 'casadi', 'pybullet', 'numba', 'scipy'}\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_numpy_kinematics_matches_pinocchio(plan: Plan, legged: RobotModel, seed: int) -> None:
    """The plan's joint data give the model's own link placements (Pinocchio) to 1e-12."""
    q = np.random.default_rng(seed).uniform(-1.5, 1.5, legged.n_joints)
    robot = plan.robot
    R, p = Kinematics(robot.joint_rotations, robot.joint_translations, robot.joint_axes).placements(
        q
    )
    R_ref, p_ref = legged.link_placements(q)
    np.testing.assert_allclose(R, R_ref, atol=ATOL_FK, rtol=0)
    np.testing.assert_allclose(p, p_ref, atol=ATOL_FK, rtol=0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_chord_roll_is_reduced_roll(legged: RobotModel, seed: int) -> None:
    """γ from head-frame placements and the head-frame up equals reduced.model.roll's γ of the same
    body in the world, for a random head orientation and shape."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, legged.n_joints)
    world = rotation_from_up(rng.normal(size=3))
    R, p = legged.link_placements(q)
    expected, _ = roll_angles(world @ R, world @ p[0], world @ p[-1])
    up = world.T @ np.array([0.0, 0.0, 1.0])
    got = chord_roll(R, p[0], p[-1], up, np.tile([0.0, 0.0, 1.0], (len(R), 1)))
    assert got == pytest.approx(float(expected), abs=ATOL_ROLL)


@pytest.mark.parametrize("xi", [0.0, 0.4, -0.6])
def test_gait_angles_are_the_gait(plan: Plan, legged: RobotModel, xi: float) -> None:
    """The controller's gait equations with the plan's phase indices are reduced.gait's."""
    from tests.righting.conftest import attempt

    a = attempt(xi if xi else 0.0, 0.6)
    phase = np.linspace(0.0, 2.0 * math.pi, 7)
    expected = Gait.two_wave(0.6, a.xi).angles_at_phase(phase, legged.roles)
    np.testing.assert_allclose(Controller(plan).gait_angles(a, phase), expected, atol=1e-14)


def test_nothing_from_upright(plan: Plan, legged: RobotModel) -> None:
    """Upright with a noisy, biased IMU for 20 s the controller never commands anything."""
    rng = np.random.default_rng(0)
    q = np.zeros(legged.n_joints)
    readings = []
    for _ in range(1600):
        imu = imu_for(legged, q, 0.3, 1.0, rng)
        readings.append(Imu(np.asarray(imu.gravity) + 0.3, rng.normal(0.0, 0.05, 3)))
    controller = Controller(plan)
    assert all(target is None for target in run(controller, readings, q))
    assert controller.state == "watch" and controller.events == []


def test_detection_waits_for_the_dwell(plan: Plan, legged: RobotModel) -> None:
    """Tipped for less than the dwell time the controller waits; past it, it takes over."""
    q = np.zeros(legged.n_joints)
    controller = Controller(plan)
    dwell_ticks = round(plan.detection.dwell_s / TICK)
    out = run(controller, [imu_for(legged, q, math.pi)] * (dwell_ticks + 2), q)
    assert all(target is None for target in out[:dwell_ticks])
    assert out[-1] is not None and controller.state == "blend"


def test_noise_around_the_side_does_not_flap(plan: Plan, legged: RobotModel) -> None:
    """On its side (γ = π/2) with gravity noise of 0.25 g the controller takes over once and
    stays in charge: no return to watch, one detection."""
    rng = np.random.default_rng(1)
    q = np.zeros(legged.n_joints)
    readings = [imu_for(legged, q, math.pi / 2, 0.25 * G, rng) for _ in range(400)]
    controller = Controller(plan)
    out = run(controller, readings, q)
    first = next(k for k, target in enumerate(out) if target is not None)
    assert all(target is not None for target in out[first:])
    assert sum("tipped" in text for _, text in controller.events) == 1


def test_blend_respects_the_speed_limit(plan: Plan, legged: RobotModel) -> None:
    """From a bent posture every tick's target moves at most speed_fraction × the no-load
    speed × Δt from the last command (the first from the measured posture), with uneven Δt."""
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.0, 1.0, legged.n_joints)
    controller = Controller(plan)
    limit = plan.speed_fraction * plan.robot.velocity_limit
    t, last, checked = 0.0, q, 0
    for _ in range(300):
        dt = rng.uniform(0.5, 1.5) * TICK
        t += dt
        target = controller.step(imu_for(legged, q, math.pi), q, t)
        if target is None:
            continue
        assert np.all(np.abs(target - last) <= limit * dt + ATOL_SPEED)
        last, checked = target, checked + 1
    assert checked > 100 and controller.state == "roll"


def test_escalates_after_a_stalled_attempt(plan: Plan, legged: RobotModel) -> None:
    """A robot that stays inverted whatever the gait does: after the attempt's stall time the
    controller moves on to the next attempt of the ladder, then wraps round to the first."""
    q = np.zeros(legged.n_joints)
    controller = Controller(plan)
    seen = []
    for k in range(round(12.0 / TICK)):
        controller.step(imu_for(legged, q, math.pi), q, k * TICK)
        if not seen or seen[-1] != controller.attempt:
            seen.append(controller.attempt)
    assert seen[:4] == [None, 0, 1, 0]
    assert any(text.startswith("blend: stalled: attempt 1") for _, text in controller.events)


def test_rights_then_returns_to_neutral_and_lets_go(plan: Plan, legged: RobotModel) -> None:
    """Once upright again it holds, goes back to the neutral posture and returns None."""
    q = np.zeros(legged.n_joints)
    controller = Controller(plan)
    t = 0.0
    for _ in range(round(1.0 / TICK)):  # detected and blending
        t += TICK
        controller.step(imu_for(legged, q, math.pi), q, t)
    targets = []
    for _ in range(round(8.0 / TICK)):
        t += TICK
        targets.append(controller.step(imu_for(legged, q, 0.05), q, t))
    states = [text.split(":")[0] for _, text in controller.events]
    assert states[-2:] == ["recover", "watch"]
    done = next(k for k, target in enumerate(targets) if target is None)
    np.testing.assert_allclose(targets[done - 1], plan.neutral, atol=1e-12)
    assert all(target is None for target in targets[done:])


def test_rolls_the_short_way_from_the_side(plan: Plan, legged: RobotModel) -> None:
    """On either side the gait is played in the direction whose predicted roll (direction ×
    the attempt's roll sign) goes back towards γ = 0: opposite for γ = +π/2 and −π/2."""
    q = np.zeros(legged.n_joints)
    directions = []
    for gamma in (math.pi / 2, -math.pi / 2):
        controller = Controller(plan)
        run(controller, [imu_for(legged, q, gamma)] * 60, q)
        directions.append(int(controller.events[0][1].split("direction ")[1].rstrip(")")))
    sign = plan.attempts[0].roll_sign
    assert [d * sign for d in directions] == [-1, 1]


def test_time_must_increase(plan: Plan, legged: RobotModel) -> None:
    """A tick at a time not after the last one is refused."""
    q = np.zeros(legged.n_joints)
    controller = Controller(plan)
    controller.step(imu_for(legged, q, 0.0), q, 1.0)
    with pytest.raises(ValueError, match="time must increase"):
        controller.step(imu_for(legged, q, 0.0), q, 1.0)
