"""The NumPy-only kinematics: Pinocchio's placements, the compiled batch, the roll measure."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable

import numpy as np
import pytest

from reduced.model.kinematics import Kinematics, chord_roll, rodrigues
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_angles, rotation_from_up

ATOL_FK = 1e-12  # [m] and rotation entries: the recursion against Pinocchio's
ATOL_KERNEL = 1e-13  # [m] and rotation entries: the same recursion, compiled
ATOL_ROLL = 1e-12  # [rad] two evaluations of the same measure
Z = np.array([0.0, 0.0, 1.0])


def _shape(model: RobotModel, seed: int) -> np.ndarray:
    """Random joint angles [rad], within ±1.5 rad."""
    return np.random.default_rng(seed).uniform(-1.5, 1.5, model.n_joints)


def _rot_x(angle: float) -> np.ndarray:
    return rodrigues(np.array([[1.0, 0.0, 0.0]]), np.array([angle]))[0]


@pytest.mark.parametrize("name", ["limbless", "legged"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_placements_are_pinocchios(request: pytest.FixtureRequest, name: str, seed: int) -> None:
    """From the model's joint frames, the NumPy recursion gives Pinocchio's own link
    rotations and origins (forwardKinematics) for random shapes."""
    model = request.getfixturevalue(name)
    q = _shape(model, seed)
    R, p = Kinematics(*model.joint_frames).placements(q)
    R_ref, p_ref = model.link_placements(q)
    np.testing.assert_allclose(R, R_ref, atol=ATOL_FK, rtol=0)
    np.testing.assert_allclose(p, p_ref, atol=ATOL_FK, rtol=0)


def test_compiled_batch_kernel_is_the_numpy_recursion(legged: RobotModel) -> None:
    """The model's compiled batch placements equal the NumPy recursion shape by shape."""
    Q = np.random.default_rng(7).uniform(-1.5, 1.5, (16, legged.n_joints))
    R, p = legged.link_placements_batch(Q)
    kin = Kinematics(*legged.joint_frames)
    for s, q in enumerate(Q):
        R_s, p_s = kin.placements(q)
        np.testing.assert_allclose(R[s], R_s, atol=ATOL_KERNEL, rtol=0)
        np.testing.assert_allclose(p[s], p_s, atol=ATOL_KERNEL, rtol=0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_chord_roll_is_the_roll_measure(legged: RobotModel, seed: int) -> None:
    """For a random shape and orientation, γ from the world placements, and from the
    head-frame placements with the head-frame up, is reduced.model.roll's γ."""
    rng = np.random.default_rng(seed)
    q = _shape(legged, seed)
    world = rotation_from_up(rng.normal(size=3))
    R, p = legged.link_placements(q)
    expected, _ = roll_angles(world @ R, world @ p[0], world @ p[-1])
    dorsal = np.tile(Z, (len(R), 1))
    in_world = chord_roll(world @ R, world @ p[0], world @ p[-1], Z, dorsal)
    in_head = chord_roll(R, p[0], p[-1], world.T @ Z, dorsal)
    assert in_world == pytest.approx(float(expected), abs=ATOL_ROLL)
    assert in_head == pytest.approx(float(expected), abs=ATOL_ROLL)


@pytest.mark.parametrize("gamma", [0.0, 0.4, math.pi / 2, -2.5, math.pi])
def test_a_straight_body_turned_about_its_axis_rolls_by_that_angle(
    limbless: RobotModel, gamma: float
) -> None:
    """The straight body (axis along x, dorsal up) turned by γ about its own axis has
    γ: the analytic case."""
    R, p = Kinematics(*limbless.joint_frames).placements(np.zeros(limbless.n_joints))
    turn = _rot_x(gamma)
    got = chord_roll(turn @ R, turn @ p[0], turn @ p[-1], Z, np.tile(Z, (len(R), 1)))
    assert math.remainder(got - gamma, 2 * math.pi) == pytest.approx(0.0, abs=ATOL_ROLL)


def test_roll_is_undefined_for_a_vertical_chord_or_cancelling_dorsal_axes(
    limbless: RobotModel,
) -> None:
    """A body standing on end (chord vertical) or whose dorsal axes cancel has no roll."""
    R, p = Kinematics(*limbless.joint_frames).placements(np.zeros(limbless.n_joints))
    stand = rodrigues(np.array([[0.0, 1.0, 0.0]]), np.array([-math.pi / 2]))[0]
    dorsal = np.tile(Z, (len(R), 1))
    assert math.isnan(chord_roll(stand @ R, stand @ p[0], stand @ p[-1], Z, dorsal))
    opposed = dorsal * np.where(np.arange(len(R)) < len(R) // 2, 1.0, -1.0)[:, None]
    assert len(R) % 2 == 0 and math.isnan(chord_roll(R, p[0], p[-1], Z, opposed))


def test_importing_the_kinematics_loads_numpy_and_the_standard_library_only(
    imported_by: Callable[[str], set[str]],
) -> None:
    """Importing reduced.model.kinematics (what the robot runs) adds no module but NumPy's,
    the standard library's and reduced's lazy package modules: no Pinocchio, Numba or
    matplotlib."""
    new = imported_by("import reduced.model.kinematics")
    tops = sorted({m.split(".")[0] for m in new} - set(sys.stdlib_module_names))
    ours = sorted(m for m in new if m.startswith("reduced"))
    assert tops == ["numpy", "reduced"]
    assert ours == ["reduced", "reduced._imports", "reduced.model", "reduced.model.kinematics"]
