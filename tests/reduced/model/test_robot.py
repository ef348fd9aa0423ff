"""The Pinocchio model: batch kinematics, gravity torques, body length, bring-your-own URDF."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from reduced.errors import InvalidRobot
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel

ATOL_KIN = 1e-12  # [m] and rotation entries
RTOL_FD = 1e-6  # finite-difference gravity torques
G = 9.81  # [m/s^2]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_batch_kinematics_equal_pinocchio(legged: RobotModel, seed: int) -> None:
    """NumPy batch link placements, points and CoM equal Pinocchio's at random shapes."""
    Q = np.random.default_rng(seed).uniform(-2.0, 2.0, (3, legged.n_joints))
    R, p = legged.link_placements_batch(Q)
    pts = legged.body_points_batch(Q)
    com = legged.com_batch(Q)
    for s, q in enumerate(Q):
        R_ref, p_ref = legged.link_placements(q)
        np.testing.assert_allclose(R[s], R_ref, atol=ATOL_KIN)
        np.testing.assert_allclose(p[s], p_ref, atol=ATOL_KIN)
        np.testing.assert_allclose(pts[s], legged.body_points(q), atol=ATOL_KIN)
        np.testing.assert_allclose(com[s], legged.com(q), atol=ATOL_KIN)


def test_points_of_placements_are_shape_point_coordinate(legged: RobotModel) -> None:
    """Points of placements relative to each shape's CoM, for kept rows, are (S, P, 3) and
    equal Pinocchio's body points of those rows less its CoM."""
    Q = np.random.default_rng(4).uniform(-2.0, 2.0, (3, legged.n_joints))
    R, p = legged.link_placements_batch(Q)
    keep = legged.extreme_points[::2]
    pts = legged.points_of_placements(R, p, origin=legged.com_of_placements(R, p), keep=keep)
    assert pts.shape == (len(Q), len(keep), 3)
    for s, q in enumerate(Q):
        expected = legged.body_points(q)[keep] - legged.com(q)
        np.testing.assert_allclose(pts[s], expected, atol=ATOL_KIN)


def test_points_are_box_corners(legged: RobotModel) -> None:
    """Each module box and each leg bar contributes its 8 corners."""
    morph = Morphology.reference(11.0)
    assert len(legged.points_local) == 8 * (morph.n_links + 2 * len(morph.leg_links))


@pytest.mark.parametrize("seed", [0, 1])
def test_gravity_torques_are_potential_gradient(legged: RobotModel, seed: int) -> None:
    """Joint gravity torques equal ∂(M g z_com)/∂q by central differences (head link held)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, legged.n_joints)
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    rot *= np.sign(np.linalg.det(rot))
    tau = legged.gravity_torques(q, rot, gravity=G)
    eps = 1e-6
    fd = []
    for j in range(legged.n_joints):
        dq = np.zeros_like(q)
        dq[j] = eps
        z_plus = legged.com(q + dq, rot)[2]
        z_minus = legged.com(q - dq, rot)[2]
        fd.append(legged.total_mass * G * (z_plus - z_minus) / (2 * eps))
    np.testing.assert_allclose(tau, fd, rtol=RTOL_FD, atol=1e-9)


def test_straight_gravity_torque_closed_form(limbless: RobotModel) -> None:
    """Straight horizontal chain held at the head: joint 1 carries the tail side's weight moment."""
    morph = Morphology.reference(0.0)
    pitch = morph.module.pitch
    tau = limbless.gravity_torques(np.zeros(9), gravity=G)
    moment = sum(morph.link_mass(k) * ((k + 0.5) * pitch - pitch) for k in range(1, 10)) * G
    assert abs(tau[0]) == pytest.approx(moment, rel=1e-12)
    np.testing.assert_allclose(tau[1::2], 0.0, atol=1e-12)  # lateral axes are vertical


def test_body_length_closed_form(limbless: RobotModel, legged: RobotModel) -> None:
    """Straight body length = (n_links − 1)·pitch + module length, legs or not."""
    mod = Morphology.reference().module
    assert limbless.body_length == pytest.approx(9 * mod.pitch + mod.length, abs=1e-12)
    assert legged.body_length == pytest.approx(9 * mod.pitch + mod.length, abs=1e-12)


