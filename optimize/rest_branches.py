r"""Rest states on the smooth landscape, and branches of them tracked along a gait.

For a frozen shape q, a rest orientation is a local minimum over the sphere of the smooth CoM
height :math:`f(z) = h_\beta(u(z))`, z = (γ, θ) roll and pitch [rad] in the roll frame of the
shape (see :mod:`optimize.symbolic`). At a rest state :math:`\nabla_z f = 0` and the 2 × 2
Hessian H is positive definite; the rest state disappears in a **fold** (saddle-node) where
:math:`\det H = 0`. A *branch* is a rest state followed continuously while the gait phase φ
advances; it ends at a fold, where the quasi-static body falls to another rest state.

:func:`track` follows branches for many gaits at once with damped Newton steps (the cheap
tracker that gives the NLP its starting points): each gait on its own in compiled code
(:mod:`optimize.newton`, :mod:`reduced.model.compiled`), back in Python only to make the shapes of
the substeps of a step that jumps, for every gait waiting for them at once.
:class:`RestCalculus` holds the CasADi functions both use.

Point arrays are (S, P, 3): shape, point, coordinate (here (G, M, P, 3): G gaits at M phases).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from landscape.energy import Shapes
from optimize.newton import descend, newton, newton_at
from optimize.symbolic import SymbolicRobot
from reduced.model.compiled import kernel
from reduced.model.robot import RobotModel

BETA = 1000.0  # [1/m] log-sum-exp sharpness: overestimate ≤ log(n)/β ≈ 5 mm for 224 points
JUMP = 0.25  # [rad] a Newton step larger than this between phase samples is a fold
SUBSTEPS = 6  # substeps of a step that jumps
FALL_ROUNDS = 6  # extra Newton rounds (of NEWTON_STEPS) for a fall to land


class RestCalculus:
    r"""CasADi functions of (q, z) for one robot: f, ∇f, H, det H, tr H and the torques.

    Attributes:
        robot: The symbolic robot.
        beta: Sharpness β [1/m].
        local: ``(q, z) -> (f [m], ∇f (2,), H (2, 2))``, in closed form from the softmax
            weights w: :math:`\nabla_u h_\beta = -\bar p`,
            :math:`\nabla^2_u h_\beta = \beta(\sum_i w_i p_i p_i^\top - \bar p\bar p^\top)`,
            :math:`\bar p = \sum_i w_i p_i`, chained through u(z).
        conditions: ``(q, z) -> (∇f (2,), det H, tr H)`` (the NLP's rest-state constraints).
        torques: ``(q, z) -> τ (n,)`` [N·m]: supported gravity torques at that rest state.
    """

    def __init__(self, robot: SymbolicRobot, beta: float = BETA) -> None:
        self.robot, self.beta = robot, beta
        q = ca.SX.sym("q", robot.model.n_joints)
        z = ca.SX.sym("z", 2)
        x, y, zb = robot.frame(q)
        cg, sg, ct, st = ca.cos(z[0]), ca.sin(z[0]), ca.cos(z[1]), ca.sin(z[1])
        ring = cg * zb + sg * y
        u = ct * ring + st * x
        du = ca.horzcat(ct * (cg * y - sg * zb), ct * x - st * ring)
        d_gg, d_gt, d_tt = -ct * ring, st * (sg * zb - cg * y), -u
        P = robot.contacts(q)
        e = -beta * (P @ u)
        lse = ca.logsumexp(e)
        w = ca.exp(e - lse)
        mean = P.T @ w
        second = P.T @ (P * ca.repmat(w, 1, 3))
        g_u = -mean
        H_u = beta * (second - mean @ mean.T)
        grad = du.T @ g_u
        curv = ca.vertcat(
            ca.horzcat(ca.dot(g_u, d_gg), ca.dot(g_u, d_gt)),
            ca.horzcat(ca.dot(g_u, d_gt), ca.dot(g_u, d_tt)),
        )
        H = du.T @ H_u @ du + curv
        det = H[0, 0] * H[1, 1] - H[0, 1] * H[1, 0]
        tau = robot.supported_torques(q, u, beta)
        self.local = ca.Function("local", [q, z], [lse / beta, grad, H])
        self.conditions = ca.Function("conditions", [q, z], [grad, det, H[0, 0] + H[1, 1]])
        self.torques = ca.Function("torques", [q, z], [tau])


@dataclass
class Branch:
    """Rest states of one gait followed from its first phase sample.

    The path goes on after a fold: the body falls to where Newton's method from the last
    rest state lands (a quasi-static rollout on the smooth landscape).

    Attributes:
        phases: Phase samples φ_k [rad] the path has a rest state at.
        z: Roll and pitch (len(phases), 2) [rad] of the rest state there.
        falls: Indices k where the body fell (a fold) between samples k − 1 and k.
        lost_phase: Phase [rad] where no rest state was found any more, or NaN.
    """

    phases: np.ndarray
    z: np.ndarray
    falls: tuple[int, ...] = ()
    lost_phase: float = math.nan

    @property
    def folds(self) -> bool:
        """Whether the path contains a fold (a fall or the loss of its rest state)."""
        return bool(self.falls) or bool(np.isfinite(self.lost_phase))

    def segment(self, start: int, stop: int) -> Branch:
        """The fold-free piece of samples ``start`` … ``stop − 1``."""
        return Branch(self.phases[start:stop], self.z[start:stop])

    def exit_segment(self, gamma_start: float, capture: float) -> tuple[Branch, bool] | None:
        """The fold-free piece that ends in the fold taking the body out of the capture band.

        Returns the piece and whether its last rest state is itself out of the band (else it
        is the fall that leaves it), or ``None`` if the body stays within ``capture`` [rad]
        of ``gamma_start`` [rad].
        """
        ends = list(self.falls) + ([len(self.z)] if np.isfinite(self.lost_phase) else [])
        begin = 0
        for k in ends:
            if k - begin >= 2:
                if abs(self.z[k - 1, 0] - gamma_start) >= capture:
                    return self.segment(begin, k), True
                if k < len(self.z) and abs(self.z[k, 0] - gamma_start) >= capture:
                    return self.segment(begin, k), False
            begin = k
        return None

    def resample(
        self, model: RobotModel, angles: np.ndarray, phases: np.ndarray, beta: float = BETA
    ) -> np.ndarray:
        """Rest states (len(phases), 2) [rad] at other phases within the branch, by Newton
        from the nearest earlier tracked sample; ``angles`` (len(phases), n) [rad] there."""
        last = len(self.phases) - 1
        near = np.clip(np.searchsorted(self.phases, phases, side="right") - 1, 0, last)
        points, frames = _shapes(model, angles[None])
        every = np.arange(len(phases))
        z, _ = newton_at(
            points, frames, every * 0, every, np.ascontiguousarray(self.z[near]), beta, 1
        )
        return z


def _shapes(model: RobotModel, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding points (G, M, P, 3) [m] from the CoM and roll frames (G, M, 3, 3) (rows
    x_B, y_B, z_B) of the shapes of joint angles Q (G, M, n) [rad]."""
    G, M, n = Q.shape
    sh = Shapes.from_angles(model, Q.reshape(G * M, n))
    frames = np.stack(sh.frame, axis=1).reshape(G, M, 3, 3)
    return np.ascontiguousarray(sh.points.reshape(G, M, -1, 3)), frames


@kernel
def _advance(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
    points: np.ndarray,
    frames: np.ndarray,
    state: tuple,
    sub_points: np.ndarray,
    sub_frames: np.ndarray,
    sub_rows: np.ndarray,
    beta: float,
    band: np.ndarray,
) -> None:
    """Follow every gait of ``state`` in place until it ends or needs substep shapes.

    First the gaits ``sub_rows`` waiting for the substeps of their sample (shapes
    ``sub_points`` (W, SUBSTEPS, P, 3), ``sub_frames``) take them; then every gait not done
    goes on from its next sample until a step jumps or is lost (it then waits) or it ends.
    ``state`` is :func:`track`'s (Z, paths, end, stop, begin, fell, nxt, waiting, pending,
    converged): pending and converged hold the first Newton result of a waiting gait's step.
    ``band`` is (γ_s, capture) [rad], or empty without an exit band (see :func:`track`).
    """
    Z, paths, end, stop, begin, fell, nxt, waiting, pending, converged = state
    G, M = points.shape[:2]
    z = np.empty(2)
    for i in range(len(sub_rows)):
        g = sub_rows[i]
        k = nxt[g]
        waiting[g] = False
        ok = True  # the substeps from the last rest state, each without a jump
        z[:] = Z[g]
        for j in range(SUBSTEPS):
            before0, before1 = z[0], z[1]
            if not (
                newton(sub_points[i, j], sub_frames[i, j], z, beta)
                and math.sqrt((z[0] - before0) ** 2 + (z[1] - before1) ** 2) < JUMP
            ):
                ok = False
                break
        if ok:
            Z[g] = z
            paths[g, k] = z
            nxt[g] = k + 1
            continue
        z[:] = pending[g]
        conv = converged[g]
        if not conv:  # a long fall: keep descending until it lands
            conv = descend(points[g, k], frames[g, k], z, beta, FALL_ROUNDS + 1)
        if not conv:
            end[g] = k  # lost
            continue
        Z[g] = z
        paths[g, k] = z
        fell[g, k] = True  # a fold: the body fell to the rest state Newton landed on
        if len(band) and k - begin[g] >= 2:
            out = max(abs(paths[g, k - 1, 0] - band[0]), abs(z[0] - band[0]))
            if out >= band[1]:
                stop[g] = k + 1
        begin[g] = k
        nxt[g] = k + 1
    for g in range(G):
        while end[g] == M and stop[g] == M and nxt[g] < M and not waiting[g]:
            k = nxt[g]
            z[:] = Z[g]
            conv = newton(points[g, k], frames[g, k], z, beta)
            if conv and math.sqrt((z[0] - Z[g, 0]) ** 2 + (z[1] - Z[g, 1]) ** 2) < JUMP:
                Z[g] = z
                paths[g, k] = z
                nxt[g] = k + 1
            else:
                waiting[g], pending[g], converged[g] = True, z, conv


def track(
    model: RobotModel,
    angles: Callable[[np.ndarray], np.ndarray],
    phases: np.ndarray,
    z0: np.ndarray,
    beta: float = BETA,
    exit_band: tuple[float, float] | None = None,
) -> list[Branch]:
    """Follow the rest state of G gaits from ``z0`` along the phase samples.

    A step whose rest state moves by more than :data:`JUMP` (or is lost) is retaken in
    :data:`SUBSTEPS` substeps; only if it still jumps is it a fold.

    Args:
        model: The robot.
        angles: Joint angles (G, len(φ), n) [rad] of the G gaits at phases φ (M,) [rad].
        phases: Phase samples (M,) [rad], starting at the branch's start.
        z0: Starting guess of (γ, θ) [rad], shape (2,) or (G, 2).
        beta: Sharpness β [1/m].
        exit_band: (γ_s, capture) [rad]: stop following a gait at the fold that takes it out
            of that band (its :meth:`Branch.exit_segment` is then decided and unchanged), or
            ``None`` to follow every gait to the last phase.

    Returns:
        One branch per gait; a branch whose start does not converge is empty, with fold
        phase ``phases[0]``.
    """
    points, frames = _shapes(model, angles(phases))
    G, M = points.shape[:2]
    gaits = np.arange(G)
    Z0 = np.array(np.broadcast_to(z0, (G, 2)), dtype=float, order="C")
    Z, ok = newton_at(points, frames, gaits, gaits * 0, Z0, beta, FALL_ROUNDS + 1)
    paths = np.full((G, M, 2), np.nan)
    paths[:, 0] = Z
    end = np.where(ok, M, 0)  # M, or the sample at which the rest state was lost
    stop = np.full(G, M)  # samples kept: fewer once the gait has left the exit band
    begin = np.zeros(G, dtype=np.int64)  # first sample of the current fold-free piece
    fell = np.zeros((G, M), dtype=bool)  # the body fell (a fold) before this sample
    nxt = np.ones(G, dtype=np.int64)  # the next sample to follow
    waiting = np.zeros(G, dtype=bool)  # the step to sample nxt jumped: substeps next
    state = (Z, paths, end, stop, begin, fell, nxt, waiting, np.zeros((G, 2)), waiting.copy())
    band = np.array([] if exit_band is None else exit_band, dtype=float)
    rows = np.flatnonzero(waiting)
    sub_points = np.empty((0, SUBSTEPS, *points.shape[2:]))
    sub_frames = np.empty((0, SUBSTEPS, 3, 3))
    while True:
        _advance(points, frames, state, sub_points, sub_frames, rows, beta, band)
        rows = np.flatnonzero(waiting)
        if not len(rows):
            break
        # the substeps of every waiting gait's own step, in one call of ``angles``
        steps, which = np.unique(nxt[rows], return_inverse=True)
        sub = np.concatenate(
            [np.linspace(phases[k - 1], phases[k], SUBSTEPS + 1)[1:] for k in steps]
        )
        cols = which[:, None] * SUBSTEPS + np.arange(SUBSTEPS)
        sub_points, sub_frames = _shapes(model, angles(sub)[rows[:, None], cols])
    n = np.minimum(end, stop)
    return [
        Branch(
            phases[: n[g]],
            paths[g, : n[g]],
            tuple(int(k) for k in np.flatnonzero(fell[g])),
            phases[end[g]] if end[g] < M else math.nan,
        )
        for g in range(G)
    ]
