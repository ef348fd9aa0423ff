"""The local executor: same results serial and parallel, errors propagate, bad sizes refused."""

from __future__ import annotations

import pytest

from reduced.engine import LocalEngine, cpu_count
from reduced.errors import InvalidValue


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


def test_default_workers_is_cpu_count() -> None:
    """Without a count the engine uses every CPU the process may run on."""
    assert LocalEngine().workers == cpu_count() >= 1
