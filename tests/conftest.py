"""Shared fixtures: the reference robot models (built once per session), the URDF builders of
the public-style robots, a Dask cluster."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType

import pytest

from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel


def _load_robots() -> ModuleType:
    """examples/urdf_robots.py (loaded by path: neither folder is a package)."""
    path = Path(__file__).parents[1] / "examples" / "urdf_robots.py"
    spec = importlib.util.spec_from_file_location("urdf_robots", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def robots() -> ModuleType:
    """The URDF builders of examples/urdf_robots.py (the public-style snake and centipede)."""
    return _load_robots()


@pytest.fixture(scope="session")
def limbless() -> RobotModel:
    """The reference robot without legs."""
    return RobotModel.from_morphology(Morphology.reference(0.0))


@pytest.fixture(scope="session")
def legged() -> RobotModel:
    """The reference robot with 11 cm legs."""
    return RobotModel.from_morphology(Morphology.reference(11.0))


ROOT = str(Path(__file__).resolve().parents[1])  # holds tests/, for the Dask workers' imports


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A 2-process LocalCluster that fails a task after 2 worker deaths and queues no task
    behind a running one; its workers can import this module (they start with the caller's
    ``sys.path``)."""
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    sys.path.insert(0, ROOT)
    with (
        dask.config.set(
            {
                "distributed.scheduler.allowed-failures": 1,
                "distributed.scheduler.worker-saturation": 1.0,
            }
        ),
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as local,
    ):
        yield local.scheduler_address
    sys.path.remove(ROOT)


HOLD = """
import sys
from reduced.run.lock import folder_lock
with folder_lock(sys.argv[1]):
    print("locked", flush=True)
    sys.stdin.readline()
"""


@pytest.fixture
def holder(tmp_path: Path) -> Iterator[subprocess.Popen]:
    """A separate process holding the run lock of ``tmp_path / "out"`` (reduced.run.lock) until
    it reads a line on stdin (or is killed)."""
    with subprocess.Popen(
        [sys.executable, "-c", HOLD, str(tmp_path / "out")],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": ROOT},
    ) as proc:
        assert proc.stdout.readline() == "locked\n"
        yield proc
        if proc.poll() is None:
            proc.communicate("\n", timeout=30)


@pytest.fixture(scope="session")
def imported_by() -> Callable[[str], set[str]]:
    """``imported_by(statement)``: the modules a fresh Python imports to run ``statement``
    (those it had imported at start-up left out)."""

    def run(statement: str) -> set[str]:
        code = f"import sys\nbefore = set(sys.modules)\n{statement}\n"
        code += "print('\\n'.join(sorted(set(sys.modules) - before)))\n"
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        return set(out.stdout.split())

    return run
