r"""Quasi-static rollout: follow the rest state of a body whose shape changes along a gait.

Quasi-statically (slow gait, heavy damping, no slip) the body keeps its contact face while
that face holds the CoM's projection and otherwise tips by the exact steepest descent of its
CoM height (:mod:`landscape.descent`).

**Rollout.** Gait phase ψ = ωt + φ0 (φ0 the perturbation's phase offset). One cycle of shapes
at ψ_j = 2πj/M (M = ``steps_per_cycle``) serves every cycle and trial; a trial starts
exactly at ψ = φ0, steps through the table points ψ_j in [φ0, φ0 + 2π·cycles) and ends exactly
at φ0 + 2π·cycles, so its shapes lie exactly on the gait path (only the first and the last
steps are shorter). Start: the gait's initial shape, up = the inverted orientation γ = π of
that shape's roll frame tilted by the perturbation's roll and pitch offsets, descended to rest.

**Step.** :data:`STEPS_PER_CYCLE` = 192 shapes per cycle (1.9° of gait phase per step):
doubling it changes the predicted diagram only in a few cells at the edges of the righting
regions (``benchmarks/diagram.py --steps-per-cycle``); the tests check M against 2M on cells
away from those edges.

**Roll.** γ(t) is :func:`reduced.roll.roll_angles` of the link rotations turned into the world
by :func:`reduced.roll.rotation_from_up`, unwrapped, and counted by
:func:`reduced.protocol.count_rolls`, exactly as the dynamic simulation is.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from landscape.descent import RolloutError, descend, follow
from reduced.gait import GaitLike
from reduced.limits import check_reach
from reduced.model import RobotModel
from reduced.protocol import CYCLES, Perturbation, RollCount, count_rolls
from reduced.roll import roll_angles, roll_frame, rotation_from_up, unwrap_roll, up_direction

STEPS_PER_CYCLE = 192  # shapes per gait cycle (see the module docstring)
_CHUNK = 20_000  # samples per batch of the roll measure


@dataclass
class Rollout:
    """One quasi-static rollout.

    Attributes:
        t: Sample times (T,) [s].
        phase: Gait phase ωt (T,) [rad] (the perturbation's offset φ0 not included).
        gamma: Unwrapped body roll (T,) [rad] by :mod:`reduced.roll`.
        up: World up expressed in the head frame (T, 3) [unit].
        count: The rolls counted from γ by :func:`reduced.protocol.count_rolls`.
    """

    t: np.ndarray
    phase: np.ndarray
    gamma: np.ndarray
    up: np.ndarray
    count: RollCount

    def rights(self) -> bool:
        """Whether the body rolled once per cycle (:meth:`RollCount.succeeded`)."""
        return self.count.succeeded()


# ---- shape tables and the rollout loop --------------------------------------------------------
@dataclass
class _Table:
    r"""Frozen shapes, head frame: contact points relative to the CoM (S, P, 3) [m], the sum
    of the link rotations :math:`\sum_k R_k` (S, 1, 3, 3) and the head and tail link origins
    (S, 2, 3) [m].

    The roll measure and its frame read the links' rotations only through the sum of their
    dorsal (third) columns, so one summed "link" gives them exactly the same body roll and
    frame as the K links, for a K-th of the work.
    """

    points: np.ndarray
    rotations: np.ndarray
    ends: np.ndarray

    @classmethod
    def build(cls, model: RobotModel, Q: np.ndarray, keep: np.ndarray) -> _Table:
        R, p = model.link_placements_batch(Q)
        com = model.com_batch(Q)
        link, local = model.point_link[keep], model.points_local[keep]
        pts = np.empty((len(Q), len(keep), 3))
        for k in np.unique(link):  # kept points are grouped by link
            sel = np.flatnonzero(link == k)
            a, b = sel[0], sel[-1] + 1
            np.matmul(local[None, a:b], R[:, k].swapaxes(1, 2), out=pts[:, a:b])
            pts[:, a:b] += (p[:, k] - com)[:, None]
        return cls(pts, R.sum(axis=1, keepdims=True), p[:, [0, -1]])

    def roll(self, rows: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Body roll γ [rad] of shapes ``rows`` held with world up ``up`` (head frame)."""
        turn = rotation_from_up(up)
        ends = np.einsum("nij,nkj->nki", turn, self.ends[rows])
        body, _ = roll_angles(turn[:, None] @ self.rotations[rows], ends[:, 0], ends[:, 1])
        return body


def rollouts(
    model: RobotModel,
    gaits: Sequence[GaitLike],
    perturbations: Sequence[Sequence[Perturbation]],
    cycles: float = CYCLES,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Callable[[int, int], None] | None = None,
) -> list[list[Rollout]]:
    """Quasi-static rollouts of many trials at once (see the module docstring).

    Args:
        model: The robot.
        gaits: One gait per cell; its shapes over one cycle are computed once.
        perturbations: For each gait, the perturbations of its trials.
        cycles: Gait cycles to run.
        steps_per_cycle: Shapes per cycle M.
        progress: Called as ``progress(done, total)`` after each time step.

    Returns:
        For each gait, one :class:`Rollout` per perturbation.
    """
    if len(gaits) != len(perturbations):
        raise RolloutError("one list of perturbations per gait is needed")
    for gait in gaits:
        check_reach(model, gait)
    if not (cycles > 0 and math.isfinite(cycles)):
        raise RolloutError(f"cycles must be > 0, got {cycles}")
    if int(steps_per_cycle) != steps_per_cycle or steps_per_cycle < 4:
        raise RolloutError(f"steps_per_cycle must be an integer ≥ 4, got {steps_per_cycle}")
    M = int(steps_per_cycle)
    step = 2.0 * math.pi / M
    cell = np.array([c for c, reps in enumerate(perturbations) for _ in reps], dtype=int)
    reps = [p for ps in perturbations for p in ps]
    if not reps:
        return [[] for _ in gaits]
    off = np.array([p.phase_offset for p in reps])
    span = 2.0 * math.pi * cycles
    j0 = np.ceil(off / step - 1e-9).astype(int)
    n_in = np.ceil((off + span) / step - 1e-9).astype(int) - j0
    length = int(n_in.max()) + 2  # start, table points, end
    grid = step * np.arange(M)
    Q = [g.angles_at_phase(grid, model.roles) for g in gaits]
    ends_q = [
        gaits[c].angles_at_phase([o, o + span], model.roles) for c, o in zip(cell, off, strict=True)
    ]
    table = _Table.build(model, np.concatenate(Q + ends_q), model.extreme_points)

    N, base = len(reps), len(gaits) * M
    k = np.arange(length)
    rows = cell[:, None] * M + (j0[:, None] + k[None, :] - 1) % M
    rows[:, 0] = base + 2 * np.arange(N)
    rows[k[None, :] > n_in[:, None]] = (base + 2 * np.arange(N) + 1).repeat(length - 1 - n_in)
    phase = np.clip(step * (j0[:, None] + k[None, :] - 1) - off[:, None], 0.0, span)
    phase[:, 0] = 0.0

    start = rows[:, 0]
    frame = roll_frame(table.rotations[start], table.ends[start, 0], table.ends[start, 1])
    roll0 = np.array([math.pi + p.roll_offset for p in reps])
    up0 = up_direction(roll0, np.array([p.pitch_offset for p in reps]), frame)
    downs = np.empty((N, length, 3))
    d, tri = descend(table.points[start], -up0)
    downs[:, 0] = d
    follow(table.points, rows, d, tri, downs, progress)
    flat = rows.reshape(-1)
    gamma = np.concatenate(
        [
            table.roll(flat[i : i + _CHUNK], -downs.reshape(-1, 3)[i : i + _CHUNK])
            for i in range(0, len(flat), _CHUNK)
        ]
    ).reshape(N, length)
    gamma = unwrap_roll(gamma.T).T

    out: list[list[Rollout]] = [[] for _ in gaits]
    for r in range(N):
        T = n_in[r] + 2
        g = gamma[r, :T]
        omega = gaits[cell[r]].omega
        ph = phase[r, :T].copy()
        ph[-1] = span
        out[cell[r]].append(Rollout(ph / omega, ph, g, -downs[r, :T], count_rolls(g, cycles)))
    return out


def rollout(
    model: RobotModel,
    gait: GaitLike,
    cycles: float = CYCLES,
    perturbation: Perturbation | None = None,
    steps_per_cycle: int = STEPS_PER_CYCLE,
) -> Rollout:
    """The quasi-static rollout of one trial (see the module docstring).

    Args:
        model: The robot.
        gait: The gait (its own phase φ0 included).
        cycles: Gait cycles to run (ωt ∈ [0, 2π·cycles]).
        perturbation: Initial roll/pitch offsets and gait phase offset; ``None`` = nominal.
        steps_per_cycle: Shapes per cycle M.
    """
    pert = Perturbation.none() if perturbation is None else perturbation
    return rollouts(model, [gait], [[pert]], cycles, steps_per_cycle)[0][0]