def test_roles_in_model_order(legged: RobotModel) -> None:
    """Joint roles follow model order head to tail and the vertical_k/lateral_k names."""
    assert legged.roles == Morphology.reference().roles
    assert legged.joint_names[:3] == ("vertical_1", "lateral_1", "vertical_2")


def test_urdf_round_trip_through_bring_your_own(legged: RobotModel, tmp_path: Path) -> None:
    """The generated URDF loaded back as a user's file gives the same model."""
    path = tmp_path / "mine.urdf"
    path.write_text(legged.urdf)
    roles = dict(zip(legged.joint_names, legged.roles, strict=True))
    other = RobotModel.from_urdf(path, roles, base_link="link_0")
    q = np.random.default_rng(5).uniform(-1, 1, 9)
    assert other.total_mass == legged.total_mass
    np.testing.assert_allclose(other.com(q), legged.com(q), atol=ATOL_KIN)
    np.testing.assert_allclose(other.body_points(q), legged.body_points(q), atol=ATOL_KIN)
    assert other.roles == legged.roles


def _renamed(urdf: str) -> tuple[str, dict[str, str]]:
    """The URDF with joints renamed j1…j9 and the matching role map."""
    roles = {}
    for k, name in enumerate(re.findall(r'<joint name="([a-z]+_\d)"', urdf), start=1):
        urdf = urdf.replace(f'name="{name}"', f'name="j{k}"')
        roles[f"j{k}"] = name.split("_")[0]
    return urdf, roles


def test_user_names_need_roles(legged: RobotModel) -> None:
    """Joints named freely load with a role map and fail with a clear error without it."""
    urdf, roles = _renamed(legged.urdf)
    assert RobotModel.from_urdf_text(urdf, roles).roles == legged.roles
    with pytest.raises(InvalidRobot, match="j1"):
        RobotModel.from_urdf_text(urdf)
    missing = dict(roles)
    del missing["j4"]
    with pytest.raises(InvalidRobot, match="joint j4: has no role"):
        RobotModel.from_urdf_text(urdf, missing)
    with pytest.raises(InvalidRobot, match="role 'twist'"):
        RobotModel.from_urdf_text(urdf, {**roles, "j2": "twist"})


def test_not_revolute_rejected(legged: RobotModel) -> None:
    """A prismatic (or fixed) joint is rejected by name."""
    urdf = legged.urdf.replace(
        'name="lateral_2" type="revolute"', 'name="lateral_2" type="prismatic"'
    )
    with pytest.raises(InvalidRobot, match="joint lateral_2: type 'prismatic' is not revolute"):
        RobotModel.from_urdf_text(urdf)


def test_branching_chain_rejected(legged: RobotModel) -> None:
    """A link with two child joints is not a serial chain."""
    extra = (
        '  <link name="spur"><inertial><mass value="0.01"/>'
        '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>\n'
        '  <joint name="vertical_9" type="revolute"><parent link="link_3"/><child link="spur"/>'
        '<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        "</robot>"
    )
    urdf = legged.urdf.replace("</robot>", extra)
    with pytest.raises(InvalidRobot, match="not a serial chain"):
        RobotModel.from_urdf_text(urdf)


def test_base_link_must_be_root(legged: RobotModel) -> None:
    """Naming a link in the middle of the chain as base is an error."""
    with pytest.raises(InvalidRobot, match="link_3"):
        RobotModel.from_urdf_text(legged.urdf, base_link="link_3")


def test_mesh_geometry_rejected(legged: RobotModel) -> None:
    """Mesh collision geometry cannot bound the body and says so."""
    urdf = legged.urdf.replace(
        '<geometry><box size="0.05 0.035 0.035"/></geometry>\n    </collision>',
        '<geometry><mesh filename="a.stl"/></geometry>\n    </collision>',
        1,
    )
    with pytest.raises(InvalidRobot, match="mesh collision geometry"):
        RobotModel.from_urdf_text(urdf)


def test_extreme_points_drop_only_interior_points(legged: RobotModel, limbless: RobotModel) -> None:
    """Legged links lose the leg bars' inner corners; every limbless box corner is kept."""
    assert len(limbless.extreme_points) == len(limbless.points_local)
    assert len(legged.extreme_points) < len(legged.points_local)
