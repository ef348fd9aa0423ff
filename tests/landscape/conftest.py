"""Fixtures of the landscape tests: an independent check of a hull face's rest state."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest


def _widest_gap(vertices: np.ndarray, normal: np.ndarray, height: float) -> float:
    """The widest angle [rad] between the face's vertices seen from the CoM's projection on
    the face (the CoM at the origin): below π exactly when the projection is inside it."""
    on_face = vertices[np.abs(vertices @ normal - height) < 1e-9] - height * normal
    e1 = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    angle = np.sort(np.arctan2(on_face @ np.cross(normal, e1), on_face @ e1))
    return float(np.max(np.diff(np.concatenate([angle, angle[:1] + 2 * math.pi]))))


@pytest.fixture(scope="session")
def widest_gap() -> Callable[[np.ndarray, np.ndarray, float], float]:
    """:func:`_widest_gap`: the rest test of a face by its vertices' angles."""
    return _widest_gap
