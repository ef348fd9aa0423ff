"""Pitch-relaxed U(γ) and the roll × pitch map against brute force and mirror symmetry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from landscape.barrier import analyse
from landscape.energy import Shapes, energy
from landscape.maps import energy_map, roll_grid, roll_profile, roll_profile_grid
from reduced.gait import rolling
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel

PITCHES = 1801  # brute-force pitch samples over [−π/2, π/2]
ATOL_EXACT = 1e-12  # [J]


def _analysis(leg_cm: float, amplitude: float, phase: float, mirror: bool = False):
    model = RobotModel.from_morphology(Morphology.reference(leg_cm))
    q = rolling(amplitude).angles_at_phase(phase, model.roles)
    if mirror:
        q = np.where(np.array(model.roles) == "lateral", -q, q)
    shapes = Shapes.from_angles(model, q)
    return shapes, analyse(shapes)


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
@pytest.mark.parametrize(
    "amplitude, phase", [(0.0, 0.0), (math.pi / 4, 0.7), (math.pi / 6, 2.4), (math.pi / 2, 4.0)]
)
def test_exact_profile_is_the_minimum_over_pitch(
    leg_cm: float, amplitude: float, phase: float
) -> None:
    """The exact pitch-relaxed U(γ) is never above a dense pitch grid and below it by at most
    the grid's Lipschitz step (m g max|q| × half the pitch spacing)."""
    _, a = _analysis(leg_cm, amplitude, phase)
    gamma = roll_grid(360)
    exact = roll_profile(a.graph, a.frame, a.mass, gamma)
    brute = roll_profile_grid(a.graph, a.frame, a.mass, gamma, PITCHES)
    step = math.pi / (PITCHES - 1) / 2
    lipschitz = a.mass * 9.81 * np.linalg.norm(a.graph.vertices, axis=1).max()
    assert np.all(exact.energy_J <= brute.energy_J + ATOL_EXACT)
    assert np.all(brute.energy_J - exact.energy_J <= lipschitz * step)


@pytest.mark.parametrize("leg_cm", [0.0, 11.0])
def test_profile_pitch_reproduces_its_energy(leg_cm: float) -> None:
    """U evaluated with energy.py at (γ, θ*(γ)) from the raw body points equals the profile."""
    shapes, a = _analysis(leg_cm, math.pi / 4, 1.9)
    gamma = roll_grid(90)
    prof = roll_profile(a.graph, a.frame, a.mass, gamma)
    up = shapes.up(gamma, prof.pitch)  # (1, G, 3)
    np.testing.assert_allclose(energy(shapes.points, up, shapes.mass)[0], prof.energy_J, atol=1e-12)


def test_mirrored_shape_gives_the_mirrored_landscape() -> None:
    """Negating the lateral joints mirrors the body: U'(γ) = U(−γ), U'(γ, θ) = U(−γ, θ)."""
    _, a = _analysis(11.0, math.pi / 4, 1.2)
    _, b = _analysis(11.0, math.pi / 4, 1.2, mirror=True)
    gamma = roll_grid(360)
    u = roll_profile(a.graph, a.frame, a.mass, gamma).energy_J
    u_mirror = roll_profile(b.graph, b.frame, b.mass, -gamma).energy_J
    np.testing.assert_allclose(u_mirror, u, atol=1e-12)
    ma = energy_map(a.graph, a.frame, a.mass, rolls=36, pitches=19)
    mb = energy_map(b.graph, b.frame, b.mass, rolls=36, pitches=19)
    # roll grid −π + kΔ: −γ_k = γ_{(36 − k) mod 36}
    np.testing.assert_allclose(mb.energy_J[:, (-np.arange(36)) % 36], ma.energy_J, atol=1e-12)


def test_map_minimum_over_pitch_bounds_the_profile() -> None:
    """Each column of the roll × pitch map is no lower than the exact pitch-relaxed U(γ)."""
    _, a = _analysis(0.0, math.pi / 3, 0.5)
    emap = energy_map(a.graph, a.frame, a.mass, rolls=72, pitches=181)
    prof = roll_profile(a.graph, a.frame, a.mass, emap.gamma)
    assert np.all(emap.energy_J.min(axis=0) >= prof.energy_J - ATOL_EXACT)
    assert emap.energy_J.shape == (181, 72)


def test_profile_does_not_depend_on_the_roll_order() -> None:
    """Shuffled rolls (the general path) give the same U(γ) as the sorted uniform grid."""
    _, a = _analysis(11.0, math.pi / 4, 2.6)
    gamma = roll_grid(180)
    order = np.random.default_rng(5).permutation(180)
    sorted_u = roll_profile(a.graph, a.frame, a.mass, gamma).energy_J
    shuffled = roll_profile(a.graph, a.frame, a.mass, gamma[order]).energy_J
    np.testing.assert_allclose(shuffled, sorted_u[order], atol=ATOL_EXACT)
