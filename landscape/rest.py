r"""Rest states of one shape: the hull faces that hold the CoM, with their kind and roll.

**Kinds.** A rest state's orientation is written as roll γ and pitch θ in the roll frame of
:func:`reduced.model.roll.roll_frame`, so γ is the roll measure the rollout and the simulation
report. With :data:`reduced.protocol.CAPTURE` = π/4 (the band the roll counting uses):
``upright`` when |γ| < π/4, ``inverted`` when |γ| > 3π/4, ``side`` otherwise — unless the
body axis is nearer vertical than horizontal (|θ| > :data:`END_PITCH` = π/4): then ``end``
(standing on the head or the tail end, where γ says little and is undefined at |θ| = π/2).

**Merging.** Rest states whose CoM heights differ by at most :data:`MERGE_HEIGHT` = 5 µm (an
energy m g · 5 µm, 0.04 mJ for the 0.79 kg reference robot, 0.18 mJ for a 3.7 kg snake) and
whose up directions are at most :data:`MERGE_ANGLE` = 0.3 rad apart are one state
(single linkage: a chain of such neighbours is one set). A set is ``upright`` if any of its
faces is (the body rolls into it at no cost), else of its lowest state's kind; it keeps all its
faces (:attr:`RestState.faces`) and stands at its lowest face of that kind (a neutral set,
below: at its face nearest the middle of that kind's band, γ = 0 or π).

**Exact heights, neutral sets.** For a body with curved pieces the body settles from each rest
face of the skeleton into its exact rest state (:mod:`landscape.exact`) before merging; a face
a round piece rolls off ends in a deeper state that other faces reach too. A straight chain of
coaxial cylinders with its CoM on their axis rests on a whole circle of orientations, which
the skeleton (cylinders sampled every 2π/32 = 0.196 rad) splits into dozens of faces; exact,
they all lie at the cylinders' radius within rounding, so they merge into one set, reported
as neutral (:attr:`RestState.neutral`: heights within :data:`NEUTRAL_HEIGHT`). The reference robots'
rest states are never that close (the closest pair within 0.3 rad, in a curled gait shape of
the 11 cm robot, is 11 µm of CoM height apart): none merge, their outputs are unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from landscape.hull import HullGraph
from reduced.model.floor import GRAVITY
from reduced.protocol import CAPTURE

KINDS = ("upright", "inverted", "side", "end")
END_PITCH = math.pi / 4  # [rad] |θ| above this: the body axis is nearer vertical than horizontal
MERGE_HEIGHT = 5e-6  # [m] CoM heights this close (and up directions MERGE_ANGLE close): one state
MERGE_ANGLE = 0.3  # [rad] up directions this close (and heights MERGE_HEIGHT close): one state
NEUTRAL_HEIGHT = 1e-9  # [m] a merged set whose faces' heights agree this well is neutral …
NEUTRAL_ANGLE = 1e-3  # [rad] … if its faces are this far apart (not one point found twice)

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
        neutral: Whether the set is a neutral family: more than one face, all at one height
            within :data:`NEUTRAL_HEIGHT` and some :data:`NEUTRAL_ANGLE` apart (a body that
            rolls on it at no cost).
    """

    kind: str
    energy_J: float  # noqa: N815
    height_m: float
    roll_rad: float
    pitch_rad: float
    up: np.ndarray
    face: int
    faces: tuple[int, ...] = ()
    neutral: bool = False

    def to_dict(self) -> dict[str, object]:
        """Plain data (JSON-ready)."""
        return {
            "kind": self.kind,
            "energy_J": self.energy_J,
            "height_m": self.height_m,
            "roll_rad": self.roll_rad,
            "pitch_rad": self.pitch_rad,
            "neutral": self.neutral,
        }


def _off_centre(state: RestState) -> float:
    """How far [rad] a state's roll is from the middle of its kind's band (0 or π)."""
    g = abs(math.remainder(state.roll_rad, 2.0 * math.pi))
    return g if state.kind == "upright" else abs(math.pi - g) if state.kind == "inverted" else 0.0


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
        spread = max(m.height_m for m in members) - min(m.height_m for m in members)
        apart = min(float(m.up @ members[0].up) for m in members) < math.cos(NEUTRAL_ANGLE)
        neutral = apart and spread <= NEUTRAL_HEIGHT
        of_kind = [m for m in members if m.kind == kind]
        # a neutral set is equally low everywhere: it stands nearest the middle of its kind
        head = (
            min(of_kind, key=lambda m: (round(_off_centre(m), 9), m.roll_rad))
            if neutral
            else of_kind[0]
        )
        head.faces = tuple(m.face for m in members)
        head.neutral = neutral
        out.append(head)
    return sorted(out, key=lambda s: s.energy_J)


def rest_states(graph: HullGraph, frame: Frame, mass: float) -> list[RestState]:
    """Rest states of a shape's hull graph, near-equal ones merged (module docstring), lowest
    energy first (``frame`` in the head frame)."""
    faces = np.flatnonzero(graph.rest)
    ups, heights = graph.normals[faces].copy(), graph.heights[faces].copy()
    if graph.exact is not None:
        for i, f in enumerate(faces):
            ups[i], heights[i] = graph.exact.rest(graph.normals[f])
        # the body may settle away from a skeleton face (a polygon's flat holds what a round
        # piece rolls off): a state then stands at the skeleton face nearest to it
        faces = np.argmax(ups @ graph.normals.T, axis=1)
    gamma, pitch = roll_pitch(ups, frame)
    states = [
        RestState(
            kind_of(float(g), float(p)),
            float(mass * GRAVITY * h),
            float(h),
            float(g),
            float(p),
            up,
            int(f),
            (int(f),),
        )
        for f, up, h, g, p in zip(faces, ups, heights, gamma, pitch, strict=True)
    ]
    return _merged(sorted(states, key=lambda s: s.energy_J))
