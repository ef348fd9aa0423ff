"""Rest states of the smooth landscape: closed forms, tracking, and the exact energy."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from landscape.energy import Shapes, height
from optimize.rest_branches import BETA, RestCalculus, track
from optimize.symbolic import SymbolicRobot
from reduced.gait import Gait
from reduced.model.loading import load_robot

RTOL_CLOSED_FORM = 1e-9  # relative to the largest entry
ATOL_GRAD = 1e-7  # [m/rad] stationarity of a tracked rest state
NEIGHBOURHOOD = 0.1  # [rad] radius of the exact-minimum check
SEEDS = [0, 1, 2]


@pytest.fixture(scope="module", params=[0.0, 0.11], ids=["limbless", "legged"])
def calc(request: pytest.FixtureRequest) -> RestCalculus:
    return RestCalculus(SymbolicRobot(load_robot(None, request.param)))


@pytest.mark.parametrize("seed", SEEDS)
def test_closed_form_derivatives_equal_casadi_ad(calc: RestCalculus, seed: int) -> None:
    """The closed-form ∇f and H of h_β(u(z)) equal CasADi's AD of the height function."""
    m = calc.robot.model
    rng = np.random.default_rng(seed)
    q = rng.uniform(m.joint_lower / 2, m.joint_upper / 2)
    z0 = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(-0.5, 0.5)])
    z = ca.SX.sym("z", 2)
    f = calc.robot.height(q, calc.robot.up(q, z[0], z[1]), calc.beta)
    g_ad, H_ad = (np.array(ca.Function("d", [z], [e])(z0)) for e in ca.hessian(f, z)[::-1])
    _, g, H = (np.array(v) for v in calc.local(q, z0))
    np.testing.assert_allclose(g.ravel(), g_ad.ravel(), atol=RTOL_CLOSED_FORM * np.abs(g_ad).max())
    np.testing.assert_allclose(H, H_ad, atol=RTOL_CLOSED_FORM * np.abs(H_ad).max())


@pytest.mark.parametrize("amplitude", [0.0, 0.05])
def test_tracked_rest_states_are_minima_of_the_exact_energy(
    calc: RestCalculus, amplitude: float
) -> None:
    """Tracked smooth rest states are stationary, and within log(n)/β of an exact local minimum.

    The exact support function (landscape.energy) at the tracked state exceeds its minimum
    over a neighbourhood by at most the smoothing bound.
    """
    m = calc.robot.model
    phases = np.linspace(0.0, math.pi / 2, 7)
    gait = Gait.two_wave(amplitude, 0.3)
    Q = gait.angles_at_phase(phases, m.roles)
    (branch,) = track(
        m, lambda phi: gait.angles_at_phase(phi, m.roles)[None], phases, np.array([math.pi, 0.0])
    )
    assert len(branch.z) == len(phases) and not branch.folds
    shapes = Shapes.from_angles(m, Q)
    dg, dt = np.meshgrid(np.linspace(-1, 1, 21), np.linspace(-1, 1, 21))
    for k, z in enumerate(branch.z):
        _, g, _ = calc.local(Q[k], z)
        assert np.abs(np.array(g)).max() < ATOL_GRAD
        gam, the = z[0] + NEIGHBOURHOOD * dg.ravel(), z[1] + NEIGHBOURHOOD * dt.ravel()
        pts = shapes.points[k : k + 1]
        exact = height(pts, shapes.up(gam, the)[k])[0]
        at = height(pts, shapes.up(z[:1], z[1:])[k])[0, 0]
        assert at - exact.min() <= calc.robot.smoothing_bound(BETA)


def test_straight_body_keeps_its_inverted_rest_state(calc: RestCalculus) -> None:
    """Without a wave the inverted rest state persists through the cycle at γ = π."""
    m = calc.robot.model
    phases = np.linspace(0.0, 2 * math.pi, 13)
    (branch,) = track(
        m, lambda phi: np.zeros((1, len(phi), m.n_joints)), phases, np.array([math.pi - 0.2, 0.1])
    )
    assert not branch.folds
    np.testing.assert_allclose(branch.z[:, 0], math.pi, atol=1e-6)
