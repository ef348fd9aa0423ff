"""Real robots' URDFs: a modular snake and a centipede tree made into the normal form."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import coal
import numpy as np
import pinocchio as pin
import pybullet as pb
import pytest

from landscape.barrier import straight
from reduced.cli.parser import main
from reduced.errors import InvalidRobot
from reduced.model.import_options import parse_lock
from reduced.model.imported import import_file, import_urdf
from reduced.model.robot import RobotModel
from reduced.model.shapes import CYLINDER_SIDES, SPHERE_SUPPORT_ERROR, shape_points

ATOL_MASS = 1e-9  # [kg]
ATOL_INERTIA = 1e-9  # [kg·m²]
ATOL_KIN = 1e-9  # [m]
ATOL_BARRIER = 1e-9  # [J]


@pytest.fixture(scope="module")
def snake(snake_file: Path) -> RobotModel:
    """The 16-joint snake, imported."""
    return RobotModel.from_urdf(snake_file)


@pytest.fixture(scope="module")
def centipede(centipede_files: tuple[Path, Path]) -> RobotModel:
    """The centipede, imported with its mesh folder."""
    path, mesh_dir = centipede_files
    return RobotModel.from_urdf(path, mesh_dir=mesh_dir)


@pytest.mark.parametrize("n_joints", [5, 14, 15, 16])
@pytest.mark.parametrize("first", ["lateral", "vertical"])
def test_snake_roles_inferred(
    robots: ModuleType, n_joints: int, first: str, tmp_path: Path
) -> None:
    """The snake's roles come from its axes, whatever its length and first role."""
    path = tmp_path / "s.urdf"
    path.write_text(robots.snake_urdf(n_joints, first))
    model = RobotModel.from_urdf(path)
    assert dict(zip(model.joint_names, model.roles, strict=True)) == robots.snake_roles(
        n_joints, first
    )


def test_snake_fixed_joints_merged(snake: RobotModel) -> None:
    """Fixed joints merge into 17 bodies; the dummies' masses are kept as given (0 and 1 kg)."""
    assert snake.n_links == 17 and snake.n_joints == 16
    assert snake.total_mass == pytest.approx(17 * 0.16 + 1.0, abs=ATOL_MASS)
    assert snake.link_masses[-1] == pytest.approx(0.16 + 1.0, abs=ATOL_MASS)


def test_snake_link_frames_have_dorsal_z(snake: RobotModel) -> None:
    """Every link's z is the base link's z at q = 0, though the user's module frames turn."""
    rots, _ = snake.link_placements(np.zeros(16))
    np.testing.assert_allclose(rots, np.broadcast_to(np.eye(3), rots.shape), atol=ATOL_KIN)


def test_snake_kinematics_match_the_users_urdf(snake: RobotModel, snake_file: Path) -> None:
    """The normal form's CoM equals Pinocchio's of the user's file at random shapes (reversed
    joints read −q of the user's)."""
    user = pin.buildModelFromUrdf(str(snake_file), pin.JointModelFreeFlyer())
    data = user.createData()
    reversed_ = {"joint_2", "joint_3", "joint_6", "joint_7", "joint_10", "joint_11"}
    reversed_ |= {"joint_14", "joint_15"}
    q = np.random.default_rng(3).uniform(-1.0, 1.0, 16)
    q_user = pin.neutral(user)
    for name, angle in zip(snake.joint_names, q, strict=True):
        q_user[user.joints[user.getJointId(name)].idx_q] = -angle if name in reversed_ else angle
    com_user = pin.centerOfMass(user, data, q_user)
    np.testing.assert_allclose(snake.com(q), com_user, atol=ATOL_KIN)


def test_import_is_idempotent(snake: RobotModel, legged: RobotModel) -> None:
    """The normal form and the generated URDF come back unchanged."""
    assert import_urdf(snake.urdf).urdf == snake.urdf
    assert import_urdf(legged.urdf).urdf == legged.urdf


