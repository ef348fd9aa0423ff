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
from optimize.newton import newton_at, substeps
from optimize.symbolic import SymbolicRobot
from reduced.model import RobotModel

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
        z, _ = newton_at(points, frames, every * 0, every, self.z[near], beta, 1)
        return z


def _shapes(model: RobotModel, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounding points (G, M, P, 3) [m] from the CoM and roll frames (G, M, 3, 3) (rows
    x_B, y_B, z_B) of the shapes of joint angles Q (G, M, n) [rad]."""
    G, M, n = Q.shape
    sh = Shapes.from_angles(model, Q.reshape(G * M, n))
    frames = np.stack(sh.frame, axis=1).reshape(G, M, 3, 3)
    return np.ascontiguousarray(sh.points.reshape(G, M, -1, 3)), frames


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
    Z0 = np.array(np.broadcast_to(z0, (G, 2)), dtype=float)
    Z, ok = newton_at(points, frames, gaits, gaits * 0, Z0, beta, FALL_ROUNDS + 1)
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
        Z_live, at_k = Z[live], np.full(len(live), k)
        Z_new, converged = newton_at(points, frames, live, at_k, Z_live, beta, 1)
        ok = converged & (np.linalg.norm(Z_new - Z_live, axis=1) < JUMP)
        retry = np.flatnonzero(~ok)
        if len(retry):
            sub = np.linspace(phases[k - 1], phases[k], SUBSTEPS + 1)[1:]
            sp, sf = _shapes(model, angles(sub)[live[retry]])
            Zs, good = substeps(sp, sf, Z_live[retry], beta, JUMP)
            Z_new[retry[good]], ok[retry[good]] = Zs[good], True
        falling = np.flatnonzero(~ok & ~converged)
        if len(falling):  # a long fall: keep descending until it lands
            rows, cols = live[falling], at_k[falling]
            Z_new[falling], converged[falling] = newton_at(
                points, frames, rows, cols, Z_new[falling], beta, FALL_ROUNDS + 1
            )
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
