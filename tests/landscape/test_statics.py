"""Floor reactions and joint torques at rest: statics invariants, closed forms and PyBullet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.descent import descend
from landscape.statics import CONTACT_TOL, reaction_shares, rest_torques
from reduced.gait import Gait
from reduced.model.loading import load_robot
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_frame, up_direction
from validation.held_shapes import hold
from validation.sim import SimConfig, Simulator

ATOL_SHARE = 1e-9  # of the weight
ATOL_MOMENT = 1e-7  # [m]: Σ f_i r_i (the plate system's regularisation)
ATOL_PYBULLET = 0.1  # [N·m]: largest joint's model − PyBullet (benchmark: median ≤ 0.067)
ATOL_UP = 0.02  # [unit]: PyBullet's resting up vs the predicted rest state's
REST_SPEED = SimConfig().settle_speed  # [m/s]: at rest, as a trial's settling judges it
SEEDS = [0, 1, 2, 3]


@pytest.fixture(scope="module", params=[0.0, 0.11], ids=["limbless", "legged"])
def model(request: pytest.FixtureRequest) -> RobotModel:
    return load_robot(None, request.param)


def _rest(model: RobotModel, q: np.ndarray, up0: np.ndarray) -> np.ndarray:
    """World up (head frame) of the rest state the shape q descends to from ``up0``."""
    pts = model.body_points(q) - model.com(q)
    d, _, _ = descend(pts[None], -up0[None])
    return -d[0]


@pytest.mark.parametrize("seed", SEEDS)
def test_shares_carry_the_weight_without_moment(model: RobotModel, seed: int) -> None:
    """At an exact rest state of a random shape the shares sum to the weight, put no moment
    about the CoM and sit only on points touching the floor."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, model.n_joints)
    up0 = rng.normal(size=3)
    up = _rest(model, q, up0 / np.linalg.norm(up0))
    pts = model.body_points(q) - model.com(q)
    f = reaction_shares(pts[None], up[None])[0]
    along = pts @ up
    across = pts - np.outer(along, up)
    assert f.sum() == pytest.approx(1.0, abs=ATOL_SHARE)
    np.testing.assert_allclose(f @ across, 0.0, atol=ATOL_MOMENT)
    assert np.all(f[along > along.min() + CONTACT_TOL] == 0.0)


@pytest.mark.parametrize("seed", SEEDS)
def test_three_contacts_share_by_barycentric_coordinates(seed: int) -> None:
    """On three points the shares are determinate: the CoM foot's barycentric coordinates."""
    rng = np.random.default_rng(seed)
    tri = np.column_stack([rng.uniform(-0.2, 0.2, (3, 2)), np.full(3, -0.02)])
    weights = rng.dirichlet(np.ones(3))
    tri[:, :2] -= weights @ tri[:, :2]  # the CoM (origin) projects to Σ w_i p_i
    lifted = np.array([[0.1, 0.1, 0.03], [-0.1, 0.05, 0.01]])
    f = reaction_shares(np.concatenate([tri, lifted])[None], np.array([[0.0, 0.0, 1.0]]))[0]
    np.testing.assert_allclose(f, np.concatenate([weights, [0.0, 0.0]]), atol=ATOL_SHARE)


def test_straight_body_on_its_back_needs_almost_no_torque() -> None:
    """A straight limbless chain lying flat is carried along its whole length: its joints need
    far less than the cantilever (head held, rest hanging) torques."""
    model = load_robot(None, 0.0)
    q = np.zeros(model.n_joints)
    up = np.array([0.0, 0.0, -1.0])  # inverted: dorsal down
    flat = np.abs(rest_torques(model, q[None], up[None])[0]).max()
    hanging = np.abs(model.gravity_torques(q, np.diag([1.0, -1.0, -1.0]))).max()
    assert flat < 0.05 * hanging


@pytest.mark.parametrize(
    ("leg_m", "amplitude", "xi", "phase", "gamma0"),
    [
        (0.0, 0.0736, 0.0, 0.0, math.pi),
        (0.0, 0.0736, 0.0, math.pi / 2, math.pi),
        (0.11, 0.4091, 0.2, 0.0, math.pi),
        (0.11, 0.4091, 0.2, math.pi / 2, 0.0),
        (0.11, 0.4091, 0.2, 3 * math.pi / 2, math.pi),
    ],
)
def test_rest_torques_equal_pybullet_servo_torques(
    leg_m: float, amplitude: float, xi: float, phase: float, gamma0: float
) -> None:
    """A shape held still on PyBullet's floor rests where predicted and its servos pull the
    predicted torques (to ATOL_PYBULLET)."""
    model = load_robot(None, leg_m)
    q = Gait(amplitude, amplitude, xi).angles_at_phase([phase], model.roles)[0]
    R, o = model.link_placements(q)
    up = _rest(model, q, up_direction(gamma0, 0.0, roll_frame(R, o[0], o[-1])))
    with Simulator(model) as sim:
        held = hold(sim, q, up)
    assert held.speed < REST_SPEED
    assert np.linalg.norm(held.up - up) < ATOL_UP
    predicted = rest_torques(model, q[None], up[None])[0]
    assert np.abs(predicted - held.torques).max() < ATOL_PYBULLET
