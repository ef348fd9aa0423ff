"""Executors of many independent jobs: the interface a sweep is written against.

A *job* is a picklable value; a *function* maps one job to one picklable result, idempotently
and deterministically (every random draw comes from a seed inside the job), so running a job
twice gives the same result and a job may be retried anywhere. An engine returns the results
in completion order, so the caller stores each one as soon as it exists.

- :class:`LocalEngine` runs jobs in worker processes on this machine (or in the calling
  process when ``workers == 1``).
- :class:`DaskEngine` runs them on a dask.distributed cluster (optional extra ``[cluster]``).

Both give every job exactly one :class:`Outcome`. A job whose function raises fails at once
(deterministic jobs raise again). A job whose worker process dies (segfault, ``kill -9``, out
of memory) is run again:

- locally, alone in a fresh pool (so the culprit is known), up to ``retries`` more times;
- on Dask, the scheduler reruns the task on another worker until it has seen
  ``distributed.scheduler.allowed-failures`` + 1 deaths (default 3 + 1), then fails it with
  ``KilledWorker``; the engine then submits it again, up to ``retries`` more times, because
  a task queued on a dying worker is charged with its death even if another task caused it
  (a scheduler started with ``worker-saturation: 1.0`` queues nothing on a worker beyond its
  running tasks, which avoids that).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar

from reduced.errors import InvalidValue, SelfRightError
from reduced.schema import Integer, check

J = TypeVar("J")
R = TypeVar("R")

INSTALL_HINT = "pip install 'selfright[cluster]'"
MAX_ERROR = 200  # characters kept of a failed job's error line
RECOUNT_S = 5.0  # [s] interval between counts of a cluster's worker threads


class EngineError(SelfRightError):
    """An engine cannot run (its package is missing, its scheduler is unreachable)."""


class TaskLost(EngineError):
    """A task's result was lost with the worker that held it; the job can run again."""