def test_straight_cylinder_snake_is_one_neutral_set(robots: ModuleType, tmp_path: Path) -> None:
    """A straight chain of coaxial cylinders rests on one neutral set with zero barrier."""
    path = tmp_path / "s.urdf"
    path.write_text(robots.snake_urdf(16, tail_dummy=False))
    analysis = straight(RobotModel.from_urdf(path))
    flat = [s for s in analysis.states if s.kind != "end"]
    assert len(flat) == 1 and len(flat[0].faces) == CYLINDER_SIDES and flat[0].neutral
    assert flat[0].height_m == pytest.approx(robots.RADIUS, abs=1e-12)  # exact, not the 32-gon's
    assert analysis.barrier.barrier_J == pytest.approx(0.0, abs=ATOL_BARRIER)


def test_centipede_spine_and_locked_legs(robots: ModuleType, centipede: RobotModel) -> None:
    """The default spine is the 8 spine joints; 36 leg joints are locked, their mass kept."""
    assert centipede.joint_names == tuple(f"spine_{k}" for k in range(1, robots.SEGMENTS + 1))
    assert (
        dict(zip(centipede.joint_names, centipede.roles, strict=True)) == robots.centipede_roles()
    )
    legs = (robots.SEGMENTS + 1) * 2 * (0.01 + 0.008)
    body = 0.1 + robots.SEGMENTS * 0.12
    assert centipede.total_mass == pytest.approx(legs + body, abs=ATOL_MASS)


def test_centipede_lock_angle_moves_the_legs(centipede_files: tuple[Path, Path]) -> None:
    """Locking the knees at another angle moves the leg tips, not the mass."""
    path, mesh_dir = centipede_files
    bent = RobotModel.from_urdf(path, mesh_dir=mesh_dir, lock=parse_lock("knee_3_l=0.8"))
    straight_legs = RobotModel.from_urdf(path, mesh_dir=mesh_dir)
    assert bent.total_mass == pytest.approx(straight_legs.total_mass, abs=ATOL_MASS)
    assert not np.allclose(bent.points_local, straight_legs.points_local)


def test_pybullet_masses_and_inertias_equal_pinocchio(
    centipede: RobotModel, snake: RobotModel, tmp_path: Path
) -> None:
    """PyBullet's link masses and inertia tensors (about the link CoM, link axes) equal
    Pinocchio's for both imported robots, the massless dummy root included."""
    for model in (snake, centipede):
        path = tmp_path / "r.urdf"
        path.write_text(model.urdf)
        client = pb.connect(pb.DIRECT)
        try:
            body = pb.loadURDF(
                str(path), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
            )
            for k in range(model.n_links):
                info = pb.getDynamicsInfo(body, k - 1, physicsClientId=client)
                rot = np.array(pb.getMatrixFromQuaternion(info[4])).reshape(3, 3)
                tensor = rot @ np.diag(info[2]) @ rot.T
                inertia = model.pin_model.inertias[k + 1]
                assert info[0] == pytest.approx(inertia.mass, abs=ATOL_MASS)
                np.testing.assert_allclose(tensor, inertia.inertia, atol=ATOL_INERTIA)
                np.testing.assert_allclose(info[3], inertia.lever, atol=ATOL_KIN)
        finally:
            pb.disconnect(client)


def test_centipede_mesh_points_are_hull_vertices(centipede: RobotModel) -> None:
    """The head's OBJ wedge adds its 5 hull vertices; each shank STL its 8."""
    head = centipede.chain.link_points[0]
    assert len(head) == 8 + 5 + 2 * (8 + 8)  # box, wedge, two thigh boxes and shank meshes


def test_sphere_sampling_error_bound() -> None:
    """The sphere sampling's support is below the exact one by at most the documented bound."""
    points = shape_points(coal.Sphere(1.0), "test")
    dirs = np.random.default_rng(0).normal(size=(20000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    support = (dirs @ points.T).max(axis=1)
    assert np.all(support <= 1.0 + 1e-12)
    assert 1.0 - support.min() <= SPHERE_SUPPORT_ERROR


def test_cylinder_sampling_error_bound() -> None:
    """The cylinder's support error is at most r (1 − cos(π/n)) and reached."""
    points = shape_points(coal.Cylinder(0.5, 2.0), "test")
    bound = 0.5 * (1 - math.cos(math.pi / CYLINDER_SIDES))
    ang = np.concatenate([np.linspace(0, 2 * math.pi, 3601), [math.pi / CYLINDER_SIDES]])
    dirs = np.column_stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)])
    error = 0.5 - (dirs @ points.T).max(axis=1)
    assert error.max() == pytest.approx(bound, rel=1e-9)
    assert np.all(error >= -1e-12)


