"""The two-wave gait equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reduced.errors import InvalidValue
from reduced.gait import (
    DEFAULT_PERIOD,
    Gait,
    one_shot,
    phase_indices,
    role_indices,
    rolling,
    sequential,
)
from reduced.model.morphology import Legs, Morphology
from reduced.model.robot import RobotModel

ROLES = Morphology.reference().roles
ATOL = 1e-12  # [rad]
T = np.linspace(0.0, 2 * DEFAULT_PERIOD, 97)  # [s]


def test_formula_at_a_known_point() -> None:
    """Lateral joint i: A_lat sin(ωt + 2πξi/N + φ0); vertical joint i: A_vert cos(…)."""
    gait = Gait(A_lat=0.4, A_vert=0.3, xi=0.7, period=2.0, phase=0.1)
    t = 0.37
    q = gait.angles(t, ROLES)[0]
    w = 2 * math.pi / 2.0
    assert q[1] == pytest.approx(0.4 * math.sin(w * t + 2 * math.pi * 0.7 * 1 / 4 + 0.1), abs=ATOL)
    assert q[8] == pytest.approx(0.3 * math.cos(w * t + 2 * math.pi * 0.7 * 5 / 4 + 0.1), abs=ATOL)


def test_rolling_gait_one_angle_per_kind() -> None:
    """ξ = 0: all vertical joints share one angle, all lateral joints another."""
    q = rolling(0.6).angles(T, ROLES)
    _, lat = role_indices(ROLES)
    assert q.shape == (len(T), 9)
    np.testing.assert_allclose(q[:, lat], q[:, [1]].repeat(lat.sum(), axis=1), atol=ATOL)
    np.testing.assert_allclose(q[:, ~lat], q[:, [0]].repeat((~lat).sum(), axis=1), atol=ATOL)


def test_rolling_is_sequential_at_zero_xi() -> None:
    """The rolling gait is the two-wave gait at ξ = 0; the sequential helper needs ξ ≠ 0."""
    np.testing.assert_allclose(
        rolling(0.5).angles(T, ROLES), Gait.two_wave(0.5, 0.0).angles(T, ROLES), atol=0
    )
    np.testing.assert_allclose(
        sequential(0.5, 1e-12).angles(T, ROLES), rolling(0.5).angles(T, ROLES), atol=1e-10
    )
    with pytest.raises(InvalidValue):
        sequential(0.5, 0.0)


def test_one_shot_is_half_a_cycle() -> None:
    """The one-shot strategy runs the rolling gait for T/2."""
    gait, duration = one_shot(math.pi / 4)
    assert gait.xi == 0.0
    assert duration == pytest.approx(gait.period / 2)


@pytest.mark.parametrize("xi", [0.3, 1.0, 1.5])
def test_wave_travels_and_reverses_with_xi(xi: float) -> None:
    """Lateral joint i+1 shows now what joint i shows ξT/N later (ξ > 0) or earlier (−ξ)."""
    period = 3.0
    lag = xi * period / 4
    _, lat = role_indices(ROLES)
    lat_cols = np.flatnonzero(lat)
    forward = Gait.two_wave(0.5, xi, period=period)
    backward = Gait.two_wave(0.5, -xi, period=period)
    for gait, shift in ((forward, lag), (backward, -lag)):
        now = gait.angles(T, ROLES)[:, lat_cols]
        shifted = gait.angles(T + shift, ROLES)[:, lat_cols]
        np.testing.assert_allclose(now[:, 1:], shifted[:, :-1], atol=1e-10)


def test_negative_xi_is_mirrored_time_reversal() -> None:
    """ξ → −ξ equals running time backwards with the lateral wave mirrored."""
    gait, mirror = Gait.two_wave(0.5, 0.6), Gait.two_wave(0.5, -0.6)
    _, lat = role_indices(ROLES)
    q, qm = gait.angles(T, ROLES), mirror.angles(-T, ROLES)
    np.testing.assert_allclose(qm[:, lat], -q[:, lat], atol=1e-12)
    np.testing.assert_allclose(qm[:, ~lat], q[:, ~lat], atol=1e-12)


@pytest.mark.parametrize("xi", [0.0, 0.4, 1.3])
def test_shapes_are_periodic(xi: float) -> None:
    """Shapes repeat after one period T."""
    gait = Gait(A_lat=0.7, A_vert=0.2, xi=xi, period=2.5)
    np.testing.assert_allclose(gait.angles(T, ROLES), gait.angles(T + 2.5, ROLES), atol=1e-12)


def test_default_period_keeps_servo_under_no_load_speed() -> None:
    """At the grid's largest amplitude π/2 the default period needs < half the no-load speed."""
    speed = Gait.two_wave(math.pi / 2).peak_speed()
    assert speed < 0.5 * Morphology().module.no_load_speed


