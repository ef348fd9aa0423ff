r"""Damped Newton minimisation of the smooth CoM height over roll and pitch, compiled.

For one frozen shape (its bounding points p_i relative to the CoM and its roll frame
x_B, y_B, z_B, head frame) and z = (γ, θ) [rad], the world up is
:math:`u(z) = \cos\theta\,(\cos\gamma\, z_B + \sin\gamma\, y_B) + \sin\theta\, x_B` and the
smooth CoM height is the log-sum-exp

.. math:: f(z) = h_\beta(u(z)) = \tfrac1\beta \log \sum_i e^{-\beta\, p_i\cdot u(z)},

with :math:`\nabla_u h_\beta = -\bar p`,
:math:`\nabla^2_u h_\beta = \beta(\sum_i w_i p_i p_i^\top - \bar p\bar p^\top)`, w the softmax
weights and :math:`\bar p = \sum_i w_i p_i`, chained through u(z) (the same closed form as
:class:`optimize.rest.RestCalculus`). :func:`newton_at` runs, for many shapes, the damped Newton
iteration that finds the rest state (local minimum of f) nearest a guess: at most
:data:`NEWTON_STEPS` steps, H shifted to be positive definite, the step clamped to
:data:`STEP_MAX`, at most :data:`BACKTRACKS` halvings until the Armijo condition holds, stopping
when :math:`\|\nabla f\| <` :data:`GRAD_TOL`. Each shape runs independently (one pass of
compiled code for all of them; see :mod:`reduced.compiled`).
"""

from __future__ import annotations

import math

import numpy as np

from reduced.compiled import kernel

NEWTON_STEPS = 12
STEP_MAX = 0.08  # [rad] Newton step clamp
BACKTRACKS = 8  # step halvings of the line search
GRAD_TOL = 1e-8  # [m/rad] stationarity accepted by the tracker
SHIFT = 1e-3  # [m/rad²] smallest eigenvalue of the shifted Hessian a step solves with
ARMIJO = 1e-4  # sufficient-decrease fraction of the line search


@kernel
def local(
    points: np.ndarray, frame: np.ndarray, gamma: float, theta: float, beta: float
) -> tuple[float, np.ndarray, np.ndarray]:
    r"""f [m], ∇f (2,) [m/rad] and H (2, 2) [m/rad²] of f(z) = h_β(u(z)) at z = (γ, θ) [rad]
    for one shape: points (P, 3) [m] from the CoM, frame rows x_B, y_B, z_B (3, 3)."""
    cg, sg, ct, st = math.cos(gamma), math.sin(gamma), math.cos(theta), math.sin(theta)
    u = np.empty(3)
    du = np.empty((3, 2))  # u_γ, u_θ
    d2 = np.empty((3, 3))  # u_γγ, u_γθ, u_θθ
    for a in range(3):
        x, y, z = frame[0, a], frame[1, a], frame[2, a]
        ring = cg * z + sg * y
        side = cg * y - sg * z
        u[a] = ct * ring + st * x
        du[a, 0], du[a, 1] = ct * side, ct * x - st * ring
        d2[a, 0], d2[a, 1], d2[a, 2] = -ct * ring, -st * side, -u[a]
    P = points.shape[0]
    e = np.empty(P)
    top = -np.inf
    for i in range(P):
        e[i] = (points[i, 0] * u[0] + points[i, 1] * u[1] + points[i, 2] * u[2]) * -beta
        top = max(top, e[i])
    total = 0.0
    for i in range(P):
        e[i] = math.exp(e[i] - top)
        total += e[i]
    f = (top + math.log(total)) / beta
    mean = np.zeros(3)
    second = np.zeros((3, 3))
    for i in range(P):
        w = e[i] / total
        for a in range(3):
            wa = points[i, a] * w
            mean[a] += wa
            for b in range(a, 3):
                second[a, b] += wa * points[i, b]
    H_u = np.empty((3, 3))
    for a in range(3):
        for b in range(a, 3):
            H_u[a, b] = H_u[b, a] = beta * (second[a, b] - mean[a] * mean[b])
    grad = np.zeros(2)
    c = np.zeros(3)
    for a in range(3):
        for j in range(2):
            grad[j] -= mean[a] * du[a, j]
        for j in range(3):
            c[j] -= mean[a] * d2[a, j]
    H = np.empty((2, 2))
    for j in range(2):
        for k in range(j, 2):
            s = 0.0
            for a in range(3):
                for b in range(3):
                    s += du[a, j] * H_u[a, b] * du[b, k]
            H[j, k] = s
    H[0, 0] += c[0]
    H[0, 1] += c[1]
    H[1, 1] += c[2]
    H[1, 0] = H[0, 1]
    return f, grad, H


