"""Shared, cached searches for the optimize tests (each NLP costs about a second)."""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import pytest

from optimize.search import Optimum, Searcher
from reduced.model.loading import load_robot


@cache
def searcher(leg_m: float, torque_fraction: float | None = None) -> Searcher:
    """The searcher of the reference robot with legs ``leg_m`` [m] (built once)."""
    return Searcher(load_robot(None, leg_m), torque_fraction)


@cache
def two_wave(leg_m: float, xi: float) -> Optimum:
    """A*(ξ) of the reference robot without torque limit (solved once per session)."""
    return searcher(leg_m).two_wave(xi)


@pytest.fixture(scope="session")
def searcher_of() -> Callable[..., Searcher]:
    """The cached :func:`searcher`."""
    return searcher


@pytest.fixture(scope="session")
def two_wave_of() -> Callable[[float, float], Optimum]:
    """The cached :func:`two_wave`."""
    return two_wave


@pytest.fixture(scope="session")
def legged_optimum() -> Optimum:
    """The two-wave optimum of the 11 cm robot at ξ = 0."""
    return two_wave(0.11, 0.0)
