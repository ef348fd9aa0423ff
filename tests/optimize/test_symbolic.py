"""The CasADi kinematics against Pinocchio, the roll frame and finite differences."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from landscape.energy import height
from optimize.symbolic import SymbolicRobot
from reduced.model.loading import load_robot
from reduced.model.roll import roll_frame, up_direction

ATOL_KIN = 1e-10  # [m] and [-]: symbolic vs Pinocchio
ATOL_TORQUE = 1e-10  # [N·m]
ATOL_TORQUE_FD = 1e-7  # [N·m] finite differences of the virtual work
FD_STEP = 1e-6  # [rad]
RTOL_FD = 1e-6  # relative to the largest derivative
BETA = 800.0  # [1/m]
SEEDS = [0, 1, 2]
LEGS_M = [0.0, 0.11]


@pytest.fixture(scope="module", params=LEGS_M, ids=["limbless", "legged"])
def robot(request: pytest.FixtureRequest) -> SymbolicRobot:
    return SymbolicRobot(load_robot(None, request.param))


def _q(robot: SymbolicRobot, seed: int) -> np.ndarray:
    m = robot.model
    return np.random.default_rng(seed).uniform(m.joint_lower, m.joint_upper)


def _up(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rot = Rotation.random(random_state=seed).as_matrix()
    return rot, rot.T @ np.array([0.0, 0.0, 1.0])


@pytest.mark.parametrize("seed", SEEDS)
def test_placements_com_points_equal_pinocchio(robot: SymbolicRobot, seed: int) -> None:
    """Link frames, CoM and bounding points equal Pinocchio's at random configurations."""
    q = _q(robot, seed)
    R, p = (np.array(x) for x in robot.placements(q))
    R_pin, p_pin = robot.model.link_placements(q)
    K = robot.model.n_links
    np.testing.assert_allclose(R.reshape(3, K, 3).transpose(1, 0, 2), R_pin, atol=ATOL_KIN)
    np.testing.assert_allclose(p.T, p_pin, atol=ATOL_KIN)
    np.testing.assert_allclose(np.array(robot.com(q)).ravel(), robot.model.com(q), atol=ATOL_KIN)
    np.testing.assert_allclose(np.array(robot.points(q)), robot.model.body_points(q), atol=ATOL_KIN)


@pytest.mark.parametrize("seed", SEEDS)
def test_roll_frame_and_up_equal_reduced(robot: SymbolicRobot, seed: int) -> None:
    """The symbolic roll frame and up direction equal reduced.model.roll's for random shapes."""
    q = _q(robot, seed)
    R_pin, p_pin = robot.model.link_placements(q)
    expected = roll_frame(R_pin, p_pin[0], p_pin[-1])
    got = [np.array(v).ravel() for v in robot.frame(q)]
    for g, e in zip(got, expected, strict=True):
        np.testing.assert_allclose(g, e, atol=ATOL_KIN)
    gamma, theta = 2.1, -0.4
    u = np.array(robot.up(q, gamma, theta)).ravel()
    np.testing.assert_allclose(u, up_direction(gamma, theta, expected), atol=ATOL_KIN)


@pytest.mark.parametrize("seed", SEEDS)
def test_gravity_torques_equal_pinocchio(robot: SymbolicRobot, seed: int) -> None:
    """The hanging-chain torques equal Pinocchio's generalized gravity for a random head pose."""
    q = _q(robot, seed)
    rot, u = _up(seed + 10)
    tau = np.array(robot.gravity_torques(q, u)).ravel()
    np.testing.assert_allclose(tau, robot.model.gravity_torques(q, rot), atol=ATOL_TORQUE)


@pytest.mark.parametrize("seed", SEEDS)
def test_smooth_height_bounds_exact_height(robot: SymbolicRobot, seed: int) -> None:
    """h ≤ h_β ≤ h + log(n)/β against the exact support function of landscape.energy."""
    q = _q(robot, seed)
    _, u = _up(seed + 20)
    pts = robot.model.body_points(q) - robot.model.com(q)
    exact = float(height(pts[None], u[None])[0, 0])
    smooth = float(robot.height(q, u, BETA))
    assert exact <= smooth <= exact + robot.smoothing_bound(BETA)


def _central_difference(f: ca.Function, x: np.ndarray) -> np.ndarray:
    cols = []
    for k in range(len(x)):
        e = np.zeros_like(x)
        e[k] = FD_STEP
        cols.append((np.array(f(x + e)).ravel() - np.array(f(x - e)).ravel()) / (2 * FD_STEP))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("what", ["com", "points", "height", "supported_torques"])
def test_casadi_jacobians_equal_finite_differences(
    robot: SymbolicRobot, seed: int, what: str
) -> None:
    """CasADi's Jacobians in q equal central finite differences (seeded configurations)."""
    q = _q(robot, seed)
    _, u = _up(seed + 30)
    x = ca.SX.sym("x", robot.model.n_joints)
    expr = {
        "com": robot.com(x),
        "points": ca.vec(robot.points(x)),
        "height": robot.height(x, u, BETA),
        "supported_torques": robot.supported_torques(x, u, BETA),
    }[what]
    f = ca.Function("f", [x], [expr])
    jac = np.array(ca.Function("j", [x], [ca.jacobian(expr, x)])(q))
    fd = _central_difference(f, q)
    np.testing.assert_allclose(jac, fd, atol=RTOL_FD * max(1.0, np.abs(fd).max()))


@pytest.mark.parametrize("seed", SEEDS)
def test_supported_torques_equal_virtual_work(robot: SymbolicRobot, seed: int) -> None:
    """Supported torques are the q-derivative of gravity's potential minus the reactions' work.

    Independent of the moment sums in the code: with the reactions w_i·M·g·u frozen, the
    torque τ_j = ∂/∂q_j [g Σ m_k u·c_k − M g Σ w_i u·p_i] (head link fixed), by finite
    differences of Pinocchio's link placements and bounding points.
    """
    m = robot.model
    q = _q(robot, seed)
    _, u = _up(seed + 40)
    contact = robot.contact_index
    pts0 = m.body_points(q)[contact] - m.com(q)
    depth = -(pts0 @ u)
    w = np.exp(BETA * (depth - depth.max()))
    w /= w.sum()
    masses = m.link_masses
    levers = np.array([m.pin_model.inertias[k + 1].lever for k in range(m.n_links)])

    def work(qq: np.ndarray) -> float:
        R, p = m.link_placements(qq)
        centres = np.einsum("kij,kj->ki", R, levers) + p
        potential = 9.81 * masses @ (centres @ u)
        return potential - m.total_mass * 9.81 * w @ (m.body_points(qq)[contact] @ u)

    fd = np.array(
        [(work(q + FD_STEP * e) - work(q - FD_STEP * e)) / (2 * FD_STEP) for e in np.eye(len(q))]
    )
    tau = np.array(robot.supported_torques(q, u, BETA)).ravel()
    np.testing.assert_allclose(tau, fd, atol=ATOL_TORQUE_FD)
