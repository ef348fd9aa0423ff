"""Exact rest states and tipping edges against closed forms and brute-force sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.barrier import analyse, straight
from landscape.energy import Shapes
from landscape.hull import hull_graph, hull_graphs, support
from landscape.rest import rest_states
from reduced.gait import rolling
from reduced.model.floor import GRAVITY
from reduced.model.morphology import Morphology, ServoModule
from reduced.model.robot import RobotModel

ATOL_HEIGHT = 1e-12  # [m] closed-form heights
ATOL_ENERGY = 1e-12  # [J] closed-form energies
ARC_SAMPLES = 4001  # samples along one tipping arc
RNG_SEED = 3


def _box_chain(width: float, height: float) -> RobotModel:
    """A limbless chain of 9 servos with a width × height module cross-section [m]."""
    return RobotModel.from_morphology(Morphology(module=ServoModule(width=width, height=height)))


def _gait_shapes(leg_cm: float, amplitude: float, phases: np.ndarray) -> Shapes:
    model = RobotModel.from_morphology(Morphology.reference(leg_cm))
    return Shapes.from_angles(model, rolling(amplitude).angles_at_phase(phases, model.roles))


@pytest.mark.parametrize("width, height", [(0.035, 0.035), (0.05, 0.03), (0.03, 0.05)])
def test_box_chain_rest_states_are_its_four_long_faces(width: float, height: float) -> None:
    """A straight limbless box chain rests on its four long faces at CoM heights h/2 and w/2."""
    result = straight(_box_chain(width, height))
    lying = sorted((s for s in result.states if s.kind != "end"), key=lambda s: s.roll_rad)
    assert [s.kind for s in lying] == ["side", "upright", "side", "inverted"]
    np.testing.assert_allclose(
        [s.roll_rad for s in lying], [-math.pi / 2, 0, math.pi / 2, math.pi], atol=1e-12
    )
    np.testing.assert_allclose(
        [s.height_m for s in lying],
        [width / 2, height / 2, width / 2, height / 2],
        atol=ATOL_HEIGHT,
    )
    assert all(
        abs(s.pitch_rad) == pytest.approx(math.pi / 2) for s in result.states if s.kind == "end"
    )


@pytest.mark.parametrize("width, height", [(0.035, 0.035), (0.05, 0.03), (0.03, 0.05)])
def test_box_chain_barrier_is_the_closed_form_tipping_barrier(width: float, height: float) -> None:
    """Inverted → upright costs m g (√(w² + h²)/2 − h/2): the CoM rises over a long edge."""
    model = _box_chain(width, height)
    barrier = straight(model).barrier
    expected = model.total_mass * GRAVITY * (math.hypot(width, height) / 2 - height / 2)
    assert barrier.barrier_J == pytest.approx(expected, abs=ATOL_ENERGY)
    assert barrier.start.kind == "inverted" and barrier.target.kind == "upright"


def test_legged_barrier_is_the_tipping_over_the_leg_tips() -> None:
    """With 11 cm legs the body must lift its CoM over the ventral leg-tip edge.

    Cross-section: dorsal face at h/2, leg tips at y = w/2 + L on the ventral plane z = −h/2;
    with the CoM at z_c (Pinocchio), the saddle is |(w/2 + L, −h/2 − z_c)| above the ground.
    """
    model = RobotModel.from_morphology(Morphology.reference(11.0))
    mod, leg = model.morphology.module, model.morphology.legs.length
    z_c = model.com(np.zeros(model.n_joints))[2]
    saddle = math.hypot(mod.width / 2 + leg, mod.height / 2 + z_c)
    expected = model.total_mass * GRAVITY * (saddle - (mod.height / 2 - z_c))
    assert straight(model).barrier.barrier_J == pytest.approx(expected, abs=ATOL_ENERGY)


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
@pytest.mark.parametrize("phase", [0.4, 1.3, 2.2, 3.3])
def test_edge_height_is_the_highest_point_of_its_tipping_arc(leg_cm: float, phase: float) -> None:
    """Each edge's height equals the max of the support function sampled along its arc."""
    graph = hull_graph(_gait_shapes(leg_cm, math.pi / 4, np.array([phase])).points[0])
    n_a, n_b = graph.normals[graph.edges[:, 0]], graph.normals[graph.edges[:, 1]]
    omega = np.arccos(np.clip(np.sum(n_a * n_b, axis=1), -1, 1))
    s = np.linspace(0, 1, ARC_SAMPLES)[:, None, None]
    arc = (np.sin((1 - s) * omega[:, None]) * n_a + np.sin(s * omega[:, None]) * n_b) / np.sin(
        omega[:, None]
    )
    sampled = support(graph.vertices, arc).max(axis=0)
    lipschitz = np.abs(graph.vertices).max() * np.sqrt(3)  # [m/rad] bound on |∇h|
    step = omega / (ARC_SAMPLES - 1)
    assert np.all(sampled <= graph.edge_height + 1e-12)
    assert np.all(graph.edge_height - sampled <= lipschitz * step)
    np.testing.assert_allclose(
        support(graph.vertices, graph.edge_top), graph.edge_height, atol=ATOL_HEIGHT
    )


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
@pytest.mark.parametrize("phase", [0.0, 0.8, 1.6, 2.9])
def test_rest_faces_hold_the_com_projection(leg_cm: float, phase: float, widest_gap) -> None:
    """A face is a rest state iff the CoM's projection is inside it (the face's vertices,
    seen from the projection, leave no angular gap ≥ π), and tilting a rest state raises it."""
    shapes = _gait_shapes(leg_cm, math.pi / 4, np.array([phase]))
    graph = hull_graph(shapes.points[0])
    rng = np.random.default_rng(RNG_SEED)
    tilt = 1e-3  # [rad]
    for f in range(graph.n_faces):
        n, h = graph.normals[f], graph.heights[f]
        gap = widest_gap(graph.vertices, n, h)
        assert (gap < math.pi) == bool(graph.rest[f])
        if graph.rest[f]:
            t = rng.normal(size=(256, 3))
            t -= (t @ n)[:, None] * n
            t /= np.linalg.norm(t, axis=1, keepdims=True)
            rise = support(graph.vertices, np.cos(tilt) * n + np.sin(tilt) * t) - h
            assert rise.min() > 0


