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

VERTICAL_TOLERANCE = math.sin(math.radians(1.0))  # |ẑ − (ẑ·a)a| below this: a is vertical
_UP = np.array([0.0, 0.0, 1.0])


def _roll_frame(head: np.ndarray, tail: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a = tail - head
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    e1 = _UP - (a @ _UP)[..., None] * a
    norm = np.linalg.norm(e1, axis=-1)
    valid = norm > VERTICAL_TOLERANCE
    e1 = e1 / np.where(valid, norm, 1.0)[..., None]
    e2 = np.cross(a, e1)
    return e1, e2, valid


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
    e1, e2, valid = _roll_frame(np.asarray(head, dtype=float), np.asarray(tail, dtype=float))
    z = rotations[..., :, 2]  # dorsal axes (..., K, 3)
    c_k = np.einsum("...kj,...j->...k", z, e1)
    s_k = np.einsum("...kj,...j->...k", z, e2)
    c, s = c_k.sum(axis=-1), s_k.sum(axis=-1)
    body = np.where(valid & (np.hypot(c, s) > 1e-9), np.arctan2(s, c), np.nan)
    links = np.where(valid[..., None], np.arctan2(s_k, c_k), np.nan)
    return body, links


def unwrap_roll(gamma: np.ndarray) -> np.ndarray:
    """Unwrap a roll time series [rad] along axis 0, carrying values over undefined samples."""
    gamma = np.asarray(gamma, dtype=float)
    flat = gamma.reshape(len(gamma), -1).copy()
    for col in range(flat.shape[1]):
        x = flat[:, col]
        ok = np.isfinite(x)
        if not ok.any():
            continue
        idx = np.where(ok, np.arange(len(x)), 0)
        np.maximum.accumulate(idx, out=idx)
        first = int(np.argmax(ok))
        idx[:first] = first
        flat[:, col] = np.unwrap(x[idx])
    return flat.reshape(gamma.shape)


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


def rotation_from_up(up: np.ndarray) -> np.ndarray:
    """A world ← body rotation that sends the body-frame vector ``up`` to world +z.

    The remaining freedom (yaw about world z) does not change the roll measure; it is fixed
    by keeping the rotation minimal (Rodrigues' formula about up × ẑ).
    """
    u = np.asarray(up, dtype=float)
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    k = np.cross(u, _UP)
    s = np.linalg.norm(k, axis=-1)
    c = u @ _UP
    out = np.empty((*u.shape[:-1], 3, 3))
    out[...] = np.eye(3)
    K = np.zeros((*u.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = k[..., 2], -k[..., 1], k[..., 0]
    denom = np.where(s > 1e-12, s * s, 1.0)[..., None, None]
    out = out + K + (K @ K) * ((1.0 - c)[..., None, None] / denom)
    flipped = (s <= 1e-12) & (c < 0)  # up = −z: half turn about x
    out[flipped] = np.diag([1.0, -1.0, -1.0])
    return out
