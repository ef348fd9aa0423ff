"""Fixtures of the real-robot URDFs (:mod:`urdf_robots`), written to disk once per session."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest


def _load_robots() -> ModuleType:
    """tests/reduced/urdf_robots.py (tests are no package: loaded by path)."""
    spec = importlib.util.spec_from_file_location(
        "urdf_robots", Path(__file__).with_name("urdf_robots.py")
    )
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
    folder = tmp_path_factory.mktemp("centipede")
    (folder / "meshes").mkdir()
    ROBOTS.write_head_obj(folder / "meshes" / "head.obj")
    mesh_dir = folder / "packages"
    (mesh_dir / "centipede" / "meshes").mkdir(parents=True)
    ROBOTS.write_binary_stl(mesh_dir / "centipede" / "meshes" / "shank.stl", *ROBOTS.shank_mesh())
    path = folder / "centipede.urdf"
    path.write_text(ROBOTS.centipede_urdf())
    return path, mesh_dir
