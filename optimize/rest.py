r"""Rest states on the smooth landscape, and branches of them tracked along a gait.

For a frozen shape q, a rest orientation is a local minimum over the sphere of the smooth CoM
height :math:`f(z) = h_\beta(u(z))`, z = (γ, θ) roll and pitch [rad] in the roll frame of the
shape (see :mod:`optimize.symbolic`). At a rest state :math:`\nabla_z f = 0` and the 2 × 2
Hessian H is positive definite; the rest state disappears in a **fold** (saddle-node) where
:math:`\det H = 0`. A *branch* is a rest state followed continuously while the gait phase φ
advances; it ends at a fold, where the quasi-static body falls to another rest state.

:func:`track` follows branches for many gaits at once with damped Newton steps (the cheap
tracker that gives the NLP its starting points); :class:`RestCalculus` holds the CasADi
functions both use.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from landscape.energy import Shapes
from optimize.symbolic import SymbolicRobot
from reduced.model import RobotModel

BETA = 1000.0  # [1/m] log-sum-exp sharpness: overestimate ≤ log(n)/β ≈ 5 mm for 224 points
JUMP = 0.25  # [rad] a Newton step larger than this between phase samples is a fold
NEWTON_STEPS = 12
STEP_MAX = 0.08  # [rad] Newton step clamp
BACKTRACKS = 8  # step halvings of the line search
SUBSTEPS = 6  # substeps of a step that jumps
FALL_ROUNDS = 6  # extra Newton rounds (of NEWTON_STEPS) for a fall to land
GRAD_TOL = 1e-8  # [m/rad] stationarity accepted by the tracker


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
        shapes = Shapes.from_angles(model, angles)
        z, _ = _newton(shapes.points, shapes.frame, self.z[near], beta)
        return z


def _local(
    points: np.ndarray, frame: tuple[np.ndarray, ...], Z: np.ndarray, beta: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f (S,), ∇f (S, 2), H (S, 2, 2) of f(z) = h_β(u(z)) for S shapes (points from the CoM).

    Written as few batched products as possible: the tracker calls it mostly for one to four
    shapes, where each NumPy call costs more than its arithmetic.
    """
    x, y, z = frame
    cos, sin = np.cos(Z), np.sin(Z)
    cg, sg, ct, st = cos[:, :1], sin[:, :1], cos[:, 1:], sin[:, 1:]
    ring = cg * z + sg * y
    u = ct * ring + st * x
    side = cg * y - sg * z
    du = np.empty((len(Z), 3, 2))  # u_γ, u_θ
    du[..., 0], du[..., 1] = ct * side, ct * x - st * ring
    d2 = np.empty((len(Z), 3, 3))  # u_γγ, u_γθ, u_θθ
    d2[..., 0], d2[..., 1], d2[..., 2] = -ct * ring, -st * side, -u
    e = (points @ u[:, :, None])[..., 0] * -beta
    top = e.max(axis=1, keepdims=True)
    w = np.exp(e - top)
    total = w.sum(axis=1, keepdims=True)
    f = (top[:, 0] + np.log(total[:, 0])) / beta
    w /= total
    weighted = points.transpose(0, 2, 1) * w[:, None, :]  # (S, 3, P)
    mean = weighted.sum(axis=2)
    H_u = beta * (weighted @ points - mean[:, :, None] * mean[:, None])
    g_u = -mean[:, None, :]  # (S, 1, 3)
    grad = (g_u @ du)[:, 0]
    c = (g_u @ d2)[:, 0]
    H = du.transpose(0, 2, 1) @ (H_u @ du) + c[:, [[0, 1], [1, 2]]]
    return f, grad, H


def _newton(
    points: np.ndarray, frame: tuple[np.ndarray, ...], Z: np.ndarray, beta: float
) -> tuple[np.ndarray, np.ndarray]:
    """Damped Newton minimisation for S shapes at once; returns z (S, 2) and success (S,)."""
    Z = Z.copy()
    f, g, H = _local(points, frame, Z, beta)
    active = np.linalg.norm(g, axis=1) >= GRAD_TOL
    for _ in range(NEWTON_STEPS):
        if not active.any():
            break
        idx = np.flatnonzero(active)
        w = np.linalg.eigvalsh(H[idx])
        shift = np.maximum(0.0, 1e-3 - w[:, 0])  # make H positive definite before solving
        step = -np.linalg.solve(H[idx] + shift[:, None, None] * np.eye(2), g[idx, :, None])[..., 0]
        norm = np.linalg.norm(step, axis=1, keepdims=True)
        step *= np.minimum(1.0, STEP_MAX / np.maximum(norm, 1e-300))
        slope = np.einsum("sk,sk->s", g[idx], step)
        for _ in range(BACKTRACKS):  # halve the step until f decreases (Armijo)
            f_t, g_t, H_t = _local(points[idx], tuple(v[idx] for v in frame), Z[idx] + step, beta)
            good = f_t <= f[idx] + 1e-4 * slope
            j = idx[good]
            Z[j], f[j], g[j], H[j] = Z[j] + step[good], f_t[good], g_t[good], H_t[good]
            idx, step, slope = idx[~good], 0.5 * step[~good], slope[~good]
            if not len(idx):
                break
        active = np.linalg.norm(g, axis=1) >= GRAD_TOL
    ok = ~active & (np.linalg.eigvalsh(H)[:, 0] > 0)
    return Z, ok


