r"""Rest states of one shape: the hull faces that hold the CoM, with their kind and roll.

**Kinds.** A rest state's orientation is written as roll γ and pitch θ in the roll frame of
:func:`reduced.roll.roll_frame`, so γ is the roll measure the rollout and the simulation
report. With :data:`reduced.protocol.CAPTURE` = π/4 (the band the roll counting uses):
``upright`` when |γ| < π/4, ``inverted`` when |γ| > 3π/4, ``side`` otherwise — unless the
body axis is nearer vertical than horizontal (|θ| > :data:`END_PITCH` = π/4): then ``end``
(standing on the head or the tail end, where γ says little and is undefined at |θ| = π/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landscape.hull import HullGraph
from reduced.model import GRAVITY
from reduced.protocol import CAPTURE

KINDS = ("upright", "inverted", "side", "end")
END_PITCH = math.pi / 4  # [rad] |θ| above this: the body axis is nearer vertical than horizontal

Frame = tuple[np.ndarray, np.ndarray, np.ndarray]


def roll_pitch(up: np.ndarray, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
    """Roll γ ∈ (−π, π] and pitch θ ∈ [−π/2, π/2] [rad] of up directions (..., 3) in ``frame``."""
    x, y, z = frame
    up = np.asarray(up, dtype=float)
    gamma = np.arctan2(up @ y, up @ z)
    pitch = np.arcsin(np.clip(up @ x, -1.0, 1.0))
    return gamma, pitch


def kind_of(gamma: float, pitch: float) -> str:
    """Kind of a rest state from its roll and pitch [rad] (bands in the module docstring)."""
    if abs(pitch) > END_PITCH:
        return "end"
    g = abs(math.remainder(gamma, 2.0 * math.pi))
    if g < CAPTURE:
        return "upright"
    if g > math.pi - CAPTURE:
        return "inverted"
    return "side"


@dataclass
class RestState:
    """A stable resting orientation of a shape: a hull face that holds the CoM's projection.

    Attributes:
        kind: ``upright``, ``inverted``, ``side`` or ``end``.
        energy_J: Potential energy m g h [J], h the CoM height (zero with the CoM on the ground).
        height_m: CoM height above the ground [m].
        roll_rad: Roll γ [rad].
        pitch_rad: Pitch θ [rad].
        up: World up in the head frame (unit).
        face: Index of the face in the shape's :class:`~landscape.hull.HullGraph`.
    """

    kind: str
    energy_J: float  # noqa: N815
    height_m: float
    roll_rad: float
    pitch_rad: float
    up: np.ndarray
    face: int

    def to_dict(self) -> dict[str, object]:
        """Plain data (JSON-ready)."""
        return {
            "kind": self.kind,
            "energy_J": self.energy_J,
            "height_m": self.height_m,
            "roll_rad": self.roll_rad,
            "pitch_rad": self.pitch_rad,
        }


def rest_states(graph: HullGraph, frame: Frame, mass: float) -> list[RestState]:
    """Rest states of a shape's hull graph, lowest energy first (``frame`` in the head frame)."""
    faces = np.flatnonzero(graph.rest)
    gamma, pitch = roll_pitch(graph.normals[faces], frame)
    states = [
        RestState(
            kind_of(float(g), float(p)),
            float(mass * GRAVITY * graph.heights[f]),
            float(graph.heights[f]),
            float(g),
            float(p),
            graph.normals[f].copy(),
            int(f),
        )
        for f, g, p in zip(faces, gamma, pitch, strict=True)
    ]
    return sorted(states, key=lambda s: s.energy_J)
