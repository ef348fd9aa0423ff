r"""Rest states of one shape: the hull faces that hold the CoM, with their kind and roll.

**Kinds.** A rest state's orientation is written as roll γ and pitch θ in the roll frame of
:func:`reduced.roll.roll_frame`, so γ is the roll measure the rollout and the simulation
report. With :data:`reduced.protocol.CAPTURE` = π/4 (the band the roll counting uses):
``upright`` when |γ| < π/4, ``inverted`` when |γ| > 3π/4, ``side`` otherwise — unless the
body axis is nearer vertical than horizontal (|θ| > :data:`END_PITCH` = π/4): then ``end``
(standing on the head or the tail end, where γ says little and is undefined at |θ| = π/2).

**Merging.** Rest states whose CoM heights differ by at most :data:`MERGE_HEIGHT` = 5 µm (an
energy m g · 5 µm, 0.04 mJ for the 0.79 kg reference robot, 0.18 mJ for a 3.7 kg snake) and
whose up directions are at most :data:`MERGE_ANGLE` = 0.3 rad apart are one state
(single linkage: a chain of such neighbours is one set). A straight chain of coaxial cylinders
rests on a neutral family of orientations, which the cylinders' polygonal sampling
(:mod:`reduced.shapes`, faces 2π/32 = 0.196 rad apart) splits into dozens of faces of equal
energy; merged, they are one neutral set. A set is ``upright`` if any of its faces is (the body
rolls into it at no cost), else of its lowest state's kind; it keeps all its faces
(:attr:`RestState.faces`) and stands at its lowest face of that kind. The reference robots'
rest states are never that close (the closest pair within 0.3 rad, in a curled gait shape of
the 11 cm robot, is 11 µm of CoM height apart): none merge, their outputs are unchanged.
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
MERGE_HEIGHT = 5e-6  # [m] CoM heights this close (and up directions MERGE_ANGLE close): one state
MERGE_ANGLE = 0.3  # [rad] up directions this close (and heights MERGE_HEIGHT close): one state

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
        faces: Every face of the merged set (module docstring), ``face`` among them.
    """

    kind: str
    energy_J: float  # noqa: N815
    height_m: float
    roll_rad: float
    pitch_rad: float
    up: np.ndarray
    face: int
    faces: tuple[int, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """Plain data (JSON-ready)."""
        return {
            "kind": self.kind,
            "energy_J": self.energy_J,
            "height_m": self.height_m,
            "roll_rad": self.roll_rad,
            "pitch_rad": self.pitch_rad,
        }


def _merged(states: list[RestState]) -> list[RestState]:
    """Sets of near-equal states (module docstring), each as one state; ``states`` sorted."""
    n = len(states)
    label = list(range(n))

    def find(i: int) -> int:
        while label[i] != i:
            label[i] = label[label[i]]
            i = label[i]
        return i

    cos_angle = math.cos(MERGE_ANGLE)
    for i in range(n):
        for j in range(i + 1, n):
            if states[j].height_m - states[i].height_m > MERGE_HEIGHT:
                break  # sorted by height: no later state is close enough
            if float(states[i].up @ states[j].up) >= cos_angle:
                label[find(j)] = find(i)
    groups: dict[int, list[RestState]] = {}
    for i, state in enumerate(states):
        groups.setdefault(find(i), []).append(state)
    out = []
    for members in groups.values():
        kinds = {m.kind for m in members}
        kind = "upright" if "upright" in kinds else members[0].kind
        head = next(m for m in members if m.kind == kind)
        head.faces = tuple(m.face for m in members)
        out.append(head)
    return sorted(out, key=lambda s: s.energy_J)


def rest_states(graph: HullGraph, frame: Frame, mass: float) -> list[RestState]:
    """Rest states of a shape's hull graph, near-equal ones merged (module docstring), lowest
    energy first (``frame`` in the head frame)."""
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
            (int(f),),
        )
        for f, g, p in zip(faces, gamma, pitch, strict=True)
    ]
    return _merged(sorted(states, key=lambda s: s.energy_J))