@kernel
def _smallest_eigenvalue(H: np.ndarray) -> float:
    """The smaller eigenvalue of a symmetric 2 × 2 matrix."""
    mid = 0.5 * (H[0, 0] + H[1, 1])
    return mid - math.hypot(0.5 * (H[0, 0] - H[1, 1]), H[0, 1])


@kernel
def _newton(points: np.ndarray, frame: np.ndarray, z: np.ndarray, beta: float) -> bool:
    """Damped Newton from ``z`` (2,) [rad] in place for one shape; whether it ended at a
    minimum (stationary, H positive definite)."""
    f, g, H = local(points, frame, z[0], z[1], beta)
    active = math.sqrt(g[0] * g[0] + g[1] * g[1]) >= GRAD_TOL
    for _ in range(NEWTON_STEPS):
        if not active:
            break
        shift = np.maximum(0.0, SHIFT - _smallest_eigenvalue(H))  # make H positive definite
        a, b, d = H[0, 0] + shift, H[0, 1], H[1, 1] + shift
        if abs(a) >= abs(b):  # 2 × 2 Gaussian elimination with partial pivoting
            m = b / a
            s1 = -(g[1] - m * g[0]) / (d - m * b)
            s0 = -(g[0] + b * s1) / a
        else:
            m = a / b
            s1 = -(g[0] - m * g[1]) / (b - m * d)
            s0 = -(g[1] + d * s1) / b
        norm = math.sqrt(s0 * s0 + s1 * s1)
        scale = np.minimum(1.0, STEP_MAX / np.maximum(norm, 1e-300))
        s0, s1 = s0 * scale, s1 * scale
        slope = g[0] * s0 + g[1] * s1
        moved = False
        for _ in range(BACKTRACKS):  # halve the step until f decreases (Armijo)
            t0, t1 = z[0] + s0, z[1] + s1
            f_t, g_t, H_t = local(points, frame, t0, t1, beta)
            if f_t <= f + ARMIJO * slope:
                z[0], z[1], f, g, H = t0, t1, f_t, g_t, H_t
                moved = True
                break
            s0, s1 = 0.5 * s0, 0.5 * s1
        if not moved:  # every later step would repeat this one exactly: stuck
            break
        active = math.sqrt(g[0] * g[0] + g[1] * g[1]) >= GRAD_TOL
    return not active and _smallest_eigenvalue(H) > 0.0


@kernel
def newton_at(
    points: np.ndarray,
    frames: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    Z: np.ndarray,
    beta: float,
    rounds: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Rest states from guesses Z (S, 2) [rad] for the S shapes ``points[rows[s], cols[s]]``.

    Args:
        points: Bounding points (G, M, P, 3) [m] from the CoM.
        frames: Roll frames (G, M, 3, 3), rows x_B, y_B, z_B.
        rows: First index (S,) of each shape.
        cols: Second index (S,) of each shape.
        Z: Starting guesses (S, 2) [rad].
        beta: Sharpness β [1/m].
        rounds: Newton runs per shape at most, each from where the last ended, until one ends
            at a minimum (1: plain Newton; more: let a fall land).

    Returns:
        z (S, 2) [rad] and whether each is a minimum (S,).
    """
    out = Z.copy()
    ok = np.zeros(len(Z), dtype=np.bool_)
    for s in range(len(Z)):
        for _ in range(rounds):
            ok[s] = _newton(points[rows[s], cols[s]], frames[rows[s], cols[s]], out[s], beta)
            if ok[s]:
                break
    return out, ok


@kernel
def substeps(
    points: np.ndarray, frames: np.ndarray, Z: np.ndarray, beta: float, jump: float
) -> tuple[np.ndarray, np.ndarray]:
    """Rest states followed through the substeps of S shapes from Z (S, 2) [rad].

    Args:
        points: Bounding points (S, J, P, 3) [m] from the CoM at J substeps.
        frames: Roll frames (S, J, 3, 3).
        Z: Rest states (S, 2) [rad] before the first substep.
        beta: Sharpness β [1/m].
        jump: A Newton result farther than this [rad] from the last substep's is a fold.

    Returns:
        The rest states (S, 2) [rad] after the last substep, and whether every substep
        converged without a jump (S,) (where not, z is the last one that did).
    """
    out = Z.copy()
    good = np.ones(len(Z), dtype=np.bool_)
    z = np.empty(2)
    for s in range(len(Z)):
        for j in range(points.shape[1]):
            z[:] = out[s]
            ok = _newton(points[s, j], frames[s, j], z, beta)
            if not (ok and math.sqrt((z[0] - out[s, 0]) ** 2 + (z[1] - out[s, 1]) ** 2) < jump):
                good[s] = False
                break
            out[s] = z
    return out, good
