"""The sweep on a Dask cluster: the local rows, worker and driver deaths, failed-to-run trials."""

from __future__ import annotations

import csv
import functools
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import pytest

from reduced import protocol
from reduced.model.loading import load_robot
from reduced.protocol import Grid, Protocol
from reduced.run.engine import DaskEngine, Engine, LocalEngine, Outcome
from reduced.run.job import RunContext
from validation.cli import main
from validation.store import DIAGRAM, FAILED, JOURNAL, read_rows
from validation.sweep import sweep
from validation.trial_jobs import TrialJob

AMPLITUDES = ["pi/4", "pi/3"]
XIS = ["0", "1"]
TRIALS = 2
GRID = len(AMPLITUDES) * len(XIS) * TRIALS
ARGS = ["sweep", "--leg", "0", "--amplitudes", ",".join(AMPLITUDES), "--xis", ",".join(XIS)]
ARGS += ["--trials", str(TRIALS), "--cycles", "1", "--quiet"]
A_VALUES = [math.pi / 4, math.pi / 3]  # [rad], AMPLITUDES as numbers
POISON = (math.pi / 3, 1.0, 1)  # (A [rad], ξ, trial) of the trial that kills its worker
WAIT_S = 60.0  # [s] longest wait for the killed driver's first rows


def _table(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV file without the wall-clock column (the only one that varies)."""
    with open(path, newline="") as fh:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(fh)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sweep run by the CLI in this process, serially, uninterrupted."""
    out = tmp_path_factory.mktemp("reference")
    assert main([*ARGS, "--workers", "1", "--out", str(out)]) == 0
    return out


def _sweep(out: Path, engine: Engine, **kwargs: object) -> list:
    grid, proto = Grid(tuple(A_VALUES), (0.0, 1.0)), Protocol(trials=TRIALS, cycles=1.0)
    return sweep({0.0: load_robot(None, 0.0)}, out, grid, proto, run=RunContext(engine), **kwargs)


def _keys(out: Path) -> list[tuple]:
    return [r.key() for r in read_rows(out / JOURNAL)]


def test_dask_sweep_gives_the_local_rows(cluster: str, reference: Path, tmp_path: Path) -> None:
    """The CLI sweep through --scheduler writes the serial run's diagram, wall time aside."""
    assert main([*ARGS, "--scheduler", cluster, "--out", str(tmp_path)]) == 0
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)
    assert len(_table(tmp_path / DIAGRAM)) == GRID


def test_killed_worker_still_completes_once(cluster: str, reference: Path, tmp_path: Path) -> None:
    """A worker killed (SIGKILL) after the first result: its trials rerun elsewhere, the sweep
    completes with every trial once and the serial run's rows."""
    distributed = pytest.importorskip("distributed")
    with distributed.Client(cluster) as client:
        before = client.run(os.getpid)
        victim = next(iter(before.values()))

        def kill(row: object, finished: int, total: int) -> None:
            if finished == 1:
                os.kill(victim, signal.SIGKILL)

        _sweep(tmp_path, DaskEngine(client), on_row=kill)
        client.wait_for_workers(2, timeout=30)
        assert victim not in client.run(os.getpid).values()
    keys = _keys(tmp_path)
    assert len(keys) == len(set(keys)) == GRID
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)


def _trial(row: dict[str, str]) -> tuple[float, float, int]:
    """(A [rad], ξ, trial) of a diagram row."""
    return float(row["A_rad"]), float(row["xi"]), int(row["trial"])


def _poisoned(fn: Callable[[TrialJob], object], job: TrialJob) -> object:
    """``fn(job)``, except that the poison trial kills the worker process running it."""
    cell = job.cells[0]
    if (cell.A_lat, cell.xi, job.config.trial) == POISON:
        os._exit(1)
    return fn(job)


class _Poisoning:
    """An engine that runs the poison trial so that it kills its worker every time."""

    def __init__(self, inner: Engine) -> None:
        self.inner = inner

    def outcomes(self, fn: Callable, jobs: Iterable[TrialJob]) -> Iterator[Outcome]:
        return self.inner.outcomes(functools.partial(_poisoned, fn), jobs)


@pytest.mark.parametrize("where", ["local", "dask"])
def test_trial_killing_every_worker_is_failed_to_run(
    where: str, cluster: str, reference: Path, tmp_path: Path
) -> None:
    """A trial that kills its worker every time is journaled failed-to-run with its error, out
    of P_sr; the other trials are the serial run's; a rerun runs it again and completes."""
    with LocalEngine(2, retries=1) if where == "local" else DaskEngine(cluster) as inner:
        _sweep(tmp_path, _Poisoning(inner))
    rows = {(r.A_rad, r.xi, r.trial): r for r in read_rows(tmp_path / JOURNAL)}
    assert len(rows) == GRID
    failed = [key for key, r in rows.items() if r.failed]
    assert failed == [POISON]
    row = rows[POISON]
    assert row.health == FAILED and not row.valid and row.steps == 0
    assert row.error.startswith("WorkerDied" if where == "local" else "KilledWorker")
    got = {_trial(r): r for r in _table(tmp_path / DIAGRAM)}
    ref = {_trial(r): r for r in _table(reference / DIAGRAM)}
    for key in set(ref) - {POISON}:
        same_cell = key[:2] == POISON[:2]
        assert {k: v for k, v in got[key].items() if not (same_cell and k == "P_sr")} == {
            k: v for k, v in ref[key].items() if not (same_cell and k == "P_sr")
        }
    survivor = got[(*POISON[:2], 0)]
    assert float(survivor["P_sr"]) == protocol.p_sr([float(survivor["rolls_per_cycle"])])
    assert got[POISON]["P_sr"] == survivor["P_sr"]
    _sweep(tmp_path, LocalEngine(1))
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)


def test_killed_driver_resumes_to_the_same_results(
    cluster: str, reference: Path, tmp_path: Path
) -> None:
    """`validate sweep --scheduler` killed with SIGKILL mid-run, then rerun: every trial once
    and the serial run's diagram."""
    script = "import sys; from validation.cli import main; sys.exit(main(sys.argv[1:]))"
    command = [sys.executable, "-c", script, *ARGS, "--scheduler", cluster]
    driver = subprocess.Popen(
        [*command, "--out", str(tmp_path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + WAIT_S
    while len(_rows_now(tmp_path)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(driver.pid, signal.SIGKILL)
    driver.wait()
    stored = _rows_now(tmp_path)
    assert 2 <= len(stored) < GRID
    assert main([*ARGS, "--scheduler", cluster, "--out", str(tmp_path)]) == 0
    keys = _keys(tmp_path)
    assert len(keys) == len(set(keys)) == GRID
    assert _table(tmp_path / DIAGRAM) == _table(reference / DIAGRAM)


def _rows_now(out: Path) -> list:
    """The journal's complete rows at this instant (none before it exists)."""
    return read_rows(out / JOURNAL) if (out / JOURNAL).exists() else []
