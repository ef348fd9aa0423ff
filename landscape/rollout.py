r"""Quasi-static rollout: follow the rest state of a body whose shape changes along a gait.

Quasi-statically (slow gait, heavy damping, no slip) the body keeps its contact face while
that face holds the CoM's projection and otherwise tips by the exact steepest descent of its
CoM height (:mod:`landscape.descent`). A body with curved pieces (cylinders, spheres,
capsules) is followed on its exact support, not on its polygonal skeleton
(:mod:`landscape.rolling`).

**Rollout.** Gait phase ψ = ωt + φ0 (φ0 the perturbation's phase offset); the run covers
ωt ∈ [ω t_s, ω t_s + 2π·cycles], ω t_s = ``start_phase`` (0 by default), so it starts at
ψ0 = start_phase + φ0. One cycle of shapes at ψ_j = 2πj/M (M = ``steps_per_cycle``) serves
every cycle and trial; a trial starts exactly at ψ0, steps through the table points ψ_j in
[ψ0, ψ0 + 2π·cycles) and ends exactly at ψ0 + 2π·cycles, so its shapes lie exactly on the gait
path (only the first and the last steps are shorter).

**Start** (reduced.protocol). ``settled``: the gait's starting shape q(ψ0), up = the inverted
orientation γ = π of that shape's roll frame tilted by the perturbation's roll and pitch
offsets, descended to rest. ``straight``: the same from the straight body q = 0, whose rest
state is then followed through the ramp of shapes s·q(ψ0), s = i/n (i = 0 … n), before the
gait: n is the smallest number of shapes whose joint step max_j |q_j(ψ0)|/n is no larger than
the gait's own largest joint step between neighbouring table shapes (so the ramp is sampled as
finely as the gait; n = 0 when q(ψ0) = 0, and the start is then the settled one). The ramp's
samples come first (:attr:`Rollout.ramp`, times t < 0 spread over the servos' ramp time
max_j |q_j(ψ0)| / v_max,j) and the roll count starts with them, as on the dynamic side.

**Step.** :data:`STEPS_PER_CYCLE` = 192 shapes per cycle (1.9° of gait phase per step):
doubling it changes the predicted diagram only in a few cells at the edges of the righting
regions (``benchmarks/diagram.py --steps-per-cycle``); the tests check M against 2M on cells
away from those edges.

**Roll.** γ(t) is :func:`reduced.model.roll.held_roll`: :func:`reduced.model.roll.roll_angles` of
the link rotations turned into the world by :func:`reduced.model.roll.rotation_from_up`, unwrapped,
and counted by :func:`reduced.protocol.count_rolls`, exactly as the dynamic simulation is.

Point arrays are (S, P, 3): shape, point, coordinate.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from landscape.descent import RolloutError, descend
from landscape.follow import follow
from landscape.rolling import descend_exact, follow_exact
from landscape.rollout_settings import STEPS_PER_CYCLE
from reduced.experiment.robustness import MAX_SLOPE_DEG
from reduced.gait import GaitLike
from reduced.model.floor import gravity_direction
from reduced.model.limits import check_reach
from reduced.model.robot import RobotModel
from reduced.model.roll import held_roll, roll_frame, unwrap_roll, up_direction
from reduced.protocol import CYCLES, START, Perturbation, RollCount, count_rolls
from reduced.schema import check

# shapes per table: cells are rolled out in batches this size, one thread per core (a small
# working set is faster than one table of every cell; trials do not interact, so the results
# are the same whatever the batches and threads)
_CHUNK_SHAPES = 2048


@dataclass
class Rollout:
    """One quasi-static rollout.

    Attributes:
        t: Sample times (T,) [s], 0 at the gait's start (the ramp of a straight start before).
        phase: Gait phase ωt (T,) [rad] (the perturbation's offset φ0 not included; the start
            phase during a ramp).
        gamma: Unwrapped body roll (T,) [rad] by :mod:`reduced.model.roll`.
        up: World up expressed in the head frame (T, 3) [unit].
        count: The rolls counted from γ by :func:`reduced.protocol.count_rolls`.
        ramp: Leading samples that are a straight start's ramp (shapes s·q(ψ0), not the
            gait's at ``phase``); 0 for a settled start.
        runaway: On a tilted floor, whether a descent did not come to rest within
            :data:`landscape.descent.MAX_EVENTS` touch-downs (the body rolls away down the
            slope); the samples after it repeat its last orientation.
    """

    t: np.ndarray
    phase: np.ndarray
    gamma: np.ndarray
    up: np.ndarray
    count: RollCount
    ramp: int = 0
    runaway: bool = False

    def rights(self) -> bool:
        """Whether the body rolled once per cycle (:meth:`RollCount.succeeded`)."""
        return self.count.succeeded()

    def shapes(self, gait: GaitLike, roles: Sequence[str], phase_offset: float) -> np.ndarray:
        """Joint angles (T, n) [rad] of the shape at each sample: the gait's at ψ = phase + φ0
        (``phase_offset``, the trial's), and before it the ramp's s·q(ψ0), s = i/n."""
        Q = gait.angles_at_phase(self.phase + phase_offset, roles)
        if self.ramp:
            Q[: self.ramp] = Q[self.ramp] * (np.arange(self.ramp) / self.ramp)[:, None]
        return Q


# ---- shape tables and the rollout loop --------------------------------------------------------
@dataclass
class _Table:
    r"""Frozen shapes, head frame: contact points relative to the CoM (S, P, 3) [m], the sum
    of the link rotations :math:`\sum_k R_k` (S, 1, 3, 3), the head and tail link origins
    (S, 2, 3) [m], and for a body with curved pieces their centres relative to the CoM and
    axes (S, F, 3) and radii (F,) [m] (:mod:`landscape.rolling`; ``None`` for a body without).

    The roll measure and its frame read the links' rotations only through the sum of their
    dorsal (third) columns, so one summed "link" gives them exactly the same body roll and
    frame as the K links, for a K-th of the work.
    """

    points: np.ndarray
    rotations: np.ndarray
    ends: np.ndarray
    pieces: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @classmethod
    def build(cls, model: RobotModel, Q: np.ndarray, keep: np.ndarray) -> _Table:
        R, p = model.link_placements_batch(Q)
        com = model.com_of_placements(R, p)
        pts = model.points_of_placements(R, p, origin=com, keep=keep)
        pieces = None
        if len(model.rounds_local):
            pieces = (*model.rounds_of_placements(R, p, com), model.rounds_local.radius)
        return cls(pts, R.sum(axis=1, keepdims=True), p[:, [0, -1]], pieces)

    def roll(self, rows: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Body roll γ [rad] of shapes ``rows`` held with world up ``up`` (head frame)."""
        ends = self.ends[rows]
        return held_roll(self.rotations[rows], ends[:, 0], ends[:, 1], up)


def rollouts(
    model: RobotModel,
    gaits: Sequence[GaitLike],
    perturbations: Sequence[Sequence[Perturbation]],
    cycles: float = CYCLES,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Callable[[int, int], None] | None = None,
    start: str = "settled",
    start_phase: float = 0.0,
    tilts: Sequence[tuple[float, float]] | None = None,
) -> list[list[Rollout]]:
    """Quasi-static rollouts of many trials at once (see the module docstring).

    Args:
        model: The robot.
        gaits: One gait per cell; its shapes over one cycle are computed once.
        perturbations: For each gait, the perturbations of its trials.
        cycles: Gait cycles to run.
        steps_per_cycle: Shapes per cycle M.
        progress: Called as ``progress(done, total)`` (trials) after each batch of gaits.
        start: Start state, ``settled`` or ``straight`` (reduced.protocol.STARTS).
        start_phase: Gait phase ωt at which the run begins [rad].
        tilts: For each gait, the floor's tilt (``floor_roll``, ``floor_pitch``) [rad] of
            :mod:`reduced.model.floor`, each within
            ±:data:`reduced.experiment.robustness.MAX_SLOPE_DEG` (``None``: level floors). No slip
            is assumed: the friction cone is the caller's.

    Returns:
        For each gait, one :class:`Rollout` per perturbation.
    """
    if len(gaits) != len(perturbations):
        raise RolloutError("one list of perturbations per gait is needed")
    tilts = [(0.0, 0.0)] * len(gaits) if tilts is None else [tuple(t) for t in tilts]
    if len(tilts) != len(gaits):
        raise RolloutError("one floor tilt per gait is needed")
    limit = math.radians(MAX_SLOPE_DEG)
    for tilt in tilts:
        if not all(abs(a) <= limit for a in tilt):
            raise RolloutError(f"floor tilts must be within ±{MAX_SLOPE_DEG:g}°, got {tilt} rad")
    for gait in gaits:
        check_reach(model, gait)
    if not (cycles > 0 and math.isfinite(cycles)):
        raise RolloutError(f"cycles must be > 0, got {cycles}")
    if int(steps_per_cycle) != steps_per_cycle or steps_per_cycle < 4:
        raise RolloutError(f"steps_per_cycle must be an integer ≥ 4, got {steps_per_cycle}")
    check(START["start"], start, path="start")
    start_phase = check(START["start_phase"], start_phase, path="start_phase")
    M = int(steps_per_cycle)
    per_chunk = max(1, _CHUNK_SHAPES // M)
    total = sum(len(p) for p in perturbations)
    starts = range(0, len(gaits), per_chunk)
    threads = max(1, min(len(starts), os.cpu_count() or 1))
    out: list[list[Rollout]] = []
    with ThreadPoolExecutor(threads) as pool:  # the kernels release the GIL
        batches = pool.map(
            lambda a: _batch(
                model,
                gaits[a : a + per_chunk],
                perturbations[a : a + per_chunk],
                cycles,
                M,
                start=start,
                start_phase=start_phase,
                tilts=tilts[a : a + per_chunk],
            ),
            starts,
        )
        for a, batch in zip(starts, batches, strict=True):
            out += batch
            if progress is not None:
                progress(sum(len(p) for p in perturbations[: a + per_chunk]), total)
    return out


def _batch(
    model: RobotModel,
    gaits: Sequence[GaitLike],
    perturbations: Sequence[Sequence[Perturbation]],
    cycles: float,
    M: int,
    *,
    start: str,
    start_phase: float,
    tilts: Sequence[tuple[float, float]],
) -> list[list[Rollout]]:
    """:func:`rollouts` of one batch of gaits (arguments checked), in one shape table."""
    step = 2.0 * math.pi / M
    cell = np.array([c for c, reps in enumerate(perturbations) for _ in reps], dtype=int)
    reps = [p for ps in perturbations for p in ps]
    if not reps:
        return [[] for _ in gaits]
    off = np.array([p.phase_offset for p in reps]) + start_phase  # ψ0 of each trial [rad]
    span = 2.0 * math.pi * cycles
    j0 = np.ceil(off / step - 1e-9).astype(int)
    n_in = np.ceil((off + span) / step - 1e-9).astype(int) - j0
    grid = step * np.arange(M)
    Q = [g.angles_at_phase(grid, model.roles) for g in gaits]
    N, base = len(reps), len(gaits) * M
    # each trial's exact first and last shape, ψ0 and ψ0 + 2π·cycles: rows (2r, 2r + 1)
    ends = np.empty((N, 2, model.n_joints))
    for c, gait in enumerate(gaits):
        mine = np.flatnonzero(cell == c)
        phases = np.stack([off[mine], off[mine] + span], axis=1)
        ends[mine] = gait.angles_at_phase(phases.ravel(), model.roles).reshape(len(mine), 2, -1)
    n_ramp, ramp_q = _ramps(Q, cell, ends[:, 0], start == "straight")
    table = _Table.build(
        model, np.concatenate([*Q, ends.reshape(2 * N, -1), *ramp_q]), model.extreme_points
    )

    length = int((n_ramp + n_in).max()) + 2  # ramp, start, table points, end
    k = np.arange(length)
    kk = k[None, :] - n_ramp[:, None]  # sample index from the gait's start
    first = base + 2 * N + np.cumsum(n_ramp) - n_ramp  # each trial's ramp rows
    rows = cell[:, None] * M + (j0[:, None] + kk - 1) % M
    rows = np.where(kk == 0, (base + 2 * np.arange(N))[:, None], rows)
    rows = np.where(kk > n_in[:, None], (base + 2 * np.arange(N) + 1)[:, None], rows)
    rows = np.where(kk < 0, first[:, None] + k[None, :], rows)
    phase = np.clip(step * (j0[:, None] + kk - 1) - off[:, None], 0.0, span)
    phase = np.where(kk <= 0, 0.0, phase) + start_phase

    start_rows = rows[:, 0]
    frame = roll_frame(
        table.rotations[start_rows], table.ends[start_rows, 0], table.ends[start_rows, 1]
    )
    roll0 = np.array([math.pi + p.roll_offset for p in reps])
    up0 = up_direction(roll0, np.array([p.pitch_offset for p in reps]), frame)
    downs = np.empty((N, length, 3))
    tau0 = _tilt_vectors(up0, frame[0], [tilts[c] for c in cell])
    if table.pieces is None:
        d, tri, settled = descend(table.points[start_rows], -up0, tau0)
        downs[:, 0] = d
        settled = follow(table.points, rows, d, tri, downs, tilt=tau0, settled=settled)
    else:  # curved pieces: every rest state exact (landscape.rolling)
        centres, axes, radius = table.pieces
        s = start_rows
        state = descend_exact(table.points[s], centres[s], axes[s], radius, -up0, tau0)
        downs[:, 0] = state[0]
        settled = follow_exact(
            table.points, centres, axes, radius, rows, state, downs=downs, tilt=tau0
        )
    gamma = table.roll(rows.reshape(-1), -downs.reshape(-1, 3)).reshape(N, length)
    gamma = unwrap_roll(gamma.T).T

    vmax = np.asarray(model.velocity_limit, dtype=float)
    out: list[list[Rollout]] = [[] for _ in gaits]
    for r in range(N):
        nr = int(n_ramp[r])
        T = nr + n_in[r] + 2
        g = gamma[r, :T]
        omega = gaits[cell[r]].omega
        ph = phase[r, :T].copy()
        ph[-1] = span + start_phase
        t = (ph - start_phase) / omega
        if nr:
            t_ramp = float(np.max(np.abs(ends[r, 0]) / vmax))  # [s] at the servos' speed
            t[:nr] = -t_ramp * (1.0 - np.arange(nr) / nr)
        run = Rollout(t, ph, g, -downs[r, :T], count_rolls(g, cycles), nr, not settled[r])
        out[cell[r]].append(run)
    return out


def _tilt_vectors(
    up: np.ndarray, axis: np.ndarray, tilts: Sequence[tuple[float, float]]
) -> np.ndarray | None:
    r"""The floor's tilt τ (N, 3) in the head frame at each trial's start, or ``None`` when
    every floor is level.

    The world frame at the start is the dynamic side's (validation.state.start_pose): z = up,
    x = the body axis ``axis`` (roll_frame's x_B) made horizontal, y = z × x. With g the unit
    gravity of the tilted floor (:func:`reduced.model.floor.gravity_direction`, z its normal),
    τ = (g_x x + g_y y) / (−g_z): the foot of the gravity line lies h·τ from the CoM's foot,
    h the CoM height; |τ| = tan θ."""
    if not any(r or p for r, p in tilts):
        return None
    g = np.array([gravity_direction(*t) for t in tilts])  # (N, 3), floor frame
    x = axis - np.sum(axis * up, axis=1, keepdims=True) * up
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(up, x)
    return (g[:, :1] * x + g[:, 1:2] * y) / -g[:, 2:]


def _ramps(
    Q: Sequence[np.ndarray], cell: np.ndarray, q_start: Sequence[np.ndarray], straight: bool
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Per trial, the number n of ramp shapes before its starting shape ``q_start`` [rad], and
    the table rows of the ramps: each trial's s·q_start, s = i/n, i = 0 … n − 1, trial after
    trial (see the module docstring; none unless ``straight``)."""
    n = np.zeros(len(cell), dtype=int)
    if not straight:
        return n, []
    # the gait's largest joint step between neighbouring table shapes (the cycle closed) [rad]
    gait_step = [float(np.abs(np.diff(q, axis=0, append=q[:1])).max()) for q in Q]
    shapes = []
    for r, (c, q0) in enumerate(zip(cell, q_start, strict=True)):
        reach = float(np.abs(q0).max())
        if reach > 0.0:
            n[r] = max(1, math.ceil(reach / gait_step[c] - 1e-9))
            shapes.append(q0[None, :] * (np.arange(n[r]) / n[r])[:, None])
    return n, shapes


def rollout(
    model: RobotModel,
    gait: GaitLike,
    cycles: float = CYCLES,
    perturbation: Perturbation | None = None,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    start: str = "settled",
    start_phase: float = 0.0,
    tilt: tuple[float, float] = (0.0, 0.0),
) -> Rollout:
    """The quasi-static rollout of one trial (see the module docstring).

    Args:
        model: The robot.
        gait: The gait (its own phase φ0 included).
        cycles: Gait cycles to run (ωt ∈ [start_phase, start_phase + 2π·cycles]).
        perturbation: Initial roll/pitch offsets and gait phase offset; ``None`` = nominal.
        steps_per_cycle: Shapes per cycle M.
        start: Start state, ``settled`` or ``straight``.
        start_phase: Gait phase ωt at which the run begins [rad].
        tilt: The floor's tilt (``floor_roll``, ``floor_pitch``) [rad] (:mod:`reduced.model.floor`).
    """
    pert = Perturbation.none() if perturbation is None else perturbation
    runs = rollouts(
        model,
        [gait],
        [[pert]],
        cycles,
        steps_per_cycle=steps_per_cycle,
        start=start,
        start_phase=start_phase,
        tilts=[tilt],
    )
    return runs[0][0]
