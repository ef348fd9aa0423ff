"""Executors of many independent jobs: the interface a sweep is written against.

A *job* is a picklable value; a *function* maps one job to one picklable result, idempotently
and deterministically (every random draw comes from a seed inside the job). An engine returns
the results in completion order, so the caller stores each one as soon as it exists.
:class:`LocalEngine` runs jobs in worker processes on this machine (or in the calling process
when ``workers == 1``); a distributed engine only has to provide the same
:meth:`Engine.map_unordered`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Protocol, TypeVar

from reduced.errors import InvalidValue

J = TypeVar("J")
R = TypeVar("R")


class Engine(Protocol):
    """Anything that maps a function over independent jobs and yields results as they finish."""

    def map_unordered(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[R]:
        """Yield ``fn(job)`` for every job, in completion order."""
        ...


def cpu_count() -> int:
    """CPUs this process may use (affinity-aware), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


class LocalEngine:
    """Worker processes on this machine (``concurrent.futures``), or serial for one worker.

    Args:
        workers: Number of worker processes; ``None`` = :func:`cpu_count`. With 1 the jobs run
            in the calling process, one after the other (no pickling, easy to debug).
        max_pending: Jobs submitted ahead of the results consumed, per worker (bounds memory
            and lets an interrupted run stop quickly).
    """

    def __init__(self, workers: int | None = None, max_pending: int = 4) -> None:
        if workers is None:
            workers = cpu_count()
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InvalidValue("workers", workers, "must be an integer ≥ 1")
        if max_pending < 1:
            raise InvalidValue("max_pending", max_pending, "must be ≥ 1")
        self.workers = workers
        self.max_pending = max_pending

    def map_unordered(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[R]:
        """Yield ``fn(job)`` for every job as it finishes; stops the pool if the consumer stops.

        A job's exception propagates to the caller (after cancelling the jobs not started).
        """
        if self.workers == 1:
            for job in jobs:
                yield fn(job)
            return
        pending: set[Future[R]] = set()
        todo = iter(jobs)
        limit = self.workers * self.max_pending
        pool = ProcessPoolExecutor(max_workers=self.workers)
        try:
            exhausted = False
            while True:
                while not exhausted and len(pending) < limit:
                    job = next(todo, _END)
                    if job is _END:
                        exhausted = True
                    else:
                        pending.add(pool.submit(fn, job))
                if not pending:
                    return
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


_END = object()
