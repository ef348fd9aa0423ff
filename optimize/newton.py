r"""Damped Newton minimisation of the smooth CoM height over roll and pitch, compiled.

For one frozen shape (its bounding points p_i relative to the CoM and its roll frame
x_B, y_B, z_B, head frame) and z = (γ, θ) [rad], the world up is
:math:`u(z) = \cos\theta\,(\cos\gamma\, z_B + \sin\gamma\, y_B) + \sin\theta\, x_B` and the
smooth CoM height is the log-sum-exp

.. math:: f(z) = h_\beta(u(z)) = \tfrac1\beta \log \sum_i e^{-\beta\, p_i\cdot u(z)},

with :math:`\nabla_u h_\beta = -\bar p`,
:math:`\nabla^2_u h_\beta = \beta(\sum_i w_i p_i p_i^\top - \bar p\bar p^\top)`, w the softmax
weights and :math:`\bar p = \sum_i w_i p_i`, chained through u(z) (the same closed form as
:class:`optimize.rest_branches.RestCalculus`). :func:`newton_at` runs, for many shapes, the damped
Newton iteration that finds the rest state (local minimum of f) nearest a guess: at most
:data:`NEWTON_STEPS` steps, H shifted to be positive definite, the step clamped to
:data:`STEP_MAX`, at most :data:`BACKTRACKS` halvings until the Armijo condition holds, stopping
when :math:`\|\nabla f\| <` :data:`GRAD_TOL`. Each shape runs independently (one pass of
compiled code for all of them; see :mod:`reduced.model.compiled`).

Point arrays are (S, P, 3): shape, point, coordinate (here (G, M, P, 3): G gaits at M phases);
one shape's are (P, 3).
"""

from __future__ import annotations

import math

import numpy as np

from reduced.model.compiled import kernel

NEWTON_STEPS = 12
STEP_MAX = 0.08  # [rad] Newton step clamp
BACKTRACKS = 8  # step halvings of the line search
GRAD_TOL = 1e-8  # [m/rad] stationarity accepted by the tracker
SHIFT = 1e-3  # [m/rad²] smallest eigenvalue of the shifted Hessian a step solves with
ARMIJO = 1e-4  # sufficient-decrease fraction of the line search


