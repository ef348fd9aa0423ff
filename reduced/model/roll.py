r"""The roll measure γ: rotation of the whole body about its own long axis.

With a the unit vector from the head link's origin to the tail link's origin (world frame),
ẑ world up, :math:`e_1 = \hat z - (\hat z\cdot a)a` normalised and :math:`e_2 = a \times e_1`,
and z_k the dorsal (z) axis of link k in the world:

.. math:: \gamma = \operatorname{atan2}\Big(\sum_k z_k\cdot e_2,\ \sum_k z_k\cdot e_1\Big)

γ = 0 is upright (dorsal up), γ = π inverted; γ grows for a right-handed roll about a (head →
tail). The per-link roll γ_k (:func:`link_rolls`) uses the same frame with one z_k. A per-link
Euler roll would flip by π whenever a link pitches past 90°, which curled postures do; this
measure does not.

Degenerate cases. When a is within :data:`VERTICAL_TOLERANCE` of vertical (|e₁| before
normalising below sin 1°) or the summed dorsal axes have no component across a, γ is undefined
at that sample: :func:`roll_angles` returns NaN there and :func:`unwrap_roll` carries the last
defined value forward (leading undefined samples take the first defined value), so a roll
count never sees a jump from a degenerate sample.

A body curled into a ring (head and tail origins close together, e.g. A ≥ 11π/24 at
ξ ≈ 0.2–0.5) has a well-defined but fast-swinging axis a: γ then follows the axis and may count
more than one roll per cycle (measured in PyBullet: up to 3.3); P_sr clips such trials to 1.
"""

from __future__ import annotations

import math

import numpy as np

from reduced.model.compiled import kernel
from reduced.model.kinematics import DORSAL_TOLERANCE, VERTICAL_TOLERANCE


@kernel
def _frame(
    head: np.ndarray, tail: np.ndarray, up: np.ndarray
) -> tuple[float, float, float, float, float, float, bool]:
    """e₁ and e₂ of the roll frame (module docstring) of one sample, with up ``up``, and
    whether the body axis is far enough from vertical."""
    a0, a1, a2 = tail[0] - head[0], tail[1] - head[1], tail[2] - head[2]
    n = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    a0, a1, a2 = a0 / n, a1 / n, a2 / n
    along = a0 * up[0] + a1 * up[1] + a2 * up[2]
    e0, e1, e2 = up[0] - along * a0, up[1] - along * a1, up[2] - along * a2
    n = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    valid = n > VERTICAL_TOLERANCE
    if valid:
        e0, e1, e2 = e0 / n, e1 / n, e2 / n
    return e0, e1, e2, a1 * e2 - a2 * e1, a2 * e0 - a0 * e2, a0 * e1 - a1 * e0, valid


@kernel
def _roll(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray, up: np.ndarray, links: np.ndarray
) -> float:
    """Body roll [rad] of one sample (NaN where undefined), the per-link rolls into ``links``
    (K,); rotations (K, 3, 3) frame ← link, head and tail origins and up (3,) in that frame."""
    e10, e11, e12, e20, e21, e22, valid = _frame(head, tail, up)
    c, s = 0.0, 0.0
    for k in range(len(links)):
        z = rotations[k, :, 2]
        c_k = z[0] * e10 + z[1] * e11 + z[2] * e12
        s_k = z[0] * e20 + z[1] * e21 + z[2] * e22
        c, s = c + c_k, s + s_k
        links[k] = math.atan2(s_k, c_k) if valid else np.nan
    return math.atan2(s, c) if valid and math.hypot(c, s) > DORSAL_TOLERANCE else np.nan


