"""The quasi-static rollout: physics limits, rest states, step convergence, symmetry, γ."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from landscape.descent import RolloutError, descend
from landscape.energy import Shapes, height
from landscape.rollout import STEPS_PER_CYCLE, rollout, rollouts
from reduced.errors import SelfRightError
from reduced.gait import Gait
from reduced.model.roll import roll_angles, rotation_from_up
from reduced.protocol import CYCLES, GRID_AMPLITUDES, Perturbation, perturbation, trial_seed

ATOL_ROLL = 1e-9  # [rad]
ATOL_UP = 1e-8  # unit-vector components
ATOL_MIRROR = 1e-6  # [rad] mirrored runs agree to rounding (the descent's choices are exact)
TILT = 1e-3  # [rad] probe rotation around a rest state
PERTURBED = [perturbation(trial_seed(3, 0.0, 0.0, 0.0, k)) for k in range(3)]


@pytest.fixture(scope="module")
def limbless_rolling(limbless) -> list:
    """Nominal rollouts of the limbless ξ = 0 rolling gait at every grid amplitude."""
    gaits = [Gait.two_wave(float(a), 0.0) for a in GRID_AMPLITUDES]
    return [cell[0] for cell in rollouts(limbless, gaits, [[Perturbation.none()]] * len(gaits))]


@pytest.mark.parametrize("index", range(len(GRID_AMPLITUDES)))
def test_limbless_rolling_gait_rolls_once_per_cycle(limbless_rolling, index: int) -> None:
    """Limbless, ξ = 0: one roll per cycle at every grid amplitude, and after the start-up γ
    follows the gait phase (two more cycles turn γ by 2π each, in the same sense)."""
    run = limbless_rolling[index]
    assert run.rights()
    assert abs(run.count.rolls_per_cycle) == pytest.approx(1.0)
    late = run.phase >= 2.0 * math.pi
    turn = run.gamma[-1] - run.gamma[late][0]
    assert abs(abs(turn) - 4.0 * math.pi) < math.pi / 2.0
    assert np.sign(turn) == np.sign(run.count.rightings)


@pytest.mark.parametrize("pert", [Perturbation.none(), *PERTURBED])
@pytest.mark.parametrize("model", ["limbless", "legged"])
def test_zero_amplitude_never_rolls(model: str, pert: Perturbation, request) -> None:
    """A = 0 keeps the body straight: it settles on its back (γ = π) and stays there."""
    run = rollout(request.getfixturevalue(model), Gait.two_wave(0.0, 0.0), perturbation=pert)
    assert run.count.rightings == 0
    np.testing.assert_allclose(run.gamma, math.pi, atol=ATOL_ROLL)


def test_legs_need_a_larger_amplitude(limbless, legged) -> None:
    """At the smallest grid amplitude the limbless body rolls and the 11 cm legged one does not."""
    gait = Gait.two_wave(float(GRID_AMPLITUDES[0]), 0.0)
    assert rollout(limbless, gait).rights()
    assert rollout(legged, gait).count.rightings == 0


@pytest.mark.parametrize(
    ("model", "amplitude", "xi"),
    [
        ("limbless", math.pi / 24, 0.0),
        ("limbless", math.pi / 3, 1.0),
        ("legged", math.pi / 6, 0.0),
        ("legged", math.pi / 3, 0.5),
    ],
)
def test_rolls_converge_with_the_step(model: str, amplitude: float, xi: float, request) -> None:
    """The documented step and half of it count the same rolls for a seeded trial."""
    robot = request.getfixturevalue(model)
    perts = [[perturbation(trial_seed(0, 0.0, amplitude, xi, 0))]]
    gait = [Gait.two_wave(amplitude, xi)]
    coarse = rollouts(robot, gait, perts, steps_per_cycle=STEPS_PER_CYCLE)[0]
    fine = rollouts(robot, gait, perts, steps_per_cycle=2 * STEPS_PER_CYCLE)[0]
    assert [r.count.rightings for r in coarse] == [r.count.rightings for r in fine]


@pytest.fixture(scope="module")
def legged_run(legged):
    """A seeded legged rollout of a sequential gait, with its shapes at every sample."""
    gait = Gait.two_wave(math.pi / 3, 0.5)
    pert = perturbation(trial_seed(1, 11.0, math.pi / 3, 0.5, 0))
    run = rollout(legged, gait, perturbation=pert, steps_per_cycle=48)
    q = gait.angles_at_phase(run.phase + pert.phase_offset, legged.roles)
    return run, Shapes.from_angles(legged, q)


def test_rest_states_are_local_minima(legged_run) -> None:
    """Tilting the rest orientation by a small angle in any direction raises the CoM."""
    run, shapes = legged_run
    u = run.up
    helper = np.where(np.abs(u[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(u, e1)
    ang = np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)
    probes = math.cos(TILT) * u[:, None] + math.sin(TILT) * (
        np.cos(ang)[None, :, None] * e1[:, None] + np.sin(ang)[None, :, None] * e2[:, None]
    )
    h0 = height(shapes.points, u[:, None])[:, 0]
    assert np.all(height(shapes.points, probes) > h0[:, None])


def test_rest_states_are_hull_faces(legged_run) -> None:
    """Every rollout orientation is the resting orientation of a rest face of the shape's hull
    (scipy's Qhull, through landscape.hull)."""
    hull = pytest.importorskip("landscape.hull")
    run, shapes = legged_run
    for k in range(0, len(run.t), 7):
        graph = hull.hull_graph(shapes.points[k])
        dist = np.linalg.norm(graph.normals[graph.rest] - run.up[k], axis=1)
        assert dist.min() < ATOL_UP


def test_gamma_is_the_roll_measure_of_pinocchio_placements(legged, legged_run) -> None:
    """γ at a sample equals reduced.model.roll of Pinocchio's link placements with the head turned
    so that the rollout's up direction is world +z."""
    run, shapes = legged_run
    for k in (0, len(run.t) // 3, len(run.t) - 1):
        R, p = legged.link_placements(shapes.q[k], rotation=rotation_from_up(run.up[k]))
        body, _ = roll_angles(R, p[0], p[-1])
        assert math.remainder(run.gamma[k] - body, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_rollout_fields(legged_run) -> None:
    """Times span the cycles, t = ωt/ω, phases increase, up directions are unit vectors."""
    run, _ = legged_run
    assert run.t[0] == 0.0
    assert run.phase[-1] == pytest.approx(2.0 * math.pi * CYCLES)
    np.testing.assert_allclose(run.t * Gait.two_wave(1.0).omega, run.phase)
    assert np.all(np.diff(run.phase) >= 0.0)
    np.testing.assert_allclose(np.linalg.norm(run.up, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize(("amplitude", "xi"), [(math.pi / 6, 0.0), (math.pi / 3, 0.5)])
def test_mirrored_gait_rolls_in_the_mirrored_sense(legged, amplitude: float, xi: float) -> None:
    """Negating the lateral wave (the left–right mirror of the robot's motion) and the initial
    roll offset mirrors γ exactly: γ → −γ (up to a constant multiple of 2π from the start's
    wrapping), rightings negated."""
    pert = perturbation(trial_seed(5, 11.0, amplitude, xi, 0))
    gait = Gait.two_wave(amplitude, xi)
    run = rollout(legged, gait, perturbation=pert, steps_per_cycle=48)
    mirror = rollout(
        legged,
        replace(gait, A_lat=-amplitude),
        perturbation=replace(pert, roll_offset=-pert.roll_offset),
        steps_per_cycle=48,
    )
    assert mirror.count.rightings == -run.count.rightings
    total = mirror.gamma + run.gamma
    assert math.remainder(total[0], 2.0 * math.pi) == pytest.approx(0.0, abs=ATOL_MIRROR)
    np.testing.assert_allclose(total, total[0], atol=ATOL_MIRROR)


@pytest.mark.parametrize(("amplitude", "xi"), [(math.pi / 12, 0.2), (math.pi / 4, 0.5)])
def test_reversed_wave_keeps_the_roll(limbless, amplitude: float, xi: float) -> None:
    """ξ → −ξ is the mirror image run backwards in time, so the roll keeps its sense; on these
    cells it also keeps the count (hysteresis can break this near the diagram's edges)."""
    gaits = [Gait.two_wave(amplitude, xi), Gait.two_wave(amplitude, -xi)]
    plus, minus = rollouts(limbless, gaits, [[Perturbation.none()]] * 2)
    assert plus[0].count.rightings == minus[0].count.rightings != 0


def test_descend_from_the_top_reaches_a_lower_rest_state(legged) -> None:
    """Descending from random orientations ends lower, in a strict local minimum of h."""
    shapes = Shapes.from_angles(
        legged, Gait.two_wave(math.pi / 4, 0.3).angles_at_phase(1.0, legged.roles)
    )
    rng = np.random.default_rng(0)
    d0 = rng.normal(size=(32, 3))
    d0 /= np.linalg.norm(d0, axis=1, keepdims=True)
    pts = np.repeat(shapes.points, len(d0), axis=0)
    d, tri, _ = descend(pts, d0)
    h_start = height(shapes.points, -d0)[0]
    h_end = height(shapes.points, -d)[0]
    assert np.all(h_end <= h_start + 1e-12)
    assert np.all(tri >= 0)


@pytest.mark.parametrize(
    "kwargs",
    [{"cycles": 0.0}, {"cycles": math.inf}, {"steps_per_cycle": 2}, {"steps_per_cycle": 9.5}],
)
def test_bad_arguments_raise(limbless, kwargs: dict) -> None:
    """Non-positive cycles and too few or fractional steps are refused with a selfright error."""
    with pytest.raises(RolloutError) as err:
        rollout(limbless, Gait.two_wave(0.3), **kwargs)
    assert isinstance(err.value, SelfRightError)


# Recorded with the code before the start state existed (commit 7d06b88): the defaults must
# keep giving exactly these rollouts.
RECORDED_ROLLOUTS = [
    # (leg [cm], A [rad], ξ, seed of the perturbation, final γ [rad], samples)
    (11.0, math.pi / 4, 0.0, 7, -20.722966764363914, 578),
    (0.0, math.pi / 6, 0.5, 7, -16.40350985425225, 578),
    (11.0, math.pi / 3, 1.0, 7, 2.9906128676917185, 578),
]
ATOL_RECORDED = 1e-12  # [rad] the same computation: rounding only
ATOL_SHIFT = 1e-9  # [rad] the same shapes on the same rest branch


@pytest.mark.parametrize(("leg", "amplitude", "xi", "seed", "final", "samples"), RECORDED_ROLLOUTS)
def test_default_start_gives_the_recorded_rollouts(
    limbless, legged, leg: float, amplitude: float, xi: float, seed: int, final: float, samples: int
) -> None:
    """The default start (settled, ωt = 0) rolls out exactly as before the option existed."""
    model = legged if leg else limbless
    run = rollout(model, Gait.two_wave(amplitude, xi), CYCLES, perturbation(seed))
    assert len(run.gamma) == samples
    assert run.gamma[-1] == pytest.approx(final, abs=ATOL_RECORDED)
    assert run.ramp == 0


@pytest.mark.parametrize("pert", [Perturbation.none(), *PERTURBED])
def test_straight_start_at_zero_amplitude_is_the_settled_start(legged, pert) -> None:
    """At A = 0 the starting posture is straight: the straight start is the settled one."""
    gait = Gait.two_wave(0.0, 0.0)
    settled = rollout(legged, gait, 1.0, pert)
    straight = rollout(legged, gait, 1.0, pert, start="straight")
    assert straight.ramp == 0
    np.testing.assert_array_equal(straight.gamma, settled.gamma)
    np.testing.assert_array_equal(straight.t, settled.t)


@pytest.mark.parametrize("start_phase", [0.0, math.pi / 2])
def test_straight_start_ramps_from_the_straight_body(legged, start_phase: float) -> None:
    """The straight start's ramp comes first, at t < 0 from −max|q0|/v_max to the gait start,
    sampled no coarser than the gait's own joint step, at the start phase."""
    gait = Gait.two_wave(math.pi / 4, 0.0)
    run = rollout(legged, gait, 0.5, start="straight", start_phase=start_phase)
    q0 = gait.angles_at_phase(start_phase, legged.roles)[0]
    gait_step = np.abs(
        np.diff(gait.angles_at_phase(np.arange(193) * 2 * math.pi / 192, legged.roles), axis=0)
    ).max()
    assert run.ramp == math.ceil(np.abs(q0).max() / gait_step - 1e-9)
    assert run.t[0] == pytest.approx(-np.max(np.abs(q0) / legged.velocity_limit))
    assert np.all(run.t[: run.ramp] < 0) and run.t[run.ramp] == 0.0
    np.testing.assert_array_equal(run.phase[: run.ramp + 1], start_phase)
    assert run.count.start_state % 2 == 1  # counted from the inverted straight body


def test_start_phase_shifts_the_gait_phase_of_the_rollout(limbless) -> None:
    """start_phase = π/2 runs ωt over [π/2, π/2 + 2π·cycles], in time from t = 0: its γ is the
    rollout of the gait advanced by π/2, and once both runs roll periodically γ at a gait
    phase is the same (mod 2π) whichever phase the run began at, T/4 earlier in time."""
    gait = Gait.two_wave(math.pi / 3, 0.0)
    base = rollout(limbless, gait, 3.0)
    shifted = rollout(limbless, gait, 3.0, start_phase=math.pi / 2)
    advanced = rollout(limbless, replace(gait, phase=math.pi / 2), 3.0)
    np.testing.assert_allclose(shifted.gamma, advanced.gamma, atol=ATOL_SHIFT)
    assert shifted.phase[0] == math.pi / 2 and shifted.phase[-1] == math.pi / 2 + 6 * math.pi
    assert shifted.t[0] == 0.0 and shifted.t[-1] == pytest.approx(3 * gait.period)
    assert base.count.rightings == shifted.count.rightings != 0
    last = (base.phase >= 4 * math.pi) & (base.phase < 6 * math.pi)
    at = np.searchsorted(shifted.phase, base.phase[last])
    np.testing.assert_allclose(shifted.phase[at], base.phase[last], atol=ATOL_SHIFT)
    np.testing.assert_allclose(shifted.t[at], base.t[last] - gait.period / 4, atol=ATOL_SHIFT)
    turn = np.angle(np.exp(1j * (shifted.gamma[at] - base.gamma[last])))
    np.testing.assert_allclose(turn, 0.0, atol=ATOL_SHIFT)


def test_no_gaits_or_no_trials_give_empty_rollouts(limbless) -> None:
    """No gait gives no rollouts; a gait without trials gives an empty list for it."""
    assert rollouts(limbless, [], []) == []
    assert rollouts(limbless, [Gait.two_wave(0.3)], [[]]) == [[]]


def test_shapes_of_a_straight_start_ramp_from_the_straight_body(legged) -> None:
    """Rollout.shapes: the ramp's samples are s·q(ψ0), s = i/n, from the straight body up to
    the gait's first shape; after it the gait's shapes at ψ = ωt + φ0."""
    gait, pert = Gait.two_wave(math.pi / 4, 0.3), perturbation(7)
    run = rollout(legged, gait, perturbation=pert, start="straight", start_phase=1.0)
    Q = run.shapes(gait, legged.roles, pert.phase_offset)
    assert run.ramp > 1 and len(Q) == len(run.t)
    np.testing.assert_array_equal(Q[0], 0.0)
    q0 = gait.angles_at_phase(1.0 + pert.phase_offset, legged.roles)[0]
    np.testing.assert_allclose(Q[run.ramp], q0, atol=1e-12)
    np.testing.assert_allclose(Q[run.ramp // 2], q0 * (run.ramp // 2) / run.ramp, atol=1e-12)
    later = gait.angles_at_phase(run.phase[-1] + pert.phase_offset, legged.roles)[0]
    np.testing.assert_allclose(Q[-1], later, atol=1e-12)
