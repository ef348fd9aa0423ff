r"""Energy landscapes of one shape: U(γ) with pitch relaxed, and the map over roll × pitch.

Orientations are u(γ, θ) = cos θ (cos γ z_B + sin γ y_B) + sin θ x_B in the roll frame
(:func:`reduced.model.roll.up_direction`), γ ∈ [−π, π) the roll measure, θ ∈ [−π/2, π/2] the pitch
of the body axis.

**Pitch relaxed, exactly.** For fixed γ the orientations θ ∈ [−π/2, π/2] form a half great
circle (a meridian from −x_B to x_B). Inside the normal cone of one hull vertex v the energy is
m g u·v, a cosine of θ, concave wherever positive (and the CoM height always is), so the
minimum over the meridian lies where it crosses a tipping edge's arc (or at an end, θ = ±π/2).
:func:`roll_profile` evaluates exactly those crossings, with no pitch grid;
:func:`roll_profile_grid` is the brute-force minimum over a pitch grid that checks it.

**Curved pieces.** For a body with cylinders, spheres or capsules the hull is their inscribed
skeleton (:mod:`landscape.exact`): every U here is the exact one, the map and the grid directly
from the exact heights, U(γ) by a golden-section search of the exact heights over the pitch
within :data:`PITCH_WINDOW` of the skeleton's minimising θ*(γ) (the skeleton is below the body
by at most the sampling bound of :mod:`reduced.model.shapes`, so only a second minimum that close in
height could be missed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landscape.hull import ARC_TOL, HullGraph, support
from reduced.model.floor import GRAVITY
from reduced.model.roll import up_direction

Frame = tuple[np.ndarray, np.ndarray, np.ndarray]
SWEEP_TOL = 1e-9  # [rad] slack when deciding which meridians an arc crosses
REFINE_SAMPLES = 21  # rolls per refinement of the roll-only barrier's top
PITCH_WINDOW = 0.25  # [rad] exact pitch search around the skeleton's (curved pieces only)
GOLDEN_STEPS = 48  # golden-section steps: the window shrinks to 0.618^48 of itself (1e-10)


@dataclass
class RollProfile:
    """U(γ) with pitch relaxed.

    Attributes:
        gamma: Rolls γ [rad] (G,).
        energy_J: min over pitch of U at each γ [J] (G,).
        pitch: The minimising pitch θ*(γ) [rad] (G,).
    """

    gamma: np.ndarray
    energy_J: np.ndarray  # noqa: N815
    pitch: np.ndarray


def roll_grid(n: int = 360) -> np.ndarray:
    """``n`` uniform rolls over [−π, π) [rad]."""
    return -math.pi + 2.0 * math.pi * np.arange(n) / n


def roll_profile(graph: HullGraph, frame: Frame, mass: float, gamma: np.ndarray) -> RollProfile:
    r"""Exact U(γ) = min_θ U(γ, θ) [J] from the tipping-edge arcs crossing each meridian.

    The arc of the edge between faces a and b lies on the great circle with normal
    c = n_a × n_b; travelling from n_a to n_b the roll changes monotonically, at a rate
    ∝ −c·x_B, so the arc crosses exactly the meridians swept from γ(n_a) to γ(n_b). The meridian
    of γ lies in the plane with normal −cos γ y_B + sin γ z_B; it meets the arc along
    k = cos γ (c × y_B) + sin γ (z_B × c), taken with the sign that puts it on the meridian
    (k·(cos γ z_B + sin γ y_B) > 0). Arcs inside one meridian plane (c·x_B = 0) are skipped:
    their lowest points are face normals, which other arcs reach.
    """
    x, y, z = (np.asarray(v, dtype=float) for v in frame)
    gamma = np.asarray(gamma, dtype=float)
    n_a = graph.normals[graph.edges[:, 0]]
    n_b = graph.normals[graph.edges[:, 1]]
    c = np.cross(n_a, n_b)
    cx = c @ x
    keep = np.abs(cx) > ARC_TOL
    c, point, n_a, n_b, cx = c[keep], graph.edge_point[keep], n_a[keep], n_b[keep], cx[keep]
    ga, gb = np.arctan2(n_a @ y, n_a @ z), np.arctan2(n_b @ y, n_b @ z)
    lo = np.where(cx < 0, ga, gb)  # dγ/ds ∝ −c·x_B along the arc from n_a to n_b
    sweep = np.mod(np.where(cx < 0, gb - ga, ga - gb), 2.0 * math.pi)
    # grid rolls inside [lo, lo + sweep] modulo 2π, with a small slack; sorted uniform grid
    # assumed for the index arithmetic, any other order falls back to a dense test
    edge, roll = _crossed(gamma, lo, sweep)
    # per edge, k = cos γ k1 + sin γ k2 and the dot products k·w are sums of per-edge scalars
    k1, k2 = np.cross(c, y), np.cross(z, c)
    cg, sg = np.cos(gamma)[roll], np.sin(gamma)[roll]

    def dot(w: np.ndarray) -> np.ndarray:
        w1, w2 = np.sum(k1 * w, axis=-1), np.sum(k2 * w, axis=-1)
        return cg * w1[edge] + sg * w2[edge]

    norm = np.sqrt(
        cg * cg * np.sum(k1 * k1, axis=1)[edge]
        + 2.0 * cg * sg * np.sum(k1 * k2, axis=1)[edge]
        + sg * sg * np.sum(k2 * k2, axis=1)[edge]
    )
    scale = np.sign(cg * dot(z) + sg * dot(y)) / norm  # onto the meridian, unit length
    h = dot(point) * scale
    best = np.full(len(gamma), np.inf)
    np.minimum.at(best, roll, h)
    pitch = np.zeros(len(gamma))
    hit = h <= best[roll]
    pitch[roll[hit]] = np.arcsin(np.clip((dot(x) * scale)[hit], -1.0, 1.0))
    ends = support(graph.vertices, np.stack([x, -x]))  # θ = ±π/2
    end = int(np.argmin(ends))
    use_end = ends[end] < best
    best = np.where(use_end, ends[end], best)
    pitch = np.where(use_end, math.pi / 2 if end == 0 else -math.pi / 2, pitch)
    if graph.exact is not None:
        best, pitch = _exact_pitch(graph, frame, gamma, pitch)
    return RollProfile(gamma, mass * GRAVITY * best, pitch)


def _exact_pitch(
    graph: HullGraph, frame: Frame, gamma: np.ndarray, pitch: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    r"""The exact min over pitch of h(γ, θ) [m] and its θ [rad] near the skeleton's θ*(γ):
    golden-section search of the exact heights within :data:`PITCH_WINDOW` of θ*, all rolls at
    once, never above the exact height at θ* itself."""

    def h(theta: np.ndarray) -> np.ndarray:
        return graph.height(up_direction(gamma, theta, frame))

    lo = np.maximum(pitch - PITCH_WINDOW, -math.pi / 2)
    hi = np.minimum(pitch + PITCH_WINDOW, math.pi / 2)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    ha, hb = h(a), h(b)
    for _ in range(GOLDEN_STEPS):
        left = ha < hb  # the minimum is in [lo, b]
        hi, lo = np.where(left, b, hi), np.where(left, lo, a)
        a, b = np.where(left, hi - ratio * (hi - lo), b), np.where(left, a, lo + ratio * (hi - lo))
        new = h(np.where(left, a, b))
        ha, hb = np.where(left, new, hb), np.where(left, ha, new)
    theta = np.where(ha < hb, a, b)
    found, start = np.minimum(ha, hb), h(pitch)
    return np.where(found < start, found, start), np.where(found < start, theta, pitch)


def _crossed(gamma: np.ndarray, lo: np.ndarray, sweep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(edge, roll) index pairs with roll γ inside [lo, lo + sweep] (mod 2π, slack SWEEP_TOL)."""
    n = len(gamma)
    step = 2.0 * math.pi / n
    if n > 1 and np.allclose(gamma, gamma[0] + step * np.arange(n), atol=1e-12, rtol=0.0):
        first = np.ceil((lo - SWEEP_TOL - gamma[0]) / step).astype(int)
        last = np.floor((lo + sweep + SWEEP_TOL - gamma[0]) / step).astype(int)
        count = np.maximum(last - first + 1, 0)
        edge = np.repeat(np.arange(len(lo)), count)
        offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        return edge, np.mod(np.repeat(first, count) + offset, n)
    rel = np.mod(gamma[None, :] - lo[:, None] + SWEEP_TOL, 2.0 * math.pi)
    return np.nonzero(rel <= sweep[:, None] + 2.0 * SWEEP_TOL)


