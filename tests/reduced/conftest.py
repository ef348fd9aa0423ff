"""Fixtures of the real-robot URDFs (:mod:`urdf_robots`, fixture ``robots`` of the shared
conftest), written to disk once per session."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import pytest


@pytest.fixture(scope="session")
def snake_file(robots: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The 16-joint snake URDF on disk."""
    path = tmp_path_factory.mktemp("snake") / "snake.urdf"
    path.write_text(robots.snake_urdf())
    return path


@pytest.fixture(scope="session")
def centipede_files(
    robots: ModuleType, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, Path]:
    """The centipede URDF and its mesh folder (``--mesh-dir``) on disk."""
    _, path, mesh_dir = robots.write_robots(tmp_path_factory.mktemp("centipede"))
    return path, mesh_dir