def _settle(
    points: np.ndarray, frame: list[np.ndarray], Z: np.ndarray, beta: float
) -> tuple[np.ndarray, np.ndarray]:
    """Newton rounds until every shape has landed in a rest state (at most FALL_ROUNDS + 1)."""
    Z, ok = _newton(points, frame, Z, beta)
    for _ in range(FALL_ROUNDS):
        todo = np.flatnonzero(~ok)
        if not len(todo):
            break
        Z[todo], ok[todo] = _newton(points[todo], [v[todo] for v in frame], Z[todo], beta)
    return Z, ok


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

    def shapes_at(phi: np.ndarray, rows: np.ndarray | slice) -> tuple[np.ndarray, list]:
        Q = angles(phi)[rows]
        G_, M_, n = Q.shape
        sh = Shapes.from_angles(model, Q.reshape(G_ * M_, n))
        return sh.points.reshape(G_, M_, -1, 3), [v.reshape(G_, M_, 3) for v in sh.frame]

    points, frames = shapes_at(phases, slice(None))
    G, M = points.shape[:2]
    Z, ok = _settle(points[:, 0], [v[:, 0] for v in frames], np.broadcast_to(z0, (G, 2)), beta)
    paths = np.full((G, M, 2), np.nan)
    paths[:, 0] = Z
    end = np.where(ok, M, 0)  # M, or the sample at which the rest state was lost
    stop = np.full(G, M)  # samples kept: fewer once the gait has left the exit band
    begin = np.zeros(G, dtype=int)  # first sample of the current fold-free piece
    falls: list[list[int]] = [[] for _ in range(G)]
    for k in range(1, M):
        live = np.flatnonzero((end == M) & (stop == M))
        if not len(live):
            break
        Z_live = Z[live]
        Z_new, converged = _newton(points[live, k], [v[live, k] for v in frames], Z_live, beta)
        ok = converged & (np.linalg.norm(Z_new - Z_live, axis=1) < JUMP)
        retry = np.flatnonzero(~ok)
        if len(retry):
            sub = np.linspace(phases[k - 1], phases[k], SUBSTEPS + 1)[1:]
            sp, sf = shapes_at(sub, live[retry])
            Zs, good = Z_live[retry], np.ones(len(retry), dtype=bool)
            for j in range(SUBSTEPS):
                Zj, okj = _newton(sp[:, j], [v[:, j] for v in sf], Zs, beta)
                good &= okj & (np.linalg.norm(Zj - Zs, axis=1) < JUMP)
                Zs = np.where(good[:, None], Zj, Zs)
            Z_new[retry[good]], ok[retry[good]] = Zs[good], True
        falling = np.flatnonzero(~ok & ~converged)
        if len(falling):  # a long fall: keep descending until it lands
            rows = live[falling]
            pk, fk = points[rows, k], [v[rows, k] for v in frames]
            Z_new[falling], converged[falling] = _settle(pk, fk, Z_new[falling], beta)
        lost = ~ok & ~converged
        end[live[lost]] = k
        paths[live[~lost], k] = Z[live[~lost]] = Z_new[~lost]
        for g in live[~ok & converged]:
            falls[g].append(k)  # a fold: the body fell to the rest state Newton landed on
            if exit_band is not None and k - begin[g] >= 2:
                gamma_s, capture = exit_band
                if max(abs(paths[g, k - 1, 0] - gamma_s), abs(Z[g, 0] - gamma_s)) >= capture:
                    stop[g] = k + 1
            begin[g] = k
    n = np.minimum(end, stop)
    return [
        Branch(
            phases[: n[g]],
            paths[g, : n[g]],
            tuple(falls[g]),
            phases[end[g]] if end[g] < M else math.nan,
        )
        for g in range(G)
    ]