def roll_profile_grid(
    graph: HullGraph, frame: Frame, mass: float, gamma: np.ndarray, pitches: int = 721
) -> RollProfile:
    """Brute-force U(γ) = min over ``pitches`` uniform pitches in [−π/2, π/2] [J]."""
    theta = np.linspace(-math.pi / 2, math.pi / 2, pitches)
    up = up_direction(np.asarray(gamma)[:, None], theta[None, :], frame)
    h = graph.height(up)
    best = np.argmin(h, axis=1)
    return RollProfile(np.asarray(gamma), mass * GRAVITY * h.min(axis=1), theta[best])


@dataclass
class EnergyMap:
    """U over roll × pitch.

    Attributes:
        gamma: Rolls γ [rad] (G,).
        pitch: Pitches θ [rad] (T,).
        energy_J: U(γ, θ) [J] (T, G).
    """

    gamma: np.ndarray
    pitch: np.ndarray
    energy_J: np.ndarray  # noqa: N815


def energy_map(
    graph: HullGraph, frame: Frame, mass: float, rolls: int = 360, pitches: int = 181
) -> EnergyMap:
    """U(γ, θ) [J] on a uniform roll × pitch grid covering the whole sphere."""
    gamma = roll_grid(rolls)
    pitch = np.linspace(-math.pi / 2, math.pi / 2, pitches)
    up = up_direction(gamma[None, :], pitch[:, None], frame)
    return EnergyMap(gamma, pitch, mass * GRAVITY * graph.height(up))