@pytest.mark.parametrize(
    "kwargs", [{"A_lat": float("nan"), "A_vert": 0.1}, {"A_lat": 0.1, "A_vert": 0.1, "period": 0.0}]
)
def test_bad_gait_rejected(kwargs: dict[str, float]) -> None:
    """Non-finite amplitudes and non-positive periods are rejected."""
    with pytest.raises(InvalidValue):
        Gait(**kwargs)


@pytest.mark.parametrize(
    "gait",
    [
        Gait(A_lat=0.4, A_vert=0.3, xi=0.7, period=2.0, phase=0.1),
        rolling(0.6),
        Gait(0.2, 0.5, -1.2),
    ],
    ids=["sequential", "rolling", "negative-xi"],
)
def test_velocities_equal_central_differences(gait: Gait) -> None:
    """The analytic dq/dt equals the central difference of the angles (step 1e-6 s)."""
    h, rtol_fd = 1e-6, 1e-7  # [s], relative to the peak speed
    fd = (gait.angles(T + h, ROLES) - gait.angles(T - h, ROLES)) / (2 * h)
    v = gait.velocities(T, ROLES)
    assert v.shape == (len(T), len(ROLES))
    np.testing.assert_allclose(v, fd, atol=rtol_fd * gait.peak_speed())
    np.testing.assert_allclose(gait.velocities_at_phase(gait.phase_at(T), ROLES), v, atol=ATOL)


# ---- conventions ---------------------------------------------------------------------------
PHASES = np.linspace(0.0, 2 * math.pi, 37)  # [rad]
ATOL_M = 1e-12  # [m]
MIRROR_GAP_M = 1e-3  # [m] a chirally wrong reading of the chain is off by more than this


@pytest.mark.parametrize(
    ("index_from", "phase_index", "expected"),
    [
        ("head", "role", [1, 1, 2, 2, 3, 3, 4, 4, 5]),
        ("tail", "role", [5, 4, 4, 3, 3, 2, 2, 1, 1]),
        ("head", "position", [0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5]),
        ("tail", "position", [4.5, 4, 3.5, 3, 2.5, 2, 1.5, 1, 0.5]),
    ],
)
def test_phase_index_per_joint_is_the_documented_one(
    index_from: str, phase_index: str, expected: list[float]
) -> None:
    """The phase index i of each joint (head to tail: v, l, v, l, …, v) under each convention,
    as the README's table gives it; the gait's argument is 2πξi/N with those i."""
    np.testing.assert_array_equal(phase_indices(ROLES, index_from, phase_index), expected)
    gait = Gait(0.3, 0.2, xi=0.7, index_from=index_from, phase_index=phase_index)
    arg = 2 * math.pi * 0.7 * np.array(expected) / 4
    lat = np.array([r == "lateral" for r in ROLES])
    want = np.where(lat, 0.3 * np.sin(arg), 0.2 * np.cos(arg))
    np.testing.assert_allclose(gait.angles_at_phase(0.0, ROLES)[0], want, atol=ATOL)


def _symmetric() -> RobotModel:
    """A chain that reads the same from both ends: tail link a servo module, legs on all."""
    morph = Morphology(tail_mass=0.080, legs=Legs(length=0.11, modules=tuple(range(10))))
    return RobotModel.from_morphology(morph)