@kernel
def _rolls(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_roll` of (n, K, 3, 3) rotations, (n, 3) origins, world up ẑ."""
    n, K = rotations.shape[:2]
    body, links = np.empty(n), np.empty((n, K))
    up = np.array([0.0, 0.0, 1.0])
    for i in range(n):
        body[i] = _roll(rotations[i], head[i], tail[i], up, links[i])
    return body, links


def roll_angles(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Body and per-link roll [rad] in (−π, π] for one or many samples.

    Args:
        rotations: Link rotations world ← link, shape (..., K, 3, 3).
        head: Head link origin [m], shape (..., 3).
        tail: Tail link origin [m], shape (..., 3).

    Returns:
        Body roll, shape (...), and per-link roll, shape (..., K); NaN where undefined.
    """
    rotations = np.asarray(rotations, dtype=float)
    lead, K = rotations.shape[:-3], rotations.shape[-3]
    body, links = _rolls(
        np.ascontiguousarray(rotations.reshape(-1, K, 3, 3)),
        np.ascontiguousarray(np.broadcast_to(head, (*lead, 3)), dtype=float).reshape(-1, 3),
        np.ascontiguousarray(np.broadcast_to(tail, (*lead, 3)), dtype=float).reshape(-1, 3),
    )
    return body.reshape(lead), links.reshape((*lead, K))


def unwrap_roll(gamma: np.ndarray) -> np.ndarray:
    """Unwrap a roll time series [rad] along axis 0, carrying values over undefined samples."""
    gamma = np.asarray(gamma, dtype=float)
    flat = gamma.reshape(len(gamma), -1)
    ok = np.isfinite(flat)
    idx = np.where(ok, np.arange(len(flat))[:, None], 0)
    np.maximum.accumulate(idx, axis=0, out=idx)
    idx = np.maximum(idx, np.argmax(ok, axis=0))  # leading undefined: the first defined value
    cols = np.arange(flat.shape[1])
    out = np.unwrap(flat[idx, cols], axis=0)
    out[:, ~ok.any(axis=0)] = flat[:, ~ok.any(axis=0)]  # never defined: left as it is
    return out.reshape(gamma.shape)


def roll_series(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Unwrapped body roll (T,) and per-link roll (T, K) [rad] over a time series.

    Args:
        rotations: Link rotations world ← link over time, shape (T, K, 3, 3).
        head: Head link origins [m], shape (T, 3).
        tail: Tail link origins [m], shape (T, 3).
    """
    body, links = roll_angles(rotations, head, tail)
    return unwrap_roll(body), unwrap_roll(links)


def link_rolls(rotations: np.ndarray, head: np.ndarray, tail: np.ndarray) -> np.ndarray:
    """Per-link roll γ_k(t) [rad], shape (T, K): each link's dorsal axis z_k about the body
    axis a in the frame e₁, e₂ of the body roll, unwrapped link by link over the series.

    Args:
        rotations: Link rotations world ← link over time, shape (T, K, 3, 3).
        head: Head link origins [m], shape (T, 3).
        tail: Tail link origins [m], shape (T, 3).
    """
    return roll_series(rotations, head, tail)[1]


def first_turned(links: np.ndarray, angle: float = math.pi / 2) -> tuple[int, int] | None:
    """The first link whose roll has moved ``angle`` [rad] from its start, and when.

    Args:
        links: Unwrapped per-link roll (T, K) [rad] (:func:`link_rolls`).
        angle: Turn |γ_k(t) − γ_k(0)| that counts as having turned [rad].

    Returns:
        (link index, sample index) of the earliest such sample (the link with the largest
        turn there on a tie), or None when no link turns that far.
    """
    turn = np.abs(np.asarray(links, dtype=float) - np.asarray(links, dtype=float)[0])
    past = turn >= angle
    if not past.any():
        return None
    sample = int(np.argmax(past.any(axis=1)))
    return int(np.argmax(np.where(past[sample], turn[sample], -np.inf))), sample


def roll_frame(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""The body frame in which the roll measure is a plain angle, for any (curled) shape.

    x_B = a (head → tail), z_B = the summed dorsal axes Σz_k minus their a-component,
    normalised, y_B = z_B × x_B; all in the frame the inputs are given in (e.g. the head
    frame). With the world's up direction written as

    .. math:: u(\gamma, \theta) = \cos\theta\,(\cos\gamma\, z_B + \sin\gamma\, y_B)
              + \sin\theta\, x_B

    the roll measure of that orientation is exactly γ (for |cos θ| above the vertical
    tolerance) whatever θ, the pitch of the body axis. For the straight body z_B is the
    dorsal axis, so γ = 0 is upright and γ = π inverted.

    Args:
        rotations: Link rotations, shape (..., K, 3, 3).
        head: Head link origin, shape (..., 3).
        tail: Tail link origin, shape (..., 3).

    Returns:
        x_B, y_B, z_B, each of shape (..., 3).
    """
    a = np.asarray(tail, dtype=float) - np.asarray(head, dtype=float)
    x = a / np.linalg.norm(a, axis=-1, keepdims=True)
    z_sum = np.asarray(rotations, dtype=float)[..., :, 2].sum(axis=-2)
    z = z_sum - np.sum(z_sum * x, axis=-1, keepdims=True) * x
    norm = np.linalg.norm(z, axis=-1, keepdims=True)
    if np.any(norm < 1e-9):
        raise ValueError("the links' dorsal axes cancel across the body axis: roll undefined")
    z = z / norm
    return x, np.cross(z, x), z


def up_direction(
    gamma: np.ndarray | float, pitch: np.ndarray | float, frame: tuple[np.ndarray, ...]
) -> np.ndarray:
    """World up u(γ, θ) in the frame of :func:`roll_frame` (broadcast over γ and θ) [unit]."""
    x, y, z = (np.asarray(v, dtype=float) for v in frame)
    g = np.asarray(gamma, dtype=float)[..., None]
    t = np.asarray(pitch, dtype=float)[..., None]
    return np.cos(t) * (np.cos(g) * z + np.sin(g) * y) + np.sin(t) * x


@kernel
def _rotation_from_up(up: np.ndarray, out: np.ndarray) -> None:
    """:func:`rotation_from_up` of one up direction (3,) into ``out`` (3, 3)."""
    n = math.sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2])
    u0, u1, u2 = up[0] / n, up[1] / n, up[2] / n
    k0, k1 = u1, -u0  # u × ẑ (its z component is 0)
    s = math.sqrt(k0 * k0 + k1 * k1)
    c = u2
    if s <= 1e-12 and c < 0:  # up = −z: half turn about x
        for i in range(3):
            for k in range(3):
                out[i, k] = 0.0
        out[0, 0], out[1, 1], out[2, 2] = 1.0, -1.0, -1.0
        return
    f = (1.0 - c) / (s * s if s > 1e-12 else 1.0)
    # I + K + K² f with K the cross-product matrix of k = (k0, k1, 0)
    out[0, 0], out[0, 1], out[0, 2] = 1.0 - k1 * k1 * f, k0 * k1 * f, k1
    out[1, 0], out[1, 1], out[1, 2] = k0 * k1 * f, 1.0 - k0 * k0 * f, -k0
    out[2, 0], out[2, 1], out[2, 2] = -k1, k0, 1.0 - (k0 * k0 + k1 * k1) * f


@kernel
def _rotations_from_up(up: np.ndarray) -> np.ndarray:
    out = np.empty((len(up), 3, 3))
    for i in range(len(up)):
        _rotation_from_up(up[i], out[i])
    return out


@kernel
def _held_rolls(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray, up: np.ndarray
) -> np.ndarray:
    """:func:`held_roll` of (n, K, 3, 3) rotations, (n, 3) origins and up directions."""
    n, K = rotations.shape[:2]
    body = np.empty(n)
    turn, turned, links = np.empty((3, 3)), np.empty((K, 3, 3)), np.empty(K)
    h, t, z = np.empty(3), np.empty(3), np.array([0.0, 0.0, 1.0])
    for i in range(n):
        _rotation_from_up(up[i], turn)
        for r in range(3):
            for k in range(K):
                for c in range(3):
                    turned[k, r, c] = (
                        turn[r, 0] * rotations[i, k, 0, c]
                        + turn[r, 1] * rotations[i, k, 1, c]
                        + turn[r, 2] * rotations[i, k, 2, c]
                    )
            h[r] = turn[r, 0] * head[i, 0] + turn[r, 1] * head[i, 1] + turn[r, 2] * head[i, 2]
            t[r] = turn[r, 0] * tail[i, 0] + turn[r, 1] * tail[i, 1] + turn[r, 2] * tail[i, 2]
        body[i] = _roll(turned, h, t, z, links)
    return body


def held_roll(
    rotations: np.ndarray, head: np.ndarray, tail: np.ndarray, up: np.ndarray
) -> np.ndarray:
    """Body roll [rad] of links given in a body frame, the body held so that the body-frame
    direction ``up`` is world up: :func:`roll_angles` after turning everything into the world
    by :func:`rotation_from_up`.

    Args:
        rotations: Link rotations body ← link (n, K, 3, 3).
        head: Head link origins (n, 3) [m], body frame.
        tail: Tail link origins (n, 3) [m], body frame.
        up: World up in the body frame (n, 3).
    """
    return _held_rolls(
        np.ascontiguousarray(rotations, dtype=float),
        np.ascontiguousarray(head, dtype=float),
        np.ascontiguousarray(tail, dtype=float),
        np.ascontiguousarray(up, dtype=float),
    )


def rotation_from_up(up: np.ndarray) -> np.ndarray:
    """A world ← body rotation that sends the body-frame vector ``up`` to world +z.

    The remaining freedom (yaw about world z) does not change the roll measure; it is fixed
    by keeping the rotation minimal (Rodrigues' formula about up × ẑ).
    """
    u = np.asarray(up, dtype=float)
    flat = np.ascontiguousarray(u.reshape(-1, 3))
    return _rotations_from_up(flat).reshape((*u.shape[:-1], 3, 3))