def roll_barrier(
    graph: HullGraph,
    frame: Frame,
    mass: float,
    start: tuple[float, float],
    target_roll: float,
    *,
    samples: int = 361,
    refine: int = 3,
) -> float:
    """The roll-only (1-D) barrier [J]: pitch relaxed, the cheaper way round in γ.

    The largest pitch-relaxed U(γ) from ``start`` = (γ, U) [rad, J] to ``target_roll`` [rad],
    over whichever of the two ways round is lower, minus the start's U. Each way is sampled at
    ``samples`` rolls, then ``refine`` times resampled within one sample of its highest one
    (:data:`REFINE_SAMPLES` rolls each time).
    """
    g0, u0 = start
    forward = np.mod(target_roll - g0, 2.0 * math.pi)
    tops = []
    for span in (forward, forward - 2.0 * math.pi):
        rolls = g0 + span * np.linspace(0.0, 1.0, samples)
        lo_end, hi_end = min(rolls[0], rolls[-1]), max(rolls[0], rolls[-1])
        step, top = abs(span) / (samples - 1), -math.inf
        for _ in range(refine + 1):
            energy = roll_profile(graph, frame, mass, _wrap(rolls)).energy_J
            i = int(np.argmax(energy))
            top = max(top, float(energy[i]))
            lo, hi = max(rolls[i] - step, lo_end), min(rolls[i] + step, hi_end)
            rolls = np.linspace(lo, hi, REFINE_SAMPLES)
            step = (hi - lo) / (REFINE_SAMPLES - 1)
        tops.append(top)
    return float(min(tops) - u0)


def _wrap(gamma: np.ndarray) -> np.ndarray:
    return np.remainder(gamma + math.pi, 2.0 * math.pi) - math.pi