@dataclass(frozen=True)
class Outcome(Generic[J, R]):
    """What became of one job.

    Attributes:
        job: The job.
        result: Its result (``None`` when it failed).
        error: One line saying why it failed (``None`` when it succeeded).
        exception: The exception behind ``error`` (not compared).
    """

    job: J
    result: R | None = None
    error: str | None = None
    exception: BaseException | None = field(default=None, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        """True when the job ran to its result."""
        return self.error is None


def describe(err: BaseException) -> str:
    """One line naming an exception: ``Type: message`` (newlines folded)."""
    text = " ".join(str(err).split())
    line = type(err).__name__ + (f": {text}" if text else "")
    return line if len(line) <= MAX_ERROR else line[: MAX_ERROR - 1] + "…"


class Engine(Protocol):
    """Anything that maps a function over independent jobs and yields outcomes as they finish."""

    def outcomes(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[Outcome[J, R]]:
        """Yield one :class:`Outcome` per job, in completion order; never raises for a job."""
        ...

    def map_unordered(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[R]:
        """Yield ``fn(job)`` for every job, in completion order; a failed job raises its error."""
        for outcome in self.outcomes(fn, jobs):
            if not outcome.ok:
                raise outcome.exception or EngineError(outcome.error)
            yield outcome.result

    @property
    def serial(self) -> bool:
        """Whether the jobs run one after another in the calling process (a caller may then
        run the work itself, unpacked into jobs)."""
        return False

    @property
    def forks(self) -> bool:
        """Whether the jobs run in worker processes forked from this one when the first job is
        submitted, so that they start with everything this process has loaded by then (a
        caller may load what every job needs once, before submitting)."""
        return False

    def close(self) -> None:
        """Release what the engine holds (nothing by default)."""

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def cpu_count() -> int:
    """CPUs this process may use (affinity-aware), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


class LocalEngine(Engine):
    """Worker processes on this machine (``concurrent.futures``), or serial for one worker.

    Args:
        workers: Number of worker processes; ``None`` = :func:`cpu_count`. With 1 the jobs run
            in the calling process, one after the other (no pickling, easy to debug; a crash
            of the process is a crash of the caller).
        max_pending: Jobs submitted ahead of the results consumed, per worker (bounds memory
            and lets an interrupted run stop quickly).
        retries: Further runs of a job whose worker process died (each alone in a fresh pool).
    """

    def __init__(self, workers: int | None = None, max_pending: int = 4, retries: int = 3) -> None:
        workers = cpu_count() if workers is None else workers
        self.workers = check(Integer(ge=1), workers, path="workers")
        self.max_pending = check(Integer(ge=1), max_pending, path="max_pending")
        self.retries = check(Integer(ge=0), retries, path="retries")

    @property
    def serial(self) -> bool:
        """One worker: the jobs run in the calling process."""
        return self.workers == 1

    @property
    def forks(self) -> bool:
        """Several workers, started by fork (the default on Linux): the pool is made when the
        first job is submitted (:meth:`Engine.forks`)."""
        return self.workers > 1 and mp.get_context().get_start_method() == "fork"

    def outcomes(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[Outcome[J, R]]:
        """Yield each job's outcome as it finishes; stops the pool if the consumer stops."""
        if self.workers == 1:
            for job in jobs:
                try:
                    yield Outcome(job, fn(job))
                except Exception as err:
                    yield Outcome(job, error=describe(err), exception=err)
            return
        pending: dict[Future[R], J] = {}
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
                        pending[pool.submit(fn, job)] = job
                if not pending:
                    return
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                if any(isinstance(f.exception(), BrokenProcessPool) for f in done):
                    done, _ = wait(pending)  # a dead worker fails every pending future
                suspects = []
                for future in done:
                    job = pending.pop(future)
                    if isinstance(future.exception(), BrokenProcessPool):
                        suspects.append(job)
                    else:
                        yield _outcome(job, future)
                if suspects:
                    pool.shutdown(wait=True)
                    pool = ProcessPoolExecutor(max_workers=self.workers)
                    for job in suspects:
                        pool, outcome = self._alone(fn, job, pool)
                        yield outcome
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def _alone(
        self, fn: Callable[[J], R], job: J, pool: ProcessPoolExecutor
    ) -> tuple[ProcessPoolExecutor, Outcome[J, R]]:
        """Run a job that was in flight when a worker died alone in ``pool`` (a fresh one), up
        to 1 + retries times; the pool to go on with and the job's outcome."""
        for _ in range(1 + self.retries):
            future = pool.submit(fn, job)
            wait([future])
            if not isinstance(future.exception(), BrokenProcessPool):
                return pool, _outcome(job, future)
            pool.shutdown(wait=True)
            pool = ProcessPoolExecutor(max_workers=self.workers)
        reason = f"its worker process died {1 + self.retries} times running it"
        return pool, Outcome(job, error=f"WorkerDied: {reason}", exception=EngineError(reason))


def _outcome(job: J, future: Future[R]) -> Outcome[J, R]:
    err = future.exception()
    if err is None:
        return Outcome(job, future.result())
    return Outcome(job, error=describe(err), exception=err)


_END = object()


def _distributed() -> Any:
    """The ``distributed`` module, or an :class:`EngineError` with the install hint."""
    try:
        import distributed
    except ImportError as err:
        raise EngineError(
            f"a scheduler needs dask.distributed, which is not installed: {INSTALL_HINT}"
        ) from err
    return distributed


class DaskEngine(Engine):
    """Jobs on a dask.distributed cluster: each job one task, results gathered as they finish.

    The workers must be able to import the job function (``pip install selfright`` on every
    worker machine); results travel back to the caller, so no shared file system is needed.
    An address is connected to at once (so a wrong one fails before any work) and the client
    is closed by :meth:`close`.

    Args:
        scheduler: Scheduler address (``tcp://HOST:PORT``) or a connected ``distributed.Client``
            (left open by :meth:`close`).
        max_pending: Tasks submitted ahead of the results consumed, per worker thread (1: a
            worker holds only the task it runs, so its death is charged to that task alone).
        retries: Further submissions of a job whose task failed with ``KilledWorker`` (see the
            module docstring); a job that raises is not retried.
        timeout: Time to wait for the scheduler when connecting [s].
    """

    def __init__(
        self, scheduler: Any, max_pending: int = 1, retries: int = 1, timeout: float = 10.0
    ) -> None:
        distributed = _distributed()
        self.max_pending = check(Integer(ge=1), max_pending, path="max_pending")
        self.retries = check(Integer(ge=0), retries, path="retries")
        self._owned = not isinstance(scheduler, distributed.Client)
        if not self._owned:
            self.client = scheduler
            return
        if not isinstance(scheduler, str) or not scheduler.strip():
            raise InvalidValue("scheduler", scheduler, "must be tcp://HOST:PORT or a Client")
        try:
            self.client = distributed.Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as err:
            raise EngineError(f"cannot reach the scheduler {scheduler}: {describe(err)}") from err

    def close(self) -> None:
        """Close the client this engine opened."""
        if self._owned:
            self.client.close()

    def outcomes(self, fn: Callable[[J], R], jobs: Iterable[J]) -> Iterator[Outcome[J, R]]:
        """Yield each job's outcome as its task finishes; cancels the rest if the consumer stops."""
        distributed = _distributed()
        todo = iter(jobs)
        pending: dict[str, tuple[Any, J, int]] = {}
        running = distributed.as_completed()

        def submit(job: J, attempt: int) -> None:
            future = self.client.submit(fn, job, pure=False)
            pending[future.key] = (future, job, attempt)
            running.add(future)

        try:
            exhausted, limit, recount = False, 0, 0.0
            while True:
                if time.monotonic() >= recount:  # workers may join or leave
                    limit = self.max_pending * max(1, sum(self.client.nthreads().values()))
                    recount = time.monotonic() + RECOUNT_S
                while not exhausted and len(pending) < limit:
                    job = next(todo, _END)
                    if job is _END:
                        exhausted = True
                    else:
                        submit(job, 0)
                if not pending:
                    return
                future = next(running)
                _, job, attempt = pending.pop(future.key)
                outcome = _task_outcome(job, future)
                future.release()
                if _is_killed(outcome.exception) and attempt < self.retries:
                    submit(job, attempt + 1)
                else:
                    yield outcome
        finally:
            running.clear()
            self.client.cancel([f for f, _, _ in pending.values()])


def _is_killed(err: BaseException) -> bool:
    """Whether a job failed through the loss of its worker (and so may run again)."""
    from distributed.scheduler import KilledWorker

    return isinstance(err, KilledWorker | TaskLost)


def make_engine(workers: int | None = None, scheduler: str | None = None) -> Engine:
    """The engine a command line asks for: a :class:`DaskEngine` on ``scheduler`` if given,
    else a :class:`LocalEngine` of ``workers`` processes (``None`` = every CPU)."""
    if scheduler is None:
        return LocalEngine(workers)
    if workers is not None:
        raise InvalidValue("workers", workers, "do not apply with a scheduler")
    return DaskEngine(scheduler)


def _task_outcome(job: J, future: Any) -> Outcome[J, Any]:
    """The outcome of a finished task (its result is fetched now and may be lost meanwhile)."""
    if future.status in ("finished", "error"):
        try:
            return Outcome(job, future.result())
        except Exception as err:  # the task's own error, or the loss of its result
            return Outcome(job, error=describe(err), exception=err)
    reason = f"its task was {future.status}"
    return Outcome(job, error=f"TaskLost: {reason}", exception=TaskLost(reason))
