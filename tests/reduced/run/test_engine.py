"""The executors: same results serial, pooled and on a Dask cluster; failures are outcomes."""

from __future__ import annotations

import multiprocessing as mp
import os
import re
import sys

import pytest

from reduced.errors import InvalidValue
from reduced.run.engine import (
    INSTALL_HINT,
    DaskEngine,
    EngineError,
    LocalEngine,
    cpu_count,
    make_engine,
)


def _square(x: int) -> int:
    return x * x


def _fail_on_three(x: int) -> int:
    if x == 3:
        raise ValueError("three")
    return x


@pytest.mark.parametrize("workers", [1, 2])
def test_every_job_once(workers: int) -> None:
    """Serial and pooled engines return each job's result exactly once."""
    results = list(LocalEngine(workers, max_pending=1).map_unordered(_square, range(10)))
    assert sorted(results) == [x * x for x in range(10)]


def test_serial_engine_keeps_order() -> None:
    """One worker runs the jobs in the calling process, in order."""
    assert list(LocalEngine(1).map_unordered(_square, [3, 1, 2])) == [9, 1, 4]


@pytest.mark.parametrize("workers", [1, 2])
def test_job_error_propagates(workers: int) -> None:
    """An exception in a job reaches the caller."""
    with pytest.raises(ValueError, match="three"):
        list(LocalEngine(workers).map_unordered(_fail_on_three, range(6)))


def test_consumer_may_stop_early() -> None:
    """Closing the result iterator early shuts the pool down without hanging."""
    results = LocalEngine(2).map_unordered(_square, range(100))
    first = next(results)
    results.close()
    assert first in {x * x for x in range(100)}


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_bad_worker_count(workers: object) -> None:
    """Worker counts that are not positive integers are refused."""
    with pytest.raises(InvalidValue):
        LocalEngine(workers)


_LOADED = {"here": False}


def _loaded_here(_: int) -> bool:
    return _LOADED["here"]


@pytest.mark.skipif("fork" not in mp.get_all_start_methods(), reason="no fork here")
def test_forked_workers_start_with_what_was_loaded_before_the_first_job() -> None:
    """Several local workers fork (on Linux) when the first job is submitted, so they see what
    this process loaded before it; one worker runs here and forks nothing."""
    engine = LocalEngine(2)
    assert engine.forks and not LocalEngine(1).forks
    _LOADED["here"] = True
    try:
        assert all(engine.map_unordered(_loaded_here, range(4)))
    finally:
        _LOADED["here"] = False


def test_default_workers_is_cpu_count() -> None:
    """Without a count the engine uses every CPU the process may run on."""
    assert LocalEngine().workers == cpu_count() >= 1


# ---- failures and the Dask engine ----------------------------------------------------------


def _crash_on_three(x: int) -> int:
    """Kill the worker process on job 3 (as a segfault would), else square."""
    if x == 3:
        os._exit(1)
    return x * x


@pytest.mark.parametrize("workers", [1, 2])
def test_raising_job_is_one_failed_outcome(workers: int) -> None:
    """A job that raises becomes a failed outcome naming the error; the others still run once."""
    outcomes = list(LocalEngine(workers).outcomes(_fail_on_three, range(6)))
    failed = [o for o in outcomes if not o.ok]
    assert [(o.job, o.error) for o in failed] == [(3, "ValueError: three")]
    assert sorted(o.result for o in outcomes if o.ok) == [0, 1, 2, 4, 5]


def test_local_worker_crash_is_isolated_and_bounded() -> None:
    """A job that kills its worker every time fails after 1 + retries runs; the jobs in flight
    with it are rerun and each yields exactly one result."""
    outcomes = list(LocalEngine(2, max_pending=2, retries=1).outcomes(_crash_on_three, range(8)))
    assert sorted(o.job for o in outcomes) == list(range(8))
    failed = [o for o in outcomes if not o.ok]
    assert [o.job for o in failed] == [3]
    assert failed[0].error.startswith("WorkerDied") and "2 times" in failed[0].error
    assert sorted(o.result for o in outcomes if o.ok) == [x * x for x in range(8) if x != 3]


def test_dask_engine_gives_the_local_results(cluster: str) -> None:
    """Through the cluster every job yields its result once, as the local pool gives it."""
    with DaskEngine(cluster, max_pending=1) as engine:
        remote = sorted(engine.map_unordered(_square, range(20)))
    assert remote == sorted(LocalEngine(2).map_unordered(_square, range(20)))


def test_dask_engine_records_raising_and_killing_jobs(cluster: str) -> None:
    """On Dask a raising job and a job that kills every worker it runs on are failed outcomes
    (ValueError, KilledWorker); every other job yields exactly one result."""
    with DaskEngine(cluster) as engine:
        outcomes = list(engine.outcomes(_crash_on_three, range(6)))
        outcomes += list(engine.outcomes(_fail_on_three, [3]))
    assert sorted(o.job for o in outcomes) == [0, 1, 2, 3, 3, 4, 5]
    errors = sorted(o.error.split(":")[0] for o in outcomes if not o.ok)
    assert errors == ["KilledWorker", "ValueError"]
    assert sorted(o.result for o in outcomes if o.ok) == [0, 1, 4, 16, 25]


def test_unreachable_scheduler_is_an_engine_error() -> None:
    """A scheduler that does not answer is refused with a one-line engine error."""
    pytest.importorskip("distributed")
    with pytest.raises(
        EngineError, match=re.escape("cannot reach the scheduler tcp://127.0.0.1:1")
    ):
        DaskEngine("tcp://127.0.0.1:1", timeout=0.5)


def test_missing_distributed_gives_the_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without dask.distributed installed the Dask engine says how to install it."""
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(EngineError, match=re.escape(INSTALL_HINT)):
        make_engine(None, "tcp://127.0.0.1:8786")


def test_make_engine_refuses_workers_with_a_scheduler() -> None:
    """--workers sizes local pools only; with a scheduler it is refused."""
    with pytest.raises(InvalidValue, match="workers"):
        make_engine(2, "tcp://127.0.0.1:8786")
    assert make_engine(2, None).workers == 2
