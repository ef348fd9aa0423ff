"""Shared fixtures: the reference robot models (built once per test session)."""

from __future__ import annotations

import pytest

from reduced.model import RobotModel
from reduced.morphology import Morphology


@pytest.fixture(scope="session")
def limbless() -> RobotModel:
    """The reference robot without legs."""
    return RobotModel.from_morphology(Morphology.reference(0.0))


@pytest.fixture(scope="session")
def legged() -> RobotModel:
    """The reference robot with 11 cm legs."""
    return RobotModel.from_morphology(Morphology.reference(11.0))
