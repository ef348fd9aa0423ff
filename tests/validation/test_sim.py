"""PyBullet trials: frames against Pinocchio, settling, rolling, health, shared counting."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from reduced import protocol
from reduced.errors import InvalidField, SelfRightError
from reduced.gait import Gait
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.model.roll import roll_frame, up_direction
from reduced.model.urdf import rpy_matrix
from reduced.protocol import Perturbation
from validation import state as state_module
from validation.health import (
    PENETRATION_DEPTH,
    RUNAWAY_SPEED,
    TRACKING_ERROR_MAX,
    assess,
    invalid_by_state,
    state_of,
    tracking_error,
)
from validation.sim import MAX_FLOOR_TILT, SimConfig, Simulator

ATOL_FRAME = 1e-6  # [m] and rotation-matrix entries: PyBullet vs Pinocchio link frames
ATOL_COM = 1e-6  # [m]
ATOL_ROLL_REST = 0.15  # [rad] roll of a body left at rest (settling, perturbation offsets)
MAX_TRACKING = 0.05  # [rad] tracking error the default gains must stay below (limbless)
WEAK_STALL_TORQUE = 0.01  # [N·m] a servo too weak to lift a module: the joints cannot follow
STILL_SPEED = 0.01  # [m/s] a body held still for 1 s on a slope it does not slide down


@pytest.fixture(scope="module")
def limbless_sim(limbless: RobotModel) -> Simulator:
    """A simulator of the limbless robot (one PyBullet client for the module)."""
    with Simulator(limbless) as sim:
        yield sim


@pytest.fixture(scope="module")
def legged_sim(legged: RobotModel) -> Simulator:
    """A simulator of the 11 cm legged robot."""
    with Simulator(legged) as sim:
        yield sim


@pytest.mark.parametrize("seed", [1, 2])
def test_link_frames_and_com_match_pinocchio(legged_sim: Simulator, seed: int) -> None:
    """A static configuration placed in PyBullet has Pinocchio's link frames and CoM."""
    model = legged_sim.model
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, model.n_joints)
    rotation = rpy_matrix(rng.uniform(-math.pi, math.pi, 3))
    position = rng.uniform(-0.2, 0.2, 3)
    legged_sim.reset(friction=0.4)
    legged_sim.state.place(rotation, position, q)
    R_pb, o_pb, _ = legged_sim.state.frames()
    R_pin, o_pin = model.link_placements(q, rotation, position)
    np.testing.assert_allclose(o_pb, o_pin, atol=ATOL_FRAME)
    np.testing.assert_allclose(R_pb, R_pin, atol=ATOL_FRAME)
    np.testing.assert_allclose(
        legged_sim.state.com(), model.com(q, rotation, position), atol=ATOL_COM
    )
    np.testing.assert_allclose(legged_sim.state.joint_angles(), q, atol=ATOL_FRAME)


@pytest.mark.parametrize(("inverted", "gamma_rest"), [(False, 0.0), (True, math.pi)])
def test_zero_amplitude_stays_where_it_settled(
    limbless_sim: Simulator, inverted: bool, gamma_rest: float
) -> None:
    """With A = 0 a settled upright body stays upright and an inverted one never rolls."""
    trial = limbless_sim.trial(Gait.two_wave(0.0), cycles=1, inverted=inverted)
    assert trial.valid
    assert trial.count.rightings == 0
    assert np.max(np.abs(trial.gamma - gamma_rest)) < ATOL_ROLL_REST
    assert trial.settle_time < limbless_sim.config.settle_max


def test_limbless_rolling_gait_rolls(limbless_sim: Simulator) -> None:
    """The rolling gait (ξ = 0, A = π/4) rights the limbless robot once per cycle."""
    trial = limbless_sim.trial(Gait.two_wave(math.pi / 4), cycles=1)
    assert trial.valid
    assert abs(trial.rolls_per_cycle) == 1.0
    assert trial.succeeded()
    assert trial.tracking_error < MAX_TRACKING
    assert trial.health.state == "ok"