def test_capsule_points_span_its_length() -> None:
    """A capsule's samples reach ±(half length + radius) along its axis (coal's lz: 0.3 m)."""
    points = shape_points(coal.Capsule(0.1, 0.3), "test")
    assert points[:, 2].max() == pytest.approx(0.25) and points[:, 2].min() == pytest.approx(-0.25)


def _one_error_line(argv: list[str], capsys: pytest.CaptureFixture[str], tmp_path: Path) -> str:
    assert main([*argv, "--urdf", str(tmp_path / "out.urdf")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:")
    return err[0]


def test_prismatic_spine_exits_2(
    robots: ModuleType,
    centipede_files: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A spine with a prismatic joint exits 2 with one line naming it."""
    good, mesh_dir = centipede_files
    path = good.with_name("prismatic.urdf")
    path.write_text(robots.centipede_urdf(spine_prismatic=True))
    argv = ["--robot", str(path), "--mesh-dir", str(mesh_dir)]
    line = _one_error_line(argv, capsys, tmp_path)
    assert "joint spine_4" in line and "prismatic" in line


def test_role_not_inferable_exits_2(
    robots: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A joint whose axis is the body axis exits 2 naming the joint and its axis."""
    path = tmp_path / "s.urdf"
    path.write_text(robots.snake_urdf(6).replace('<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>', 1))
    line = _one_error_line(["--robot", str(path)], capsys, tmp_path)
    assert "joint joint_1" in line and "axis (1 0 0)" in line


def test_missing_mesh_exits_2(
    centipede_files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A mesh that is not found exits 2 with one line naming the file."""
    path, _ = centipede_files
    line = _one_error_line(["--robot", str(path)], capsys, tmp_path)
    assert "package://centipede/meshes/shank.stl" in line


def test_spine_option_must_be_a_chain(
    centipede_files: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--spine naming joints off one chain exits 2."""
    path, mesh_dir = centipede_files
    argv = ["--robot", str(path), "--mesh-dir", str(mesh_dir)]
    line = _one_error_line([*argv, "--spine", "spine_1,hip_3_l"], capsys, tmp_path)
    assert "hip_3_l" in line


def test_placeholder_warnings_one_line_per_kind(snake_file: Path) -> None:
    """The snake's 0 kg and 1 kg unit-inertia links give one warning line each, as a real
    subprocess prints them."""
    run = subprocess.run(
        [sys.executable, "-m", "reduced", "--robot", str(snake_file), "--urdf", "/dev/null"],
        capture_output=True,
        text=True,
        check=True,
    )
    warnings = [line for line in run.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 2
    assert "0 kg" in warnings[0] and "dummy_root" in warnings[0]
    assert "unit inertia" in warnings[1] and "tail_dummy" in warnings[1]
    assert "16 revolute joints" in run.stdout


def test_dorsal_axis_override_changes_the_roles(robots: ModuleType, snake_file: Path) -> None:
    """With the base's y as dorsal, the snake's vertical and lateral roles swap."""
    model = RobotModel.from_urdf(snake_file, dorsal_axis=np.array([0.0, 1.0, 0.0]))
    swap = {"vertical": "lateral", "lateral": "vertical"}
    assert dict(zip(model.joint_names, model.roles, strict=True)) == {
        k: swap[v] for k, v in robots.snake_roles().items()
    }


def test_unknown_lock_name_rejected(centipede_files: tuple[Path, Path]) -> None:
    """Locking a spine joint is an error naming it."""
    path, mesh_dir = centipede_files
    with pytest.raises(InvalidRobot, match="joint spine_2: is in the spine"):
        import_file(path, mesh_dir, lock={"spine_2": 0.1})
