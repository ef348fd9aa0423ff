"""The compiled damped Newton on h_β against independent references (NumPy, scipy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.special import logsumexp

from landscape.energy import Shapes
from optimize.newton import local, newton_at
from optimize.rest_branches import BETA, FALL_ROUNDS
from reduced.gait import Gait
from reduced.model.loading import load_robot
from reduced.model.robot import RobotModel
from reduced.model.roll import up_direction

RTOL_HEIGHT = 1e-12  # relative, of f against the NumPy log-sum-exp
STEP_GRAD = 1e-5  # [rad] central-difference step of ∇f
STEP_HESS = 2e-5  # [rad] central-difference step of H
RTOL_GRAD = 1e-6  # relative to the largest entry of ∇f
RTOL_HESS = 1e-4  # relative to the largest entry of H
ATOL_MINIMUM = 1e-6  # [rad] Newton's rest state against scipy's minimiser
START_OFFSET = 0.02  # [rad] both start this far from a rest state
SEEDS = [0, 1, 2]


@pytest.fixture(scope="module", params=[0.0, 0.11], ids=["limbless", "legged"])
def model(request: pytest.FixtureRequest) -> RobotModel:
    return load_robot(None, request.param)


def _reference_height(shapes: Shapes, k: int, z: np.ndarray) -> float:
    """h_β(u(z)) [m] of shape k by scipy's log-sum-exp over the exact up direction."""
    u = up_direction(z[0], z[1], tuple(v[k] for v in shapes.frame))
    return float(logsumexp(-BETA * (shapes.points[k] @ u)) / BETA)


def _arrays(shapes: Shapes) -> tuple[np.ndarray, np.ndarray]:
    frames = np.stack(shapes.frame, axis=1)[None]
    return np.ascontiguousarray(shapes.points[None]), np.ascontiguousarray(frames)


def _local(points: np.ndarray, frame: np.ndarray, z: np.ndarray) -> tuple:
    """The kernel's f [m], ∇f (2,) and H (2, 2) at z [rad]."""
    f, g0, g1, h00, h01, h11 = local(points, frame, z[0], z[1], BETA, np.empty(len(points)))
    return f, np.array([g0, g1]), np.array([[h00, h01], [h01, h11]])


@pytest.mark.parametrize("seed", SEEDS)
def test_local_derivatives_equal_finite_differences(model: RobotModel, seed: int) -> None:
    """The kernel's f is the NumPy log-sum-exp height, and its ∇f and H equal central
    differences of that independent height at random shapes and orientations."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(model.joint_lower / 2, model.joint_upper / 2)
    shapes = Shapes.from_angles(model, q[None])
    points, frames = _arrays(shapes)
    z = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(-0.5, 0.5)])
    f, g, H = _local(points[0, 0], frames[0, 0], z)

    def ref(dz: np.ndarray) -> float:
        return _reference_height(shapes, 0, z + dz)

    assert f == pytest.approx(ref(np.zeros(2)), rel=RTOL_HEIGHT)
    e = np.eye(2)
    g_fd = np.array(
        [(ref(STEP_GRAD * e[i]) - ref(-STEP_GRAD * e[i])) / (2 * STEP_GRAD) for i in range(2)]
    )
    h = STEP_HESS
    H_fd = np.array(
        [
            [
                (
                    ref(h * (e[i] + e[j]))
                    - ref(h * (e[i] - e[j]))
                    - ref(h * (e[j] - e[i]))
                    + ref(-h * (e[i] + e[j]))
                )
                / (4 * h * h)
                for j in range(2)
            ]
            for i in range(2)
        ]
    )
    np.testing.assert_allclose(g, g_fd, atol=RTOL_GRAD * np.abs(g_fd).max())
    np.testing.assert_allclose(H, H_fd, atol=RTOL_HESS * np.abs(H_fd).max())


@pytest.mark.parametrize("phase", [0.0, 1.0, 2.5])
def test_newton_lands_on_the_scipy_minimum(model: RobotModel, phase: float) -> None:
    """From a guess off the inverted rest state of a waving shape, Newton's rest state is
    the minimiser scipy's Nelder–Mead finds on the independent height from the same guess,
    and a minimum (stationary, positive-definite H)."""
    q = Gait.two_wave(0.3, 0.5).angles_at_phase(np.array([phase]), model.roles)
    shapes = Shapes.from_angles(model, q)
    points, frames = _arrays(shapes)
    guess = np.array([[math.pi + START_OFFSET, -START_OFFSET]])
    Z, ok = newton_at(
        points, frames, np.zeros(1, int), np.zeros(1, int), guess, BETA, FALL_ROUNDS + 1
    )
    found = minimize(
        lambda z: _reference_height(shapes, 0, z),
        guess[0],
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-16, "maxiter": 4000},
    )
    assert ok[0] and found.success
    np.testing.assert_allclose(Z[0], found.x, atol=ATOL_MINIMUM)
    _, _, H = _local(points[0, 0], frames[0, 0], Z[0])
    assert np.linalg.eigvalsh(H)[0] > 0