def test_rest_state_energies_match_pinocchio_com_heights() -> None:
    """Upright and inverted straight-body energies are m g × the CoM heights reduced reports."""
    model = RobotModel.from_morphology(Morphology.reference(11.0))
    result = straight(model)
    q0 = np.zeros(model.n_joints)
    com, pts = model.com(q0), model.body_points(q0)
    by_kind = {s.kind: s for s in result.states}
    mg = model.total_mass * GRAVITY
    assert by_kind["upright"].energy_J == pytest.approx(mg * (com[2] - pts[:, 2].min()), abs=1e-12)
    assert by_kind["inverted"].energy_J == pytest.approx(mg * (pts[:, 2].max() - com[2]), abs=1e-12)


def test_mirrored_shape_has_mirrored_rest_states() -> None:
    """Negating the lateral joint angles mirrors the body: rest rolls flip sign, energies stay."""
    model = RobotModel.from_morphology(Morphology.reference(11.0))
    q = rolling(math.pi / 4).angles_at_phase(np.array([1.1]), model.roles)
    mirrored = np.where(np.array(model.roles) == "lateral", -q, q)
    a = analyse(Shapes.from_angles(model, q))
    b = analyse(Shapes.from_angles(model, mirrored))
    key = lambda s: (round(s.energy_J, 9), round(abs(s.roll_rad), 9))  # noqa: E731
    for s, t in zip(sorted(a.states, key=key), sorted(b.states, key=key), strict=True):
        assert s.kind == t.kind
        assert s.energy_J == pytest.approx(t.energy_J, abs=ATOL_ENERGY)
    assert a.barrier.barrier_J == pytest.approx(b.barrier.barrier_J, abs=ATOL_ENERGY)
    assert sorted(round(s.roll_rad, 9) for s in a.states) == sorted(
        round(-s.roll_rad, 9) if abs(abs(s.roll_rad) - math.pi) > 1e-9 else round(s.roll_rad, 9)
        for s in b.states
    )


def test_rest_states_need_the_face_graph_frame() -> None:
    """rest_states sorts by energy and reports m g h for every rest face."""
    model = RobotModel.from_morphology(Morphology.reference(0.0))
    shapes = Shapes.from_angles(model, np.zeros((1, model.n_joints)))
    graph = hull_graph(shapes.points[0])
    states = rest_states(graph, tuple(v[0] for v in shapes.frame), shapes.mass)
    assert len(states) == int(graph.rest.sum())
    energies = [s.energy_J for s in states]
    assert energies == sorted(energies)
    np.testing.assert_allclose(energies, np.sort(graph.heights[graph.rest]) * shapes.mass * GRAVITY)


def test_batched_hull_graphs_equal_one_by_one() -> None:
    """hull_graphs over a batch gives, shape by shape, the graphs of separate calls."""
    shapes = _gait_shapes(11.0, math.pi / 4, np.linspace(0.0, 6.0, 7))
    for s, graph in enumerate(hull_graphs(shapes.points)):
        single = hull_graph(shapes.points[s])
        for name in ("normals", "heights", "rest", "edges", "edge_height", "edge_top"):
            np.testing.assert_array_equal(getattr(graph, name), getattr(single, name))