def _centres(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """Centre of each link's bounding points (K, 3) [m], head to tail."""
    points, link = model.body_points(q), model.point_link
    return np.array([points[link == k].mean(axis=0) for k in range(model.n_links)])


def _misfit(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance [m] between point sets a and b after the best proper rigid motion."""
    a, b = a - a.mean(axis=0), b - b.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    return float(np.abs(a @ (u @ d @ vt) - b).max())


def _reversed_reading(q: np.ndarray, roles: tuple[str, ...]) -> np.ndarray:
    """Joint angles of the same chain read from the tail: order reversed, lateral negated."""
    lat = np.array([r == "lateral" for r in roles])
    return q[..., ::-1] * np.where(lat[::-1], -1.0, 1.0)


def test_reading_the_chain_from_the_tail_reverses_and_negates_lateral_angles() -> None:
    """On a symmetric chain, the body with angles q is, link for link from the other end, the
    body with q reversed and its lateral angles negated (a proper rigid motion apart); reversing
    without that sign gives its mirror image, which no rigid motion matches."""
    model = _symmetric()
    q = np.random.default_rng(3).uniform(-1.0, 1.0, model.n_joints)
    forward = _centres(model, q)
    assert _misfit(forward, _centres(model, _reversed_reading(q, model.roles))[::-1]) < ATOL_M
    assert _misfit(forward, _centres(model, q[::-1])[::-1]) > MIRROR_GAP_M


@pytest.mark.parametrize("phase_index", ["role", "position"])
def test_tail_convention_is_the_head_convention_on_the_reversed_chain(phase_index: str) -> None:
    """index_from = tail on a symmetric robot is the head convention on the same chain read
    from the tail, with the lateral wave mirrored (A_lat → −A_lat): at every phase the two give
    one body (checked on the link centres, up to a rigid motion)."""
    model = _symmetric()
    tail = Gait(0.5, 0.4, xi=0.6, index_from="tail", phase_index=phase_index)
    head_mirrored = Gait(-0.5, 0.4, xi=0.6, index_from="head", phase_index=phase_index)
    reversed_roles = model.roles[::-1]
    for phase in PHASES[::6]:
        q_tail = tail.angles_at_phase(phase, model.roles)[0]
        q_read = _reversed_reading(
            head_mirrored.angles_at_phase(phase, reversed_roles)[0], reversed_roles
        )
        np.testing.assert_allclose(q_tail, q_read, atol=ATOL)
        assert _misfit(_centres(model, q_tail), _centres(model, q_read)) < ATOL_M


def test_vertical_sign_is_the_mirrored_gait_half_a_cycle_on() -> None:
    """vertical_sign = −1 at phase φ equals the default gait at φ + π with the lateral wave
    mirrored: sin and cos both change sign over half a cycle."""
    minus = Gait(0.5, 0.4, xi=0.3, vertical_sign=-1).angles_at_phase(PHASES, ROLES)
    plus = Gait(0.5, 0.4, xi=0.3).angles_at_phase(PHASES + math.pi, ROLES)
    lat = np.array([r == "lateral" for r in ROLES])
    np.testing.assert_allclose(minus, plus * np.where(lat, -1.0, 1.0), atol=ATOL)


def test_position_index_from_the_tail_reverses_the_wave() -> None:
    """With position indices, counting from the tail is ξ → −ξ plus one common phase shift
    2πξ(n + 1)/(2N): the wave runs the other way and nothing else changes."""
    xi, n, n_lat = 0.6, len(ROLES), 4
    tail = Gait(0.5, 0.4, xi=xi, index_from="tail", phase_index="position")
    head = Gait(0.5, 0.4, xi=-xi, phase_index="position")
    shift = 2 * math.pi * xi * (n + 1) / (2 * n_lat)
    np.testing.assert_allclose(
        tail.angles_at_phase(PHASES, ROLES), head.angles_at_phase(PHASES + shift, ROLES), atol=ATOL
    )


def test_conventions_do_not_matter_for_the_rolling_gait() -> None:
    """At ξ = 0 every joint of a role has the same phase, whichever end or index is used."""
    base = rolling(0.6).angles_at_phase(PHASES, ROLES)
    for index_from in ("head", "tail"):
        for phase_index in ("role", "position"):
            gait = Gait.two_wave(0.6, 0.0, index_from=index_from, phase_index=phase_index)
            np.testing.assert_allclose(gait.angles_at_phase(PHASES, ROLES), base, atol=ATOL)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("index_from", "middle"),
        ("phase_index", "order"),
        ("vertical_sign", 0),
        ("vertical_sign", 2),
    ],
)
def test_unknown_conventions_are_refused(field: str, value: object) -> None:
    """A convention outside the documented ones raises InvalidValue naming it."""
    with pytest.raises(InvalidValue, match=field):
        Gait(0.3, 0.3, **{field: value})
