"""Fixtures of the real-robot URDFs (:mod:`urdf_robots`), written to disk once per session."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest


def _load_robots() -> ModuleType:
    """examples/urdf_robots.py (loaded by path: neither folder is a package)."""
    path = Path(__file__).parents[2] / "examples" / "urdf_robots.py"
    spec = importlib.util.spec_from_file_location("urdf_robots", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


ROBOTS = _load_robots()


@pytest.fixture(scope="session")
def robots() -> ModuleType:
    """The URDF builders of :mod:`urdf_robots`."""
    return ROBOTS


@pytest.fixture(scope="session")
def snake_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The 16-joint snake URDF on disk."""
    path = tmp_path_factory.mktemp("snake") / "snake.urdf"
    path.write_text(ROBOTS.snake_urdf())
    return path


@pytest.fixture(scope="session")
def centipede_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The centipede URDF and its mesh folder (``--mesh-dir``) on disk."""
    _, path, mesh_dir = ROBOTS.write_robots(tmp_path_factory.mktemp("centipede"))
    return path, mesh_dir
