r"""The roll measure γ: rotation of the whole body about its own long axis.

With a the unit vector from the head link's origin to the tail link's origin (world frame),
ẑ world up, :math:`e_1 = \hat z - (\hat z\cdot a)a` normalised and :math:`e_2 = a \times e_1`,
and z_k the dorsal (z) axis of link k in the world:

.. math:: \gamma = \operatorname{atan2}\Big(\sum_k z_k\cdot e_2,\ \sum_k z_k\cdot e_1\Big)

γ = 0 is upright (dorsal up), γ = π inverted; γ grows for a right-handed roll about a (head →
tail). The per-link roll uses the same frame with one z_k. A per-link Euler roll would flip by
π whenever a link pitches past 90°, which curled postures do; this measure does not.

Degenerate cases. When a is within :data:`VERTICAL_TOLERANCE` of vertical (|e₁| before
normalising below sin 1°) or the summed dorsal axes have no component across a, γ is undefined
at that sample: :func:`roll_angles` returns NaN there and :func:`unwrap_roll` carries the last
defined value forward (leading undefined samples take the first defined value), so a roll
count never sees a jump from a degenerate sample.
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