@kernel
def local(
    points: np.ndarray, frame: np.ndarray, gamma: float, theta: float, beta: float, e: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    r"""f [m], ∇f [m/rad] and H [m/rad²] of f(z) = h_β(u(z)) at z = (γ, θ) [rad] for one
    shape, as (f, f_γ, f_θ, H_γγ, H_γθ, H_θθ).

    Args:
        points: Bounding points (P, 3) [m] from the CoM.
        frame: Roll frame (3, 3), rows x_B, y_B, z_B.
        gamma: Roll γ [rad].
        theta: Pitch θ [rad].
        beta: Sharpness β [1/m].
        e: Scratch (P,) for the softmax weights (overwritten).
    """
    cg, sg, ct, st = math.cos(gamma), math.sin(gamma), math.cos(theta), math.sin(theta)
    x0, x1, x2 = frame[0, 0], frame[0, 1], frame[0, 2]
    y0, y1, y2 = frame[1, 0], frame[1, 1], frame[1, 2]
    z0, z1, z2 = frame[2, 0], frame[2, 1], frame[2, 2]
    r0, r1, r2 = cg * z0 + sg * y0, cg * z1 + sg * y1, cg * z2 + sg * y2  # ring
    s0, s1, s2 = cg * y0 - sg * z0, cg * y1 - sg * z1, cg * y2 - sg * z2  # side
    u0, u1, u2 = ct * r0 + st * x0, ct * r1 + st * x1, ct * r2 + st * x2
    a0, a1, a2 = ct * s0, ct * s1, ct * s2  # u_γ
    b0, b1, b2 = ct * x0 - st * r0, ct * x1 - st * r1, ct * x2 - st * r2  # u_θ
    P = points.shape[0]
    top = -np.inf
    for i in range(P):
        e[i] = (points[i, 0] * u0 + points[i, 1] * u1 + points[i, 2] * u2) * -beta
        top = max(top, e[i])
    total = 0.0
    for i in range(P):
        e[i] = math.exp(e[i] - top)
        total += e[i]
    f = (top + math.log(total)) / beta
    m0 = m1 = m2 = 0.0  # mean point
    q00 = q01 = q02 = q11 = q12 = q22 = 0.0  # second moment
    for i in range(P):
        w = e[i] / total
        p0, p1, p2 = points[i, 0] * w, points[i, 1] * w, points[i, 2] * w
        m0, m1, m2 = m0 + p0, m1 + p1, m2 + p2
        q00, q01, q02 = q00 + p0 * points[i, 0], q01 + p0 * points[i, 1], q02 + p0 * points[i, 2]
        q11, q12, q22 = q11 + p1 * points[i, 1], q12 + p1 * points[i, 2], q22 + p2 * points[i, 2]
    h00, h01, h02 = beta * (q00 - m0 * m0), beta * (q01 - m0 * m1), beta * (q02 - m0 * m2)
    h11, h12, h22 = beta * (q11 - m1 * m1), beta * (q12 - m1 * m2), beta * (q22 - m2 * m2)
    g_g = -m0 * a0 - m1 * a1 - m2 * a2
    g_t = -m0 * b0 - m1 * b1 - m2 * b2
    c_gg = m0 * ct * r0 + m1 * ct * r1 + m2 * ct * r2  # -mean · u_γγ, u_γγ = -cos θ ring
    c_gt = m0 * st * s0 + m1 * st * s1 + m2 * st * s2  # u_γθ = -sin θ side
    c_tt = m0 * u0 + m1 * u1 + m2 * u2  # u_θθ = -u
    Ha0 = h00 * a0 + h01 * a1 + h02 * a2  # H_u u_γ
    Ha1 = h01 * a0 + h11 * a1 + h12 * a2
    Ha2 = h02 * a0 + h12 * a1 + h22 * a2
    Hb0 = h00 * b0 + h01 * b1 + h02 * b2  # H_u u_θ
    Hb1 = h01 * b0 + h11 * b1 + h12 * b2
    Hb2 = h02 * b0 + h12 * b1 + h22 * b2
    H_gg = a0 * Ha0 + a1 * Ha1 + a2 * Ha2 + c_gg
    H_gt = a0 * Hb0 + a1 * Hb1 + a2 * Hb2 + c_gt
    H_tt = b0 * Hb0 + b1 * Hb1 + b2 * Hb2 + c_tt
    return f, g_g, g_t, H_gg, H_gt, H_tt


@kernel
def _smallest_eigenvalue(h00: float, h01: float, h11: float) -> float:
    """The smaller eigenvalue of the symmetric 2 × 2 matrix [[h00, h01], [h01, h11]]."""
    return 0.5 * (h00 + h11) - math.hypot(0.5 * (h00 - h11), h01)


@kernel
def newton(points: np.ndarray, frame: np.ndarray, z: np.ndarray, beta: float) -> bool:
    """Damped Newton from ``z`` (2,) [rad] in place for one shape; whether it ended at a
    minimum (stationary, H positive definite)."""
    e = np.empty(points.shape[0])
    f, g0, g1, a, b, d = local(points, frame, z[0], z[1], beta, e)
    active = math.sqrt(g0 * g0 + g1 * g1) >= GRAD_TOL
    for _ in range(NEWTON_STEPS):
        if not active:
            break
        shift = np.maximum(0.0, SHIFT - _smallest_eigenvalue(a, b, d))  # H made positive definite
        p, r = a + shift, d + shift
        if abs(p) >= abs(b):  # 2 × 2 Gaussian elimination with partial pivoting
            m = b / p
            s1 = -(g1 - m * g0) / (r - m * b)
            s0 = -(g0 + b * s1) / p
        else:
            m = p / b
            s1 = -(g0 - m * g1) / (b - m * r)
            s0 = -(g1 + r * s1) / b
        norm = math.sqrt(s0 * s0 + s1 * s1)
        scale = np.minimum(1.0, STEP_MAX / np.maximum(norm, 1e-300))
        s0, s1 = s0 * scale, s1 * scale
        slope = g0 * s0 + g1 * s1
        moved = False
        for _ in range(BACKTRACKS):  # halve the step until f decreases (Armijo)
            t0, t1 = z[0] + s0, z[1] + s1
            f_t, h0, h1, ha, hb, hd = local(points, frame, t0, t1, beta, e)
            if f_t <= f + ARMIJO * slope:
                z[0], z[1], f, g0, g1, a, b, d = t0, t1, f_t, h0, h1, ha, hb, hd
                moved = True
                break
            s0, s1 = 0.5 * s0, 0.5 * s1
        if not moved:  # every later step would repeat this one exactly: stuck
            break
        active = math.sqrt(g0 * g0 + g1 * g1) >= GRAD_TOL
    return not active and _smallest_eigenvalue(a, b, d) > 0.0


@kernel
def descend(points: np.ndarray, frame: np.ndarray, z: np.ndarray, beta: float, rounds: int) -> bool:
    """Newton runs from ``z`` (2,) [rad] in place, each from where the last ended, until one
    ends at a minimum (at most ``rounds``); whether it did."""
    ok = False
    for _ in range(rounds):
        ok = newton(points, frame, z, beta)
        if ok:
            break
    return ok


@kernel
def newton_at(  # noqa: PLR0917 (a compiled kernel takes its arguments by position)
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
        ok[s] = descend(points[rows[s], cols[s]], frames[rows[s], cols[s]], out[s], beta, rounds)
    return out, ok