def test_counting_is_the_shared_function(
    limbless_sim: Simulator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Rolls come from reduced.protocol.count_rolls applied to the trial's own γ(t)."""
    calls = []

    def spy(gamma: np.ndarray, cycles: float = protocol.CYCLES) -> protocol.RollCount:
        calls.append(np.array(gamma))
        return protocol.count_rolls(gamma, cycles)

    monkeypatch.setattr(state_module, "count_rolls", spy)
    trial = limbless_sim.trial(Gait.two_wave(math.pi / 4), cycles=1)
    assert len(calls) == 1
    np.testing.assert_array_equal(calls[0], trial.gamma)
    assert trial.count == protocol.count_rolls(trial.gamma, 1)


def test_same_perturbation_same_trial(limbless_sim: Simulator) -> None:
    """A trial is a pure function of its inputs (fresh world each time)."""
    pert = protocol.perturbation(protocol.trial_seed(0, 0.0, math.pi / 6, 0.5, 3))
    gait = Gait.two_wave(math.pi / 6, 0.5)
    a = limbless_sim.trial(gait, pert, cycles=0.5)
    b = limbless_sim.trial(gait, pert, cycles=0.5)
    np.testing.assert_array_equal(a.gamma, b.gamma)
    np.testing.assert_array_equal(a.com, b.com)


def test_perturbation_sets_the_start_roll(limbless_sim: Simulator) -> None:
    """The start pose has roll π + the perturbation's roll offset before settling."""
    model = limbless_sim.model
    pert = Perturbation(0.08, 0.0, 0.0, 1.0, 7)
    q0 = np.zeros(model.n_joints)
    rotation, _ = state_module.start_pose(model, q0, math.pi, pert, 0.002)
    R, o = model.link_placements(q0, rotation)
    from reduced.model.roll import roll_angles

    gamma, _ = roll_angles(R, o[0], o[-1])
    assert math.remainder(float(gamma) - (math.pi + 0.08), 2 * math.pi) == pytest.approx(
        0.0, abs=1e-9
    )


def test_health_flag_fires_on_a_huge_time_step(limbless: RobotModel) -> None:
    """A 0.1 s physics step blows the contact solver up and the trial is marked invalid."""
    config = SimConfig(timestep=0.1, sample_every=1)
    with Simulator(limbless, config) as sim:
        trial = sim.trial(Gait.two_wave(math.pi / 2), cycles=1)
    assert not trial.valid
    assert trial.count is None
    assert math.isnan(trial.rolls_per_cycle)
    assert not trial.succeeded()


@pytest.mark.parametrize(
    ("points_z", "speed", "fragment"),
    [
        (np.zeros((3, 4)), np.zeros(3), "ok"),
        (np.array([[0.0, np.nan]]), np.zeros(1), "non-finite"),
        (np.zeros((2, 2)), np.array([0.0, 2 * RUNAWAY_SPEED]), "runaway"),
        (np.full((1, 2), -2 * PENETRATION_DEPTH), np.zeros(1), "penetration"),
    ],
)
def test_health_verdicts(points_z: np.ndarray, speed: np.ndarray, fragment: str) -> None:
    """NaN, runaway speed and deep penetration each make a trial invalid; else it is valid."""
    health = assess(points_z, speed, np.zeros_like(speed))
    assert health.valid == (fragment == "ok")
    assert fragment in health.reason
    assert health.state == fragment


@pytest.mark.parametrize(
    ("tracking", "state"),
    [
        (0.5 * TRACKING_ERROR_MAX, "ok"),
        (2.0 * TRACKING_ERROR_MAX, "tracking"),
        (np.nan, "non-finite"),
    ],
)
def test_tracking_verdict(tracking: float, state: str) -> None:
    """A tracking error above TRACKING_ERROR_MAX makes an otherwise healthy trial invalid."""
    health = assess(np.zeros((3, 2)), np.zeros(3), np.zeros(3), tracking=tracking)
    assert health.state == state
    assert health.valid == (state == "ok")


def test_tracking_error_sees_a_short_jam() -> None:
    """A joint stuck for 5 of 200 samples sets the tracking error though its median is ~0."""
    t = np.linspace(0.0, 4.0, 200)
    q_cmd = np.stack([np.sin(t + k) for k in range(6)], axis=1)  # [rad]
    q = q_cmd + 0.01
    q[100:105, 3] = q_cmd[100, 3] - 1.5  # jammed 1.5 rad away from where it should be
    assert np.median(np.abs(q - q_cmd)) == pytest.approx(0.01)
    assert tracking_error(q, q_cmd) > 1.5
    assert not assess(np.zeros((1, 1)), np.zeros(1), np.zeros(1), tracking=1.5).valid


def test_states_of_stored_reasons() -> None:
    """Invalid trials are counted per state, the first word of their reason; ok is left out."""
    reasons = [
        "ok",
        "tracking: joint error 2.3 rad > 1 rad",
        "runaway: base speed 4 m/s > 3.0 m/s",
        "tracking: joint error 1.2 rad > 1 rad",
        "non-finite state (NaN/inf)",
        "failed-to-run",
    ]
    assert state_of("penetration 12 mm > 10 mm") == "penetration"
    assert invalid_by_state(reasons) == {
        "failed-to-run": 1,
        "non-finite": 1,
        "runaway": 1,
        "tracking": 2,
    }


def test_joints_too_weak_to_follow_are_flagged_tracking() -> None:
    """Servos of 0.01 N·m cannot bend the chain into the gait: the trial is invalid, tracking."""
    reference = Morphology.reference(0.0)
    weak = replace(reference, module=replace(reference.module, stall_torque=WEAK_STALL_TORQUE))
    with Simulator(RobotModel.from_morphology(weak)) as sim:
        trial = sim.trial(Gait.two_wave(math.pi / 4), cycles=1)
    assert trial.tracking_error > TRACKING_ERROR_MAX
    assert trial.health.state == "tracking"
    assert not trial.valid
    assert trial.count is None and not trial.succeeded()


@pytest.mark.parametrize(
    ("amplitude", "expect_pairs"), [(math.pi / 12, False), (math.pi / 2, True)]
)
def test_commanded_self_contacts_are_excluded(
    limbless_sim: Simulator, amplitude: float, expect_pairs: bool
) -> None:
    """The rolling gait's curl closes on itself at A = π/2 (pairs excluded), not at π/12."""
    model = limbless_sim.model
    gait = Gait.two_wave(amplitude)
    limbless_sim.reset(friction=0.4)
    q0 = gait.angles(0.0, model.roles)[0]
    assert (limbless_sim.state.exclude_overlaps(gait, q0) > 0) == expect_pairs
    np.testing.assert_allclose(limbless_sim.state.joint_angles(), q0, atol=ATOL_FRAME)


# Recorded with the code before the start state existed (commit 7d06b88), limbless robot,
# perturbation seed 3, one cycle: the default start must keep giving these trials.
RECORDED_TRIALS = [
    # (A [rad], ξ, net rightings, final γ [rad], physics steps), recorded once the links'
    # friction is applied (0.2.0: the floor's μ = 0.4 had acted as 0.2 on every link but the head)
    (math.pi / 3, 0.0, -1, -8.569517347360764, 1040),
    (math.pi / 4, 0.5, -1, -3.9521855969898225, 1216),
]
ATOL_RECORDED = 1e-9  # [rad] the same simulation: rounding only
RAMP_LAG_MAX = 0.3  # [rad] lag of a joint driven at its no-load speed when the ramp ends
# (measured 0.25 rad on the vertical joints at A = π/4; the tracking bound is 1 rad)


class _FirstJoints:
    """Observer keeping the joint angles at the first gait step (one step after the ramp)."""

    every = 1

    def __init__(self) -> None:
        self.q: np.ndarray | None = None

    def __call__(self, sim: Simulator, t: float) -> None:
        if self.q is None:
            self.q = sim.state.joint_angles()


@pytest.mark.parametrize(("amplitude", "xi", "rightings", "final", "steps"), RECORDED_TRIALS)
def test_default_start_gives_the_recorded_trials(
    limbless_sim: Simulator, amplitude: float, xi: float, rightings: int, final: float, steps: int
) -> None:
    """The default start (settled, ωt = 0) simulates exactly the recorded trials."""
    trial = limbless_sim.trial(Gait.two_wave(amplitude, xi), protocol.perturbation(3), 1.0)
    assert trial.count.rightings == rightings
    assert trial.gamma[-1] == pytest.approx(final, abs=ATOL_RECORDED)
    assert trial.steps == steps and trial.t[0] == 0.0


def test_straight_start_at_zero_amplitude_is_the_settled_trial(legged_sim: Simulator) -> None:
    """At A = 0 there is nothing to ramp: the straight start is the settled one."""
    gait, pert = Gait.two_wave(0.0, 0.0), protocol.perturbation(5)
    settled = legged_sim.trial(gait, pert, 0.5)
    straight = legged_sim.trial(gait, pert, 0.5, start="straight")
    np.testing.assert_array_equal(straight.gamma, settled.gamma)
    assert straight.steps == settled.steps


@pytest.mark.parametrize("start_phase", [0.0, math.pi / 2])
def test_straight_ramp_takes_the_servo_time_and_reaches_the_start_posture(
    legged_sim: Simulator, start_phase: float
) -> None:
    """The ramp lasts max|q0|/v_max (rounded up to a physics step), is sampled at t < 0, and
    ends with the joints at q(start_phase) within the lag of a servo at full speed."""
    gait, seen = Gait.two_wave(math.pi / 4, 0.0), _FirstJoints()
    trial = legged_sim.trial(
        gait, None, 0.05, observer=seen, start="straight", start_phase=start_phase
    )
    q0 = gait.angles_at_phase(start_phase, legged_sim.model.roles)[0]
    t_ramp = float(np.max(np.abs(q0) / legged_sim.model.velocity_limit))
    dt = legged_sim.config.timestep
    assert t_ramp <= -trial.t[0] < t_ramp + dt
    assert np.abs(seen.q - q0).max() < RAMP_LAG_MAX
    assert trial.valid and trial.count.start_state % 2 == 1


@pytest.mark.parametrize(
    ("field", "value", "reason"),
    [
        ("timestep", 0.0, "> 0 [s]"),
        ("friction", math.inf, "> 0"),
        ("position_gain", -0.5, "> 0"),
        ("velocity_gain", -1e-9, "≥ 0"),
        ("solver_iterations", 0, "integer ≥ 1"),
        ("sample_every", 2.5, "integer ≥ 1"),
        ("settle_max", math.nan, "> 0 [s]"),
        ("settle_speed", "slow", "> 0 [m/s]"),
        ("drop_height", -0.001, "≥ 0 [m]"),
        ("self_collision", "yes", "true or false"),
        ("floor_pitch", MAX_FLOOR_TILT + 1e-9, f"≤ {MAX_FLOOR_TILT:g} [rad]"),
        ("torque_fraction", True, "> 0 and ≤ 1"),
    ],
)
def test_sim_config_refuses_each_field_by_name(field: str, value: object, reason: str) -> None:
    """Each setting outside its declared range is one InvalidField naming it and its range."""
    with pytest.raises(InvalidField) as err:
        SimConfig(**{field: value})
    assert err.value.field == field and reason in str(err.value)


def test_sim_config_takes_the_range_ends_and_whole_floats() -> None:
    """The tilt limits themselves, a full-stall fraction and 4.0 samples are settings (the
    count as the integer 4)."""
    config = SimConfig(floor_roll=-MAX_FLOOR_TILT, floor_pitch=MAX_FLOOR_TILT,
                       torque_fraction=1.0, sample_every=4.0)  # fmt: skip
    assert config.sample_every == 4 and isinstance(config.sample_every, int)


def test_bad_start_is_refused(limbless_sim: Simulator) -> None:
    """A start state that is not settled|straight raises before anything runs."""
    with pytest.raises(SelfRightError, match="start"):
        limbless_sim.trial(Gait.two_wave(0.1), start="upright")


def test_every_link_carries_its_friction(limbless_sim: Simulator) -> None:
    """After a reset every link, not only the base, has lateral friction 1 (the floor's μ then
    acts unchanged) and no rolling or spinning friction."""
    limbless_sim.reset(0.4)
    p, body, cid = limbless_sim.p, limbless_sim.body, limbless_sim.client
    for j in range(-1, limbless_sim.model.n_joints):
        info = p.getDynamicsInfo(body, j, physicsClientId=cid)
        assert (info[1], info[6], info[7]) == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("leg_m", [0.0, 0.11])
def test_a_still_body_slides_exactly_beyond_the_friction_angle(leg_m: float, request) -> None:
    """A straight body held still on its back on a floor tilted about its axis stays put 2°
    below arctan μ (μ = 0.4: 21.8°) and slides 2° above it: the floor's μ is the one PyBullet
    applies (half of it acted before the links' friction was set in its own call)."""
    from validation.held_shapes import hold

    model = request.getfixturevalue("legged" if leg_m else "limbless")
    q = np.zeros(model.n_joints)
    R, o = model.link_placements(q)
    frame = roll_frame(R, o[0], o[-1])
    up = up_direction(math.pi, 0.0, frame)
    side = np.cross(up, frame[0])
    edge = math.atan(0.4)
    speeds = []
    for tilt in (edge - math.radians(2.0), edge + math.radians(2.0)):
        with Simulator(model, SimConfig(floor_roll=tilt, friction=0.4)) as sim:
            speeds.append(hold(sim, q, up, 1.0, downhill=side).speed)
    assert speeds[0] < STILL_SPEED < speeds[1]
